"""The packed rows of the gradient and smoothing passes (solver/packed.py): line-aligned rows,
copies of exactly the fields each pass names, and scratch only — what a pass leaves in them
from an earlier call, or any garbage, changes nothing in its results."""

import numpy as np
import pytest

from solver import fields as f
from solver import packed as pkd
from solver import step as st
from tests.solver.test_half_pairs import random_block
from tests.solver.test_prefetch import pair_passes


@pytest.mark.parametrize("n", [1, 7, 1000])
def test_rows_start_on_a_cache_line(n):
    pk = pkd.pair_buffer(n)
    assert pk.shape == (n, pkd.ROW_WIDTH) and pk.dtype == np.float64
    assert pk.ctypes.data % pkd.LINE_BYTES == 0
    assert pk.strides[0] % pkd.LINE_BYTES == 0  # so every row does
    assert not pk.any()


def test_each_pack_copies_its_fields_into_its_columns():
    for inputs in (pkd.GRADIENT_INPUTS, pkd.SMOOTHING_INPUTS):
        assert len(set(inputs)) == len(inputs) <= pkd.SUM0  # never into the sums' line
    b = random_block(True)
    s = b.state
    pk = pkd.pair_buffer(s.shape[1])
    pkd.pack(s, pk, pkd.GRADIENT_INPUTS)
    gradient = {pkd.G_X: s[f.X], pkd.G_Y: s[f.Y], pkd.G_VX: s[f.VX], pkd.G_VY: s[f.VY],
                pkd.G_MASS: s[f.MASS], pkd.G_RHO: s[f.RHO]}  # fmt: skip
    for col, row in gradient.items():
        np.testing.assert_array_equal(pk[:, col], row)
    pkd.pack(s, pk, pkd.SMOOTHING_INPUTS)
    smoothing = {pkd.S_MASS: s[f.MASS], pkd.S_RHO: s[f.RHO], pkd.S_P: s[f.P],
                 pkd.S_SXX: s[f.SXX], pkd.S_SYY: s[f.SYY], pkd.S_SXY: s[f.SXY]}  # fmt: skip
    for col, row in smoothing.items():
        np.testing.assert_array_equal(pk[:, col], row)


@pytest.mark.parametrize("blocks", [1, 3])
def test_the_packed_rows_are_scratch(blocks):
    b = random_block(True)
    rng = np.random.default_rng(5)
    for row in (f.SXX, f.SYY, f.SXY, f.P):  # stresses for the smoothing pass (tension somewhere)
        b.state[row] = rng.normal(0.0, 1e9, b.state.shape[1])
    n = b.state.shape[1]
    clean = pair_passes(b, blocks, 0, pkd.pair_buffer(n))  # [state, work, *lists]
    assert np.abs(clean[1][list(st.FORCE_SUMS[:2])]).max() > 0.0
    dirty = pkd.pair_buffer(n)
    dirty[:] = rng.normal(0.0, 1e30, dirty.shape)
    dirty[::7] = np.nan
    again = pair_passes(b, blocks, 0, dirty)
    for a, c in zip(clean, again, strict=True):
        np.testing.assert_array_equal(a, c)
