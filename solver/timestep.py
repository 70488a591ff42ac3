"""Stable time step (physics.md §7).

Δt = CFL · h / (c + |v|_max), c = √((K + 4G/3)/ρ0) the elastic P-wave speed (Courant,
Friedrichs & Lewy 1928; Monaghan, ARAA 30 (1992) §10); with conduction also
Δt ≤ 0.4 dx²/α_th (explicit diffusion limit, Cleary & Monaghan 1999).
"""

import math

from numba import njit

from solver import material_params as mp

HEAT_LIMIT = 0.4


def wave_speed_m_s(mat) -> float:
    """c = √((K + 4G/3)/ρ0)."""
    return math.sqrt((mat[mp.BULK] + 4.0 * mat[mp.SHEAR] / 3.0) / mat[mp.RHO0])


@njit(cache=True, fastmath=False)
def stable_dt(cfl, h, c, v_max, heat_dt):
    """min(CFL h/(c + |v|max), heat limit); pass heat_dt = inf when not conducting."""
    dt = cfl * h / (c + v_max)
    if heat_dt < dt:
        dt = heat_dt
    return dt


def heat_dt_limit(dx_m: float, mat) -> float:
    """0.4 dx²/α_th, α_th = k/(ρ0 c_p); inf when the card has no conductivity."""
    k = mat[mp.CONDUCTIVITY]
    if k <= 0.0:
        return math.inf
    alpha = k / (mat[mp.RHO0] * mat[mp.CP])
    return HEAT_LIMIT * dx_m * dx_m / alpha
