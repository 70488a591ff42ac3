"""The solver of an earlier revision against the working tree's, in one process (issue #7).

    python bench/revision_ab.py --rev af8a8e6 [--ppc 13 30] [--threads 1 2] [--rounds 10]
                                [--steps 40] [--profile 10] [--json]

REV's solver/ and bench/cutting.py are unpacked under .venv/revisions/SHA/ as the package
`solver_rev` and the module `cutting_rev` (their imports of `solver` rewritten; REV's kernels
in their own Numba cache folder, numba_cache.py), so the two solvers load side by side. Per
case (bench/scaling.py's CASES, by particles per chip) and thread count, each side's own
`make_run` builds the same scene (the default cut, freezing off); both are brought to contact,
then timed in alternate turns, the order swapped every round, over the same particle-updates
as bench/scaling.py times. Printed: the per-round ratio of PU/s, working tree over REV (median
and range), and whether the two runs' state, work and clock agree to the last bit at contact
and after the last round — a change meant to leave every result alone is checked by the same
run that times it. `--profile N`: after each round's timings, N steps of each side's
`profile_steps` (a timer around each compiled pass), in the same alternating order: the
median ms per step of each pass and their ratio. Whole processes on these 2-vCPU hosts differ
by up to ±25 %; a round's two timings are seconds apart.
"""

from __future__ import annotations

import argparse
import importlib
import io
import json
import math
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tarfile
from datetime import UTC, datetime
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cutting  # noqa: E402
from scaling import CASES, REFERENCE_PARTICLES  # noqa: E402

from solver import numba_cache  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = "solver_rev"
BENCH_MODULE = "cutting_rev"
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
    """REV's solver/ as PACKAGE and its bench/cutting.py as BENCH_MODULE.py under base/SHA
    (kept: its Numba cache stays valid); the folder to put on sys.path."""
    base = base or ROOT / ".venv" / "revisions"
    dest = base / sha
    if (dest / f"{BENCH_MODULE}.py").exists():
        return dest
    cmd = ["git", "-C", str(ROOT), "archive", "--format=tar", sha, "solver", "bench/cutting.py"]
    tar = subprocess.run(cmd, check=True, capture_output=True).stdout
    tmp = dest.with_name(dest.name + ".part")
    shutil.rmtree(tmp, ignore_errors=True)
    with tarfile.open(fileobj=io.BytesIO(tar)) as t:
        t.extractall(tmp, filter="data")
    for path in [*(tmp / "solver").rglob("*.py"), tmp / "bench" / "cutting.py"]:
        path.write_text(rename_imports(path.read_text()))
    shutil.rmtree(dest, ignore_errors=True)
    tmp.rename(dest)
    (dest / "solver").rename(dest / PACKAGE)
    (dest / "bench" / "cutting.py").rename(dest / f"{BENCH_MODULE}.py")
    (dest / "bench").rmdir()
    return dest


def load_revision(sha: str, base: Path | None = None):
    """REV's bench/cutting.py as a module, on REV's solver. Its numba_cache points Numba's
    cache at REV's own digest folder while its kernels are decorated; the live solver's is
    put back after, so that a module either imports later caches in its own solver's folder."""
    folder = str(unpack_revision(sha, base))
    if folder not in sys.path:
        sys.path.insert(0, folder)
    live = numba_cache.CACHE_DIR
    try:
        importlib.import_module(f"{PACKAGE}.driver")
        return importlib.import_module(BENCH_MODULE)
    finally:
        numba.config.CACHE_DIR = live


def same(a, b) -> bool:
    return all(
        x.shape == y.shape and np.array_equal(x, y)
        for x, y in ((a.state, b.state), (a.work, b.work), (a.clock, b.clock))
    )


def paired(sides, ppc, length, threads, steps, rounds, profile=0) -> dict:
    """`sides`: {"rev": REV's bench/cutting module, "now": the working tree's}."""
    numba.set_num_threads(threads)
    runs = {}
    for name, side in sides.items():
        runs[name] = side.make_run(None, ppc, length)
        runs[name].use_threads(threads, min_particles=0)
        side.advance_to_contact(runs[name])
    at_contact = same(runs["rev"], runs["now"])
    n = runs["now"].state.shape[1]
    steps = max(1, -(-steps * REFERENCE_PARTICLES // n))
    pu = {"rev": [], "now": []}
    passes = {"rev": {}, "now": {}}
    for k in range(rounds):
        order = ("rev", "now") if k % 2 == 0 else ("now", "rev")
        for name in order:
            done, wall, _ = sides[name].timed_steps(runs[name], steps)
            pu[name].append(n * done / wall)
        for name in order if profile else ():
            for key, s in sides[name].profile_steps(runs[name], profile).items():
                passes[name].setdefault(key, []).append(1e3 * s / profile)
    ratio = [b / a for a, b in zip(pu["rev"], pu["now"], strict=True)]
    row = {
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
    if profile:
        row["pass_ms_per_step"] = {
            key: {
                "rev": statistics.median(passes["rev"][key]),
                "now": statistics.median(passes["now"].get(key, [math.nan])),
            }
            for key in passes["rev"]
        }
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rev", default="HEAD", help="the git revision to time against")
    ap.add_argument("--ppc", type=int, nargs="*", default=[13, 30])
    ap.add_argument("--threads", type=int, nargs="*", default=[1, 2])
    ap.add_argument("--rounds", type=int, default=10)
    ap.add_argument("--steps", type=int, default=40, help="of the ~25k case, per timing")
    ap.add_argument("--profile", type=int, default=0, help="steps of profile_steps per round")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    out = sys.stderr if a.json else sys.stdout
    sha = rev_sha(a.rev)
    sides = {"rev": load_revision(sha), "now": cutting}
    lengths = dict(CASES)
    outer = numba.get_num_threads()
    rows = []
    try:
        for ppc in a.ppc:
            for t in a.threads:
                r = paired(sides, ppc, lengths.get(ppc), t, a.steps, a.rounds, a.profile)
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
                for key, ms in r.get("pass_ms_per_step", {}).items():
                    if ms["rev"] > 0.01:
                        print(
                            f"    {key:16s} rev {ms['rev']:8.3f}  now {ms['now']:8.3f} ms/step  "
                            f"now/rev {ms['now'] / ms['rev']:.3f}",
                            file=out,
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
