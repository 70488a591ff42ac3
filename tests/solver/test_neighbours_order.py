"""The cell list numbered row by row or column by column (neighbours.G_ORDER): either way every
pair closer than r_list is listed, exactly those (against all pairs by brute force), and
`cell_order` sorts the particles by the same ids the binning uses, frozen ones last."""

import numpy as np
import pytest

from solver import fields as f
from solver.neighbours import (
    G_NX,
    G_NY,
    G_ORDER,
    NeighbourSearch,
    bin_particles,
    cell_columns_rows,
    cell_of,
    cell_order,
    gather_neighbours,
    make_grid,
)

DX = 1e-5
H = 1.5 * DX


def wide_cloud(rng, n=180):
    """Particles scattered over a strip 0.3 × 0.06 mm (spacing ~DX), wider than high, as a
    cut's workpiece."""
    state = np.zeros((f.N_STATE, n))
    state[f.X] = rng.uniform(0.0, 3e-4, n)
    state[f.Y] = rng.uniform(0.0, 0.6e-4, n)
    return state


@pytest.mark.parametrize("columns_first", [False, True])
@pytest.mark.parametrize("half", [False, True])
def test_every_pair_within_the_list_radius_is_listed_in_either_order(columns_first, half):
    rng = np.random.default_rng(11)
    state = wide_cloud(rng)
    n = state.shape[1]
    grid = make_grid(-1e-5, 3.1e-4, -1e-5, 0.7e-4, H, DX, columns_first)
    assert grid[G_ORDER] == (1.0 if columns_first else 0.0)
    ns = NeighbourSearch(n, grid, 1.5, DX, half=half)
    state[:] = state[:, cell_order(state, grid)]
    assert bin_particles(state, grid, ns.cell_start, ns.cell_count, ns.cell_particles,
                         ns.particle_cell) == 0  # fmt: skip
    vl, vnn = np.zeros((n, n), dtype=ns.vl.dtype), np.zeros(n, dtype=ns.vnn.dtype)  # room for all
    gather_neighbours(
        state, grid, ns.cell_start, ns.cell_particles, ns.particle_cell, vl, vnn, ns.r_list, -1,
        half,
    )  # fmt: skip
    d2 = (state[f.X][:, None] - state[f.X][None, :]) ** 2
    d2 += (state[f.Y][:, None] - state[f.Y][None, :]) ** 2
    close = d2 < ns.r_list**2
    np.fill_diagonal(close, False)
    assert close.sum() > 10 * n  # a real neighbourhood, not a sparse one
    for i in range(n):
        expected = set(np.flatnonzero(close[i]).tolist())
        if half:
            expected = {j for j in expected if j > i}
        assert set(vl[i, : vnn[i]].tolist()) == expected


def test_cell_order_sorts_by_the_binning_ids_frozen_last():
    rng = np.random.default_rng(12)
    state = wide_cloud(rng)
    frozen = rng.random(state.shape[1]) < 0.2
    for columns_first in (False, True):
        grid = make_grid(-1e-5, 3.1e-4, -1e-5, 0.7e-4, H, DX, columns_first)
        perm = cell_order(state, grid, frozen)
        s = state[:, perm]
        ids = np.array([cell_of(s[f.X, i], s[f.Y, i], grid)[0] for i in range(s.shape[1])])
        k = int(np.count_nonzero(~frozen))
        assert not frozen[perm[:k]].any() and frozen[perm[k:]].all()
        assert np.all(np.diff(ids[:k]) >= 0) and np.all(np.diff(ids[k:]) >= 0)
        fx, fy = cell_columns_rows(s, grid)
        nx, ny = int(grid[G_NX]), int(grid[G_NY])
        assert np.array_equal(ids, fx * ny + fy if columns_first else fy * nx + fx)
        # column by column, a column's particles come before the next column's
        if columns_first:
            assert np.all(np.diff(fx[:k]) >= 0)
