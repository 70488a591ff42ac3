"""J2 plasticity by radial return (Wilkins 1964; Simo & Hughes, *Computational Inelasticity*
(1998) §3.3), plane strain with S_zz kept (physics.md §3).

σ_trial = √(3/2 S:S). If σ_trial > σ_y, solve for the plastic increment Δε_p
  f(Δε_p) = σ_trial − 3 G Δε_p − σ_y(ε_p + Δε_p, Δε_p/Δt, T) = 0
(safeguarded Newton with a bracketing bisection fallback, |f|/σ_trial < 1e-6), then scale S
by (σ_trial − 3GΔε_p)/σ_trial so the stress lands on the yield surface.
"""

import math

from numba import njit

from solver import material_params as mp
from solver.flow_stress import flow_stress

TOLERANCE = 1e-6
MAX_ITERATIONS = 60


@njit(cache=True, fastmath=False)
def von_mises(sxx, syy, sxy, szz):
    """√(3/2 S:S) of a plane-strain deviator (S_xz = S_yz = 0)."""
    return math.sqrt(1.5 * (sxx * sxx + syy * syy + szz * szz + 2.0 * sxy * sxy))


@njit(cache=True, fastmath=False)
def plastic_increment(
    sigma_trial, eps_p, temperature_k, dt, mat, sigma_y_static=-1.0, d_guess=-1.0
):
    """Δε_p ≥ 0 returning σ_trial to σ_y(ε_p + Δε_p, Δε_p/Δt, T); 0 when elastic.
    `sigma_y_static` = σ_y(ε_p, 0, T) when the caller has it (the elastic check), else < 0.
    `d_guess` > 0: the first Newton iterate (the caller passes last step's ε̇_p Δt: a particle
    flowing steadily needs one or two iterations from there instead of ~10 from the
    perfectly plastic guess); the root and its tolerance are the same either way."""
    g3 = 3.0 * mat[mp.SHEAR]
    if sigma_y_static < 0.0:
        sigma_y_static = flow_stress(eps_p, 0.0, temperature_k, mat)
    f0 = sigma_trial - sigma_y_static
    if f0 <= 0.0:
        return 0.0
    lo = 0.0
    hi = sigma_trial / g3  # f(hi) = −σ_y < 0
    d = f0 / g3  # perfectly plastic first guess
    if 0.0 < d_guess < hi:
        d = d_guess
    if d >= hi:
        d = 0.5 * hi
    scale = sigma_trial
    for _ in range(MAX_ITERATIONS):
        f = sigma_trial - g3 * d - flow_stress(eps_p + d, d / dt, temperature_k, mat)
        if abs(f) < TOLERANCE * scale:
            return d
        if f > 0.0:
            lo = d
        else:
            hi = d
        # slope by a one-sided difference: σ_y has a log-rate term and ε_pⁿ (n < 1) at 0
        step = 1e-7 * (d + 1e-9)
        f2 = (
            sigma_trial
            - g3 * (d + step)
            - flow_stress(eps_p + d + step, (d + step) / dt, temperature_k, mat)
        )
        slope = (f2 - f) / step
        if slope < 0.0:
            d_new = d - f / slope
        else:
            d_new = 0.5 * (lo + hi)
        if d_new <= lo or d_new >= hi:
            d_new = 0.5 * (lo + hi)
        d = d_new
        if hi - lo < 1e-14 * (hi + 1e-30):
            return d
    return d
