"""Cell-list neighbour search (Hockney & Eastwood, *Computer Simulation Using Particles*
(1988) §8.4; Monaghan, Rep. Prog. Phys. 68 (2005) §8).

A fixed grid of square cells of side ≥ 2h + skin covers a generous box around the workpiece;
a particle that leaves the box is *lost* (an instability check, driver.py). A counting sort
bins the particles (O(N), no allocation) and `gather_neighbours` lists, for each particle,
every other particle inside r_list = 2h + skin from its 3 × 3 cells (a Verlet list: Verlet,
Phys. Rev. 159 (1967) 98; Allen & Tildesley, *Computer Simulation of Liquids* (2017) §5.3).
The list stays exact — it holds every pair closer than 2h — for as long as no two particles
have closed in by more than the skin, i.e. while 2 Σ_steps max_i |Δx_i| < skin; chunk.py
rebuilds it then, and at the start of every chunk. Each step the gradient pass (step.py)
computes W and ∇W of the listed pairs (zero beyond 2h) and every later pass reuses them.
Between chunks the driver reorders the particles by cell (`cell_order`) so that neighbours
sit close in memory.
"""

import math

import numpy as np
from numba import njit, prange

from solver import fields as f

# grid = float64 [x0, y0, cell size, nx, ny, order]
G_X0 = 0
G_Y0 = 1
G_CELL = 2
G_NX = 3
G_NY = 4
# 0: cells numbered row by row (id = row · nx + column), 1: column by column (column · ny + row).
# The particles are kept sorted by cell id (cell_order), and a half list reaches about one line
# of cells ahead, so lines along the body's shorter extent keep neighbours closer in memory and
# put fewer pairs across the boundary between two threads' blocks (docs/performance.md, session
# 18: the 4.8k-particle cut, 38 × 13 occupied cells, reaches 496 particles ahead row by row and
# 160 column by column).
G_ORDER = 5


# Verlet skin in units of the initial spacing: the list is rebuilt every ~skin/(2 |v|max Δt)
# steps (hundreds at cutting speeds, Δt ≈ 0.3 h/c); its width grows by (1 + skin/2h)².
SKIN_DX = 0.3


@njit(cache=True, fastmath=False)
def list_radius(h, dx):
    """r_list = 2h + skin of the Verlet list."""
    return 2.0 * h + SKIN_DX * dx


def make_grid(x_min, x_max, y_min, y_max, h, dx, columns_first=False):
    """Grid over the box [x_min, x_max] × [y_min, y_max] with cells of side r_list = 2h + skin,
    numbered column by column when `columns_first` (for a body wider than high), else row by
    row."""
    cell = list_radius(h, dx) * (1.0 + 1e-9)
    nx = max(1, math.ceil((x_max - x_min) / cell))
    ny = max(1, math.ceil((y_max - y_min) / cell))
    return np.array([x_min, y_min, cell, nx, ny, 1.0 if columns_first else 0.0])


@njit(cache=True, fastmath=False)
def cell_id(cx, cy, grid):
    """The id of the cell in column cx, row cy (G_ORDER); cx, cy integers or integer arrays."""
    if grid[G_ORDER] != 0.0:
        return cx * int(grid[G_NY]) + cy
    return cy * int(grid[G_NX]) + cx


# Width of the lists: the lattice points inside r_list, π (r_list/dx)² (half of them for a
# half list, each pair once), with 20 % headroom; a list that fills up is widened by half
# (`NeighbourSearch.grow`) up to COLLAPSE_FACTOR × that count, beyond which the particles have
# collapsed (a diagnosed instability). A half list in rows sized for the full one (49 slots
# for ~18 used) cost 15 % at 400k particles (docs/performance.md, session 15).
LIST_HEADROOM = 1.2
COLLAPSE_FACTOR = 4.0


def lattice_neighbours(smoothing_ratio, half=False):
    """π (r_list/dx)²: the lattice points inside the Verlet radius of an undeformed block; half
    of them for a half list (the pairs j > i)."""
    full = math.pi * (2.0 * smoothing_ratio + SKIN_DX) ** 2
    return 0.5 * full if half else full


def max_neighbours(smoothing_ratio, half=False):
    """Initial room per particle in the lists."""
    return int(lattice_neighbours(smoothing_ratio, half) * LIST_HEADROOM) + 8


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
    return cell_id(int(fx), int(fy), grid), outside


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


@njit(cache=True, fastmath=False, parallel=True)
def gather_neighbours(
    state, grid, cell_start, cell_particles, particle_cell, vl, vnn, r_list, n_active=-1,
    half=False,
):  # fmt: skip
    """List in vl[i, :vnn[i]] every j ≠ i with |x_i − x_j| < r_list, from the 3 × 3 cells
    around i (cells of side ≥ r_list; particles binned first), for the particles i < n_active
    (all when n_active < 0; frozen particles come last and need no list, but are listed as
    neighbours). `half`: only the j > i, each pair once (step.py's half-pair passes). Returns
    the largest count a row had to hold, of the list asked for (above vl.shape[1]: the list
    overflowed; the caller widens it or, past the collapse bound, stops)."""
    n = state.shape[1] if n_active < 0 else n_active
    nx = int(grid[G_NX])
    ny = int(grid[G_NY])
    columns_first = grid[G_ORDER] != 0.0
    n_major = nx if columns_first else ny  # lines of cells, each `n_minor` consecutive ids
    n_minor = ny if columns_first else nx
    k_max = vl.shape[1]
    r2_list = r_list * r_list
    most = 0
    for i in prange(n):
        xi = state[f.X, i]
        yi = state[f.Y, i]
        cell = particle_cell[i]
        major = cell // n_minor
        minor = cell % n_minor
        k = 0  # to be listed (beyond k_max: counted, not stored)
        for line in range(max(major - 1, 0), min(major + 2, n_major)):
            # the (up to) three cells of this line around i: consecutive ids, one run of
            # cell_particles
            first = line * n_minor + max(minor - 1, 0)
            last = line * n_minor + min(minor + 2, n_minor)
            for a in range(cell_start[first], cell_start[last]):
                j = cell_particles[a]
                dx = xi - state[f.X, j]
                dy = yi - state[f.Y, j]
                if dx * dx + dy * dy < r2_list and j != i and (j > i or not half):
                    if k < k_max:
                        vl[i, k] = j
                    k += 1
        vnn[i] = min(k, k_max)
        most = max(most, k)
    return most


def cell_columns_rows(state, grid):
    """(column, row) of each particle's cell, clamped to the grid (numpy, outside the loop)."""
    fx = np.clip((state[f.X] - grid[G_X0]) / grid[G_CELL], 0, grid[G_NX] - 1).astype(np.int64)
    fy = np.clip((state[f.Y] - grid[G_Y0]) / grid[G_CELL], 0, grid[G_NY] - 1).astype(np.int64)
    return fx, fy


def cell_order(state, grid, last=None):
    """Permutation that sorts particles by cell id (G_ORDER), stable within a cell; the
    particles of the boolean mask `last` (frozen ones) go after all the others."""
    fx, fy = cell_columns_rows(state, grid)
    key = cell_id(fx, fy, grid)  # (on the arrays of every particle's column and row)
    if last is not None:
        key = key + last.astype(np.int64) * int(grid[G_NX]) * int(grid[G_NY])
    return np.argsort(key, kind="stable")


class NeighbourSearch:
    """The preallocated arrays of one run's cell list, its Verlet list (`vl`, `vnn`: pairs
    closer than r_list) and the step's list (`nbr`, `nnb`: pairs closer than 2h, with W and
    (1/r)∂W/∂r, written by the gradient pass). Both lists have the same width, sized for half
    lists (each pair once: chunk.half_lists) when `half`, else for full ones."""

    def __init__(
        self, n_particles: int, grid: np.ndarray, smoothing_ratio: float, dx: float,
        half: bool = False,
    ) -> None:  # fmt: skip
        n_cells = int(grid[G_NX]) * int(grid[G_NY])
        self.grid = grid
        self.cell_start = np.zeros(n_cells + 1, dtype=np.int64)
        self.cell_count = np.zeros(n_cells, dtype=np.int64)
        self.cell_particles = np.zeros(n_particles, dtype=np.int64)
        self.particle_cell = np.zeros(n_particles, dtype=np.int64)
        self.r_list = list_radius(smoothing_ratio * dx, dx)
        self.smoothing_ratio = smoothing_ratio
        self._size_for(half)
        self._allocate(n_particles, max_neighbours(smoothing_ratio, half))

    def _size_for(self, half: bool) -> None:
        self.half = half
        self.collapse_width = int(COLLAPSE_FACTOR * lattice_neighbours(self.smoothing_ratio, half))

    def _allocate(self, n: int, width: int) -> None:
        self.vl = np.zeros((n, width), dtype=np.int32)
        self.vnn = np.zeros(n, dtype=np.int32)
        self.nbr = np.zeros((n, width), dtype=np.int32)
        self.nnb = np.zeros(n, dtype=np.int32)
        self.nb_dwr = np.zeros((n, width))  # (1/r)∂W/∂r of each listed pair
        self.nb_w = np.zeros((n, width))  # W of each listed pair

    @property
    def width(self) -> int:
        return self.vl.shape[1]

    def grow(self) -> bool:
        """Widen the lists by half after an overflow; False once the width needed exceeds the
        collapse bound (the caller stops with a diagnosis). The next step rebuilds the lists."""
        if self.width >= self.collapse_width:
            return False
        self._allocate(self.vl.shape[0], min(int(1.5 * self.width) + 1, self.collapse_width))
        return True

    def resize(self, n_particles: int) -> None:
        """Arrays for `n_particles` (after erosion removed some), the list width kept. The
        next step rebuilds the lists."""
        self.cell_particles = np.zeros(n_particles, dtype=np.int64)
        self.particle_cell = np.zeros(n_particles, dtype=np.int64)
        self._allocate(n_particles, self.width)

    def lists(self) -> tuple:
        """(vl, vnn, nbr, nnb, nb_dwr, nb_w), in the order chunk.run_chunk takes them."""
        return self.vl, self.vnn, self.nbr, self.nnb, self.nb_dwr, self.nb_w

    def bin(self, state: np.ndarray) -> int:
        """Bin the particles and gather the full Verlet list (outside the compiled loop: tests,
        set-up; a search sized for half lists is widened to full ones first); returns how
        many particles are lost."""
        if self.half:
            self._size_for(False)
            self._allocate(self.vl.shape[0], max(self.width, max_neighbours(self.smoothing_ratio)))
        lost = bin_particles(
            state,
            self.grid,
            self.cell_start,
            self.cell_count,
            self.cell_particles,
            self.particle_cell,
        )
        most = gather_neighbours(
            state, self.grid, self.cell_start, self.cell_particles, self.particle_cell,
            self.vl, self.vnn, self.r_list,
        )  # fmt: skip
        if most > self.width:
            raise RuntimeError(f"neighbour list overflow: {most} > {self.width}")
        return lost
