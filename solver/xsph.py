"""XSPH position smoothing (Monaghan, JCP 82 (1989) 1; physics.md §2).

dx_i/dt = v_i + ε Σ_j (m_j/ρ̄_ij)(v_j − v_i) W_ij, ρ̄_ij = ½(ρ_i + ρ_j), ε = 0.5. Only the
positions move with the smoothed velocity; momentum is carried by v.
"""

from numba import njit

from solver.fastmath import PAIR_FASTMATH

EPSILON = 0.5


@njit(cache=True, fastmath=PAIR_FASTMATH)
def xsph_pair(eps, m_j, rho_mean, dv, w_ij):
    """One neighbour's contribution to the XSPH velocity correction (one component)."""
    return m_j * xsph_weight(eps, rho_mean, w_ij) * dv


@njit(cache=True, fastmath=PAIR_FASTMATH)
def xsph_weight(eps, rho_mean, w_ij):
    """ε W_ij / ρ̄_ij: the pair's factor, so that i's term is m_j (this) (v_j − v_i) and j's
    m_i (this) (v_i − v_j) — the half-pair pass evaluates it once for both particles."""
    return eps * w_ij / rho_mean
