"""The workpiece lattice (physics.md §1, §2).

A rectangle [0, length] × [0, height] filled with particles at the centres of dx × dx cells,
mass m = ρ0 dx² per unit width, at rest and stress free. Fixed (velocity held at zero): the
bottom `n_fixed` rows and the `n_fixed` end columns at x = 0, away from the tool, which
starts at the +x end. `n_fixed` ≥ 2h/dx so the kernel support of the moving particles
stays filled. Sizes come from `solver.scene.workpiece_extent` (one place for the margins).
`jitter` perturbs the free particles of a lattice for replicate runs (`resolution.lattice_seed`).
"""

import numpy as np

from solver import fields as f
from solver import material_params as mp


def lattice(length_m: float, height_m: float, dx_m: float, rho0: float, n_fixed: int) -> np.ndarray:
    """state array (fields.N_STATE × N) of the workpiece rectangle."""
    nx = int(round(length_m / dx_m))
    ny = int(round(height_m / dx_m))
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    ix = ix.ravel()
    iy = iy.ravel()
    state = np.zeros((f.N_STATE, nx * ny), dtype=np.float64)
    state[f.X] = (ix + 0.5) * dx_m
    state[f.Y] = (iy + 0.5) * dx_m
    state[f.X0] = state[f.X]
    state[f.Y0] = state[f.Y]
    state[f.RHO] = rho0
    state[f.MASS] = rho0 * dx_m * dx_m
    state[f.FIXED] = ((iy < n_fixed) | (ix < n_fixed)).astype(np.float64)
    return state


# Largest displacement of a jittered lattice, in dx: far below the resolution (a 1e-3 dx
# jitter moved the A2024 draft F_c by a few per cent, the weakly chaotic cut's own scatter;
# 1e-6 dx by 0.02 %, docs/validation.md), and far too small to change a particle's cell.
LATTICE_JITTER_DX = 1e-3


def jitter(state: np.ndarray, dx_m: float, seed: int) -> None:
    """Displace every free particle's (x, y) by independent uniform amounts in
    ±LATTICE_JITTER_DX · dx, drawn by numpy's default_rng(seed); in place. The reference
    positions (x0, y0), masses and the fixed particles are left as built; seed 0 changes
    nothing."""
    if seed == 0:
        return
    rng = np.random.default_rng(seed)
    free = state[f.FIXED] == 0.0
    for row in (f.X, f.Y):
        state[row, free] += LATTICE_JITTER_DX * dx_m * rng.uniform(-1.0, 1.0, int(free.sum()))


def rectangle(x0_m, y0_m, nx: int, ny: int, dx_m: float, mat) -> np.ndarray:
    """A free nx × ny block with its lower-left cell corner at (x0, y0) (verification scenes)."""
    state = lattice(nx * dx_m, ny * dx_m, dx_m, mat[mp.RHO0], 0)
    state[f.X] += x0_m
    state[f.Y] += y0_m
    state[f.X0] = state[f.X]
    state[f.Y0] = state[f.Y]
    return state
