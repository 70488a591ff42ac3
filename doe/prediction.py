"""Prediction at the optimum and its confidence intervals (taguchi.md Sect. 5).

Additive model (Phadke 1989, Ch. 3; Ross 1996, Ch. 7; Roy 2010, Ch. 9):

- eta_opt = ybar + sum over kept factors (m_f,opt - ybar)
  + sum over kept interactions (m_AB,ij - m_A,i - m_B,j + ybar)
- n_eff = N / (1 + sum of the dof of the terms used in the prediction)
- CI of the mean at the optimum: +- sqrt(F(alpha; 1, nu_e) V_e / n_eff)
- CI of the mean of r confirmation runs: +- sqrt(F(alpha; 1, nu_e) V_e (1/n_eff + 1/r))

For a balanced array these equal OLS ``mean_ci`` / ``obs_ci`` (r = 1) of the kept-term model.
A factor of a kept interaction is used with its main effect even when that row was pooled
(hierarchy); the levels of interacting factors are chosen jointly over their cells.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Optimum:
    """The best levels, the predicted value there and its intervals."""

    levels: dict
    level_numbers: dict[str, int]
    predicted: float
    quantity: str  # "sn" (dB) or "mean" (the response)
    n_eff: float
    terms_used: list[str]
    dof_used: int
    alpha: float
    ci_half_width: float | None
    confirmation_runs: int
    confirmation_ci_half_width: float | None
    f_critical: float | None
    predicted_response: dict | None = None
    notes: list[str] = field(default_factory=list)
    error_ms: float | None = None

    def confirmation_half_width(self, runs: int) -> float | None:
        """+- sqrt(F(alpha; 1, nu_e) V_e (1/n_eff + 1/r)) for the mean of r confirmation runs."""
        if self.f_critical is None or not self.error_ms:
            return None
        return math.sqrt(self.f_critical * self.error_ms * (1 / self.n_eff + 1 / runs))

    def to_dict(self) -> dict:
        ci, cc = self.ci_half_width, self.confirmation_ci_half_width
        return {
            "levels": dict(self.levels),
            "level_numbers": dict(self.level_numbers),
            "predicted_sn": self.predicted if self.quantity == "sn" else None,
            "predicted_mean": self.predicted if self.quantity == "mean" else None,
            "predicted": self.predicted,
            "quantity": self.quantity,
            "ci_half_width": ci,
            "interval": None if ci is None else [self.predicted - ci, self.predicted + ci],
            "confirmation_ci_half_width": cc,
            "confirmation_interval": None
            if cc is None
            else [self.predicted - cc, self.predicted + cc],
            "confirmation_runs": self.confirmation_runs,
            "n_eff": self.n_eff,
            "terms_used": list(self.terms_used),
            "dof_used": self.dof_used,
            "alpha": self.alpha,
            "f_critical": self.f_critical,
            "predicted_response": self.predicted_response,
            "notes": list(self.notes),
        }


def _cell_means(y: np.ndarray, ca: np.ndarray, cb: np.ndarray, ka: int, kb: int) -> np.ndarray:
    idx = ca * kb + cb
    sums = np.bincount(idx, weights=y, minlength=ka * kb)
    counts = np.bincount(idx, minlength=ka * kb)
    with np.errstate(invalid="ignore", divide="ignore"):
        return (sums / counts).reshape(ka, kb)


def predict(
    y: np.ndarray,
    codes: dict[str, np.ndarray],
    nlevels: dict[str, int],
    kept: list[str],
    interactions: dict[str, tuple[str, str]],
    dof: dict[str, int],
    maximise: bool,
    error_ms: float | None,
    error_dof: int,
    alpha: float,
    confirmation_runs: int = 1,
    fixed_levels: dict[str, int] | None = None,
) -> tuple[dict[str, int], float, float, list[str], int, float | None, float | None, float | None]:
    """Best level index per factor and eta_opt, n_eff, terms used and the two half widths."""
    from scipy import stats  # here, not at import: scipy.stats costs seconds to load

    grand = float(y.mean())
    means = {f: np.bincount(c, weights=y, minlength=nlevels[f]) / np.maximum(
        np.bincount(c, minlength=nlevels[f]), 1) for f, c in codes.items()}  # fmt: skip
    kept_inter = [n for n in kept if n in interactions]
    used_main = [f for f in codes if f in kept]
    for name in kept_inter:
        for f in interactions[name]:
            if f not in used_main:
                used_main.append(f)
    cells = {n: _cell_means(y, codes[a], codes[b], nlevels[a], nlevels[b])
             for n, (a, b) in ((n, interactions[n]) for n in kept_inter)}  # fmt: skip

    def eta(level: dict[str, int]) -> float:
        total = grand + sum(means[f][level[f]] - grand for f in used_main)
        for n in kept_inter:
            a, b = interactions[n]
            i, j = level[a], level[b]
            total += cells[n][i, j] - means[a][i] - means[b][j] + grand
        return float(total)

    pick = max if maximise else min
    best = {}
    for f in codes:  # independent factors: best level of their own response
        vals = list(means[f])
        best[f] = vals.index(pick(vals))
    joint = sorted({f for n in kept_inter for f in interactions[n]}, key=list(codes).index)
    if joint:
        space = itertools.product(*[range(nlevels[f]) for f in joint])
        scored = []
        for combo in space:
            level = dict(best, **dict(zip(joint, combo, strict=True)))
            value = eta(level)
            if np.isfinite(value):  # a cell no run visited has no mean: not a candidate
                scored.append((value, combo))
        top = pick(scored, key=lambda s: s[0])[1]
        best.update(dict(zip(joint, top, strict=True)))
    if fixed_levels:
        best.update(fixed_levels)
    terms = used_main + [n for n in kept_inter if n not in used_main]
    dof_used = sum(dof[t] for t in terms)
    n_eff = y.size / (1 + dof_used)
    ci = cc = fcrit = None
    if error_ms is not None and error_ms > 0 and error_dof > 0:
        fcrit = float(stats.f.ppf(1 - alpha, 1, error_dof))
        ci = math.sqrt(fcrit * error_ms / n_eff)
        cc = math.sqrt(fcrit * error_ms * (1 / n_eff + 1 / confirmation_runs))
    return best, eta(best), n_eff, terms, dof_used, ci, cc, fcrit
