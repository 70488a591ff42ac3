"""Constitutive values against hand calculations (physics.md §3, §8)."""

import math

import numpy as np
import pytest

from solver import material_params as mp
from solver.damage import failure_strain
from solver.eos import pressure
from solver.flow_stress import flow_stress, flow_stress_and_slopes, temperature_factors
from solver.jaumann import deviatoric_stress_rate
from solver.materials import card_to_params, get_card
from solver.plasticity import plastic_increment, von_mises


def params(name, eos=None):
    return card_to_params(get_card(name), eos_model=eos)


def test_johnson_cook_by_hand():
    mat = params("Ti6Al4V-JC-Johnson")  # A 862, B 331, n 0.34, C 0.012, m 0.8, T_m 1878, T_r 298
    eps, rate, t = 0.2, 1000.0, 600.0
    hand = (
        (862e6 + 331e6 * 0.2**0.34)
        * (1 + 0.012 * math.log(1000.0))
        * (1 - ((600 - 298) / (1878 - 298)) ** 0.8)
    )
    assert flow_stress(eps, rate, t, mat) == pytest.approx(hand, rel=1e-12)
    assert hand == pytest.approx(837.2e6, rel=1e-3)  # the number itself, so a typo above shows


def test_johnson_cook_guards():
    mat = params("Ti6Al4V-JC-Johnson")
    # ε̇* < 1 → (1 + ε̇*)^C, continuous with the log branch at ε̇* = 1 only in the limit of small C
    assert flow_stress(0.1, 0.5, 298.0, mat) == pytest.approx(
        (862e6 + 331e6 * 0.1**0.34) * 1.5**0.012, rel=1e-12
    )
    assert flow_stress(0.1, 0.0, 298.0, mat) == pytest.approx(862e6 + 331e6 * 0.1**0.34, rel=1e-12)
    # below room temperature T* = 0; at and above melt T* → 1⁻: small, positive, finite
    assert flow_stress(0.0, 1.0, 200.0, mat) == pytest.approx(862e6, rel=1e-12)
    hot = flow_stress(0.0, 1.0, 5000.0, mat)
    assert 0.0 < hot < 1e-3 * 862e6


def test_tanh_by_hand():
    mat = params(
        "Ti6Al4V-TANH-Niu2019"
    )  # A 968, B 380, C .02, N .577, M .421, a .05, b 2, c 1, d 1, r 5
    eps, rate, t = 0.5, 1e4, 700.0
    tm, tr = 1878.0, 298.0
    d = 1 - (t / tm) ** 1
    s = (t / tm) ** 2
    hand = (
        (968e6 + 380e6 * eps**0.577 * math.exp(-(eps**0.05)))
        * (1 + 0.02 * math.log(rate))
        * (1 - ((t - tr) / (tm - tr)) ** 0.421)
        * (d + (1 - d) * math.tanh(1 / (eps + s) ** 1) ** 5)
    )
    assert flow_stress(eps, rate, t, mat) == pytest.approx(hand, rel=1e-12)
    assert hand == pytest.approx(479.4e6, rel=1e-3)  # 1065 MPa × 1.184 × 0.438 × 0.868


@pytest.mark.parametrize(
    "card", ["Ti6Al4V-JC-Johnson", "Ti6Al4V-TANH-Niu2019", "A2024T351-JC", "OFHC-Cu-JC"]
)
@pytest.mark.parametrize("t", [298.0, 900.0, 1500.0])
def test_flow_stress_slopes_match_central_differences(card, t):
    """The radial return's Newton slope: ∂σ_y/∂ε_p and ∂σ_y/∂ε̇_p of flow_stress_and_slopes
    against central differences of flow_stress, on both rate branches (ε̇* < 1 and ≥ 1) and
    through TANH's softening range (ε_p ≈ 0.3–3, where ∂σ_y/∂ε_p turns negative)."""
    mat = params(card)
    factors = temperature_factors(t, mat)
    signs = set()
    for eps in (1e-3, 0.05, 0.3, 1.0, 3.0):
        for rate in (0.2, 0.7, 30.0, 1e5):
            y, d_eps, d_rate = flow_stress_and_slopes(eps, rate, *factors, mat)
            assert y == pytest.approx(flow_stress(eps, rate, t, mat), rel=1e-13)
            he, hr = 1e-6 * eps, 1e-6 * rate
            fd_eps = (flow_stress(eps + he, rate, t, mat) - flow_stress(eps - he, rate, t, mat)) / (
                2 * he
            )
            fd_rate = (
                flow_stress(eps, rate + hr, t, mat) - flow_stress(eps, rate - hr, t, mat)
            ) / (2 * hr)
            assert d_eps == pytest.approx(fd_eps, rel=1e-5, abs=1e-9 * y / eps)
            assert d_rate == pytest.approx(fd_rate, rel=1e-5, abs=1e-9 * y / rate)
            assert d_rate > 0.0
            signs.add(d_eps > 0.0)
    if card.startswith("Ti6Al4V-TANH"):
        assert signs == {True, False}  # hardening at small strain, softening beyond


@pytest.mark.parametrize("card", ["Ti6Al4V-JC-Johnson", "Ti6Al4V-TANH-Niu2019", "A2024T351-JC"])
@pytest.mark.parametrize("overstress", [1.01, 1.5, 4.0])
def test_radial_return_lands_on_yield_surface(card, overstress):
    mat = params(card)
    g = mat[mp.SHEAR]
    eps_p, t, dt = 0.3, 500.0, 2e-9
    sy0 = flow_stress(eps_p, 0.0, t, mat)
    base = np.array([1.0, -0.4, 0.7, -0.6])  # S_xx, S_yy, S_xy, S_zz (deviatoric: xx + yy + zz = 0)
    s = base * overstress * sy0 / von_mises(*base)
    trial = von_mises(*s)
    d = plastic_increment(trial, eps_p, t, dt, mat)
    assert d > 0.0
    returned = trial - 3.0 * g * d
    target = flow_stress(eps_p + d, d / dt, t, mat)
    assert abs(returned - target) <= 1e-6 * trial
    scaled = s * returned / trial
    assert von_mises(*scaled) == pytest.approx(target, rel=1e-6)
    # elastic trial states return nothing
    assert plastic_increment(0.99 * sy0, eps_p, t, dt, mat) == 0.0


def test_eos_linear_and_mie_gruneisen():
    lin = params("Ti6Al4V-JC-Johnson")
    k = lin[mp.BULK]
    assert pressure(4430.0 * 1.01, 0.0, lin) == pytest.approx(k * 0.01, rel=1e-12)
    assert pressure(4430.0 * 0.99, 0.0, lin) == pytest.approx(-k * 0.01, rel=1e-12)
    mg = params("Ti6Al4V-TANH-Niu2019", eos="mie_gruneisen")  # c0 5130, s1 1.028, Γ0 1.23
    rho0, c0, s1, g0 = 4430.0, 5130.0, 1.028, 1.23
    mu, e = 0.02, 1e4
    hand = rho0 * c0**2 * mu * (1 + (1 - g0 / 2) * mu) / (1 - (s1 - 1) * mu) ** 2 + g0 * rho0 * e
    assert pressure(rho0 * (1 + mu), e, mg) == pytest.approx(hand, rel=1e-12)
    assert pressure(rho0 * 0.98, 0.0, mg) == pytest.approx(rho0 * c0**2 * -0.02, rel=1e-12)


def test_jaumann_rate_is_objective_under_pure_spin():
    """Under a pure spin ∂v_x/∂y = ω, ∂v_y/∂x = −ω the deviator only rotates: S(t) = Q S0 Qᵀ."""
    omega, t_end, n = 1.0, 0.5, 20000
    s = np.array([3.0, -1.0, 0.5, -2.0])
    dt = t_end / n
    for _ in range(n):  # RK2 (midpoint)
        k1 = np.array(deviatoric_stress_rate(0.0, omega, -omega, 0.0, s[0], s[1], s[2], 1.0))
        mid = s + 0.5 * dt * k1
        k2 = np.array(deviatoric_stress_rate(0.0, omega, -omega, 0.0, mid[0], mid[1], mid[2], 1.0))
        s = s + dt * k2
    c, sn = math.cos(omega * t_end), math.sin(omega * t_end)
    q = np.array([[c, sn], [-sn, c]])
    s0 = np.array([[3.0, 0.5], [0.5, -1.0]])
    exact = q @ s0 @ q.T
    assert s[0] == pytest.approx(exact[0, 0], abs=1e-8)
    assert s[1] == pytest.approx(exact[1, 1], abs=1e-8)
    assert s[2] == pytest.approx(exact[0, 1], abs=1e-8)
    assert s[3] == pytest.approx(-2.0, abs=1e-12)


def test_jaumann_elastic_part():
    g = 40e9
    d = deviatoric_stress_rate(1.0, 0.0, 0.0, -0.5, 0.0, 0.0, 0.0, g)
    tr3 = 0.5 / 3
    assert d == pytest.approx(
        (2 * g * (1 - tr3), 2 * g * (-0.5 - tr3), 0.0, -2 * g * tr3), rel=1e-12
    )


def test_johnson_cook_failure_strain_by_hand():
    mat = params("A2024T351-JC")  # D1 .13 D2 .13 D3 −1.5 D4 .011 D5 0
    p, seq, rate, t = -100e6, 300e6, 1000.0, 400.0
    hand = (0.13 + 0.13 * math.exp(-1.5 * (100.0 / 300.0))) * (1 + 0.011 * math.log(1000.0))
    assert failure_strain(p, seq, rate, t, mat) == pytest.approx(hand, rel=1e-12)
    assert failure_strain(p, seq, 0.1, t, mat) == pytest.approx(
        hand / (1 + 0.011 * math.log(1000.0)), rel=1e-12
    )
