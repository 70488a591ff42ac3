"""Chip geometry: thickness, compression ratio, Merchant shear angle, segmentation.

Chip particles: workpiece particles (not fixed) that started above the cut line
(y0 > top − h_uc) and ended more than one dx above the original top surface.

Thickness is measured perpendicular to the rake face. With rake angle α and the tool moving
in −x, the rake face runs up from the cutting edge along r̂ = (sin α, cos α); n̂ = (−cos α,
sin α) points from it into the chip (for α = 0: r̂ = +y, thickness along x). Chip particles
get s = (p − e)·r̂ and d = (p − e)·n̂ about the edge point e = (tool tip x, cut line y). In bins
of width dx along s, the local height is t(s) = max d − min d + dx (the particle rows span
their own cell). Bins run from 2 h_uc above the edge (past the chip root and the primary shear
zone) to one h_uc short of the chip's far end (the curled free end); the mean thickness h_c is
the mean of t(s) over these bins.

Compression ratio λ = h_c / h_uc; Merchant (1945) shear angle from the chip ratio
r = h_uc / h_c: φ = atan(r cos α / (1 − r sin α)).

Segmentation: t(s) is split into teeth and valleys with a hysteresis band of
δ = max(dx/2, 5 % of the mean) around its mean. h1 = mean tooth maximum, h2 = mean valley
minimum, pitch W = mean spacing of the tooth maxima. `segmented` when at least two teeth are
found and the segmentation degree G = (h1 − h2)/h1 ≥ 0.2. For a continuous chip h1, h2 are the
largest and smallest t(s) and the pitch is None.

With damage on, `detached_pct` is the share of the chip particles no longer bonded to the
workpiece: a chip that breaks up (its segments separating) shows it; the thickness and
segmentation figures are then taken over the pieces as they lie.
"""

from __future__ import annotations

import math

import numpy as np

SEGMENTATION_DEGREE_MIN = 0.2
ROOT_SKIP_H_UC = 2.0
FREE_END_SKIP_H_UC = 1.0


def chip_mask(state: dict, geometry: dict) -> np.ndarray:
    """Boolean mask of the chip particles (rule in the module docstring)."""
    y0 = np.asarray(state["y0_m"], dtype=np.float64)
    y = np.asarray(state["y_m"], dtype=np.float64)
    fixed = np.asarray(state.get("fixed", np.zeros(y.size, dtype=bool)), dtype=bool)
    above_cut = y0 > geometry["cut_line_y_m"] + 1e-12
    risen = y > geometry["top_y_m"] + geometry["dx_m"]
    return above_cut & risen & ~fixed & np.isfinite(y)


def shear_angle_deg(
    uncut_chip_thickness_m: float, chip_thickness_m: float, rake_deg: float
) -> float:
    """Merchant (1945): φ = atan(r cos α / (1 − r sin α)), r = h_uc / h_c."""
    r = uncut_chip_thickness_m / chip_thickness_m
    alpha = math.radians(rake_deg)
    return math.degrees(math.atan2(r * math.cos(alpha), 1.0 - r * math.sin(alpha)))


def thickness_profile(
    state: dict, geometry: dict, mask: np.ndarray, uncut_chip_thickness_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """(s_m, t_m): bin centres along the rake face and the local chip height there."""
    dx = geometry["dx_m"]
    alpha = math.radians(geometry["rake_deg"])
    ex, ey = geometry["tool_tip_x_m"], geometry["cut_line_y_m"]
    x = np.asarray(state["x_m"], dtype=np.float64)[mask] - ex
    y = np.asarray(state["y_m"], dtype=np.float64)[mask] - ey
    s = x * math.sin(alpha) + y * math.cos(alpha)
    d = -x * math.cos(alpha) + y * math.sin(alpha)
    if s.size == 0:
        return np.empty(0), np.empty(0)
    s_lo = ROOT_SKIP_H_UC * uncut_chip_thickness_m
    s_hi = float(s.max()) - FREE_END_SKIP_H_UC * uncut_chip_thickness_m
    if s_hi - s_lo < 3 * dx:  # short chip: use all of it above the top surface
        s_lo, s_hi = float(s.min()), float(s.max()) + 0.5 * dx
    edges = np.arange(s_lo, s_hi + 1e-12 * dx, dx)
    if edges.size < 2:
        return np.empty(0), np.empty(0)
    k = np.floor((s - s_lo) / dx).astype(np.int64)
    inside = (k >= 0) & (k < edges.size - 1)
    k, d = k[inside], d[inside]
    n_bins = edges.size - 1
    d_max = np.full(n_bins, -np.inf)
    d_min = np.full(n_bins, np.inf)
    np.maximum.at(d_max, k, d)
    np.minimum.at(d_min, k, d)
    filled = np.isfinite(d_max)
    centres = edges[:-1] + 0.5 * dx
    return centres[filled], (d_max - d_min + dx)[filled]


def _teeth(t: np.ndarray, s: np.ndarray, delta: float) -> tuple[list, list]:
    """Tooth maxima (s, t) and valley minima (t) of the profile, hysteresis ±delta."""
    mean = float(t.mean())
    peaks: list[tuple[float, float]] = []
    valleys: list[float] = []
    state, best, best_s = 0, 0.0, 0.0
    for si, ti in zip(s, t, strict=True):
        level = 1 if ti > mean + delta else (-1 if ti < mean - delta else 0)
        if level != 0 and level != state:
            if state == 1:
                peaks.append((best_s, best))
            elif state == -1:
                valleys.append(best)
            state, best, best_s = level, ti, si
        elif level == state != 0 and ((state == 1 and ti > best) or (state == -1 and ti < best)):
            best, best_s = ti, si
    if state == 1:
        peaks.append((best_s, best))
    elif state == -1:
        valleys.append(best)
    return peaks, valleys


def _detached_pct(state: dict, mask: np.ndarray) -> float | None:
    """% of the chip particles not bonded to the held base (`state["bonded"]`, damage on only;
    solver/driver.py "Erosion"): pieces broken off the chip and still in the box. Fragments
    already eroded are gone from the state (health.particles_eroded counts them)."""
    if not mask.any():
        return None
    bonded = np.asarray(state["bonded"], dtype=bool)
    return 100.0 * np.count_nonzero(mask & ~bonded) / np.count_nonzero(mask)


def chip_metrics(state: dict, geometry: dict, uncut_chip_thickness_m: float) -> dict:
    """The chip group of RunResult (lengths in mm, angle in degrees)."""
    mask = chip_mask(state, geometry)
    s, t = thickness_profile(state, geometry, mask, uncut_chip_thickness_m)
    out = {
        "thickness_mm": None,
        "compression_ratio": None,
        "shear_angle_deg": None,
        "segmented": False,
        "h1_mm": None,
        "h2_mm": None,
        "pitch_mm": None,
        "segmentation_degree": None,
        "particles": int(np.count_nonzero(mask)),
        "bins": int(t.size),
    }
    if "bonded" in state:  # damage on: the share of the chip no longer bonded (broken off)
        out["detached_pct"] = _detached_pct(state, mask)
    if t.size == 0:
        return out
    h_c = float(t.mean())
    out["thickness_mm"] = h_c * 1e3
    out["compression_ratio"] = h_c / uncut_chip_thickness_m
    out["shear_angle_deg"] = shear_angle_deg(uncut_chip_thickness_m, h_c, geometry["rake_deg"])
    delta = max(0.5 * geometry["dx_m"], 0.05 * h_c)
    peaks, valleys = _teeth(t, s, delta)
    if len(peaks) >= 2 and valleys:
        h1 = float(np.mean([p[1] for p in peaks]))
        h2 = float(np.mean(valleys))
        degree = (h1 - h2) / h1
        out["segmentation_degree"] = degree
        if degree >= SEGMENTATION_DEGREE_MIN:
            out["segmented"] = True
            out["h1_mm"], out["h2_mm"] = h1 * 1e3, h2 * 1e3
            out["pitch_mm"] = float(np.mean(np.diff([p[0] for p in peaks]))) * 1e3
            return out
    out["h1_mm"], out["h2_mm"] = float(t.max()) * 1e3, float(t.min()) * 1e3
    if out["segmentation_degree"] is None:
        out["segmentation_degree"] = float((t.max() - t.min()) / t.max())
    return out
