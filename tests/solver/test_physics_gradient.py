"""Patch test, rigid motion and density re-initialisation (physics.md §2, §8)."""

import numpy as np
import pytest

from solver import fields as f
from solver import material_params as mp
from solver.block import Block, interior
from solver.density_reinit import reinitialise_density
from solver.workpiece import rectangle

DX = 1e-4


def elastic_material(rho=7800.0, e=200e9, nu=0.3):
    mat = np.zeros(mp.SIZE)
    mat[mp.RHO0] = rho
    mat[mp.YOUNGS] = e
    mat[mp.POISSON] = nu
    mat[mp.SHEAR] = e / (2 * (1 + nu))
    mat[mp.BULK] = e / (3 * (1 - 2 * nu))
    mat[mp.CP] = 500.0
    mat[mp.A] = 1e30  # never yields
    mat[mp.M] = 1.0  # (1 − T*ᵐ) = 1 at room temperature (m = 0 would give 0⁰ = 1 → σ_y = 0)
    mat[mp.T_MELT] = 2000.0
    mat[mp.T_ROOM] = 300.0
    mat[mp.EPS_DOT_0] = 1.0
    return mat


def block(nx=20, ny=14, jitter=0.0, **physics):
    state = rectangle(0.0, 0.0, nx, ny, DX, elastic_material())
    if jitter:
        rng = np.random.default_rng(1)
        state[f.X] += rng.uniform(-jitter, jitter, state.shape[1]) * DX
        state[f.Y] += rng.uniform(-jitter, jitter, state.shape[1]) * DX
    return Block(state, elastic_material(), DX, **physics)


A_GRAD = np.array([[3.0, -1.5], [0.7, 2.0]])  # ∂v_a/∂x_b, 1/s


def impose_linear_velocity(b):
    x, y = b.state[f.X], b.state[f.Y]
    b.state[f.VX] = 0.3 + A_GRAD[0, 0] * x + A_GRAD[0, 1] * y
    b.state[f.VY] = -0.2 + A_GRAD[1, 0] * x + A_GRAD[1, 1] * y


@pytest.mark.parametrize("jitter", [0.0, 0.2])
def test_patch_test_corrected_gradient_is_exact_everywhere(jitter):
    b = block(jitter=jitter)
    impose_linear_velocity(b)
    g = b.gradients()
    free = b.state[f.FREE] != 0.0
    assert free.any() and (~free).any()
    expected = A_GRAD.ravel()[:, None]
    # every particle, free-surface and corner ones included
    assert np.max(np.abs(g - expected)) < 1e-9 * np.abs(A_GRAD).max()


def test_without_correction_the_surface_gradient_is_wrong():
    b = block(kernel_correction=False)
    impose_linear_velocity(b)
    g = b.gradients()
    inner = interior(b.state, DX, 1.5)
    free = b.state[f.FREE] != 0.0
    # interior: the lattice moment Σ V x ⊗ ∇W ≈ I, a few per cent off; surface: ~50 % off
    assert np.max(np.abs(g[0, inner] - 3.0)) < 0.05 * 3.0
    assert np.max(np.abs(g[0, free] - 3.0)) > 0.3 * 3.0


def test_free_surface_flag_marks_the_outer_layer():
    b = block()
    b.gradients()
    free = b.state[f.FREE] != 0.0
    x, y = b.state[f.X], b.state[f.Y]
    edge = (
        (x < x.min() + 0.5 * DX)
        | (x > x.max() - 0.5 * DX)
        | (y < y.min() + 0.5 * DX)
        | (y > y.max() - 0.5 * DX)
    )
    assert free[edge].all()
    assert not free[interior(b.state, DX, 1.5)].any()


def test_rigid_translation_produces_no_stress():
    b = block(artificial_stress=True, xsph=True, density_reinit_interval=5)
    b.state[f.VX] = 12.0
    b.state[f.VY] = -7.0
    x0 = b.state[f.X].copy()
    b.run_until(50 * b.dt_s)
    stress = np.abs(b.state[[f.SXX, f.SYY, f.SXY, f.SZZ, f.P]]).max()
    assert stress < 1e-12 * elastic_material()[mp.SHEAR]  # round-off only (< 0.1 Pa)
    assert np.allclose(b.state[f.X] - x0, 12.0 * b.time_s, rtol=1e-9)
    assert np.allclose(b.state[f.RHO], 7800.0, rtol=1e-13)


def test_rigid_rotation_has_no_strain_rate():
    """v = ω × r is linear: the corrected gradient is exactly skew, so ε̇ = 0 on every particle
    and one step leaves no stress (the spin only rotates the zero deviator)."""
    b = block(jitter=0.1)
    omega = 500.0
    xc, yc = b.state[f.X].mean(), b.state[f.Y].mean()
    b.state[f.VX] = -omega * (b.state[f.Y] - yc)
    b.state[f.VY] = omega * (b.state[f.X] - xc)
    g = b.gradients()
    strain_rate = np.abs(np.vstack([g[0], g[3], 0.5 * (g[1] + g[2])])).max()
    assert strain_rate < 1e-9 * omega
    assert np.allclose(0.5 * (g[1] - g[2]), -omega, rtol=1e-9)
    b.run_until(0.5 * b.dt_s)  # one step
    assert np.abs(b.state[[f.SXX, f.SYY, f.SXY, f.SZZ]]).max() < 1e-9 * elastic_material()[mp.SHEAR]


def test_mls_density_reinitialisation_reproduces_a_linear_field():
    b = block(jitter=0.15)
    x, y = b.state[f.X], b.state[f.Y]
    rho = 7800.0 * (
        1.0
        + 0.02 * (x - x.mean()) / (x.max() - x.min())
        - 0.01 * (y - y.mean()) / (y.max() - y.min())
    )
    # masses consistent with the field: m = ρ V with V the Voronoi-like lattice volume dx²
    b.state[f.RHO] = rho
    b.state[f.MASS] = rho * DX * DX
    b.gradients()  # neighbour list
    reinitialise_density(b.state, b.work, b.ns.nbr, b.ns.nnb, b.h)
    inner = interior(b.state, DX, 1.5)
    # the MLS estimate equals the field to the accuracy of the volumes V = m/ρ it assumes
    assert np.max(np.abs(b.state[f.RHO][inner] / rho[inner] - 1.0)) < 2e-3
    assert np.max(np.abs(b.state[f.RHO] / rho - 1.0)) < 2e-2
