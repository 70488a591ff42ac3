"""Johnson–Cook failure (Johnson & Cook, Eng. Fract. Mech. 21 (1985) 31; physics.md §3).

ε_f = [D1 + D2 exp(D3 σ*)] [1 + D4 ln ε̇*] [1 + D5 T*],  σ* = σ_m/σ_eq = −p/σ_eq,
floored at ε_f,min; damage D = Σ Δε_p/ε_f. At D ≥ 1 the particle keeps no deviatoric stress
and no tension (step.py). The rate factor uses ln max(ε̇*, 1) so it never goes below 1.
"""

import math

from numba import njit

from solver import material_params as mp
from solver.flow_stress import homologous_temperature


@njit(cache=True, fastmath=False)
def failure_strain(pressure_pa, sigma_eq_pa, eps_p_rate, temperature_k, mat):
    """ε_f of the JC failure model at the current triaxiality, rate and temperature."""
    if sigma_eq_pa > 0.0:
        triax = -pressure_pa / sigma_eq_pa
    else:
        triax = 0.0
    if triax > 5.0:
        triax = 5.0
    if triax < -5.0:
        triax = -5.0
    rate_star = eps_p_rate / mat[mp.EPS_DOT_0]
    if rate_star < 1.0:
        rate_star = 1.0
    t_star = homologous_temperature(temperature_k, mat)
    eps_f = (
        (mat[mp.D1] + mat[mp.D2] * math.exp(mat[mp.D3] * triax))
        * (1.0 + mat[mp.D4] * math.log(rate_star))
        * (1.0 + mat[mp.D5] * t_star)
    )
    if eps_f < mat[mp.FAILURE_STRAIN_MIN]:
        eps_f = mat[mp.FAILURE_STRAIN_MIN]
    if eps_f < 1e-12:
        eps_f = 1e-12
    return eps_f
