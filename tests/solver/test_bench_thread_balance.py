"""`bench/thread_balance.py` (issue #7): its timed force pass is step.force_pass_half with a
cycle counter around each block — the same sums to the last bit — and the counter advances.
(The timings themselves are the host's, not tested.)"""

import numpy as np

from solver import chunk as ch
from solver import fields as f
from solver import step as st
from solver.freezing import no_guard
from solver.packed import pair_buffer
from tests.solver.bench_scripts import load


def test_the_timed_force_pass_is_the_half_pass():
    tb = load("thread_balance")
    block, _ = load("taylor_bar").taylor_bar_block(1.0)
    side = st.half_side_buffer(2, block.state.shape[1])
    ns = block.ns
    n, why = ch.run_chunk(
        block.state, block.work, block.temp, block.dmg, ns.grid, ns.cell_start, ns.cell_count,
        ns.cell_particles, ns.particle_cell, *ns.lists(), block.mat, block.opts, block.tool,
        block.ledger, block.penetration, block.clock, np.inf, *(np.zeros(30) for _ in range(4)),
        side, pair_buffer(block.state.shape[1]), no_guard(),
    )  # fmt: skip
    assert n == 30 and why == ch.BUFFER_FULL
    # the bar still flies at one velocity before the wall: stir it, so the pairs' terms
    # (artificial viscosity, XSPH) are not all zero
    rng = np.random.default_rng(7)
    block.state[f.VX] += rng.normal(0.0, 5.0, block.state.shape[1])
    block.state[f.VY] += rng.normal(0.0, 5.0, block.state.shape[1])
    lists = (ns.nbr, ns.nnb, ns.nb_dwr, ns.nb_w)
    ref, timed = block.work.copy(), block.work.copy()
    st.force_pass_half(block.state, ref, side, block.temp, *lists, block.mat, block.opts)
    cyc = np.zeros(2, np.int64)
    tb.force_blocks_timed(block.state, timed, side, block.temp, *lists, block.mat, block.opts, cyc)
    rows = list(st.FORCE_SUMS)
    assert np.abs(ref[rows]).max() > 0.0
    np.testing.assert_array_equal(timed[rows], ref[rows])
    assert not side.any()  # the closing loop cleared the side rows, as the pass does
    assert (cyc > 0).all()
