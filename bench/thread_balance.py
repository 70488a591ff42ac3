"""How evenly the two threads of a cut run their halves (issue #7): a probe of the 4.8k efficiency.

    python bench/thread_balance.py [--ppc 13] [--length-mm L] [--seconds 30] [--steps 200] [--json]

The default Ti6Al4V scene at `--ppc` (freezing off; `--length-mm`: another cut length, as
bench/scaling.py's 400k case, `--ppc 100 --length-mm 0.9`) on two threads, as bench/cutting.py
times it: `--steps` steps of the compiled chunk (PU/s), then one extra half-pair force pass
(solver/step.py `force_half_block`, the largest pass) with a cycle counter (LLVM
`readcyclecounter`, the TSC) around each of its two blocks — numba's static schedule runs
block b on thread b, block 0 on the main thread — and so on for `--seconds`. The extra pass
only rewrites the force sums, which the next step recomputes before anything reads them.
Printed per probe: PU/s and t₁/t₀, the worker's block time over the main thread's (1 where the
two vCPUs run alike; both blocks hold the same number of particles and nearly the same pairs);
then the deciles of t₁/t₀ and the median PU/s of the balanced probes (|t₁/t₀ − 1| < 0.1)
and of the others. `--paired`: a second run of the case on one thread is timed in alternate
turns with the two-thread run (as bench/scaling.py --paired; the order swapped every round),
and each round's efficiency PU/s(2) / (2 PU/s(1)) is kept with its probe: the efficiency's
median over the balanced rounds and over the others. A benchmark: it prints figures, it never
fails on time.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

import numpy as np
from llvmlite import ir
from numba import njit, prange, types
from numba.core import cgutils
from numba.extending import intrinsic

sys.path.insert(0, str(Path(__file__).resolve().parent))
from cutting import advance_to_contact, make_run, timed_steps  # noqa: E402

from solver import step as st  # noqa: E402

BALANCED = 0.1  # |t1/t0 - 1| below this: the two threads ran their blocks alike


def balanced(row: dict) -> bool:
    return abs(row["t1_over_t0"] - 1.0) < BALANCED


@intrinsic
def cycles(typingctx):
    """The CPU's time-stamp counter (LLVM readcyclecounter; constant-rate on these hosts)."""

    def codegen(context, builder, sig, args):
        fnty = ir.FunctionType(ir.IntType(64), [])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.readcyclecounter")
        return builder.call(fn, [])

    return types.int64(), codegen


@njit(cache=True, parallel=True, fastmath=st.PAIR_FASTMATH)
def force_blocks_timed(state, work, side, temp, nbr, nnb, nb_dwr, nb_w, mat, opts, cyc):
    """step.force_pass_half's blocks, each timed into cyc[b]; then its closing loop."""
    n = state.shape[1]
    blocks = side.shape[0]
    for b in prange(blocks):
        t0 = cycles()
        st.force_half_block(
            state, work, side[b], temp, nbr, nnb, nb_dwr, nb_w, mat, opts, n,
            b * n // blocks, (b + 1) * n // blocks,
        )  # fmt: skip
        cyc[b] = cycles() - t0
    for i in prange(n):
        for b in range(blocks - 1):
            for q in range(st.HALF_SIDE_ROWS):
                work[st.FORCE_SUMS[q], i] += side[b, q, i]
                side[b, q, i] = 0.0


def probe(ppc, seconds, steps, out, paired=False, length_mm=None) -> dict:
    run = make_run(None, ppc, length_mm)
    run.use_threads(2, min_particles=0)
    if run.side.shape[0] != 2:
        raise SystemExit("needs two threads (NUMBA_NUM_THREADS ≥ 2)")
    advance_to_contact(run)
    one = None
    if paired:
        one = make_run(None, ppc, length_mm)
        one.use_threads(1, min_particles=0)
        advance_to_contact(one)
    ns, n = run.ns, run.state.shape[1]
    cyc = np.zeros(2, np.int64)
    args = (run.state, run.work, run.side, run.temp, ns.nbr, ns.nnb, ns.nb_dwr, ns.nb_w)
    force_blocks_timed(*args, run.mat, run.opts, cyc)  # compile (or load)
    rows = []
    t_start = time.perf_counter()
    while time.perf_counter() - t_start < seconds:
        row = {}
        if one is not None and len(rows) % 2 == 1:  # every other round: the one thread first
            d1, w1, _ = timed_steps(one, steps)
            row["pu_per_s_1"] = n * d1 / w1
        done, wall, _ = timed_steps(run, steps)
        force_blocks_timed(*args, run.mat, run.opts, cyc)
        if one is not None and len(rows) % 2 == 0:
            d1, w1, _ = timed_steps(one, steps)
            row["pu_per_s_1"] = n * d1 / w1
        row.update(
            t_s=time.perf_counter() - t_start, pu_per_s=n * done / wall,
            t1_over_t0=float(cyc[1] / cyc[0]),
        )  # fmt: skip
        if one is not None:
            row["efficiency"] = row["pu_per_s"] / (2.0 * row["pu_per_s_1"])
        rows.append(row)
        print(
            f"{row['t_s']:6.1f} s  {row['pu_per_s']:.3e} PU/s  t1/t0 {row['t1_over_t0']:.2f}"
            + (f"  efficiency {row['efficiency']:.0%}" if one is not None else ""),
            file=out,
            flush=True,
        )
    ratio = [r["t1_over_t0"] for r in rows]
    even = [r["pu_per_s"] for r in rows if balanced(r)]
    uneven = [r["pu_per_s"] for r in rows if not balanced(r)]
    res = {
        "ppc": ppc,
        "particles": n,
        "steps_per_probe": steps,
        "probes": rows,
        "t1_over_t0_deciles": statistics.quantiles(ratio, n=10) if len(ratio) > 1 else ratio,
        "balanced_probes": len(even),
        "pu_per_s_balanced": statistics.median(even) if even else None,
        "pu_per_s_unbalanced": statistics.median(uneven) if uneven else None,
    }
    if one is not None:
        for key, keep in (("balanced", True), ("unbalanced", False)):
            e = [r["efficiency"] for r in rows if balanced(r) == keep]
            res[f"efficiency_median_{key}"] = statistics.median(e) if e else None
        res["efficiency_median"] = statistics.median(r["efficiency"] for r in rows)
    return res


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ppc", type=int, default=13)
    ap.add_argument("--length-mm", type=float, default=None)
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--paired", action="store_true", help="and a one-thread run, alternately")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    out = sys.stderr if a.json else sys.stdout
    r = probe(a.ppc, a.seconds, a.steps, out, a.paired, a.length_mm)
    fmt = lambda v: "—" if v is None else f"{v:.3e}"  # noqa: E731
    print(
        f"{r['particles']} particles, {len(r['probes'])} probes: t1/t0 deciles "
        + " ".join(f"{q:.2f}" for q in r["t1_over_t0_deciles"])
        + f"; PU/s balanced {fmt(r['pu_per_s_balanced'])} ({r['balanced_probes']} probes), "
        f"unbalanced {fmt(r['pu_per_s_unbalanced'])}",
        file=out,
    )
    if a.paired:
        pct = lambda v: "—" if v is None else f"{v:.0%}"  # noqa: E731
        print(
            f"paired efficiency median {pct(r['efficiency_median'])}: balanced rounds "
            f"{pct(r['efficiency_median_balanced'])}, unbalanced "
            f"{pct(r['efficiency_median_unbalanced'])}",
            file=out,
        )
    res = {
        **r,
        "machine": platform.node(),
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "command": " ".join(["python", "bench/thread_balance.py", *(argv or sys.argv[1:])]),
    }
    if a.json:
        print(json.dumps(res))
    return res


if __name__ == "__main__":
    main()
