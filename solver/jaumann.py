"""Jaumann rate of the deviatoric stress in plane strain (physics.md §3; Gray, Monaghan &
Swift, CMAME 190 (2001) 6641, eq. 5; Libersky et al., JCP 109 (1993) 67).

dS/dt = 2G (ε̇ − ⅓ tr ε̇ I) + S Ωᵀ + Ω S, with ε̇ = ½(∇v + ∇vᵀ), Ω = ½(∇v − ∇vᵀ).
In plane strain ε̇_zz = 0 but S_zz ≠ 0; with ω = Ω_xy = ½(∂v_x/∂y − ∂v_y/∂x) the rotation terms
are 2ωS_xy (xx), −2ωS_xy (yy), ω(S_yy − S_xx) (xy) and 0 (zz).
"""

from numba import njit


@njit(cache=True, fastmath=False)
def deviatoric_stress_rate(gxx, gxy, gyx, gyy, sxx, syy, sxy, g_pa):
    """(dS_xx, dS_yy, dS_xy, dS_zz)/dt from the velocity gradient g_ab = ∂v_a/∂x_b."""
    tr3 = (gxx + gyy) / 3.0
    exy = 0.5 * (gxy + gyx)
    omega = 0.5 * (gxy - gyx)
    dsxx = 2.0 * g_pa * (gxx - tr3) + 2.0 * omega * sxy
    dsyy = 2.0 * g_pa * (gyy - tr3) - 2.0 * omega * sxy
    dsxy = 2.0 * g_pa * exy + omega * (syy - sxx)
    dszz = 2.0 * g_pa * (-tr3)
    return dsxx, dsyy, dsxy, dszz
