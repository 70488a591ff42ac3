"""How much cache the host lends each CPU of this machine right now (issue #7).

    python bench/host_state.py [--mib 1 2 8 16] [--loads 1000000] [--json]

On the 2-vCPU cloud machines the benchmarks run on, the last-level cache sysfs reports
(32 MiB on the AMD EPYC Zen 5 kind) is shared with other tenants' CPUs, and how much of it a
vCPU keeps changes from one half-minute to the next: a chase of dependent loads over 4 MiB
took 18 ns per load on one vCPU and 140–160 ns (memory) on the other, then 18 ns on both a
minute later (docs/performance.md, "What the host lends each CPU"). A 2-thread cut whose
working set fits one CPU's share but not the other's runs at the slower thread's pace, so a
parallel-efficiency figure means little without this state beside it.

Per CPU and buffer size (4 and 64 MiB always, besides `--mib`): the mean latency of `--loads` dependent loads (one per 64-byte line,
in a random cyclic order, so neither the hardware prefetcher nor out-of-order execution hides
them), the calling thread pinned to that CPU. Cost: ~0.05–0.4 s per CPU and size.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from datetime import UTC, datetime

import numpy as np
from numba import njit

LINE_INTS = 8  # int64 per 64-byte cache line
PROBE_MIB = 4.0  # the size whose latency says whether a CPU's share holds a ~5k-particle cut
MEMORY_MIB = 64.0  # beyond any share: the latency of memory itself
# a CPU counts as holding PROBE_MIB when its latency there is below this share of its latency
# at MEMORY_MIB (Zen 5: 18–25 ns from the L3, 140–200 ns from memory)
HOLDS_SHARE = 1.0 / 3.0

_chains: dict[float, np.ndarray] = {}


def chain(mib: float, seed: int = 1) -> np.ndarray:
    """A buffer of `mib` MiB whose line k's first int64 holds the index of the next line's
    first int64, the lines visited in one random cycle."""
    if mib not in _chains:
        lines = max(2, int(mib * 2**20) // (8 * LINE_INTS))
        order = np.random.default_rng(seed).permutation(lines)
        nxt = np.zeros(lines * LINE_INTS, dtype=np.int64)
        nxt[order * LINE_INTS] = np.roll(order, -1) * LINE_INTS
        _chains[mib] = nxt
    return _chains[mib]


@njit(cache=True)
def chase(nxt, loads):
    """Follow the chain `loads` times (each load's address is the previous load's value)."""
    p = 0
    for _ in range(loads):
        p = nxt[p]
    return p


def load_latency_ns(cpu: int, mib: float, loads: int = 2_000_000) -> float:
    """Mean ns per dependent load over `mib` MiB, the calling thread pinned to `cpu`."""
    nxt = chain(mib)
    mask = os.sched_getaffinity(0)
    try:
        os.sched_setaffinity(0, {cpu})
        chase(nxt, nxt.size // LINE_INTS)  # one lap: the buffer into this CPU's caches
        t0 = time.perf_counter()
        chase(nxt, loads)
        return (time.perf_counter() - t0) * 1e9 / loads
    finally:
        os.sched_setaffinity(0, mask)


def snapshot(mib=(PROBE_MIB, MEMORY_MIB), loads: int = 1_000_000) -> dict:
    """Latency per CPU this process may run on and per size (`mib` must hold PROBE_MIB and
    MEMORY_MIB); `holds_probe`: whether every CPU holds PROBE_MIB (its latency there below
    HOLDS_SHARE of its latency at MEMORY_MIB)."""
    cpus = sorted(os.sched_getaffinity(0))
    ns = {c: {m: load_latency_ns(c, m, loads) for m in mib} for c in cpus}
    return {
        "time": datetime.now(UTC).isoformat(timespec="seconds"),
        "latency_ns": {str(c): {str(m): round(v, 1) for m, v in d.items()} for c, d in ns.items()},
        "holds_probe": all(d[PROBE_MIB] < HOLDS_SHARE * d[MEMORY_MIB] for d in ns.values()),
        "probe_mib": PROBE_MIB,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mib", type=float, nargs="*", default=[1.0, 2.0, 8.0, 16.0])
    ap.add_argument("--loads", type=int, default=1_000_000)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    s = snapshot(tuple(sorted({*a.mib, PROBE_MIB, MEMORY_MIB})), a.loads)
    out = sys.stderr if a.json else sys.stdout
    for c, d in s["latency_ns"].items():
        sizes = "  ".join(f"{m} MiB {v:6.1f} ns" for m, v in d.items())
        print(f"cpu {c}: {sizes}", file=out)
    print(f"every CPU holds {s['probe_mib']} MiB: {s['holds_probe']}", file=out)
    if a.json:
        meta = {
            "machine": platform.node(),
            "command": " ".join(["python", "bench/host_state.py", *(argv or sys.argv[1:])]),
        }
        print(json.dumps({**s, **meta}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
