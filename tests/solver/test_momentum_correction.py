"""The corrected-gradient momentum and energy equations (`physics.momentum_correction`,
step.force_pass; Bonet & Lok, CMAME 180 (1999) 97): conservation pair by pair, reduction to
the default form where L = I, and the Gray 2001 oscillating plate with the option on
(test_verification_plate.py has the set-up and the full table; docs/validation.md,
"Oscillating plate and the momentum correction").
"""

import numpy as np
import pytest

from solver import fields as f
from solver import step as st
from solver.block import Block
from solver.workpiece import rectangle
from tests.solver.test_physics_gradient import DX, elastic_material
from tests.solver.test_verification_plate import oscillating_plate


def jittered_lattice(nx, ny, seed, speed_m_s):
    """(material, state, rng): an nx × ny elastic block with positions jittered by ±0.2 dx
    (so every L_i ≠ I, free surface included), densities by ±1 %, and random velocities of
    standard deviation `speed_m_s`; the generator goes on for the caller's random fields."""
    mat = elastic_material()
    state = rectangle(0.0, 0.0, nx, ny, DX, mat)
    rng = np.random.default_rng(seed)
    n = state.shape[1]
    state[f.X] += rng.uniform(-0.2, 0.2, n) * DX
    state[f.Y] += rng.uniform(-0.2, 0.2, n) * DX
    state[f.RHO] *= 1.0 + rng.uniform(-0.01, 0.01, n)
    state[f.VX] = rng.normal(0.0, speed_m_s, n)
    state[f.VY] = rng.normal(0.0, speed_m_s, n)
    return mat, state, rng


def jittered_block(**physics):
    """A 14 × 10 jittered block (`jittered_lattice`), random σ/ρ² and artificial stress R, and
    this step's gradient pass."""
    mat, state, rng = jittered_lattice(14, 10, 7, 1.0)
    n = state.shape[1]
    b = Block(state, mat, DX, artificial_stress=True, **physics)
    b.gradients()  # bins, gathers, gradient pass (and L_i when the option is on)
    for row in (f.SIG_XX, f.SIG_YY, f.SIG_XY):
        b.work[row] = rng.normal(0.0, 1e9, n) / state[f.RHO] ** 2
    for row in (f.RXX, f.RYY, f.RXY):
        b.work[row] = rng.normal(0.0, 1e8, n) / state[f.RHO] ** 2
    return b


def forces(b):
    ns = b.ns
    st.force_pass(b.state, b.work, b.temp, *ns.lists()[2:], b.mat, b.opts)
    return b.work[f.AX].copy(), b.work[f.AY].copy(), b.work[f.DE].copy()


def assert_pair_terms_conserve(b, ax, ay, de):
    """Σ m a = 0 and Σ m (de/dt + v·a) = 0 to round-off: the pair terms are antisymmetric."""
    m, vx, vy = b.state[f.MASS], b.state[f.VX], b.state[f.VY]
    scale = np.sum(m * np.hypot(ax, ay))
    assert abs(np.sum(m * ax)) < 1e-12 * scale
    assert abs(np.sum(m * ay)) < 1e-12 * scale
    power = np.sum(m * (vx * ax + vy * ay))
    assert abs(np.sum(m * de) + power) < 1e-12 * np.sum(m * np.abs(vx * ax + vy * ay))


@pytest.mark.parametrize("corrected", [False, True])
def test_pair_force_conserves_momentum_and_energy(corrected):
    b = jittered_block(momentum_correction=corrected)
    if corrected:
        lxx = b.work[f.LXX]
        assert np.abs(lxx - 1.0).max() > 0.3  # the surface's L_i is far from I
    ax, ay, de = forces(b)
    assert_pair_terms_conserve(b, ax, ay, de)
    m = b.state[f.MASS]
    # angular momentum: not exact in either form (anisotropic σ, m_j/ρ² for V_j), but with the
    # corrected gradient Σ_j V_j (x_j − x_i) ⊗ L_i ∇_i W_ij = I makes the torque nearly vanish:
    # measured 1.1e-4 of Σ m |x| |a| corrected, 6.7e-3 default
    x = b.state[f.X] - b.state[f.X].mean()
    y = b.state[f.Y] - b.state[f.Y].mean()
    torque = abs(np.sum(m * (x * ay - y * ax))) / np.sum(m * np.hypot(x, y) * np.hypot(ax, ay))
    assert torque < (1e-3 if corrected else 3e-2)


def test_identity_correction_gives_the_default_force():
    """With L_i = I for every particle the corrected pair force is the default one, and the
    energy equation (σ_i/ρ_i² of each side instead of the pair mean) has the same total."""
    default = jittered_block()
    b = jittered_block(momentum_correction=True)
    b.work[f.LXX] = 1.0
    b.work[f.LYY] = 1.0
    b.work[f.LXY] = 0.0
    ax0, ay0, de0 = forces(default)
    ax, ay, de = forces(b)
    m = b.state[f.MASS]
    np.testing.assert_allclose(ax, ax0, rtol=1e-12, atol=1e-12 * np.abs(ax0).max())
    np.testing.assert_allclose(ay, ay0, rtol=1e-12, atol=1e-12 * np.abs(ay0).max())
    assert abs(np.sum(m * de) - np.sum(m * de0)) < 1e-12 * np.sum(m * np.abs(de0))
    assert np.abs(de - de0).max() > 1e-6 * np.abs(de0).max()  # but not particle by particle


def test_plate_period_with_momentum_correction():
    """Gray's set-up (artificial stress on), n = 10: measured +11.1 % (default +17.3 %)."""
    run = oscillating_plate(10, momentum_correction=True)
    assert 0.0 < run["error"] < 0.13
    assert np.isfinite(run["state"]).all()


def test_plate_stores_the_work_of_the_corrected_force():
    """Artificial stress off, n = 10 (stable for this run): with the corrected pair force the
    strain energy the stresses hold, W_el = Σ V (S:S/4G + p²/2K), is the work the forces did,
    KE + W_el within −0.8..0 % of the initial KE (AV dissipates a little). Default form,
    same run: +10.3 % at the peak. Period +8.5 % (default +14.2 %)."""
    run = oscillating_plate(10, momentum_correction=True, artificial_stress=False)
    ke0 = run["ke"][0]
    stored = (run["ke"] + run["w_el"]) / ke0 - 1.0
    assert -0.02 < stored.min() and stored.max() < 0.01
    conserved = (run["ke"] + run["internal"]) / ke0 - 1.0  # what the scheme conserves
    assert np.abs(conserved).max() < 0.005  # measured +0.20 % (time integration)
    assert 0.0 < run["error"] < 0.10
