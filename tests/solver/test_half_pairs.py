"""The half-pair passes (step.gradient_pass_half / force_pass_half, one block of particles per
thread) against the full-list passes: the same equations on the same operands, so every derived field agrees to
round-off, on a jittered block where every L_i ≠ I and with every pair term on (corrected and
plain stress, artificial viscosity and stress, XSPH, conduction), a frozen tail included."""

import numpy as np
import pytest

from solver import fields as f
from solver import material_params as mp
from solver import step as st
from solver.block import Block
from solver.neighbours import NeighbourSearch, gather_neighbours, make_grid, max_neighbours
from solver.packed import pair_buffer
from solver.thermal import THERMAL_CONDUCTION
from tests.solver.test_momentum_correction import jittered_lattice
from tests.solver.test_physics_gradient import DX

GRADIENT_ROWS = (f.GXX, f.GXY, f.GYX, f.GYY, f.LXX, f.LXY, f.LYY)
FORCE_ROWS = (f.AX, f.AY, f.DE, f.VISC_DE, f.XSPH_X, f.XSPH_Y, f.DT_COND)


def random_block(momentum_correction):
    mat, state, rng = jittered_lattice(16, 11, 11, 5.0)
    mat[mp.CONDUCTIVITY] = 7.0
    n = state.shape[1]
    temp = 300.0 + rng.uniform(0.0, 200.0, n)
    b = Block(state, mat, DX, thermal=THERMAL_CONDUCTION, temperature_k=temp,
              artificial_stress=True, xsph=True, momentum_correction=momentum_correction)  # fmt: skip
    return binned_with_random_stress(b, rng)


def binned_with_random_stress(b, rng):
    """Bin the block and give it random σ/ρ² and artificial stress R (the pair passes' inputs
    from the constitutive pass)."""
    n = b.state.shape[1]
    b.ns.bin(b.state)
    for row in (f.SIG_XX, f.SIG_YY, f.SIG_XY):
        b.work[row] = rng.normal(0.0, 1e9, n) / b.state[f.RHO] ** 2
    for row in (f.RXX, f.RYY, f.RXY):
        b.work[row] = rng.normal(0.0, 1e8, n) / b.state[f.RHO] ** 2
    return b


def passes(b, blocks, n_active):
    """Gradient + force pass, full (blocks = 0) or half on `blocks` blocks (more blocks than
    threads is allowed: the blocks then run in turn, and every term that crosses a block
    still goes through `side`); a copy of work and the step's list (nbr, nnb)."""
    work = b.work.copy()
    lists = [a.copy() for a in b.ns.lists()]
    if blocks:
        n = b.state.shape[1]
        side = np.zeros((blocks, st.HALF_SIDE_ROWS, n if blocks > 1 else 1))
        pk = pair_buffer(n)
        st.gradient_pass_half(b.state, work, side, pk, *lists, b.opts, n_active)
        assert not side.any()  # added in and cleared for the next pass
        st.force_pass_half(b.state, work, side, b.temp, *lists[2:], b.mat, b.opts, n_active)
        assert not side.any()
    else:
        st.gradient_pass(b.state, work, *lists, b.opts, n_active)
        st.force_pass(b.state, work, b.temp, *lists[2:], b.mat, b.opts, n_active)
    return work, lists[2], lists[3]


@pytest.mark.parametrize("corrected", [False, True])
@pytest.mark.parametrize("frozen", [0, 40])
@pytest.mark.parametrize("blocks", [1, 2, 3])
def test_half_pairs_give_the_full_list_result(corrected, frozen, blocks):
    b = random_block(corrected)
    n = b.state.shape[1]
    n_active = n - frozen if frozen else -1
    # a frozen particle keeps what its last active step left: mark it, the passes must not touch it
    b.work[:, n - frozen :] = 12345.0
    full, nbr_full, nnb_full = passes(b, 0, n_active)
    half, _, nnb_half = passes(b, blocks, n_active)
    m = n - frozen
    # each pair once, under its lower index: the pairs of two active particles are listed
    # twice in the full list, those with a frozen particle once (frozen ones have no list)
    both_active = sum(int(np.sum(nbr_full[i, : nnb_full[i]] < m)) for i in range(m))
    assert both_active % 2 == 0
    assert nnb_half[:m].sum() == both_active // 2 + (nnb_full[:m].sum() - both_active)
    for row in GRADIENT_ROWS + FORCE_ROWS + (f.RXX, f.SIG_XX):
        if row in (f.LXX, f.LXY, f.LYY) and not corrected:
            continue  # scratch on the half path when L is not kept
        scale = np.abs(full[row, :m]).max()
        assert scale > 0.0, row
        np.testing.assert_allclose(half[row, :m], full[row, :m], rtol=0, atol=1e-11 * scale)
    np.testing.assert_array_equal(half[:, m:], 12345.0)
    # momentum: Σ m a = 0 to round-off on the half path as well (nothing frozen)
    if not frozen:
        mass = b.state[f.MASS]
        scale = np.sum(mass * np.hypot(half[f.AX], half[f.AY]))
        assert abs(np.sum(mass * half[f.AX])) < 1e-12 * scale


def test_half_verlet_list_is_the_upper_half_with_its_own_count():
    """gather_neighbours(half=True) lists each pair once, under its lower index, and returns
    the largest count a row of that list had to hold; a row too narrow is counted in full
    and stored up to its width (the caller widens the list)."""
    b = random_block(True)
    ns = b.ns
    n = b.state.shape[1]
    args = (b.state, ns.grid, ns.cell_start, ns.cell_particles, ns.particle_cell)
    vl_full, vnn_full = np.zeros_like(ns.vl), np.zeros_like(ns.vnn)
    vl_half, vnn_half = np.zeros_like(ns.vl), np.zeros_like(ns.vnn)
    most_full = gather_neighbours(*args, vl_full, vnn_full, ns.r_list)
    most_half = gather_neighbours(*args, vl_half, vnn_half, ns.r_list, -1, True)
    assert most_full == vnn_full.max() and most_half == vnn_half.max()
    assert most_half < most_full <= ns.width
    for i in range(n):
        full = set(vl_full[i, : vnn_full[i]].tolist())
        assert set(vl_half[i, : vnn_half[i]].tolist()) == {j for j in full if j > i}
    assert 2 * vnn_half.sum() == vnn_full.sum()
    narrow = most_half - 3
    vl_narrow, vnn_narrow = np.zeros((n, narrow), dtype=ns.vl.dtype), np.zeros_like(ns.vnn)
    assert gather_neighbours(*args, vl_narrow, vnn_narrow, ns.r_list, -1, True) == most_half
    assert vnn_narrow.max() == narrow
    for i in range(n):
        assert (vl_narrow[i, : vnn_narrow[i]] == vl_half[i, : vnn_narrow[i]]).all()


def test_lists_sized_for_half_pairs_are_half_as_wide_and_bin_widens_them():
    """A search for half lists starts at half the room of a full one, with half its collapse
    bound; `bin` (the full list, set-up and tests) widens it to a full search first."""
    grid = make_grid(0.0, 1e-3, 0.0, 1e-3, 1.5e-5, 1e-5)
    full = NeighbourSearch(100, grid, 1.5, 1e-5)
    half = NeighbourSearch(100, grid, 1.5, 1e-5, half=True)
    assert half.width == max_neighbours(1.5, True) < 0.6 * full.width
    assert half.collapse_width == full.collapse_width // 2
    rng = np.random.default_rng(3)
    state = np.zeros((f.N_STATE, 100))
    state[f.X], state[f.Y] = rng.uniform(0.0, 1e-3, (2, 100))
    half.bin(state)
    assert not half.half and half.width == full.width
    assert half.collapse_width == full.collapse_width


@pytest.mark.parametrize("blocks", [0, 1, 2])
def test_pairs_of_fixed_particles_moving_together_are_skipped_exactly(blocks):
    """The force passes skip the pairs of two fixed particles with the same velocity
    (step.held_pair): every derived field but the fixed particles' own (discarded)
    accelerations is bit for bit what the passes give with the particles not marked fixed.
    Fixed here: the bottom rows at rest, a column moving together at 2 m/s (skipped too) and
    two particles moving apart from their fixed neighbours (not skipped: their pairs' work,
    viscous work and XSPH are not zero, so a skip would show in DE)."""
    mat, state, rng = jittered_lattice(16, 11, 5, 5.0)
    n = state.shape[1]
    row, col = np.divmod(np.arange(n), 16)
    bottom = row < 3
    column = (col < 3) & ~bottom
    state[f.VX, bottom] = 0.0
    state[f.VY, bottom] = 0.0
    state[f.VX, column] = 2.0
    state[f.VY, column] = 0.0
    apart = np.flatnonzero(bottom & (col == 8))[:2]
    state[f.VX, apart] = [1.0, -1.5]
    held = bottom | column
    b = random_block_from(mat, state, rng)
    marked = b.state.copy()
    marked[f.FIXED] = held.astype(np.float64)
    work_plain, _, _ = passes(b, blocks, -1)
    b.state[:] = marked
    work_fixed, _, _ = passes(b, blocks, -1)
    moving = ~held
    for r in FORCE_ROWS + GRADIENT_ROWS:
        cols = moving if r in (f.AX, f.AY) else slice(None)
        np.testing.assert_array_equal(work_fixed[r, cols], work_plain[r, cols], err_msg=str(r))
    # the skip did happen (the fixed particles' own accelerations lost their held pairs)
    assert not np.array_equal(work_fixed[f.AX, held], work_plain[f.AX, held])
    assert np.abs(work_plain[f.DE, apart]).min() > 0.0


def random_block_from(mat, state, rng):
    """random_block's fields on a given lattice, adiabatic (the skip is off when conducting)."""
    b = Block(state, mat, DX, artificial_stress=True, xsph=True, momentum_correction=True)
    return binned_with_random_stress(b, rng)
