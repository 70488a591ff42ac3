"""The solver of an earlier revision against the working tree's, in one process (issue #7).

    python bench/revision_ab.py --rev af8a8e6 [--ppc 13 30] [--threads 1 2] [--rounds 10]
                                [--steps 40] [--json]

`git archive REV solver` is unpacked under .venv/revisions/SHA/ as the package `solver_rev`
(its imports of `solver` rewritten; its own Numba cache folder, numba_cache.py), so the two
solvers load side by side. Per case (bench/scaling.py's CASES, by particles per chip) and
thread count, one run of each is built from the same scene (bench/cutting.make_run's: the
default cut, freezing off), brought to contact, then timed in alternate turns, the order
swapped every round, over the same particle-updates as bench/scaling.py times. Printed: the
per-round ratio of PU/s, working tree over REV (median and range), and whether the two runs'
state, work and clock agree to the last bit at contact and after the last round — a change
meant to leave every result alone is checked by the same run that times it. Whole processes
on these 2-vCPU hosts differ by up to ±25 %; a round's two timings are seconds apart.
"""

from __future__ import annotations

import argparse
import importlib
import io
import json
import platform
import re
import statistics
import subprocess
import sys
import tarfile
from datetime import UTC, datetime
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from cutting import advance_to_contact, make_run, timed_steps  # noqa: E402
from scaling import CASES, REFERENCE_PARTICLES  # noqa: E402

from solver import numba_cache  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = "solver_rev"
# `from solver import x`, `from solver.y import x`, `import solver` at any indent
IMPORT = re.compile(r"^(\s*)(from|import) solver(?=[\s.])", re.MULTILINE)


def rev_sha(rev: str) -> str:
    cmd = ["git", "-C", str(ROOT), "rev-parse", "--verify", f"{rev}^{{commit}}"]
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip()


def rename_imports(text: str) -> str:
    """The source of a solver module with its imports of `solver` made imports of PACKAGE
    (`import solver` binds the old name, so `solver.x` in the module still resolves)."""
    return IMPORT.sub(
        lambda m: (
            f"{m[1]}from {PACKAGE}" if m[2] == "from" else f"{m[1]}import {PACKAGE} as solver"
        ),
        text,
    )


def unpack_revision(sha: str, base: Path | None = None) -> Path:
    """REV's solver/ as PACKAGE under base/SHA (kept: its Numba cache stays valid); the folder
    to put on sys.path."""
    base = base or ROOT / ".venv" / "revisions"
    dest = base / sha
    pkg = dest / PACKAGE
    if (pkg / "__init__.py").exists():
        return dest
    cmd = ["git", "-C", str(ROOT), "archive", "--format=tar", sha, "solver"]
    tar = subprocess.run(cmd, check=True, capture_output=True).stdout
    tmp = dest.with_name(dest.name + ".part")
    with tarfile.open(fileobj=io.BytesIO(tar)) as t:
        t.extractall(tmp, filter="data")
    for path in (tmp / "solver").rglob("*.py"):
        path.write_text(rename_imports(path.read_text()))
    dest.mkdir(parents=True, exist_ok=True)
    (tmp / "solver").rename(pkg)
    tmp.rmdir()
    return dest


def load_revision(sha: str, base: Path | None = None):
    """PACKAGE's driver module, REV's solver. Its numba_cache points Numba's cache at REV's
    own digest folder while its kernels are decorated; the live solver's is put back after,
    so that a module either imports later caches in its own solver's folder."""
    folder = str(unpack_revision(sha, base))
    if folder not in sys.path:
        sys.path.insert(0, folder)
    live = numba_cache.CACHE_DIR
    try:
        importlib.import_module(PACKAGE)
        return importlib.import_module(f"{PACKAGE}.driver")
    finally:
        numba.config.CACHE_DIR = live


def rev_run(rev_solver, ppc: int, length_mm: float | None):
    """bench/cutting.make_run's scene, built by REV's solver."""
    scene = rev_solver.apply_parameters(dict(rev_solver.DEFAULT_SCENE), {"physics.freeze": False})
    scene = rev_solver.apply_parameters(scene, {"resolution.particles_per_chip": ppc})
    if length_mm is not None:
        scene["cut"]["length_mm"] = length_mm
    return rev_solver.driver.CuttingRun(rev_solver.load_scene(scene, max_particles=2_000_000))


def same(a, b) -> bool:
    return all(
        x.shape == y.shape and np.array_equal(x, y)
        for x, y in ((a.state, b.state), (a.work, b.work), (a.clock, b.clock))
    )


def paired(rev_solver, ppc, length, threads, steps, rounds) -> dict:
    runs = {"rev": rev_run(rev_solver, ppc, length), "now": make_run(None, ppc, length)}
    numba.set_num_threads(threads)
    for r in runs.values():
        r.use_threads(threads, min_particles=0)
        advance_to_contact(r)
    at_contact = same(runs["rev"], runs["now"])
    n = runs["now"].state.shape[1]
    steps = max(1, -(-steps * REFERENCE_PARTICLES // n))
    pu = {"rev": [], "now": []}
    for k in range(rounds):
        for name in ("rev", "now") if k % 2 == 0 else ("now", "rev"):
            done, wall, _ = timed_steps(runs[name], steps)
            pu[name].append(n * done / wall)
    ratio = [b / a for a, b in zip(pu["rev"], pu["now"], strict=True)]
    return {
        "ppc": ppc,
        "particles": n,
        "threads": threads,
        "steps_per_timing": steps,
        "pu_per_s_rev": pu["rev"],
        "pu_per_s_now": pu["now"],
        "ratio_median": statistics.median(ratio),
        "ratio_min": min(ratio),
        "ratio_max": max(ratio),
        "bit_identical_at_contact": at_contact,
        "bit_identical_at_end": same(runs["rev"], runs["now"]),
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rev", default="HEAD", help="the git revision to time against")
    ap.add_argument("--ppc", type=int, nargs="*", default=[13, 30])
    ap.add_argument("--threads", type=int, nargs="*", default=[1, 2])
    ap.add_argument("--rounds", type=int, default=10)
    ap.add_argument("--steps", type=int, default=40, help="of the ~25k case, per timing")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    out = sys.stderr if a.json else sys.stdout
    sha = rev_sha(a.rev)
    load_revision(sha)
    rev_solver = sys.modules[PACKAGE]
    lengths = dict(CASES)
    outer = numba.get_num_threads()
    rows = []
    try:
        for ppc in a.ppc:
            for t in a.threads:
                r = paired(rev_solver, ppc, lengths.get(ppc), t, a.steps, a.rounds)
                rows.append(r)
                print(
                    f"ppc {ppc:3d}  {r['particles']:7d} particles  {t} thr  now/rev "
                    f"{r['ratio_median']:.3f} ({r['ratio_min']:.3f}-{r['ratio_max']:.3f})  "
                    f"rev {statistics.median(r['pu_per_s_rev']):.3e}  now "
                    f"{statistics.median(r['pu_per_s_now']):.3e} PU/s  bit-identical at contact "
                    f"{r['bit_identical_at_contact']}, at end {r['bit_identical_at_end']}",
                    file=out,
                    flush=True,
                )
    finally:
        numba.set_num_threads(outer)
    meta = {
        "rev": sha,
        "machine": platform.node(),
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "command": " ".join(["python", "bench/revision_ab.py", *(argv or sys.argv[1:])]),
    }
    if a.json:
        print(json.dumps({"cases": rows, **meta}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
