"""Steady forces: the settled-window rule and the unit conversions."""

import numpy as np
import pytest

from solver.outputs.forces import steady_forces, steady_window

V_C = 2.0  # m/s
H_UC = 0.1e-3


def test_force_series_with_transient_gives_steady_mean():
    t = np.linspace(0.0, 400e-6, 801)  # 0.8 mm of travel at 2 m/s
    rng = np.random.default_rng(1)
    steady_fc, steady_ft = 250e3, 90e3  # N/m
    ramp = 1.0 - np.exp(-t / 20e-6)
    noise = rng.normal(0.0, 5e3, t.size)
    fc = steady_fc * ramp + noise
    ft = steady_ft * ramp + 3.0 * steady_ft * np.exp(-t / 10e-6)  # overshoot early on
    forces, series = steady_forces(t, fc, ft, V_C, H_UC, width_mm=4.0)
    assert forces["steady_window_s"] == [pytest.approx(200e-6), pytest.approx(400e-6)]
    assert forces["settled"]
    assert forces["fc_n_per_mm"] == pytest.approx(250.0, rel=0.01)
    assert forces["ft_n_per_mm"] == pytest.approx(90.0, rel=0.01)
    assert forces["fc_std_n_per_mm"] == pytest.approx(5.0, rel=0.15)
    assert forces["fc_n"] == pytest.approx(4.0 * forces["fc_n_per_mm"])
    np.testing.assert_allclose(series["fc_n_per_mm"], fc / 1000.0)
    # the whole-series mean is biased by the transient; the window is not
    assert abs(np.mean(fc) / 1e3 - 250.0) > 5.0


def test_window_waits_three_chip_thicknesses():
    t = np.linspace(0.0, 200e-6, 201)
    # 3 h_uc / v_c = 150 µs > half of the cut (100 µs)
    t0, t1, settled = steady_window(t, V_C, H_UC)
    assert (t0, t1, settled) == (pytest.approx(150e-6), pytest.approx(200e-6), True)
    t0, _, _ = steady_window(t, V_C, H_UC, engage_time_s=20e-6)
    assert t0 == pytest.approx(170e-6)


def test_too_short_cut_falls_back_to_last_half():
    t = np.linspace(0.0, 50e-6, 11)  # 0.1 mm: shorter than 3 h_uc
    t0, t1, settled = steady_window(t, V_C, H_UC)
    assert not settled and t0 == pytest.approx(25e-6) and t1 == pytest.approx(50e-6)
    forces, _ = steady_forces(t, np.ones(11) * 1e3, np.ones(11), V_C, H_UC, 1.0)
    assert forces["fc_n_per_mm"] == pytest.approx(1.0) and forces["settled"] is False


def test_empty_series_gives_none():
    forces, series = steady_forces([], [], [], V_C, H_UC, 1.0)
    assert forces["fc_n_per_mm"] is None and forces["fc_n"] is None
    assert series["time_s"].size == 0
