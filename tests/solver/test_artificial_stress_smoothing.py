"""The artificial stress from the kernel-smoothed stress (`physics.artificial_stress_smoothing`,
solver/artificial_stress.py): R_i = R(σ̄_i), σ̄_i = Σ_j V_j σ_j W_ij / Σ_j V_j W_ij.

- a uniform stress is its own average, so R is the unsmoothed R at every particle, surface
  included (the Shepard normalisation);
- a checkerboard stress (tension ± an alternating part) is averaged out: R follows the mean
  tension, not the particle's own stress — the point of the option;
- the half-list path, on one or several blocks, a frozen tail included, gives the full-list
  result to round-off;
- in a cut it removes most of the artificial stress's work (the energy ledger's unaccounted
  internal energy)."""

import numpy as np
import pytest

import solver
from solver import fields as f
from solver import step as st
from solver.artificial_stress import artificial_stress, smoothed_artificial_stress
from solver.block import Block
from solver.packed import pair_buffer
from tests.solver.test_momentum_correction import jittered_lattice
from tests.solver.test_physics_gradient import DX

EPS = 0.3


def block_with_lists(half, stress):
    """A jittered 16 × 11 block with the stress `stress(state)` = (σ_xx, σ_yy, σ_xy) set as
    S − pI (S_zz = 0), binned and listed by the gradient pass (half or full list: `nbr`)."""
    mat, state, _ = jittered_lattice(16, 11, 11, 5.0)
    b = Block(state, mat, DX, artificial_stress=True, artificial_stress_smoothing=True)
    sxx, syy, sxy = stress(state)
    p = -0.5 * (sxx + syy)
    state[f.P] = p
    state[f.SXX] = sxx + p
    state[f.SYY] = syy + p
    state[f.SXY] = sxy
    b.ns.bin(b.state)  # bins and gathers the full Verlet list
    ns = b.ns
    if half:  # the half pass keeps the pairs j > i of the full list (step.gradient_half_block)
        side = np.zeros((1, st.HALF_SIDE_ROWS, 1))
        st.gradient_pass_half(
            b.state, b.work, side, pair_buffer(b.state.shape[1]), *ns.lists(), b.opts
        )
    else:
        st.gradient_pass(b.state, b.work, *ns.lists(), b.opts)
    return b


def smoothed_r(b, half, blocks=1, n_active=-1):
    n = b.state.shape[1]
    side = np.zeros((blocks, st.HALF_SIDE_ROWS, n if blocks > 1 else 1))
    work = b.work.copy()
    smoothed_artificial_stress(
        b.state, work, side, pair_buffer(n), b.ns.nbr, b.ns.nnb, b.ns.nb_w, b.h, EPS, half,
        n_active,
    )  # fmt: skip
    assert not side.any()  # added in and cleared for the next pass
    return work[[f.RXX, f.RYY, f.RXY]]


def own_r(state):
    return np.array(
        [
            artificial_stress(
                state[f.SXX, i] - state[f.P, i],
                state[f.SYY, i] - state[f.P, i],
                state[f.SXY, i],
                state[f.RHO, i],
                EPS,
            )  # fmt: skip
            for i in range(state.shape[1])
        ]
    ).T


def uniform_tension(state):
    n = state.shape[1]
    return np.full(n, 300e6), np.full(n, 100e6), np.full(n, 50e6)


def test_a_uniform_stress_gives_the_unsmoothed_r_everywhere():
    b = block_with_lists(False, uniform_tension)
    r = smoothed_r(b, False)
    expected = own_r(b.state)
    assert np.abs(expected).max() > 0.0
    np.testing.assert_allclose(r, expected, rtol=1e-12, atol=0.0)


def test_a_checkerboard_stress_is_averaged_to_its_mean_tension():
    """σ_xx = 200 MPa ± 400 MPa alternating on the lattice: the particle's own stress is
    tensile on one colour (R ≠ 0) and compressive on the other (R = 0); the smoothed stress
    of an interior particle is near the 200 MPa mean on both."""

    def checker(state):
        ix = np.round(state[f.X0] / DX - 0.5).astype(int)
        iy = np.round(state[f.Y0] / DX - 0.5).astype(int)
        sign = np.where((ix + iy) % 2 == 0, 1.0, -1.0)
        n = state.shape[1]
        return 200e6 + 400e6 * sign, np.zeros(n), np.zeros(n)

    b = block_with_lists(False, checker)
    r = smoothed_r(b, False)
    own = own_r(b.state)
    s = b.state
    x0, y0 = s[f.X0] / DX, s[f.Y0] / DX
    interior = (x0 > 3) & (x0 < 13) & (y0 > 3) & (y0 < 8)
    mean_r = artificial_stress(200e6, 0.0, 0.0, s[f.RHO][interior].mean(), EPS)[0]
    assert np.count_nonzero(own[0, interior] == 0.0) > 10  # the compressive colour: no R
    # the smoothed R of every interior particle within 25 % of the mean tension's R, where the
    # particle's own R is 0 or three times it
    np.testing.assert_allclose(r[0, interior], mean_r, rtol=0.25)


@pytest.mark.parametrize("frozen", [0, 40])
@pytest.mark.parametrize("blocks", [1, 2, 3])
def test_half_lists_give_the_full_list_result(frozen, blocks):
    rng = np.random.default_rng(5)

    def random_stress(state):
        n = state.shape[1]
        return rng.normal(1e8, 3e8, n), rng.normal(1e8, 3e8, n), rng.normal(0.0, 1e8, n)

    full_b = block_with_lists(False, random_stress)
    rng = np.random.default_rng(5)
    half_b = block_with_lists(True, random_stress)
    n = full_b.state.shape[1]
    n_active = n - frozen if frozen else -1
    m = n - frozen
    full = smoothed_r(full_b, False, 1, n_active)
    half = smoothed_r(half_b, True, blocks, n_active)
    scale = np.abs(full[:, :m]).max()
    assert scale > 0.0
    np.testing.assert_allclose(half[:, :m], full[:, :m], rtol=0, atol=1e-11 * scale)


def tiny_cut(smoothing):
    scene = solver.load_scene(
        {
            "cut": {"length_mm": 0.1, "speed_m_min": 600.0},
            "resolution": {"particles_per_chip": 4},
            "physics": {"artificial_stress_smoothing": smoothing},
        }
    )
    return solver.simulate(scene).to_dict()


def test_smoothing_removes_most_of_the_artificial_stress_work_in_a_cut():
    """The tiny cut of test_verification_cut: the internal energy no physical term accounts for
    is the artificial stress's work (−3.4 % of the tool's work with R from the particle's own
    stress); with the smoothed stress it must be under half of that, with finite results."""
    own, smoothed = tiny_cut(False), tiny_cut(True)
    share = {
        name: d["energy"]["unaccounted_internal_j_per_mm"] / d["energy"]["tool_work_j_per_mm"]
        for name, d in (("own", own), ("smoothed", smoothed))
    }
    print(share, own["forces"]["fc_n_per_mm"], smoothed["forces"]["fc_n_per_mm"])
    assert share["own"] < -0.02  # the artificial stress's work is there to remove
    assert abs(share["smoothed"]) < 0.5 * abs(share["own"])
    assert smoothed["health"]["nan_count"] == 0 and smoothed["health"]["particles_lost"] == 0
