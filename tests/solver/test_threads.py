"""The threads a cut runs on (solver/threads.py): the gauge gives up a thread while another
process keeps a core busy, and the executing thread count does not change a cut's trajectory
(the half-pair passes' blocks are fixed for the run)."""

import subprocess
import sys
import time

import numba
import numpy as np
import pytest

from solver import chunk as ch
from solver import fields as f
from solver import step as st
from solver import threads
from solver.freezing import no_guard
from solver.packed import pair_buffer
from solver.threads import CoreGauge
from tests.solver.bench_scripts import load

two_threads = pytest.mark.skipif(
    numba.config.NUMBA_NUM_THREADS < 2, reason="needs Numba built with two threads or more"
)


def test_gauge_gives_up_a_thread_to_a_busy_process():
    hog = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        time.sleep(0.3)  # started and spinning
        gauge = CoreGauge(2, cores=2)
        assert gauge.threads_now() == 1  # at once: the first reading waits out its interval
        time.sleep(1.0)  # this process sleeps: whatever the machine did was the others'
        others = gauge.others_busy_cores(gauge._read())
        assert others is not None and others >= threads.BUSY_CORE_SHARE
        assert gauge.threads_now() == 1
        assert gauge.reduced_readings == 2
    finally:
        hog.kill()
        hog.wait()


def test_gauge_counts_this_process_as_its_own():
    """Busy in this process only (one core for 0.5 s): its CPU time is not the others' load,
    which would rise by ≈ 1 core if it were counted. The others' load is first read over an
    idle 0.5 s (other jobs on the machine are then part of the baseline); where they leave no
    core free for the busy loop the difference cannot show, and the test says so."""
    gauge = CoreGauge(2, cores=2)
    time.sleep(0.5)
    idle = gauge._read()
    baseline = gauge.others_busy_cores(idle)
    if baseline is None:
        pytest.skip("no /proc/stat: the machine's busy time cannot be read")
    if baseline > gauge.cores - 1.0:  # no core left for the busy loop below
        pytest.skip(f"other processes keep {baseline:.2f} of {gauge.cores} cores busy")
    gauge._last = idle
    t0 = time.monotonic()
    while time.monotonic() - t0 < 0.5:
        pass
    now = gauge._read()
    own = now[2] - gauge._last[2]
    assert own > 0.3  # the busy loop above, as this process's CPU time
    others = gauge.others_busy_cores(now)
    assert others is not None and others < baseline + threads.BUSY_CORE_SHARE
    gauge._last = idle
    if baseline < threads.BUSY_CORE_SHARE:  # an idle machine: both cores free for the cut
        assert gauge.threads_now() == 2


def test_gauge_keeps_the_wanted_threads_without_proc_stat(monkeypatch):
    monkeypatch.setattr(threads, "_machine_busy_s", lambda: None)
    gauge = CoreGauge(2, cores=2)
    time.sleep(threads.MIN_INTERVAL_S + 0.05)
    assert gauge.threads_now() == 2
    assert CoreGauge(1).threads_now() == 1


@two_threads
def test_trajectory_does_not_depend_on_the_executing_threads():
    """Two blocks of the half-pair passes run on one thread and on two: the same state to the
    last bit after 700 steps of the Taylor bar (impact on the wall and yielding after ~210),
    while the prange totals (wall force, energies) may differ by round-off."""
    bench = load("taylor_bar")
    finals = []
    outer = numba.get_num_threads()
    try:
        for executing in (1, 2):
            block, n_bar = bench.taylor_bar_block(1.0)
            side = st.half_side_buffer(2, block.state.shape[1])
            numba.set_num_threads(executing)
            buffers = [np.zeros(700) for _ in range(4)]
            ns = block.ns
            done, why = 0, ch.NEIGHBOUR_OVERFLOW
            while why == ch.NEIGHBOUR_OVERFLOW:  # the bar compresses at the wall: widen, resume
                n, why = ch.run_chunk(
                    block.state, block.work, block.temp, block.dmg, ns.grid, ns.cell_start,
                    ns.cell_count, ns.cell_particles, ns.particle_cell, *ns.lists(), block.mat,
                    block.opts, block.tool, block.ledger, block.penetration, block.clock, np.inf,
                    *(b[done:] for b in buffers), side, pair_buffer(block.state.shape[1]), no_guard(),
                )  # fmt: skip
                done += int(n)
                assert why != ch.NEIGHBOUR_OVERFLOW or ns.grow()
            assert done == 700 and why == ch.BUFFER_FULL
            finals.append((block.state.copy(), buffers[0].copy(), block.ledger.copy()))
    finally:
        numba.set_num_threads(outer)
    (s1, t1, e1), (s2, t2, e2) = finals
    assert s1[f.EPS_P, :n_bar].max() > 1e-3  # it hit the wall and yielded
    assert np.abs(s1 - s2).max() == 0.0
    np.testing.assert_array_equal(t1, t2)
    np.testing.assert_allclose(e1, e2, rtol=1e-10, atol=1e-12 * np.abs(e1).max())
