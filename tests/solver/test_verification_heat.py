"""2-D heat diffusion (physics.md §8): a Gaussian temperature bump spreads as the point-source
solution T − T_r = Q/(4πα t) exp(−r²/(4α t)) under the Brookshaw SPH Laplacian."""

import math

import numpy as np

from solver import fields as f
from solver import material_params as mp
from solver.block import Block
from solver.thermal import THERMAL_CONDUCTION
from solver.workpiece import rectangle
from tests.solver.test_physics_gradient import elastic_material

DX = 1e-3
Q = 1e-2  # K·m²


def gaussian(r2, alpha, t):
    return Q / (4 * math.pi * alpha * t) * np.exp(-r2 / (4 * alpha * t))


def test_gaussian_heat_diffusion():
    mat = elastic_material(rho=1000.0, e=1e2, nu=0.3)  # soft: the heat limit sets Δt
    mat[mp.CP] = 1.0
    mat[mp.CONDUCTIVITY] = 1.0
    alpha = 1.0 / (1000.0 * 1.0)
    n = 40
    state = rectangle(0.0, 0.0, n, n, DX, mat)
    xc = yc = 0.5 * n * DX
    r2 = (state[f.X] - xc) ** 2 + (state[f.Y] - yc) ** 2
    t0 = (3 * DX) ** 2 / (4 * alpha)  # initial width: 3 dx
    temp = 300.0 + gaussian(r2, alpha, t0)
    b = Block(state, mat, DX, thermal=THERMAL_CONDUCTION, temperature_k=temp)
    assert abs(b.dt_s / (0.4 * DX**2 / alpha) - 1.0) < 1e-12  # the heat limit governs
    b.run_until(2.0 * t0)  # the bump widens by 1.7×, its peak falls by 3×
    t = t0 + b.time_s
    exact = 300.0 + gaussian(r2, alpha, t)
    peak_exact = Q / (4 * math.pi * alpha * t)
    centre = np.argmin(r2)  # the particle nearest the centre (0.7 dx off it)
    peak = b.temp[centre] - 300.0
    peak_there = exact[centre] - 300.0
    worst = np.abs(b.temp - exact).max()
    print(f"heat diffusion: centre {peak:.4f} K vs {peak_there:.4f} K ({100 * (peak / peak_there - 1):+.3f} %),"
          f" largest error {100 * worst / peak_exact:.2f} % of the peak after {int(b.clock[2])} steps")  # fmt: skip
    assert abs(peak / peak_there - 1.0) < 0.01
    assert worst < 0.03 * peak_exact
    # heat is conserved (no flux through the far boundary yet)
    total = np.sum(b.temp - 300.0) * DX * DX
    assert total == np.float64(total) and abs(total / Q - 1.0) < 1e-3
    assert np.abs(state[[f.VX, f.VY, f.SXX, f.P]]).max() == 0.0  # nothing else moved
