"""Chip metrics against synthetic chip bands of known thickness, angle and segments."""

import math

import numpy as np
import pytest

from solver.outputs.chip import chip_mask, chip_metrics, shear_angle_deg

DX = 5e-6
H_UC = 40e-6
CUT_LINE = 80e-6
TOP = CUT_LINE + H_UC
TIP_X = 0.3e-3


def band(rake_deg, thickness, length=12 * H_UC, tooth=None):
    """A chip lying on the rake face: lattice in (s, d), rotated into (x, y) about the edge.

    `tooth(s)` gives a local thickness to make a segmented (saw-tooth) chip.
    """
    a = math.radians(rake_deg)
    s = (np.arange(int(length / DX)) + 0.5) * DX
    d = (np.arange(int(round(2 * thickness / DX)) + 4) + 0.5) * DX
    S, D = np.meshgrid(s, d)
    local = thickness if tooth is None else tooth(S)
    keep = D < local
    S, D = S[keep], D[keep]
    # r̂ = (sin α, cos α) up the rake face, n̂ = (−cos α, sin α) into the chip
    x = TIP_X + S * math.sin(a) - D * math.cos(a)
    y = CUT_LINE + S * math.cos(a) + D * math.sin(a)
    # an uncut layer ahead of the tool (above the cut line, not risen) and the workpiece below
    ux, uy = np.meshgrid(np.arange(0.5, 40) * DX, CUT_LINE + np.arange(0.5, H_UC / DX) * DX)
    bx, by = np.meshgrid(np.arange(0.5, 120) * DX, np.arange(0.5, CUT_LINE / DX) * DX)
    xs = np.concatenate([x, ux.ravel(), bx.ravel()])
    ys = np.concatenate([y, uy.ravel(), by.ravel()])
    y0 = np.concatenate([np.full(x.size, TOP - DX), uy.ravel(), by.ravel()])
    state = {"x_m": xs, "y_m": ys, "x0_m": xs, "y0_m": y0, "fixed": np.zeros(xs.size, bool)}
    geometry = {
        "dx_m": DX,
        "top_y_m": TOP,
        "cut_line_y_m": CUT_LINE,
        "tool_tip_x_m": TIP_X,
        "rake_deg": rake_deg,
    }
    return state, geometry, x.size


def test_merchant_shear_angle():
    assert shear_angle_deg(1.0, 2.0, 0.0) == pytest.approx(math.degrees(math.atan(0.5)))
    r, a = 0.4, math.radians(10)
    expected = math.degrees(math.atan(r * math.cos(a) / (1 - r * math.sin(a))))
    assert shear_angle_deg(0.4, 1.0, 10.0) == pytest.approx(expected)


@pytest.mark.parametrize("rake_deg", [0.0, 10.0, -7.0])
def test_continuous_band_thickness_and_shear_angle(rake_deg):
    h_c = 100e-6  # 20 dx, compression ratio 2.5
    state, geometry, n_chip = band(rake_deg, h_c)
    mask = chip_mask(state, geometry)
    m = chip_metrics(state, geometry, H_UC)
    assert m["thickness_mm"] == pytest.approx(h_c * 1e3, rel=0.02)
    assert m["compression_ratio"] == pytest.approx(2.5, rel=0.02)
    assert m["shear_angle_deg"] == pytest.approx(shear_angle_deg(H_UC, h_c, rake_deg), abs=0.5)
    assert not m["segmented"] and m["pitch_mm"] is None
    assert n_chip * 0.8 < mask.sum() <= n_chip  # the chip, none of the uncut layer


def test_segmented_band_heights_and_pitch():
    pitch, h1, h2 = 60e-6, 100e-6, 60e-6

    def saw(s):  # rises linearly from h2 to h1 over each pitch, then drops
        return h2 + (h1 - h2) * ((s % pitch) / pitch)

    state, geometry, _ = band(0.0, h1, length=20 * H_UC, tooth=saw)
    m = chip_metrics(state, geometry, H_UC)
    assert m["segmented"]
    assert m["pitch_mm"] == pytest.approx(pitch * 1e3, rel=0.05)
    assert m["h1_mm"] == pytest.approx(h1 * 1e3, abs=DX * 1e3 * 1.01)
    assert m["h2_mm"] == pytest.approx(h2 * 1e3, abs=DX * 1e3 * 1.01)
    assert m["segmentation_degree"] >= 0.2


def test_no_chip_gives_nones():
    state, geometry, _ = band(0.0, 100e-6)
    state["y_m"] = np.minimum(state["y_m"], TOP - DX)
    m = chip_metrics(state, geometry, H_UC)
    assert m["thickness_mm"] is None and m["shear_angle_deg"] is None and m["segmented"] is False


def test_detached_share_of_a_broken_chip():
    """With damage (state["bonded"]) the chip's share not bonded to the base; without, no key."""
    state, geometry, n_chip = band(0.0, 100e-6)
    assert "detached_pct" not in chip_metrics(state, geometry, H_UC)
    mask = chip_mask(state, geometry)
    chip = np.flatnonzero(mask)
    state["bonded"] = np.ones(state["x_m"].size, bool)
    state["bonded"][chip[: chip.size // 4]] = False  # a quarter of it broke off
    m = chip_metrics(state, geometry, H_UC)
    assert m["detached_pct"] == pytest.approx(100.0 * (chip.size // 4) / chip.size)
    state["bonded"][:] = True
    assert chip_metrics(state, geometry, H_UC)["detached_pct"] == 0.0
