"""The quadratic-MLS gradient at free-surface particles (step.surface_gradient, the Block
option `surface_correction`): exact for a quadratic velocity field where the kernel-corrected
gradient is not, the pair force still its conservative dual, and with it the Gray 2001
oscillating plate within the 5 % of physics.md §8 (docs/validation.md, "Oscillating plate").
"""

import numpy as np
import pytest

from solver import fields as f
from solver.block import Block
from tests.solver.test_momentum_correction import (
    assert_pair_terms_conserve,
    forces,
    jittered_block,
    jittered_lattice,
)
from tests.solver.test_physics_gradient import DX
from tests.solver.test_verification_plate import oscillating_plate


def quadratic_gradients(surface_correction):
    """(block, exact ∇v) for v = (x² − 2xy, 3y² + xy) / dx on a jittered 14 × 10 block."""
    mat, state, _ = jittered_lattice(14, 10, 3, 0.0)
    x, y = state[f.X], state[f.Y]
    state[f.VX] = (x * x - 2.0 * x * y) / DX
    state[f.VY] = (3.0 * y * y + x * y) / DX
    b = Block(state, mat, DX, momentum_correction=True, surface_correction=surface_correction)
    b.gradients()
    exact = np.array([2.0 * x - 2.0 * y, -2.0 * x, y, 6.0 * y + x]) / DX
    return b, exact


def gradient_error(b, exact):
    got = np.array([b.work[f.GXX], b.work[f.GXY], b.work[f.GYX], b.work[f.GYY]])
    return np.abs(got - exact).max(axis=0) / np.abs(exact).max()


def test_surface_gradient_is_exact_for_a_quadratic_field():
    b, exact = quadratic_gradients(True)
    free = b.state[f.FREE] != 0.0
    on = b.work[f.SC_ON] != 0.0
    assert free.sum() > 30 and np.array_equal(on, free)  # every surface particle took it
    assert gradient_error(b, exact)[free].max() < 1e-9
    # the kernel-corrected gradient it replaces is off by a fraction of dx there
    lin, exact = quadratic_gradients(False)
    assert gradient_error(lin, exact)[free].max() > 0.05


def test_pair_force_with_surface_correction_conserves_momentum_and_energy():
    b = jittered_block(momentum_correction=True, surface_correction=True)
    assert (b.work[f.SC_ON] != 0.0).sum() > 30
    ax, ay, de = forces(b)
    assert_pair_terms_conserve(b, ax, ay, de)
    # and it is a different force from the linear correction's
    ax0, _, _ = forces(jittered_block(momentum_correction=True))
    assert np.abs(ax - ax0).max() > 1e-3 * np.abs(ax0).max()


def test_oscillating_plate_within_5_percent_with_surface_correction():
    """n = 10, corrected pair force, quadratic surface gradient, no artificial stress: measured
    +3.98 % (the linear correction gives +8.5 %; with the artificial stress on, which softens
    the tension side by ~2.4 %, +6.39 %, and 5 % at n = 16: +4.95 %)."""
    run = oscillating_plate(
        10, momentum_correction=True, surface_correction=True, artificial_stress=False
    )
    assert 0.0 < run["error"] < 0.05
    stored = (run["ke"] + run["w_el"]) / run["ke"][0] - 1.0
    assert stored.min() > -0.02 and stored.max() < 0.01  # measured −0.95 … 0.00 %
    assert np.isfinite(run["state"]).all()


def test_surface_correction_without_the_corrected_force_is_refused():
    mat, state, _ = jittered_lattice(6, 4, 1, 0.0)
    with pytest.raises(ValueError, match="momentum_correction"):
        Block(state, mat, DX, surface_correction=True)
