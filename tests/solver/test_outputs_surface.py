"""Roughness against profiles with known answers (ISO 4287 definitions)."""

import math

import numpy as np
import pytest

from solver.outputs.roughness import (
    iso4287,
    least_squares_line,
    nominal_line_ra,
    surface_metrics,
    surface_profile,
    turning_ra_estimate_um,
)

A = 2e-6
WAVELENGTH = 50e-6


def sine(n_waves=10, points_per_wave=200, tilt=0.0):
    x = np.arange(n_waves * points_per_wave) * (WAVELENGTH / points_per_wave)
    # a cosine over whole waves: uncorrelated with x, so the LS mean line is its axis
    return x, A * np.cos(2 * np.pi * x / WAVELENGTH) + tilt * x + 3e-4


def test_sine_profile_ra_rq_rz():
    x, z = sine()
    r = iso4287(x, z)
    assert r["ra"] == pytest.approx(2 * A / math.pi, rel=1e-3)
    assert r["rq"] == pytest.approx(A / math.sqrt(2), rel=1e-3)
    assert r["rz"] == pytest.approx(2 * A, rel=1e-3)  # every sampling length holds full waves


def test_sine_on_a_tilted_surface_same_roughness():
    x, z = sine(tilt=0.05)
    assert iso4287(x, z)["ra"] == pytest.approx(2 * A / math.pi, rel=2e-3)


def test_tilted_line_has_no_roughness_about_the_least_squares_line():
    x = np.linspace(0, 1e-3, 101)
    z = 0.02 * x + 1e-4
    r = iso4287(x, z)
    assert r["ra"] == pytest.approx(0.0, abs=1e-15) and r["rz"] == pytest.approx(0.0, abs=1e-15)
    np.testing.assert_allclose(least_squares_line(x, z), z, atol=1e-15)


def test_nominal_line_variant_removes_outliers_and_counts_them():
    z = np.array([0.1, -0.1, 0.2, -0.2, 5.0, -3.0]) * 1e-6
    ra, removed = nominal_line_ra(z, 0.0, 0.5e-6)
    assert removed == 2
    assert ra == pytest.approx(0.15e-6)
    assert nominal_line_ra(z, 0.0, 10e-6) == (pytest.approx(np.mean(np.abs(z))), 0)
    assert nominal_line_ra(z, 0.0, 1e-9)[0] is None


def test_turning_estimate():
    assert turning_ra_estimate_um(0.1, 0.8) == pytest.approx(0.1**2 / (32 * 0.8) * 1e3)
    assert turning_ra_estimate_um(0.1, None) is None


def machined_state(
    dx=5e-6, h_uc=30e-6, amplitude=2e-6, wavelength=60e-6, tool_tip=0.2e-3, x_max=1.0e-3
):
    """Lattice below the cut line from x_min=0 to x_max; behind the tool a sine top surface."""
    cut_line = 90e-6
    xs = (np.arange(int(x_max / dx)) + 0.5) * dx
    ys = (np.arange(int(cut_line / dx)) + 0.5) * dx
    X, Y = np.meshgrid(xs, ys)
    X, Y = X.ravel(), Y.ravel()
    top_row = np.isclose(Y, ys[-1])
    Yf = Y.copy()
    behind = X > tool_tip
    Yf[top_row & behind] += amplitude * np.sin(2 * np.pi * X[top_row & behind] / wavelength)
    state = {
        "x_m": X,
        "y_m": Yf,
        "x0_m": X,
        "y0_m": Y,
        "fixed": np.zeros(X.size, bool),
        "free_surface": top_row,
    }
    geometry = {
        "dx_m": dx,
        "top_y_m": cut_line + h_uc,
        "cut_line_y_m": cut_line,
        "workpiece_x_min_m": 0.0,
        "workpiece_x_max_m": x_max,
        "tool_tip_x_m": tool_tip,
        "tool_start_x_m": x_max,
        "edge_radius_m": 10e-6,
        "rake_deg": 0.0,
    }
    return state, geometry


def test_surface_metrics_from_particles_sine():
    state, geometry = machined_state()
    chip = np.zeros(state["x_m"].size, bool)
    surface, profile = surface_metrics(
        state, geometry, chip, 30e-6, {"outlier_rule_um": 0.5, "nose_radius_mm": None}
    )
    # profile: x from tip + h_uc + r_edge = 0.24 mm to x_max − h_uc = 0.97 mm
    assert profile["x_mm"].min() == pytest.approx(0.2425, abs=1e-9)
    assert profile["x_mm"].max() < 0.97
    # sampled at dx = λ/12 the sine's Ra is (1/12)Σ|sin| · A → within 3 % of 2A/π
    assert surface["ra_um"] == pytest.approx(2 * 2.0 / math.pi, rel=0.03)
    assert surface["rz_um"] == pytest.approx(4.0, rel=0.05)
    assert surface["note"] is None
    # the top row centre sits dx/2 below the cut line → every nominal deviation ≥ 0.5 µm... here
    # |z − y_n| = |A sin − dx/2| so with the 0.5 µm rule most points are outliers
    assert surface["outliers_removed"] > 0
    np.testing.assert_allclose(
        profile["y_um"], (surface_profile(state, geometry, chip, 30e-6)[1] - 90e-6) * 1e6
    )


def test_flat_surface_says_below_resolution():
    state, geometry = machined_state(amplitude=0.0)
    chip = np.zeros(state["x_m"].size, bool)
    surface, _ = surface_metrics(
        state, geometry, chip, 30e-6, {"outlier_rule_um": 5.0, "nose_radius_mm": 0.8}
    )
    assert surface["ra_um"] == pytest.approx(0.0, abs=1e-9)
    assert "below resolution" in surface["note"]
    assert surface["ra_nominal_um"] == pytest.approx(0.0, abs=1e-9)  # top faces on the cut line
    assert surface["outliers_removed"] == 0
    assert surface["ra_turning_estimate_um"] == pytest.approx(0.03**2 / (32 * 0.8) * 1e3)


def test_no_surface_gives_none_not_nan():
    state, geometry = machined_state()
    geometry["tool_tip_x_m"] = geometry["workpiece_x_max_m"]
    surface, profile = surface_metrics(
        state, geometry, np.zeros(state["x_m"].size, bool), 30e-6, {"outlier_rule_um": 0.5}
    )
    assert surface["ra_um"] is None and "no machined surface" in surface["note"]
    assert profile["x_mm"].size == 0


def test_envelope_ignores_deep_free_surface_flags():
    """A bin whose top particle is not flagged but whose bottom row is must not read deep."""
    state, geometry = machined_state(amplitude=0.0)
    state["free_surface"] = state["y0_m"] < 5e-6  # only the bottom row flagged
    surface, profile = surface_metrics(
        state, geometry, np.zeros(state["x_m"].size, bool), 30e-6, {"outlier_rule_um": 0.5}
    )
    assert np.allclose(profile["y_um"], 0.0) and surface["ra_um"] == pytest.approx(0.0, abs=1e-9)


def test_loose_particles_lying_on_the_surface_are_not_surface():
    """With damage, particles not bonded to the held base (failed, or in a detached fragment)
    lying on a flat machined surface leave it flat; counted as surface they would not."""
    state, geometry = machined_state(amplitude=0.0)
    dx = geometry["dx_m"]
    top = np.flatnonzero(state["y_m"] > state["y_m"].max() - 1e-9)[::7]
    n = state["x_m"].size
    # debris from the machined layer: one particle resting on every 7th top particle
    for key in ("x_m", "x0_m"):
        state[key] = np.concatenate([state[key], state["x_m"][top]])
    state["y_m"] = np.concatenate([state["y_m"], state["y_m"][top] + dx])
    state["y0_m"] = np.concatenate([state["y0_m"], state["y0_m"][top]])
    for key in ("fixed", "free_surface"):
        state[key] = np.concatenate([state[key], np.zeros(top.size, bool)])
    opts = {"outlier_rule_um": 0.5}
    chip = np.zeros(state["x_m"].size, bool)
    counted, _ = surface_metrics(state, geometry, chip, 30e-6, opts)
    assert counted["ra_um"] > 1.0
    state["bonded"] = np.arange(state["x_m"].size) < n
    surface, profile = surface_metrics(state, geometry, chip, 30e-6, opts)
    assert surface["ra_um"] == pytest.approx(0.0, abs=1e-9)
    assert np.allclose(profile["y_um"], 0.0)
