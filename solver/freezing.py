"""Particle freezing (`physics.freeze`, issue #6): what "at rest" means, the guard band, and the
in-loop check that thaws a frozen block in the step a disturbance reaches it.

A particle is *at rest* when nothing about it is changing: its velocity, acceleration and
velocity gradient are exactly zero, it is not yielding, and with conduction it is exactly at
room temperature (`at_rest`). A particle at rest whose neighbours (everything within r_list)
are all at rest too has rates that are exactly zero — the continuity, momentum, stress-rate,
artificial-viscosity, XSPH and heat sums (physics.md §2–§3) are sums of terms in velocity
differences, stresses and temperatures that do not change — so skipping it changes nothing
but the order of the sums (frozen particles go last): the default Ti6Al4V draft cut comes out
bit for bit, the A2024 one within 1e-7 %. The driver (driver.py, `CuttingRun.frozen_mask`) freezes such particles at
a chunk boundary when they are also far from the edge (they cannot be touched by the tool
within the chunk). A frozen particle's own state is held, so only its active neighbours can
say when it must move again: the *guard band* (`guard_band`), the active particles within a
cell of a frozen one. Every step `run_chunk` looks at the guards (`guard_stirred`): the step
in which one of them leaves rest ends the chunk (chunk.THAW), and the driver thaws the frozen
particles near it before the next step. The frozen particle's rates in that step were still
those of an unchanged neighbourhood (zero), so nothing is lost.

Why "exactly": with a rest speed of 1e-3 v_c and the set decided once per chunk (~2 200
steps, while an elastic wave crosses the workpiece in ~100) the frozen far field reflected the
first wave off the tool as a rigid wall (F_c +5.6 % on the default Ti6Al4V draft cut). With
the guard band but rest speeds of 1e-3 / 1e-4 v_c, the velocities below them that freezing
dropped still moved that cut's F_c by 4.7 % / 0.39 % seed for seed, against 0.22 % for a
rounding-sized nudge of the lattice (docs/performance.md, "Freezing exactly at rest"). An
elastic workpiece with no damping never comes exactly to rest once loaded, so what freezes is
what the first disturbance has not reached yet: in practice the far field while the tool
approaches.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from solver import fields as f
from solver import material_params as mp
from solver import step as st
from solver.thermal import THERMAL_CONDUCTION


def no_guard() -> np.ndarray:
    """The guard array of a loop that freezes nothing: `run_chunk(..., no_guard(), n_active)`."""
    return np.empty(0, dtype=np.int64)


@njit(cache=True, fastmath=False)
def at_rest(state, work, temp, mat, opts, i) -> bool:
    """Particle i at rest: v, a and ∇v exactly zero, ε̇_p = 0 and, with conduction, T = T_room
    (its last step's rates: `work` holds them, a frozen particle's those of its last active
    step or the zeros it started with)."""
    if state[f.VX, i] != 0.0 or state[f.VY, i] != 0.0:
        return False
    if work[f.AX, i] != 0.0 or work[f.AY, i] != 0.0:
        return False
    if work[f.GXX, i] != 0.0 or work[f.GXY, i] != 0.0:
        return False
    if work[f.GYX, i] != 0.0 or work[f.GYY, i] != 0.0:
        return False
    if state[f.EPS_P_RATE, i] != 0.0:
        return False
    if opts[st.O_THERMAL] == THERMAL_CONDUCTION and temp[i] != mat[mp.T_ROOM]:
        return False
    return True


@njit(cache=True, fastmath=False)
def rest_mask(state, work, temp, mat, opts):
    """`at_rest` of every particle (boolean array)."""
    n = state.shape[1]
    out = np.empty(n, dtype=np.bool_)
    for i in range(n):
        out[i] = at_rest(state, work, temp, mat, opts, i)
    return out


@njit(cache=True, fastmath=False)
def guard_stirred(state, work, temp, mat, opts, guard) -> bool:
    """Whether a guard particle has left rest in the step just done."""
    for k in range(guard.shape[0]):
        if not at_rest(state, work, temp, mat, opts, guard[k]):
            return True
    return False


def dilate_cells(cells: np.ndarray) -> np.ndarray:
    """Each cell of the padded (ny + 2, nx + 2) boolean grid `cells` or one of its 8 neighbours
    set (the padding rows and columns stay False)."""
    out = np.zeros_like(cells)
    ny, nx = cells.shape[0] - 2, cells.shape[1] - 2
    for oy in (-1, 0, 1):
        for ox in (-1, 0, 1):
            out[1:-1, 1:-1] |= cells[1 + oy : ny + 1 + oy, 1 + ox : nx + 1 + ox]
    return out


def near_cells(mask: np.ndarray, cx: np.ndarray, cy: np.ndarray, nx: int, ny: int) -> np.ndarray:
    """Per particle: whether a particle of the boolean `mask` lies in its 3 × 3 cells (cell
    columns `cx`, rows `cy` of an nx × ny grid; cells of side ≥ r_list, so every particle within
    r_list is among them)."""
    cells = np.zeros((ny + 2, nx + 2), dtype=bool)
    cells[cy[mask] + 1, cx[mask] + 1] = True
    return dilate_cells(cells)[cy + 1, cx + 1]


def guard_band(frozen: np.ndarray, cx: np.ndarray, cy: np.ndarray, nx: int, ny: int) -> np.ndarray:
    """The active particles within a cell of a frozen one (boolean mask): every neighbour a
    frozen particle has that can move."""
    return ~frozen & near_cells(frozen, cx, cy, nx, ny)
