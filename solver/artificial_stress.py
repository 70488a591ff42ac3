"""Artificial stress against the tensile instability (Gray, Monaghan & Swift, CMAME 190
(2001) 6641, §4; Monaghan, JCP 159 (2000) 290; physics.md §2).

In the principal frame of σ (= −pI + S, tension positive), R'_aa = −ε σ'_aa/ρ² where
σ'_aa > 0, else 0; R = Q R' Qᵀ. The momentum equation gains f_ij^n (R_i + R_j) with
f_ij = W(r_ij)/W(Δp), n = 4, ε = 0.3, Δp the initial particle spacing.
"""

import math

from numba import njit

EPSILON = 0.3
EXPONENT_N = 4


@njit(cache=True, fastmath=False)
def artificial_stress(sig_xx, sig_yy, sig_xy, rho, epsilon):
    """(R_xx, R_yy, R_xy) of Gray 2001 eq. 4.9–4.11 from the in-plane Cauchy stress."""
    # principal angle: tan 2θ = 2σ_xy / (σ_xx − σ_yy)
    theta = 0.5 * math.atan2(2.0 * sig_xy, sig_xx - sig_yy)
    c = math.cos(theta)
    s = math.sin(theta)
    s1 = c * c * sig_xx + 2.0 * c * s * sig_xy + s * s * sig_yy
    s2 = s * s * sig_xx - 2.0 * c * s * sig_xy + c * c * sig_yy
    inv_rho2 = 1.0 / (rho * rho)
    r1 = -epsilon * s1 * inv_rho2 if s1 > 0.0 else 0.0
    r2 = -epsilon * s2 * inv_rho2 if s2 > 0.0 else 0.0
    rxx = c * c * r1 + s * s * r2
    ryy = s * s * r1 + c * c * r2
    rxy = c * s * (r1 - r2)
    return rxx, ryy, rxy
