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

The radial return (plasticity.py) solves at one temperature, so the model is split in two: the
temperature factors (`temperature_factors`, once per return) and σ_y with its partial
derivatives in ε_p and ε̇_p at those factors (`flow_stress_and_slopes`, once per Newton
iterate: the slopes share the powers of σ_y, so an iterate costs one evaluation, not the two
of a difference quotient). The powers of ε_p come from one logarithm, ε_pⁿ = exp(n ln ε_p).
"""

import math

from numba import njit

from solver import material_params as mp

T_STAR_MAX = 1.0 - 1e-6  # the open end of the [0, 1) clamp
SMALL_INTEGER_POWER = 8  # xʳ by repeated products for integer r up to this (TANH's r = 5)


@njit(cache=True, fastmath=False)
def rate_factor_and_slope(eps_p_rate, mat):
    """The rate factor 1 + C ln ε̇* for ε̇* ≥ 1, (1 + ε̇*)^C below (low-rate guard), and its
    derivative in ε̇_p (s): C/ε̇_p on the log branch, C (1 + ε̇*)^(C−1)/ε̇0 below."""
    c = mat[mp.C]
    rate_star = eps_p_rate / mat[mp.EPS_DOT_0]
    if rate_star >= 1.0:
        return 1.0 + c * math.log(rate_star), c / eps_p_rate
    if rate_star < 0.0:
        rate_star = 0.0
    factor = (1.0 + rate_star) ** c
    return factor, c * factor / ((1.0 + rate_star) * mat[mp.EPS_DOT_0])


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
    """(1 − T*ᵐ, D, S) at T; D = 1 and S = 0 for Johnson–Cook (no TANH term)."""
    thermal = 1.0 - homologous_temperature(temperature_k, mat) ** mat[mp.M]
    if mat[mp.FLOW_MODEL] != mp.TANH:
        return thermal, 1.0, 0.0
    t_ratio = temperature_k / mat[mp.T_MELT]
    if t_ratio < 0.0:
        t_ratio = 0.0
    return (
        thermal,
        1.0 - real_power(t_ratio, mat[mp.TANH_d]),
        real_power(t_ratio, mat[mp.TANH_b]),
    )


@njit(cache=True, fastmath=False)
def real_power(x, p):
    """xᵖ for x ≥ 0: repeated products when p is a small positive integer (exact for p = 1,
    correctly rounded for 2), else x ** p."""
    if p == math.floor(p) and 1.0 <= p <= SMALL_INTEGER_POWER:
        y = x
        for _ in range(int(p) - 1):
            y *= x
        return y
    return x**p


@njit(cache=True, fastmath=False)
def flow_stress_and_slopes(eps_p, eps_p_rate, thermal, d_soft, s_shift, mat):
    """(σ_y in Pa, ∂σ_y/∂ε_p in Pa, ∂σ_y/∂ε̇_p in Pa s) at the temperature factors of
    `temperature_factors`. ∂/∂ε_p is not defined at ε_p = 0 for exponents below 1 (ε_pⁿ has
    an infinite slope there): 0 is returned for it at ε_p = 0, where the radial return never
    asks for it (its iterates have Δε_p > 0)."""
    if eps_p < 0.0:
        eps_p = 0.0
    rate, d_rate = rate_factor_and_slope(eps_p_rate, mat)
    a = mat[mp.A]
    b = mat[mp.B]
    n = mat[mp.N]
    if mat[mp.FLOW_MODEL] == mp.TANH:
        # H = A + B εᴺ exp(−εᵃ), dH/dε = B εᴺ exp(−εᵃ) (N − a εᵃ)/ε
        if eps_p > 0.0:
            ln_eps = math.log(eps_p)
            eps_a = math.exp(mat[mp.TANH_a] * ln_eps)
            g = b * math.exp(n * ln_eps - eps_a)
            hardening = a + g
            d_hardening = g * (n - mat[mp.TANH_a] * eps_a) / eps_p
        else:
            hardening = a + b * 0.0**n  # (0⁰ = 1)
            d_hardening = 0.0
        # Z = tanh(u)ʳ, u = (ε + S)^(−c): dZ/dε = r tanh(u)^(r−1) (1 − tanh²u) (−c u/(ε + S))
        base = eps_p + s_shift
        if base <= 0.0:
            z = 1.0  # tanh(1/0⁺) → 1
            dz = 0.0
        else:
            c_exp = mat[mp.TANH_c]
            u = 1.0 / base if c_exp == 1.0 else math.exp(-c_exp * math.log(base))
            th = math.tanh(u)
            r = mat[mp.TANH_r]
            z = real_power(th, r)
            dz = 0.0
            if th > 0.0:
                dz = r * (z / th) * (1.0 - th * th) * (-c_exp * u / base)
        soft = d_soft + (1.0 - d_soft) * z
        y = hardening * rate * thermal * soft
        d_eps = rate * thermal * (d_hardening * soft + hardening * (1.0 - d_soft) * dz)
        return y, d_eps, hardening * d_rate * thermal * soft
    # Johnson–Cook: H = A + B εⁿ, dH/dε = n B εⁿ/ε
    if eps_p > 0.0:
        g = b * math.exp(n * math.log(eps_p))
        hardening = a + g
        d_hardening = n * g / eps_p
    else:
        hardening = a + b * 0.0**n
        d_hardening = 0.0
    return hardening * rate * thermal, d_hardening * rate * thermal, hardening * d_rate * thermal


@njit(cache=True, fastmath=False)
def flow_stress(eps_p, eps_p_rate, temperature_k, mat):
    """σ_y in Pa for plastic strain `eps_p`, rate `eps_p_rate` (1/s), temperature in K."""
    thermal, d_soft, s_shift = temperature_factors(temperature_k, mat)
    return flow_stress_and_slopes(eps_p, eps_p_rate, thermal, d_soft, s_shift, mat)[0]
