"""Software prefetch in the half-pair passes (solver/prefetch.py) is a hint only: the passes
and a short cut give bit for bit the same numbers with it and without, at any distance,
including one that reaches past the end of every array."""

import numpy as np
import pytest

from solver import fields as f
from solver import step as st
from solver.artificial_stress import smoothed_artificial_stress
from solver.packed import pair_buffer
from solver.prefetch import PREFETCH_DISTANCE, last_level_cache_bytes, prefetch_distance
from tests.solver.test_freezing import advance, small_run
from tests.solver.test_half_pairs import random_block


def pair_passes(b, blocks, distance, pk=None):
    """The step's three half-pair passes in chunk.run_chunk's order (gradient, smoothing,
    force) on copies of b's state, work and lists, with the packed rows pk (fresh ones when
    None); those copies."""
    b.opts[st.O_PREFETCH] = distance
    state = b.state.copy()
    work = b.work.copy()
    lists = [a.copy() for a in b.ns.lists()]
    n = state.shape[1]
    side = np.zeros((blocks, st.HALF_SIDE_ROWS, n if blocks > 1 else 1))
    pk = pair_buffer(n) if pk is None else pk
    st.gradient_pass_half(state, work, side, pk, *lists, b.opts)
    vl, vnn, nbr, nnb, nb_dwr, nb_w = lists
    smoothed_artificial_stress(
        state, work, side, pk, nbr, nnb, nb_w, b.h, 0.3, True, -1, distance
    )  # fmt: skip
    st.force_pass_half(state, work, side, b.temp, nbr, nnb, nb_dwr, nb_w, b.mat, b.opts)
    return [state, work, *lists]


@pytest.mark.parametrize("blocks", [1, 3])
def test_pair_passes_are_bit_identical_with_and_without_prefetch(blocks):
    b = random_block(True)
    assert b.opts[st.O_PREFETCH] == 0  # a small block's arrays fit in the cache
    rng = np.random.default_rng(3)
    for row in (f.SXX, f.SYY, f.SXY, f.P):  # stresses for the smoothing pass (tension somewhere)
        b.state[row] = rng.normal(0.0, 1e9, b.state.shape[1])
    off = pair_passes(b, blocks, 0)
    assert off[5].sum() > 0 and np.any(off[1][f.RXX] != 0.0)  # pairs listed, R smoothed
    for distance in (1, PREFETCH_DISTANCE, 10 * b.state.shape[1]):
        on = pair_passes(b, blocks, distance)
        for a, c in zip(off, on, strict=True):
            assert np.array_equal(a, c)


def test_a_cut_is_bit_identical_with_and_without_prefetch():
    off = small_run(freeze=False, length_mm=0.05)
    on = small_run(freeze=False, length_mm=0.05)
    assert off.opts[st.O_PREFETCH] == 0  # a small run's arrays fit in the cache
    on.opts[st.O_PREFETCH] = PREFETCH_DISTANCE
    advance(off, 0.3)
    advance(on, 0.3)
    assert np.array_equal(off.state, on.state)
    assert np.array_equal(off.work, on.work)
    assert off.particle_updates == on.particle_updates > 0


def test_prefetch_only_where_the_arrays_do_not_fit_in_the_cache():
    llc = last_level_cache_bytes()
    assert llc >= 1024 * 1024  # read from sysfs, or the 32 MiB fallback
    half = np.zeros(llc // 16)  # llc / 2 bytes
    assert prefetch_distance(half) == 0
    assert prefetch_distance(half, half, half) == PREFETCH_DISTANCE
    assert PREFETCH_DISTANCE > 0
