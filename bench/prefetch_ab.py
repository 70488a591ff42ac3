"""Software prefetch in the half-pair passes on and off, in one process (issue #7).

    python bench/prefetch_ab.py [--ppc 30 100] [--threads 1] [--rounds 6] [--json]

Each case (the default Ti6Al4V cut as in bench/scaling.py: ppc 13, 30, 60, or 100 with a
0.9 mm cut, freezing off) is brought to contact once, then timed in alternating rounds with
`opts[O_PREFETCH]` = 0 and = PREFETCH_DISTANCE (the order swapped every round), each over the
same particle-updates as bench/scaling.py times. Whole processes on these 2-vCPU machines
differ by up to ±25 %, so the paired figure is the per-round ratio on / off (its median and
range); the prefetch changes no result (tests/solver/test_prefetch.py).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
from datetime import UTC, datetime
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from cutting import advance_to_contact, make_run, timed_steps  # noqa: E402
from scaling import CASES, REFERENCE_PARTICLES  # noqa: E402

from solver import step as st  # noqa: E402
from solver.prefetch import PREFETCH_DISTANCE  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ppc", type=int, nargs="*", default=[30, 100])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument("--steps", type=int, default=16, help="of the ~25k case, per timing")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    out = sys.stderr if a.json else sys.stdout
    rows = []
    for ppc, length in CASES:
        if ppc not in a.ppc:
            continue
        run = make_run(None, ppc, length)
        n = run.state.shape[1]
        run.use_threads(a.threads, min_particles=0)
        advance_to_contact(run)
        steps = max(4, -(-a.steps * REFERENCE_PARTICLES // n))
        pu = {0: [], PREFETCH_DISTANCE: []}
        for k in range(a.rounds):
            for d in (0, PREFETCH_DISTANCE) if k % 2 == 0 else (PREFETCH_DISTANCE, 0):
                run.opts[st.O_PREFETCH] = d
                done, wall, _ = timed_steps(run, steps)
                pu[d].append(n * done / wall)
        ratios = [b / c for c, b in zip(pu[0], pu[PREFETCH_DISTANCE], strict=True)]
        r = {
            "ppc": ppc,
            "particles": n,
            "threads": run.gauge.wanted,
            "steps_per_timing": steps,
            "pu_per_s_off": pu[0],
            "pu_per_s_on": pu[PREFETCH_DISTANCE],
            "ratio_median": statistics.median(ratios),
            "ratio_min": min(ratios),
            "ratio_max": max(ratios),
        }
        rows.append(r)
        print(
            f"ppc {ppc:3d}  {n:7d} particles  {r['threads']} thr  off {statistics.median(pu[0]):.3e}"
            f"  on {statistics.median(pu[PREFETCH_DISTANCE]):.3e} PU/s  on/off {r['ratio_median']:.3f}"
            f" ({r['ratio_min']:.3f}–{r['ratio_max']:.3f})",
            file=out,
            flush=True,
        )
    meta = {
        "machine": platform.node(),
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "command": " ".join(["python", "bench/prefetch_ab.py", *(argv or sys.argv[1:])]),
        "prefetch_distance": PREFETCH_DISTANCE,
    }
    if a.json:
        print(json.dumps({"runs": rows, **meta}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
