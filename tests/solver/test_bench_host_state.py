"""`bench/host_state.py` (issue #7): the chain its latency probe follows visits every cache
line of the buffer once per lap, in a scattered order, and a probe leaves the process's CPU
mask as it found it. (The latencies themselves are the host's, not tested.)"""

import math
import os

import numpy as np

from tests.solver.bench_scripts import load


def test_the_chain_is_one_cycle_over_every_line():
    hs = load("host_state")
    nxt = hs.chain(0.25)  # 4 096 lines
    lines = nxt.size // hs.LINE_INTS
    assert lines == 4096
    p, seen, steps = 0, set(), []
    for _ in range(lines):
        assert p % hs.LINE_INTS == 0  # every hop lands on a line's first int64
        seen.add(p)
        q = int(nxt[p])
        steps.append(abs(q - p) // hs.LINE_INTS)
        p = q
    assert p == 0 and len(seen) == lines  # back at the start after exactly one lap
    assert hs.chase(nxt, lines) == 0 and hs.chase(nxt, 1) == nxt[0]
    # scattered: consecutive lines of the cycle are mostly not neighbours in memory
    assert np.median(steps) > 100


def test_a_probe_restores_the_cpu_mask_and_reports_each_cpu():
    hs = load("host_state")
    mask = os.sched_getaffinity(0)
    s = hs.snapshot(mib=(hs.PROBE_MIB, hs.MEMORY_MIB), loads=20_000)
    assert os.sched_getaffinity(0) == mask
    assert set(s["latency_ns"]) == {str(c) for c in mask}
    for d in s["latency_ns"].values():
        assert set(d) == {str(hs.PROBE_MIB), str(hs.MEMORY_MIB)}
        assert all(math.isfinite(v) and v > 0.0 for v in d.values())
    assert isinstance(s["holds_probe"], bool)
