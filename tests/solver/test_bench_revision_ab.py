"""`bench/revision_ab.py` (issue #7): an earlier revision's solver and bench/cutting.py unpack
as their own package and module, every import of `solver` in them rewritten, so that they load
beside the live ones without touching them. (Timing both takes their compilation, minutes: the benchmark's, not a test's.)"""

import subprocess
import sys

from tests.solver.bench_scripts import BENCH, load

ROOT = BENCH.parent


def test_imports_of_solver_are_rewritten_and_nothing_else():
    ab = load("revision_ab")
    src = (
        "from solver import fields as f\n"
        "from solver.kernel import w\n"
        "    from solver.outputs import build_result\n"
        "import solver\n"
        "import solvers_elsewhere\n"
        "from solverish import x\n"
        "# from solver import nothing: a comment\n"
        "x = 'import solver'\n"
    )
    assert ab.rename_imports(src) == (
        "from solver_rev import fields as f\n"
        "from solver_rev.kernel import w\n"
        "    from solver_rev.outputs import build_result\n"
        "import solver_rev as solver\n"
        "import solvers_elsewhere\n"
        "from solverish import x\n"
        "# from solver import nothing: a comment\n"
        "x = 'import solver'\n"
    )


def test_a_revision_loads_beside_the_live_solver(tmp_path):
    ab = load("revision_ab")
    sha = ab.rev_sha("HEAD")
    dest = ab.unpack_revision(sha, base=tmp_path)
    assert dest == tmp_path / sha
    sources = [*(dest / ab.PACKAGE).rglob("*.py"), dest / f"{ab.BENCH_MODULE}.py"]
    assert len(sources) > 20 and (dest / ab.PACKAGE / "materials").is_dir()
    for path in sources:
        assert not ab.IMPORT.search(path.read_text()), path  # no import of `solver` left
    assert ab.unpack_revision(sha, base=tmp_path) == dest  # kept, not unpacked again
    check = (
        "import sys, numba\n"
        "from pathlib import Path\n"
        "from tests.solver.bench_scripts import load\n"
        "import solver.driver\n"
        "live = numba.config.CACHE_DIR\n"
        f"cut = load('revision_ab').load_revision({sha!r}, Path({str(tmp_path)!r}))\n"
        "import solver_rev.driver\n"
        "assert numba.config.CACHE_DIR == live  # put back for the live solver\n"
        "assert solver_rev.numba_cache.CACHE_DIR != live  # REV's kernels: their own folder\n"
        "assert cut.CuttingRun is solver_rev.driver.CuttingRun is not solver.driver.CuttingRun\n"
        "assert cut.st.__name__ == 'solver_rev.step' and callable(cut.profile_steps)\n"
        f"assert solver_rev.__file__.startswith({str(dest)!r})\n"
        "assert solver_rev.driver.st.__name__ == 'solver_rev.step'\n"
        "print(len(solver_rev.DEFAULT_SCENE))\n"
    )
    r = subprocess.run([sys.executable, "-c", check], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip()
