"""Machined-surface profile and roughness (ISO 4287), plus the source's nominal-line variant.

Profile: workpiece particles that started below the cut line (y0 ≤ top − h_uc), are not
chip and lie on the machined stretch between the tool's final edge and its start, less one
h_uc + edge radius behind the final edge (the flank contact and elastic spring-back zone) and
one h_uc at the entry end (the entry transient); a cut too short for that (under 4 dx left)
keeps the whole stretch from half a dx behind the final edge to the entry end. In bins of width dx along x the profile
height is the top envelope: the top face (centre + dx/2) of the highest particle in the bin —
a free-surface particle by construction. (The state's `free_surface` flag is not used: it also
marks the bottom and any interior particle with a thin support, and the highest *flagged*
particle of a bin can lie deep below the surface.) An undisturbed lattice whose top cells end
at the cut line lies exactly on the nominal line. With damage on, only the material still
bonded to the held base counts (`state["bonded"]`, solver/driver.py "Erosion"): failed
(D ≥ 1) particles carry no tension and lie loose on the surface, like detached fragments.

ISO 4287 with a least-squares mean line z_m(x) = a + b x over the evaluation length:
Ra = mean |z − z_m|, Rq = sqrt(mean (z − z_m)²), and Rz = mean over five equal sampling
lengths of (highest peak + deepest valley) (ISO 4287 Rz, five sampling lengths of ISO 4288;
fewer when the profile has fewer than 10 points).

Nominal-line variant (Niu et al. 2019): deviations from the nominal machined line
y_n = H − h_uc, ignoring points farther than `outlier_rule_um` from it (the count is
reported): Ra_nominal = mean |z − y_n| over the rest.

A profile with Ra below 0.1 dx is numerical texture, not roughness: the note says so.
Kinematic turning estimate (nose radius r_ε, feed f = h_uc): Ra ≈ f² / (32 r_ε).
"""

from __future__ import annotations

import numpy as np

SAMPLING_LENGTHS = 5
RESOLUTION_FRACTION = 0.1


def surface_profile(
    state: dict, geometry: dict, chip: np.ndarray, uncut_chip_thickness_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """(x_m, z_m) of the machined-surface top envelope, sorted by x."""
    dx = geometry["dx_m"]
    x = np.asarray(state["x_m"], dtype=np.float64)
    y = np.asarray(state["y_m"], dtype=np.float64)
    y0 = np.asarray(state["y0_m"], dtype=np.float64)
    tip = geometry["tool_tip_x_m"]
    start = min(
        geometry.get("tool_start_x_m", geometry["workpiece_x_max_m"]), geometry["workpiece_x_max_m"]
    )
    lo = tip + uncut_chip_thickness_m + geometry.get("edge_radius_m", 0.0)
    hi = start - uncut_chip_thickness_m
    if hi - lo < 4 * dx:  # a very short cut: keep what there is
        lo, hi = tip + 0.5 * dx, start
    base = (y0 <= geometry["cut_line_y_m"] + 1e-12) & ~chip & np.isfinite(x) & np.isfinite(y)
    if "bonded" in state:  # damage on: loose failed particles and fragments are not surface
        base &= np.asarray(state["bonded"], dtype=bool)
    base &= (x >= lo) & (x < hi)
    if hi <= lo or not base.any():
        return np.empty(0), np.empty(0)
    n_bins = max(1, int(np.floor((hi - lo) / dx)))
    k = np.minimum(((x - lo) / dx).astype(np.int64), n_bins - 1)
    z = np.full(n_bins, -np.inf)
    np.maximum.at(z, k[base], y[base])
    z += 0.5 * dx
    keep = np.isfinite(z)
    centres = lo + (np.arange(n_bins) + 0.5) * dx
    return centres[keep], z[keep]


def least_squares_line(x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The ISO 4287 least-squares mean line evaluated at x."""
    if x.size < 2:
        return np.full_like(z, z.mean() if z.size else 0.0)
    slope, intercept = np.polyfit(x, z, 1)
    return intercept + slope * x


def iso4287(x: np.ndarray, z: np.ndarray) -> dict:
    """Ra, Rq, Rz (same length unit as z) about the least-squares mean line."""
    if z.size < 2:
        return {"ra": None, "rq": None, "rz": None, "mean_line": least_squares_line(x, z)}
    mean_line = least_squares_line(x, z)
    e = z - mean_line
    n_s = SAMPLING_LENGTHS if e.size >= 2 * SAMPLING_LENGTHS else max(1, e.size // 2)
    rz = float(np.mean([part.max() - part.min() for part in np.array_split(e, n_s)]))
    return {
        "ra": float(np.mean(np.abs(e))),
        "rq": float(np.sqrt(np.mean(e**2))),
        "rz": rz,
        "mean_line": mean_line,
    }


def nominal_line_ra(
    z: np.ndarray, nominal_y: float, outlier_rule: float
) -> tuple[float | None, int]:
    """(Ra about the nominal line without outliers, number of outliers removed)."""
    dev = np.abs(z - nominal_y)
    kept = dev <= outlier_rule
    removed = int(dev.size - np.count_nonzero(kept))
    return (float(dev[kept].mean()) if kept.any() else None), removed


def turning_ra_estimate_um(feed_mm: float, nose_radius_mm: float | None) -> float | None:
    """Kinematic Ra ≈ f² / (32 r_ε) of a turned surface, in µm."""
    if not nose_radius_mm:
        return None
    return feed_mm**2 / (32.0 * nose_radius_mm) * 1e3


def surface_metrics(
    state: dict, geometry: dict, chip: np.ndarray, uncut_chip_thickness_m: float, output: dict
) -> tuple[dict, dict]:
    """(surface group of RunResult in µm, profile {x_mm, y_um, mean_line_um})."""
    dx = geometry["dx_m"]
    x, z = surface_profile(state, geometry, chip, uncut_chip_thickness_m)
    nominal = geometry["cut_line_y_m"]
    iso = iso4287(x, z)
    ra_nom, removed = (
        nominal_line_ra(z, nominal, output["outlier_rule_um"] * 1e-6) if z.size else (None, 0)
    )
    notes = []
    if z.size < 2:
        notes.append("no machined surface found behind the tool")
    elif iso["ra"] < RESOLUTION_FRACTION * dx:
        notes.append(
            f"below resolution: numerical texture (Ra < 0.1 dx = {RESOLUTION_FRACTION * dx * 1e6:.3g} µm)"
        )
    if 0 < z.size < 2 * SAMPLING_LENGTHS:
        notes.append(f"short profile ({z.size} points): Rz over fewer than five sampling lengths")

    def um(v: float | None) -> float | None:
        return None if v is None else v * 1e6

    surface = {
        "ra_um": um(iso["ra"]),
        "rq_um": um(iso["rq"]),
        "rz_um": um(iso["rz"]),
        "ra_nominal_um": um(ra_nom),
        "outliers_removed": removed,
        "note": "; ".join(notes) or None,
        "profile_points": int(z.size),
        "evaluation_length_mm": float(x.max() - x.min() + dx) * 1e3 if z.size else None,
        "ra_turning_estimate_um": turning_ra_estimate_um(
            uncut_chip_thickness_m * 1e3, output.get("nose_radius_mm")
        ),
    }
    profile = {
        "x_mm": x * 1e3,
        "y_um": (z - nominal) * 1e6,
        "mean_line_um": (np.asarray(iso["mean_line"]) - nominal) * 1e6,
    }
    return surface, profile
