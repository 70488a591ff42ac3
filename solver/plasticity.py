"""J2 plasticity by radial return (Wilkins 1964; Simo & Hughes, *Computational Inelasticity*
(1998) §3.3), plane strain with S_zz kept (physics.md §3).

σ_trial = √(3/2 S:S). If σ_trial > σ_y, solve for the plastic increment Δε_p
  f(Δε_p) = σ_trial − 3 G Δε_p − σ_y(ε_p + Δε_p, Δε_p/Δt, T) = 0
(safeguarded Newton on the analytic slope with a bracketing bisection fallback,
|f|/σ_trial < 1e-6), then scale S
by (σ_trial − 3GΔε_p)/σ_trial so the stress lands on the yield surface.
"""

import math

from numba import njit

from solver import material_params as mp
from solver.flow_stress import flow_stress_and_slopes, temperature_factors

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
    perfectly plastic guess); the root and its tolerance are the same either way.
    Newton on f with the analytic slope
      f'(Δε_p) = −3G − ∂σ_y/∂ε_p − (1/Δt) ∂σ_y/∂ε̇_p   (flow_stress.flow_stress_and_slopes),
    kept inside the bracket [lo, hi] with f(lo) > 0 > f(hi); where f' ≥ 0 (strain softening
    steeper than 3G) or the step leaves the bracket, bisection."""
    thermal, d_soft, s_shift = temperature_factors(temperature_k, mat)
    return return_map(
        sigma_trial, eps_p, dt, mat, thermal, d_soft, s_shift, sigma_y_static, d_guess
    )


@njit(cache=True, fastmath=False)
def return_map(sigma_trial, eps_p, dt, mat, thermal, d_soft, s_shift, sigma_y_static, d_guess):
    """plastic_increment at the temperature factors (1 − T*ᵐ, D, S) of
    flow_stress.temperature_factors, which the caller computes once per particle."""
    g3 = 3.0 * mat[mp.SHEAR]
    if sigma_y_static < 0.0:
        sigma_y_static = flow_stress_and_slopes(eps_p, 0.0, thermal, d_soft, s_shift, mat)[0]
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
    inv_dt = 1.0 / dt
    for _ in range(MAX_ITERATIONS):
        y, dy_deps, dy_drate = flow_stress_and_slopes(
            eps_p + d, d * inv_dt, thermal, d_soft, s_shift, mat
        )
        f = sigma_trial - g3 * d - y
        if abs(f) < TOLERANCE * scale:
            return d
        if f > 0.0:
            lo = d
        else:
            hi = d
        slope = -g3 - dy_deps - dy_drate * inv_dt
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
