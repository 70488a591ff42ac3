"""The per-particle constitutive update of one step (physics.md §2, §3), in this order:
continuity dρ/dt = −ρ tr(∇v); Jaumann rate (jaumann.py); J2 radial return on the card's flow
stress (plasticity.py, flow_stress.py); plastic heating (thermal.py); JC damage (damage.py,
D ≥ 1: no deviatoric stress, no tension, ρ ≥ ρ0); then the pressure of the new density
(eos.py) and the Gray 2001 artificial stress R of the new stress (artificial_stress.py, only
when on).
"""

from numba import njit, prange

from solver import fields as f
from solver import material_params as mp
from solver import step as st
from solver.artificial_stress import artificial_stress
from solver.damage import failure_strain
from solver.eos import pressure
from solver.flow_stress import flow_stress_and_slopes, temperature_factors
from solver.jaumann import deviatoric_stress_rate
from solver.plasticity import return_map, von_mises
from solver.thermal import THERMAL_CONDUCTION, THERMAL_OFF, plastic_heating_rate


@njit(cache=True, fastmath=False, parallel=True)
def constitutive_pass(state, work, temp, dmg, mat, opts, dt, n_active=-1):
    """Advance ρ, S, ε_p (and T, D) by dt from work[GXX..GYY]; set p and R (particles
    i < n_active; all when n_active < 0). Returns the plastic work of this step, J per metre
    of width (Σ m σ_y Δε_p / ρ)."""
    n = state.shape[1] if n_active < 0 else n_active
    g_pa = mat[mp.SHEAR]
    rho0 = mat[mp.RHO0]
    cp = mat[mp.CP]
    t_room = mat[mp.T_ROOM]
    thermal = opts[st.O_THERMAL]
    cache_yield = thermal != THERMAL_CONDUCTION  # conduction changes T every step
    damage_on = opts[st.O_DAMAGE] != 0.0
    # R of the particle's own stress; with the smoothing on, artificial_stress.py sets R after
    # this pass from the smoothed stress instead
    eps_as = opts[st.O_ART_STRESS] if opts[st.O_AS_SMOOTH] == 0.0 else 0.0
    plastic_work = 0.0
    for i in prange(n):
        gxx = work[f.GXX, i]
        gyy = work[f.GYY, i]
        rho = state[f.RHO, i] * (1.0 - dt * (gxx + gyy))
        failed = damage_on and dmg[i] >= 1.0
        if failed and rho < rho0:
            # failed material carries no tension (§3): pulled apart, it opens a crack between
            # particles, its own volume m/ρ does not grow (else ρ → 0 in free debris and the
            # 1/ρ² of the pair terms amplifies any collision into an energy blow-up)
            rho = rho0
        state[f.RHO, i] = rho
        sxx = state[f.SXX, i]
        syy = state[f.SYY, i]
        sxy = state[f.SXY, i]
        dsxx, dsyy, dsxy, dszz = deviatoric_stress_rate(
            gxx, work[f.GXY, i], work[f.GYX, i], gyy, sxx, syy, sxy, g_pa
        )
        sxx += dt * dsxx
        syy += dt * dsyy
        sxy += dt * dsxy
        szz = state[f.SZZ, i] + dt * dszz
        temperature = temp[i] if thermal != THERMAL_OFF else t_room
        d_eps = 0.0
        sigma_y = 0.0
        if failed:
            sxx = 0.0
            syy = 0.0
            sxy = 0.0
            szz = 0.0
        else:
            sigma_trial = von_mises(sxx, syy, sxy, szz)
            y_static = state[f.Y_STATIC, i]
            cached = cache_yield and y_static > 0.0
            if not (cached and sigma_trial <= y_static):  # (else elastic: nothing to compute)
                thermal_f, d_soft, s_shift = temperature_factors(temperature, mat)
                if not cached:
                    y_static = flow_stress_and_slopes(
                        state[f.EPS_P, i], 0.0, thermal_f, d_soft, s_shift, mat
                    )[0]
                    state[f.Y_STATIC, i] = y_static
                d_eps = return_map(
                    sigma_trial, state[f.EPS_P, i], dt, mat, thermal_f, d_soft, s_shift,
                    y_static, state[f.EPS_P_RATE, i] * dt,
                )  # fmt: skip
            if d_eps > 0.0:
                state[f.Y_STATIC, i] = 0.0  # ε_p and T change: recompute next step
                sigma_y = sigma_trial - 3.0 * g_pa * d_eps
                scale = sigma_y / sigma_trial
                sxx *= scale
                syy *= scale
                sxy *= scale
                szz *= scale
                state[f.EPS_P, i] += d_eps
                plastic_work += state[f.MASS, i] * sigma_y * d_eps / rho
        state[f.SXX, i] = sxx
        state[f.SYY, i] = syy
        state[f.SXY, i] = sxy
        state[f.SZZ, i] = szz
        rate = d_eps / dt
        state[f.EPS_P_RATE, i] = rate
        if thermal != THERMAL_OFF and d_eps > 0.0:
            temp[i] += dt * plastic_heating_rate(sigma_y, rate, rho, cp)
        p = pressure(rho, state[f.E_INT, i], mat)
        if damage_on and not failed and d_eps > 0.0:
            dmg[i] += d_eps / failure_strain(p, sigma_y, rate, temperature, mat)
        if damage_on and dmg[i] >= 1.0 and p < 0.0:
            p = 0.0  # a failed particle carries no tension
        state[f.P, i] = p
        inv_rho2 = 1.0 / (rho * rho)
        work[f.SIG_XX, i] = (sxx - p) * inv_rho2
        work[f.SIG_YY, i] = (syy - p) * inv_rho2
        work[f.SIG_XY, i] = sxy * inv_rho2
        if eps_as > 0.0:
            rxx, ryy, rxy = artificial_stress(sxx - p, syy - p, sxy, rho, eps_as)
            work[f.RXX, i] = rxx
            work[f.RYY, i] = ryy
            work[f.RXY, i] = rxy
    return plastic_work
