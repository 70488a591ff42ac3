"""Cubic-spline (M4) smoothing kernel in 2-D (physics.md §2).

W(r, h) = σ (1 − 1.5 q² + 0.75 q³)  for 0 ≤ q < 1
        = σ · 0.25 (2 − q)³          for 1 ≤ q < 2
        = 0                          for q ≥ 2,      q = r / h,  σ = 10 / (7 π h²)
Monaghan & Lattanzio, A&A 149 (1985) 135; Liu & Liu, *Smoothed Particle Hydrodynamics* (2003)
eq. 3.71.
"""

import math

from numba import njit

from solver.fastmath import PAIR_FASTMATH

SUPPORT = 2.0  # kernel support radius in units of h


@njit(cache=True, fastmath=False)
def sigma_2d(h):
    """Normalisation 10 / (7 π h²) of the 2-D cubic spline."""
    return 10.0 / (7.0 * math.pi * h * h)


@njit(cache=True, fastmath=PAIR_FASTMATH)
def kernel_pair(r, inv_h, sigma):
    """(W, (1/r) ∂W/∂r) at distance r, given 1/h and σ = 10/(7π h²) (hoisted by the caller:
    at most one division per pair). ∇_i W_ij = (x_i − x_j) · the second value.

    ∂W/∂r = σ/h (−3 q + 2.25 q²) for q < 1 (so (1/r)∂W/∂r = σ/h² (−3 + 2.25 q), finite at
    r → 0), σ/h (−0.75 (2 − q)²) for 1 ≤ q < 2."""
    q = r * inv_h
    if q >= 2.0:
        return 0.0, 0.0
    # Both pieces, then a select: which side of q = 1 a pair falls is random pair by pair, and
    # a mispredicted branch costs more than the arithmetic of the other piece.
    t = 2.0 - q
    inner = q < 1.0
    w_q = (1.0 - 1.5 * q * q + 0.75 * q * q * q) if inner else 0.25 * t * t * t
    dw_q = (inv_h * inv_h * (-3.0 + 2.25 * q)) if inner else inv_h * (-0.75 * t * t) / r
    return sigma * w_q, sigma * dw_q


@njit(cache=True, fastmath=False)
def w(r, h):
    """W(r, h) of the M4 cubic spline (Monaghan & Lattanzio 1985)."""
    return kernel_pair(r, 1.0 / h, sigma_2d(h))[0]


@njit(cache=True, fastmath=False)
def dw_dr_over_r(r, h):
    """(1/r) ∂W/∂r, so that ∇_i W_ij = (x_i − x_j) · dw_dr_over_r(r_ij, h)."""
    return kernel_pair(r, 1.0 / h, sigma_2d(h))[1]
