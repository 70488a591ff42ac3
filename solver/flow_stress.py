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
def flow_stress(eps_p, eps_p_rate, temperature_k, mat):
    """σ_y in Pa for plastic strain `eps_p`, rate `eps_p_rate` (1/s), temperature in K."""
    if eps_p < 0.0:
        eps_p = 0.0
    t_star = homologous_temperature(temperature_k, mat)
    rate = rate_factor(eps_p_rate, mat)
    if mat[mp.FLOW_MODEL] == mp.TANH:
        t_ratio = temperature_k / mat[mp.T_MELT]
        if t_ratio < 0.0:
            t_ratio = 0.0
        d_soft = 1.0 - t_ratio ** mat[mp.TANH_d]
        s_shift = t_ratio ** mat[mp.TANH_b]
        hardening = mat[mp.A] + mat[mp.B] * eps_p ** mat[mp.N] * math.exp(
            -(eps_p ** mat[mp.TANH_a])
        )
        base = eps_p + s_shift
        if base <= 0.0:
            tanh_term = 1.0  # tanh(1/0⁺) → 1
        else:
            tanh_term = math.tanh(1.0 / base ** mat[mp.TANH_c]) ** mat[mp.TANH_r]
        thermal = 1.0 - t_star ** mat[mp.M]
        return hardening * rate * thermal * (d_soft + (1.0 - d_soft) * tanh_term)
    hardening = mat[mp.A] + mat[mp.B] * eps_p ** mat[mp.N]
    return hardening * rate * (1.0 - t_star ** mat[mp.M])
