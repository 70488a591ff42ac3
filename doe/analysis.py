"""``analyze``: S/N per run, response tables, ANOVA with pooling, prediction at the optimum.

``on="sn"`` analyses the per-run S/N ratios (N = runs); ``on="raw"`` analyses the observations
themselves (N = runs x r, equal replicates r required), every column SS from all N values and
the pure error sum over runs of sum (y - ybar_run)^2 with runs (r - 1) dof (Ross 1996, Ch. 6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .anova import AnovaResult, Term, anova, level_ss
from .design import Design
from .errors import AnalysisOptionError, ObservationError, SignalToNoiseError
from .prediction import Optimum, predict
from .response import ResponseTable, response_table
from .sn import (
    NOMINAL,
    back_transform,
    check_characteristic,
    clean_values,
    run_statistics,
    sn_ratio,
)

if TYPE_CHECKING:  # pandas only when a frame is asked for
    import pandas as pd

NEAR_TIE_FRACTION = 0.05  # best two levels closer than 5 % of the factor's Delta: say so
# Two-step optimisation (Phadke 1989, Sect. 5.4): an adjustment factor moves the mean but hardly
# the S/N. Rule used here: largest Delta on the mean among the factors whose S/N Delta is at most
# this fraction of the largest S/N Delta.
ADJUSTMENT_SN_FRACTION = 0.25
ADJUSTMENT_RULE = (
    "largest mean Delta among factors whose S/N Delta <= 25 % of the largest S/N Delta"
)


def json_safe(value: Any) -> Any:
    """Plain Python containers and numbers, NaN/inf replaced by None."""
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    if isinstance(value, np.ndarray):
        return [json_safe(v) for v in value.tolist()]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        v = float(value)
        return v if math.isfinite(v) else None
    return value


@dataclass
class Analysis:
    """Everything ``analyze`` computed; ``to_dict()`` is the analysis body of the HTTP contract."""

    design: Design
    characteristic: str
    on: str
    alpha: float
    observations: list[list[float]]
    sn_per_run: list[float] | None
    mean_per_run: list[float]
    s_per_run: list[float | None]
    ln_s_per_run: list[float | None]
    response_tables: dict[str, ResponseTable]
    anova: AnovaResult
    optimum: Optimum | None
    notes: list[str] = field(default_factory=list)
    adjustment_factor: dict | None = None

    def to_dict(self) -> dict:
        return json_safe(
            {
                "characteristic": self.characteristic,
                "on": self.on,
                "alpha": self.alpha,
                "array": self.design.array,
                "sn_per_run": self.sn_per_run,
                "mean_per_run": self.mean_per_run,
                "s_per_run": self.s_per_run,
                "ln_s_per_run": self.ln_s_per_run,
                "response_tables": {k: t.to_dict() for k, t in self.response_tables.items()},
                "anova": self.anova.to_dict(),
                "pooling_rule": self.anova.pooling_rule,
                "optimum": None if self.optimum is None else self.optimum.to_dict(),
                "adjustment_factor": self.adjustment_factor,
                "notes": list(self.notes),
            }
        )

    def confirm(self, runs: list[list[float]]) -> dict:
        """The additivity check: do r confirmation runs at the optimum fall inside the interval?

        Each run's observations give one S/N (or, for ``on="raw"``, one mean); their mean is held
        against eta_opt +- the confirmation half width for r runs (Phadke 1989, Sect. 3.6).
        """
        opt = self.optimum
        out = {"levels": None if opt is None else dict(opt.levels),
               "predicted": None if opt is None else opt.predicted, "quantity": self.on,
               "observed": None, "runs": 0, "interval": None, "verdict": "pending"}  # fmt: skip
        runs = [r for r in (runs or []) if r is not None and len(r)]
        if opt is None or not runs:
            return json_safe(out)
        values = []
        for k, r in enumerate(runs, 1):
            y = clean_values(r, f"confirmation[run {k}]")
            if self.on == "sn":
                values.append(sn_ratio(y, self.characteristic, f"confirmation[run {k}]"))
            else:
                values.extend(y.tolist())
        observed = float(np.mean(values))
        width = opt.confirmation_half_width(len(values) if self.on == "raw" else len(runs))
        out.update(observed=observed, runs=len(runs))
        if width is None:
            out["verdict"] = None
            out["note"] = "no error variance: the confirmation interval is undefined"
        else:
            lo, hi = opt.predicted - width, opt.predicted + width
            out["interval"] = [lo, hi]
            out["verdict"] = "inside" if lo <= observed <= hi else "outside"
        return json_safe(out)

    def to_frame(self) -> pd.DataFrame:
        """One row per run: its levels, S/N, mean, s and ln s."""
        frame = self.design.to_frame()
        frame["sn"] = self.sn_per_run if self.sn_per_run is not None else None
        frame["mean"] = self.mean_per_run
        frame["s"] = self.s_per_run
        frame["ln_s"] = self.ln_s_per_run
        return frame

    def anova_frame(self) -> pd.DataFrame:
        return self.anova.to_frame()

    def response_frame(self, characteristic: str = "sn") -> pd.DataFrame:
        return self.response_tables[characteristic].to_frame()


def _observations(design: Design, observations) -> list[np.ndarray]:
    if observations is None or isinstance(observations, str | bytes):
        raise ObservationError("observations", "a list per run of replicate values is required")
    obs = list(observations)
    if len(obs) != design.runs:
        raise ObservationError(
            "observations",
            f"{len(obs)} runs of observations for the {design.runs} runs of {design.array}",
        )
    out = []
    for k, values in enumerate(obs, 1):
        if values is None or (hasattr(values, "__len__") and len(values) == 0):
            raise ObservationError(f"observations[run {k}]", f"run {k} has no observations")
        if np.isscalar(values):
            values = [values]
        out.append(clean_values(values, f"observations[run {k}]"))
    return out


def analyze(
    design: Design,
    observations,
    characteristic: str = "smaller_is_better",
    on: str = "sn",
    pool="none",
    alpha: float = 0.05,
    auto_rule: str = "half",
    confirmation_runs: int = 1,
) -> Analysis:
    """Analyse a finished design. See the module docstring and anova.py / prediction.py."""
    check_characteristic(characteristic)
    if on not in ("sn", "raw"):
        raise AnalysisOptionError("on", f"on must be 'sn' or 'raw', not {on!r}")
    if not (isinstance(alpha, float | int) and 0 < alpha < 1):
        raise AnalysisOptionError("alpha", f"alpha must be in (0, 1), not {alpha!r}")
    if (
        isinstance(confirmation_runs, bool)
        or not isinstance(confirmation_runs, int)
        or confirmation_runs < 1
    ):
        raise AnalysisOptionError("confirmation_runs", "a positive whole number of runs")
    runs = _observations(design, observations)
    notes: list[str] = []
    stats_ = [run_statistics(v) for v in runs]
    try:
        sn = [sn_ratio(v, characteristic, f"observations[run {k}]") for k, v in enumerate(runs, 1)]
    except SignalToNoiseError as exc:
        if on == "sn":
            raise
        sn = None
        notes.append(f"S/N not available ({exc}); raw analysis only")
    codes = design.level_codes()
    nlevels = {f.name: len(f.levels) for f in design.factors}
    levels = {f.name: f.levels for f in design.factors}
    if on == "sn":
        y, obs_codes, pure = np.array(sn), codes, None
    else:
        reps = {v.size for v in runs}
        if len(reps) != 1:
            raise ObservationError(
                "observations",
                f"raw analysis needs the same number of replicates in every run (got {sorted(reps)})",
            )
        r = reps.pop()
        y = np.concatenate(runs)
        obs_codes = {f: np.repeat(c, r) for f, c in codes.items()}
        pure = None
        if r > 1:
            pure = (float(sum(np.sum((v - v.mean()) ** 2) for v in runs)), design.runs * (r - 1))
    terms, pairs, dof = _terms(design, y, obs_codes, nlevels)
    table = anova(y, terms, pool=pool, auto_rule=auto_rule, pure_error=pure, on=on)
    tables = {}
    if sn is not None:
        tables["sn"] = response_table("sn", np.array(sn), codes, levels)
    tables["mean"] = response_table("mean", np.array([s["mean"] for s in stats_]), codes, levels)
    if all(s["s"] is not None for s in stats_):
        tables["s"] = response_table("s", np.array([s["s"] for s in stats_]), codes, levels)
    notes += _tie_notes(tables.get("sn"))
    kept = table.kept
    if table.error_dof == 0 or table.error_ms is None:
        notes.append("no usable error variance: the prediction at the optimum has no interval")
    optimum = _optimum(design, characteristic, on, y, obs_codes, nlevels, kept, pairs, dof, table,
                       alpha, confirmation_runs, tables, runs, stats_)  # fmt: skip
    adjust = _adjustment_factor(tables) if characteristic in NOMINAL else None
    return Analysis(design, characteristic, on, float(alpha), [v.tolist() for v in runs], sn,
                    [s["mean"] for s in stats_], [s["s"] for s in stats_],
                    [s["ln_s"] for s in stats_], tables, table, optimum,
                    notes + table.notes, adjust)  # fmt: skip


def _adjustment_factor(tables: dict[str, ResponseTable]) -> dict | None:
    if "sn" not in tables:
        return None
    sn, mean = tables["sn"].factors, tables["mean"].factors
    top = max(fr.delta for fr in sn.values())
    weak = [f for f, fr in sn.items() if fr.delta <= ADJUSTMENT_SN_FRACTION * top]
    if not weak:
        return None
    best = max(weak, key=lambda f: (mean[f].delta, -list(sn).index(f)))
    return {"factor": best, "mean_delta": mean[best].delta, "sn_delta": sn[best].delta,
            "rule": ADJUSTMENT_RULE}  # fmt: skip


def _terms(design: Design, y, codes, nlevels):
    terms: list[Term] = []
    ss_main = {}
    for f in design.factors:
        ss_main[f.name] = level_ss(y, codes[f.name])
        terms.append(Term(f.name, nlevels[f.name] - 1, ss_main[f.name], (f.name,)))
    pairs = {}
    for a, b in design.interactions:
        name = f"{a}×{b}"
        cells = codes[a] * nlevels[b] + codes[b]
        ss = level_ss(y, cells) - ss_main[a] - ss_main[b]
        terms.append(
            Term(
                name,
                (nlevels[a] - 1) * (nlevels[b] - 1),
                max(ss, 0.0) if abs(ss) < 1e-12 else ss,
                (a, b),
            )
        )
        pairs[name] = (a, b)
    return terms, pairs, {t.name: t.dof for t in terms}


def _tie_notes(table: ResponseTable | None) -> list[str]:
    out = []
    for name, fr in table.factors.items() if table else []:
        order = np.argsort(fr.means)[::-1]
        gap = fr.means[order[0]] - fr.means[order[1]]
        if fr.delta > 0 and gap < NEAR_TIE_FRACTION * fr.delta:
            out.append(
                f"{name}: levels {order[0] + 1} and {order[1] + 1} are a near-tie on S/N "
                f"({gap:.4g} dB apart); level {order[0] + 1} is taken"
            )
    return out


def _optimum(design, characteristic, on, y, codes, nlevels, kept, pairs, dof, table, alpha,
             confirmation_runs, tables, runs, stats_):  # fmt: skip
    fixed = None
    if on == "sn":
        maximise = True
    elif characteristic in NOMINAL:
        if "sn" not in tables:
            return None
        # two-step optimisation: S/N fixes the levels; the raw model predicts the mean there
        maximise = True
        fixed = {f: tables["sn"].best_level(f) for f in nlevels}
    else:
        maximise = characteristic == "larger_is_better"
    best, eta, n_eff, terms, dof_used, ci, cc, fcrit = predict(
        y, codes, nlevels, kept, pairs, dof, maximise, table.error_ms, table.error_dof, alpha,
        confirmation_runs, fixed,
    )  # fmt: skip
    levels = {f.name: f.levels[best[f.name]] for f in design.factors}
    response = None
    if on == "sn":
        reps = round(float(np.mean([v.size for v in runs])))
        response = back_transform(eta, characteristic, reps)
        means = np.array([s["mean"] for s in stats_])
        grand = means.mean()
        response["mean_at_optimum"] = float(grand + sum(
            tables["mean"].factors[t].means[best[t]] - grand for t in terms if t in nlevels))  # fmt: skip
    return Optimum(levels, {f: best[f] + 1 for f in nlevels}, eta, "sn" if on == "sn" else "mean",
                   n_eff, terms, dof_used, float(alpha), ci, confirmation_runs, cc, fcrit,
                   response, error_ms=table.error_ms)  # fmt: skip
