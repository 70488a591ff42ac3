"""Cell-list neighbour search (Hockney & Eastwood, *Computer Simulation Using Particles*
(1988) §8.4; Monaghan, Rep. Prog. Phys. 68 (2005) §8).

A fixed grid of square cells of side ≥ 2h covers a generous box around the workpiece; a
particle that leaves the box is *lost* (an instability check, driver.py). Every step a
counting sort bins the particles (O(N), no allocation); the gradient pass (step.py) then
gathers, for each particle, the neighbours inside 2h from its 3 × 3 cells into one row of
`nbr` (with their kernel values), and every later pass of that step reuses the list. Between chunks the driver reorders the particles by cell (`cell_order`) so
that neighbours sit close in memory.
"""

import math

import numpy as np
from numba import njit

from solver import fields as f

# grid = float64 [x0, y0, cell size, nx, ny]
G_X0 = 0
G_Y0 = 1
G_CELL = 2
G_NX = 3
G_NY = 4


def make_grid(x_min, x_max, y_min, y_max, h):
    """Grid over the box [x_min, x_max] × [y_min, y_max] with cells of side 2h."""
    cell = 2.0 * h * (1.0 + 1e-9)
    nx = max(1, math.ceil((x_max - x_min) / cell))
    ny = max(1, math.ceil((y_max - y_min) / cell))
    return np.array([x_min, y_min, cell, nx, ny], dtype=np.float64)


def max_neighbours(smoothing_ratio):
    """Room per particle: lattice points inside 2h (π (2h/dx)²) with headroom for compression."""
    return int(math.pi * (2.0 * smoothing_ratio) ** 2 * 1.8) + 16


@njit(cache=True, fastmath=False)
def cell_of(x, y, grid):
    """Cell index of a point, and 1 when the point lies outside the grid (clamped to it)."""
    nx = int(grid[G_NX])
    ny = int(grid[G_NY])
    fx = (x - grid[G_X0]) / grid[G_CELL]
    fy = (y - grid[G_Y0]) / grid[G_CELL]
    outside = 0
    if not (fx >= 0.0 and fx < nx and fy >= 0.0 and fy < ny):  # also catches NaN
        outside = 1
        fx = min(max(fx, 0.0), nx - 1.0) if fx == fx else 0.0
        fy = min(max(fy, 0.0), ny - 1.0) if fy == fy else 0.0
    return int(fy) * nx + int(fx), outside


@njit(cache=True, fastmath=False)
def bin_particles(state, grid, cell_start, cell_count, cell_particles, particle_cell):
    """Counting sort of the particles into cells; returns how many lie outside the grid."""
    n = state.shape[1]
    n_cells = cell_count.shape[0]
    for c in range(n_cells):
        cell_count[c] = 0
    lost = 0
    for i in range(n):
        c, out = cell_of(state[f.X, i], state[f.Y, i], grid)
        particle_cell[i] = c
        cell_count[c] += 1
        lost += out
    cell_start[0] = 0
    for c in range(n_cells):
        cell_start[c + 1] = cell_start[c] + cell_count[c]
        cell_count[c] = 0
    for i in range(n):
        c = particle_cell[i]
        cell_particles[cell_start[c] + cell_count[c]] = i
        cell_count[c] += 1
    return lost


def cell_order(state, grid):
    """Permutation that sorts particles by cell (row-major), stable within a cell."""
    fx = np.clip((state[f.X] - grid[G_X0]) / grid[G_CELL], 0, grid[G_NX] - 1).astype(np.int64)
    fy = np.clip((state[f.Y] - grid[G_Y0]) / grid[G_CELL], 0, grid[G_NY] - 1).astype(np.int64)
    return np.argsort(fy * int(grid[G_NX]) + fx, kind="stable")


class NeighbourSearch:
    """The preallocated arrays of one run's cell list and neighbour list."""

    def __init__(self, n_particles: int, grid: np.ndarray, smoothing_ratio: float) -> None:
        n_cells = int(grid[G_NX]) * int(grid[G_NY])
        self.grid = grid
        self.cell_start = np.zeros(n_cells + 1, dtype=np.int64)
        self.cell_count = np.zeros(n_cells, dtype=np.int64)
        self.cell_particles = np.zeros(n_particles, dtype=np.int64)
        self.particle_cell = np.zeros(n_particles, dtype=np.int64)
        self.nbr = np.zeros((n_particles, max_neighbours(smoothing_ratio)), dtype=np.int32)
        self.nnb = np.zeros(n_particles, dtype=np.int32)
        self.nb_dwr = np.zeros(self.nbr.shape)  # (1/r)∂W/∂r of each listed pair
        self.nb_w = np.zeros(self.nbr.shape)  # W of each listed pair

    def bin(self, state: np.ndarray) -> int:
        """Bin the particles (outside the compiled loop: tests, set-up); returns how many are lost.
        `step.gradient_pass` then gathers the neighbour list."""
        return bin_particles(
            state,
            self.grid,
            self.cell_start,
            self.cell_count,
            self.cell_particles,
            self.particle_cell,
        )
