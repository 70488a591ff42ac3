"""Flow stress σ_y(ε_p, ε̇_p, T) of the card's model (physics.md §3), temperatures in kelvin.

Johnson–Cook (Johnson & Cook, Proc. 7th Int. Symp. Ballistics, 1983):
  σ_y = (A + B ε_pⁿ)(1 + C ln ε̇*)(1 − T*ᵐ),  ε̇* = ε̇_p/ε̇0,  T* = (T − T_r)/(T_m − T_r)
TANH (Calamaz, Coupard & Girot, IJMTM 48 (2008) 275; exponent r after Sima & Özel,
IJMTM 50 (2010) 943), as in Niu et al., Appl. Sci. 9 (2019) 654:
  σ_y = [A + B ε_pᴺ exp(−ε_pᵃ)] [1 + C ln ε̇*] [1 − T*ᴹ] [D + (1 − D)(tanh(1/(ε_p + S)ᶜ))ʳ]
  D = 1 − (T/T_m)ᵈ,  S = (T/T_m)ᵇ
Guards (physics.md §3): for ε̇* < 1 the rate factor is (1 + ε̇*)^C (continuous, ≥ 1, no log of
zero); T* is clamped to [0, 1) — at and above melt the factor (1 − T*ᵐ) stays a small positive
number instead of going negative. The same guards apply to both models.
"""

import math

from numba import njit

from solver import material_params as mp

T_STAR_MAX = 1.0 - 1e-6  # the open end of the [0, 1) clamp


@njit(cache=True, fastmath=False)
def rate_factor(eps_p_rate, mat):
    """1 + C ln ε̇* for ε̇* ≥ 1, (1 + ε̇*)^C below (low-rate guard)."""
    rate_star = eps_p_rate / mat[mp.EPS_DOT_0]
    if rate_star >= 1.0:
        return 1.0 + mat[mp.C] * math.log(rate_star)
    if rate_star < 0.0:
        rate_star = 0.0
    return (1.0 + rate_star) ** mat[mp.C]


@njit(cache=True, fastmath=False)
def homologous_temperature(temperature_k, mat):
    """T* = (T − T_r)/(T_m − T_r) clamped to [0, 1)."""
    t_star = (temperature_k - mat[mp.T_ROOM]) / (mat[mp.T_MELT] - mat[mp.T_ROOM])
    if t_star < 0.0:
        return 0.0
    if t_star > T_STAR_MAX:
        return T_STAR_MAX
    return t_star


@njit(cache=True, fastmath=False)
def temperature_factors(temperature_k, mat):
    """The factors of σ_y that depend on T alone, (1 − T*ᵐ, D, S) (D = 1 − (T/T_m)ᵈ and
    S = (T/T_m)ᵇ of TANH; 1, 0 for Johnson–Cook): the radial return holds T fixed while it
    iterates on Δε_p, so it computes them once (plasticity.py)."""
    t_star = homologous_temperature(temperature_k, mat)
    thermal = 1.0 - t_star ** mat[mp.M]
    if mat[mp.FLOW_MODEL] == mp.TANH:
        t_ratio = temperature_k / mat[mp.T_MELT]
        if t_ratio < 0.0:
            t_ratio = 0.0
        return thermal, 1.0 - t_ratio ** mat[mp.TANH_d], t_ratio ** mat[mp.TANH_b]
    return thermal, 1.0, 0.0


@njit(cache=True, fastmath=False)
def rate_factor_slope(eps_p_rate, mat):
    """(rate_factor, its derivative in ε̇_p, s): C/ε̇_p for ε̇* ≥ 1, C (1 + ε̇*)^(C−1)/ε̇0 below."""
    rate_star = eps_p_rate / mat[mp.EPS_DOT_0]
    if rate_star >= 1.0:
        return 1.0 + mat[mp.C] * math.log(rate_star), mat[mp.C] / eps_p_rate
    if rate_star < 0.0:
        rate_star = 0.0
    factor = (1.0 + rate_star) ** mat[mp.C]
    return factor, mat[mp.C] * factor / (1.0 + rate_star) / mat[mp.EPS_DOT_0]


@njit(cache=True, fastmath=False)
def flow_stress_slope(eps_p, eps_p_rate, thermal, d_soft, s_shift, mat, inv_dt):
    """(σ_y in Pa, ∂σ_y/∂ε_p + inv_dt ∂σ_y/∂ε̇_p) from `temperature_factors` (thermal, d_soft,
    s_shift) of the temperature. Along the radial return's path ε_p = ε_p⁰ + Δε_p,
    ε̇_p = Δε_p/Δt, inv_dt = 1/Δt makes the second value dσ_y/dΔε_p (plasticity.py's Newton
    slope). Derivatives of the formulas above, with the powers reused:
      JC:   ∂(A + B εⁿ)/∂ε = B n εⁿ/ε;
      TANH: ∂[A + B εᴺ exp(−εᵃ)]/∂ε = B εᴺ exp(−εᵃ)(N − a εᵃ)/ε,
            ∂[D + (1 − D) tanhʳ u]/∂ε = (1 − D) r tanhʳ⁻¹u (1 − tanh²u)(−c u/(ε + S)),
            u = (ε + S)⁻ᶜ.
    The slope is 0 at ε_p = 0 (where εⁿ⁻¹ is unbounded for n < 1)."""
    if eps_p < 0.0:
        eps_p = 0.0
    rate, rate_slope = rate_factor_slope(eps_p_rate, mat)
    if mat[mp.FLOW_MODEL] == mp.TANH:
        e_n = eps_p ** mat[mp.N]
        e_a = eps_p ** mat[mp.TANH_a]
        softening = math.exp(-e_a)
        hardening = mat[mp.A] + mat[mp.B] * e_n * softening
        base = eps_p + s_shift
        d_tanh = 0.0
        if base <= 0.0:
            tanh_term = 1.0  # tanh(1/0⁺) → 1
        else:
            u = 1.0 / base ** mat[mp.TANH_c]
            th = math.tanh(u)
            tanh_term = th ** mat[mp.TANH_r]
            if th > 0.0:
                d_tanh = (
                    (1.0 - d_soft) * mat[mp.TANH_r] * tanh_term / th * (1.0 - th * th)
                    * (-mat[mp.TANH_c] * u / base)
                )  # fmt: skip
        psi = d_soft + (1.0 - d_soft) * tanh_term
        sigma = hardening * rate * thermal * psi
        if eps_p <= 0.0:
            return sigma, 0.0
        d_hard = mat[mp.B] * e_n * softening * (mat[mp.N] - mat[mp.TANH_a] * e_a) / eps_p
        slope = thermal * (
            rate * (d_hard * psi + hardening * d_tanh) + inv_dt * rate_slope * hardening * psi
        )
        return sigma, slope
    e_n = eps_p ** mat[mp.N]
    hardening = mat[mp.A] + mat[mp.B] * e_n
    sigma = hardening * rate * thermal
    if eps_p <= 0.0:
        return sigma, 0.0
    d_hard = mat[mp.B] * mat[mp.N] * e_n / eps_p
    return sigma, thermal * (rate * d_hard + inv_dt * rate_slope * hardening)


@njit(cache=True, fastmath=False)
def flow_stress_at(eps_p, eps_p_rate, thermal, d_soft, s_shift, mat):
    """σ_y in Pa from `temperature_factors` (thermal, d_soft, s_shift) of the temperature."""
    return flow_stress_slope(eps_p, eps_p_rate, thermal, d_soft, s_shift, mat, 0.0)[0]


@njit(cache=True, fastmath=False)
def flow_stress(eps_p, eps_p_rate, temperature_k, mat):
    """σ_y in Pa for plastic strain `eps_p`, rate `eps_p_rate` (1/s), temperature in K."""
    thermal, d_soft, s_shift = temperature_factors(temperature_k, mat)
    return flow_stress_at(eps_p, eps_p_rate, thermal, d_soft, s_shift, mat)
