"""Equations of state: pressure from density and specific internal energy (physics.md §3).

Linear: p = K (ρ/ρ0 − 1).
Mie–Grüneisen (shock Hugoniot reference, as LS-DYNA *EOS_GRUNEISEN with a = 0), μ = ρ/ρ0 − 1:
  μ > 0:  p = ρ0 c0² μ [1 + (1 − Γ0/2) μ] / [1 − (s1 − 1) μ]² + Γ0 ρ0 e
  μ ≤ 0:  p = ρ0 c0² μ + Γ0 ρ0 e
(LS-DYNA Keyword User's Manual Vol. II, *EOS_GRUNEISEN; e per unit mass here, so ρ0 e is
the energy per initial volume of the manual.)
"""

from numba import njit

from solver import material_params as mp


@njit(cache=True, fastmath=False)
def pressure(rho, e_int, mat):
    """Pressure (Pa) at density `rho` (kg/m³) and specific internal energy `e_int` (J/kg)."""
    rho0 = mat[mp.RHO0]
    mu = rho / rho0 - 1.0
    if mat[mp.EOS_MODEL] == mp.EOS_MIE_GRUNEISEN:
        c0 = mat[mp.MG_C0]
        s1 = mat[mp.MG_S1]
        g0 = mat[mp.MG_GAMMA0]
        if mu > 0.0:
            den = 1.0 - (s1 - 1.0) * mu
            return (
                rho0 * c0 * c0 * mu * (1.0 + (1.0 - 0.5 * g0) * mu) / (den * den)
                + g0 * rho0 * e_int
            )
        return rho0 * c0 * c0 * mu + g0 * rho0 * e_int
    return mat[mp.BULK] * mu
