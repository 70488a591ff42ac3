"""Cubic-spline (M4) smoothing kernel in 2-D (physics.md §2).

W(r, h) = σ (1 − 1.5 q² + 0.75 q³)  for 0 ≤ q < 1
        = σ · 0.25 (2 − q)³          for 1 ≤ q < 2
        = 0                          for q ≥ 2,      q = r / h,  σ = 10 / (7 π h²)
Monaghan & Lattanzio, A&A 149 (1985) 135; Liu & Liu, *Smoothed Particle Hydrodynamics* (2003)
eq. 3.71.
"""

import math

from numba import njit

SUPPORT = 2.0  # kernel support radius in units of h


@njit(cache=True, fastmath=False)
def sigma_2d(h):
    """Normalisation 10 / (7 π h²) of the 2-D cubic spline."""
    return 10.0 / (7.0 * math.pi * h * h)


@njit(cache=True, fastmath=False)
def w(r, h):
    """W(r, h) of the M4 cubic spline (Monaghan & Lattanzio 1985)."""
    q = r / h
    s = 10.0 / (7.0 * math.pi * h * h)
    if q < 1.0:
        return s * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    if q < 2.0:
        t = 2.0 - q
        return s * 0.25 * t * t * t
    return 0.0


@njit(cache=True, fastmath=False)
def dw_dr_over_r(r, h):
    """(1/r) ∂W/∂r, so that ∇_i W_ij = (x_i − x_j) · dw_dr_over_r(r_ij, h).

    ∂W/∂r = σ/h (−3 q + 2.25 q²) for q < 1, σ/h (−0.75 (2 − q)²) for 1 ≤ q < 2.
    """
    q = r / h
    s = 10.0 / (7.0 * math.pi * h * h)
    if q < 1.0:
        # (−3q + 2.25q²)/(h r) = (−3 + 2.25 q)/h²: finite at r → 0
        return s * (-3.0 + 2.25 * q) / (h * h)
    if q < 2.0:
        t = 2.0 - q
        return s * (-0.75 * t * t) / (h * r)
    return 0.0
