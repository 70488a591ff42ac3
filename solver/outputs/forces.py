"""Steady cutting and thrust forces from the sampled force series (physics.md §4, §6).

Settled-window rule: the tool engages the workpiece at t_e (when its edge reaches the
workpiece's entry end; 0 when it starts there). The steady window is [t0, t_end] with
t0 = t_e + max(½ (t_end − t_e), 3 h_uc / v_c): the last half of the engaged cut, and never
before the tool has travelled three uncut chip thicknesses (the chip-formation transient).
When the cut is too short for that rule (fewer than 3 samples inside), the window falls back
to the last half of the samples and `settled` is False.

Means and standard deviations (population, ddof = 0) are over the samples in the window.
2D forces are per unit width: N/m ÷ 1000 → N/mm, × width_mm → N.
"""

from __future__ import annotations

import numpy as np

MIN_WINDOW_SAMPLES = 3
TRANSIENT_CHIP_THICKNESSES = 3.0


def steady_window(
    time_s: np.ndarray,
    cutting_speed_m_s: float,
    uncut_chip_thickness_m: float,
    engage_time_s: float = 0.0,
) -> tuple[float, float, bool]:
    """(t0, t1, settled) of the steady window by the rule in the module docstring."""
    t = np.asarray(time_s, dtype=np.float64)
    t = t[np.isfinite(t)]
    if t.size == 0:
        return float("nan"), float("nan"), False
    t_end = float(t.max())
    t_e = min(max(float(engage_time_s), float(t.min())), t_end)
    transient = TRANSIENT_CHIP_THICKNESSES * uncut_chip_thickness_m / max(cutting_speed_m_s, 1e-30)
    t0 = t_e + max(0.5 * (t_end - t_e), transient)
    if np.count_nonzero(t >= t0) >= MIN_WINDOW_SAMPLES:
        return t0, t_end, True
    ordered = np.sort(t)
    return float(ordered[len(ordered) // 2]), t_end, False


def steady_forces(
    time_s: np.ndarray,
    fc_n_per_m: np.ndarray,
    ft_n_per_m: np.ndarray,
    cutting_speed_m_s: float,
    uncut_chip_thickness_m: float,
    width_mm: float,
    engage_time_s: float = 0.0,
) -> tuple[dict, dict]:
    """(forces group of RunResult, series in N/mm) from the per-unit-width force series."""
    t = np.asarray(time_s, dtype=np.float64).ravel()
    fc = np.asarray(fc_n_per_m, dtype=np.float64).ravel() / 1000.0
    ft = np.asarray(ft_n_per_m, dtype=np.float64).ravel() / 1000.0
    n = min(t.size, fc.size, ft.size)
    t, fc, ft = t[:n], fc[:n], ft[:n]
    series = {"time_s": t, "fc_n_per_mm": fc, "ft_n_per_mm": ft}
    t0, t1, settled = steady_window(t, cutting_speed_m_s, uncut_chip_thickness_m, engage_time_s)
    inside = (t >= t0) & (t <= t1) if np.isfinite(t0) else np.zeros(n, dtype=bool)

    def stats(f: np.ndarray) -> tuple[float | None, float | None]:
        values = f[inside & np.isfinite(f)]
        if values.size == 0:
            return None, None
        return float(values.mean()), float(values.std())

    fc_mean, fc_std = stats(fc)
    ft_mean, ft_std = stats(ft)
    forces = {
        "fc_n_per_mm": fc_mean,
        "ft_n_per_mm": ft_mean,
        "fc_std_n_per_mm": fc_std,
        "ft_std_n_per_mm": ft_std,
        "fc_n": None if fc_mean is None else fc_mean * width_mm,
        "ft_n": None if ft_mean is None else ft_mean * width_mm,
        "steady_window_s": [t0, t1],
        "settled": settled,
        "samples_in_window": int(np.count_nonzero(inside)),
    }
    return forces, series
