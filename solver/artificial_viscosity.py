"""Monaghan artificial viscosity (Monaghan & Gingold, JCP 52 (1983) 374; Monaghan, ARAA 30
(1992) 543, eq. 4.2; physics.md §2).

Π_ij = (−α c̄_ij μ_ij + β μ_ij²)/ρ̄_ij when v_ij·x_ij < 0, else 0,
μ_ij = h v_ij·x_ij / (|x_ij|² + 0.01 h²), v_ij = v_i − v_j, x_ij = x_i − x_j.
"""

from numba import njit

from solver.fastmath import PAIR_FASTMATH


@njit(cache=True, fastmath=PAIR_FASTMATH)
def monaghan_pi(vdotx, r2, h, c_mean, rho_mean, alpha, beta):
    """Π_ij (m²/s² per kg/m³ ⇒ units of σ/ρ²) for approaching pairs, 0 for receding ones
    (μ_ij = 0 there: min(v_ij·x_ij, 0) instead of a branch, which the chaotic flow of a chip
    would mispredict pair by pair)."""
    mu = h * min(vdotx, 0.0) / (r2 + 0.01 * h * h)
    return (-alpha * c_mean * mu + beta * mu * mu) / rho_mean
