"""Throughput against problem size and threads (issue #7): PU/s of the default Ti6Al4V cut
(full physics, freezing off) from ~5k to ~400k particles on 1 and 2 threads.

    python bench/scaling.py [--steps 100] [--threads 1 2] [--repeats 3] [--json]

The size is set by particles per chip (13, 30, 60, 100) and, for the largest, a longer cut
(0.9 mm at 100 ppc); each case is timed as in bench/cutting.py (compiled chunk, compilation
and set-up excluded) over at least as many particle-updates as `--steps` steps of the ~25k
case (so the 4.8k case runs ~520 steps: 100 of them take ~0.07 s on two threads, too short
to time), `--repeats` times in a row, and the median timing is reported (every timing is in
the JSON). Printed: PU/s per case, PU/s relative to the ~25k case, and the 2-thread parallel
efficiency PU/s(2) / (2 PU/s(1)).

`--paired`: instead, per case, one run on one thread and one on two, brought to contact, then
timed in alternate turns (`--repeats` rounds, the order swapped every round): the efficiency of
each round and their median and range. Whole processes and minutes apart differ by up to
±25 % on these 2-vCPU machines; a round's two timings are seconds apart. `--host-state`
(with `--paired`): before each round, how much cache the host lends each CPU
(bench/host_state.py, ~0.5 s; its 64 MiB lap also evicts the cut's arrays, so each round's
first timing starts from memory, a few ms of ~1 s), kept with the round, and the efficiency's
median over the rounds in which every CPU held 4 MiB and over those in which one did not.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
from datetime import UTC, datetime
from pathlib import Path

import numba

sys.path.insert(0, str(Path(__file__).resolve().parent))
import host_state  # noqa: E402
from cutting import advance_to_contact, make_run, measure, timed_steps  # noqa: E402

CASES = [(13, None), (30, None), (60, None), (100, 0.9)]  # (ppc, cut length mm)
REFERENCE_PARTICLES = 25_110  # the ppc 30 case: every case is timed over --steps of its work
HOST_LOADS = 500_000  # per CPU and size in each round's host_state snapshot


def paired_efficiency(ppc, length, steps, min_updates, rounds, host=False) -> dict:
    """One run per thread count (1, 2) of the case, timed in alternate turns; `host`: a
    host_state snapshot before each round."""
    runs = {}
    for t in (1, 2):
        runs[t] = make_run(None, ppc, length)
        runs[t].use_threads(t, min_particles=0)
        advance_to_contact(runs[t])
    n = runs[1].state.shape[1]
    steps = max(steps, -(-min_updates // n))
    pu = {1: [], 2: []}
    states = []
    for k in range(rounds):
        if host:
            states.append(host_state.snapshot(loads=HOST_LOADS))
        for t in (1, 2) if k % 2 == 0 else (2, 1):
            done, wall, _ = timed_steps(runs[t], steps)
            pu[t].append(n * done / wall)
    eff = [b / (2.0 * a) for a, b in zip(pu[1], pu[2], strict=True)]
    by_state = {}
    if host:
        for key, holds in (("held", True), ("not_held", False)):
            e = [x for x, s in zip(eff, states, strict=True) if s["holds_probe"] == holds]
            by_state[f"efficiency_median_{key}"] = statistics.median(e) if e else None
            by_state[f"rounds_{key}"] = len(e)
        by_state["host_state"] = states
    return {
        "ppc": ppc,
        "particles": n,
        "steps_per_timing": steps,
        "pu_per_s_1": pu[1],
        "pu_per_s_2": pu[2],
        "efficiency_median": statistics.median(eff),
        "efficiency_min": min(eff),
        "efficiency_max": max(eff),
        **by_state,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--threads", type=int, nargs="*", default=[1, 2])
    ap.add_argument("--ppc", type=int, nargs="*", default=None, help="only these cases")
    ap.add_argument("--repeats", type=int, default=3, help="timings per case (median kept)")
    ap.add_argument("--paired", action="store_true", help="1 and 2 threads in alternate turns")
    ap.add_argument(
        "--host-state", action="store_true", help="with --paired: the host's cache share per round"
    )
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    out = sys.stderr if a.json else sys.stdout
    rows = []
    if a.paired:
        for ppc, length in CASES:
            if a.ppc and ppc not in a.ppc:
                continue
            r = paired_efficiency(
                ppc, length, a.steps, a.steps * REFERENCE_PARTICLES, max(2, 2 * a.repeats),
                a.host_state,
            )  # fmt: skip
            rows.append(r)
            print(
                f"ppc {ppc:3d}  {r['particles']:7d} particles  1 thr "
                f"{statistics.median(r['pu_per_s_1']):.3e}  2 thr "
                f"{statistics.median(r['pu_per_s_2']):.3e} PU/s  paired efficiency "
                f"{r['efficiency_median']:.0%} ({r['efficiency_min']:.0%}–{r['efficiency_max']:.0%})",
                file=out,
                flush=True,
            )
            if a.host_state:
                held, other = r["efficiency_median_held"], r["efficiency_median_not_held"]
                print(
                    f"          every CPU held {host_state.PROBE_MIB:g} MiB in "
                    f"{r['rounds_held']} rounds (median "
                    f"{'—' if held is None else f'{held:.0%}'}), not in {r['rounds_not_held']} "
                    f"(median {'—' if other is None else f'{other:.0%}'})",
                    file=out,
                    flush=True,
                )
        return _finish(a, argv, rows)
    for ppc, length in CASES:
        if a.ppc and ppc not in a.ppc:
            continue
        for t in a.threads:
            if t > numba.config.NUMBA_NUM_THREADS:
                continue
            r = measure(
                None, ppc, a.steps, t, False, length,
                min_updates=a.steps * REFERENCE_PARTICLES, repeats=a.repeats,
            )  # fmt: skip
            r["cut_length_mm"] = length
            rows.append(r)
            print(
                f"ppc {ppc:3d}  {r['particles']:7d} particles  {t} thr  {r['steps']} steps  "
                f"{r['wall_s']:7.2f} s  {r['pu_per_s']:.3e} PU/s  "
                f"({r['pu_per_cpu_s']:.2e} per CPU s)  {r['bytes_per_particle']:.0f} B/particle",
                file=out,
                flush=True,
            )
    ref = {r["threads"]: r["pu_per_s"] for r in rows if r["ppc"] == 30}
    one = {r["ppc"]: r["pu_per_s"] for r in rows if r["threads"] == 1}
    for r in rows:
        r["relative_to_25k"] = r["pu_per_s"] / ref[r["threads"]] if r["threads"] in ref else None
        if r["threads"] == 2 and r["ppc"] in one:
            r["parallel_efficiency"] = r["pu_per_s"] / (2.0 * one[r["ppc"]])
    for r in rows:
        if r.get("parallel_efficiency") is not None:
            rel = r["relative_to_25k"]  # None when the 25k case was not run (--ppc)
            print(
                f"ppc {r['ppc']:3d}: 2-thread efficiency {r['parallel_efficiency']:.0%}, "
                f"PU/s vs 25k {'—' if rel is None else f'{rel:.2f}'}",
                file=out,
            )
    return _finish(a, argv, rows)


def _finish(a, argv, rows) -> int:
    meta = {
        "machine": platform.node(),
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "command": " ".join(["python", "bench/scaling.py", *(argv or sys.argv[1:])]),
        "numba_threading_layer": numba.config.THREADING_LAYER,
    }
    if a.json:
        print(json.dumps({"runs": rows, **meta}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
