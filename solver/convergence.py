"""Error against run time (physics.md §8): one scene at several resolutions.

`convergence_study(scene_dict, ppc=(5, 7, 10, 14, 20))` runs the scene at each
`resolution.particles_per_chip` with `solver.simulate` and returns a `ConvergenceStudy`:
per run F_c, F_t, Ra, chip thickness, wall time and particle-updates per second; the error of
each against the finest run and against a Richardson extrapolate with the observed order.
Pure numpy orchestration: no plotting here (`api/convergence_plot.py` draws the PNG).

Richardson extrapolation with an observed order (Roache, *Verification and Validation in
Computational Science and Engineering*, 1998, §5.4; Celik et al., J. Fluids Eng. 130 (2008)
078001). Model f(dx) = f_∞ + C dx^p. With the three finest runs dx1 < dx2 < dx3 (values f1, f2,
f3) the order p solves

    (f3 − f2)/(f2 − f1) = (dx3^p − dx2^p)/(dx2^p − dx1^p),

which for a constant ratio r = dx2/dx1 = dx3/dx2 is p = ln((f3 − f2)/(f2 − f1))/ln r. For
non-uniform ratios (ppc 5, 7, 10, 14, 20 are not exactly geometric) the right-hand side is
increasing in p > 0, so the root is found by bisection. Then

    f_∞ = f1 + (f1 − f2)/((dx2/dx1)^p − 1).

No order exists when the differences change sign (oscillatory convergence) or the ratio is
below the p → 0 limit (the finer runs differ *more*: not in the asymptotic range); the study
then says why and gives errors against the finest run only.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from solver.errors import InstabilityError, SceneError
from solver.json_safe import json_safe
from solver.scene import apply_parameters, load_scene

DEFAULT_PPC = (5, 7, 10, 14, 20)
# quantity name in the study -> dot path into RunResult.to_dict()
QUANTITIES = {
    "fc_n_per_mm": ("forces", "fc_n_per_mm"),
    "ft_n_per_mm": ("forces", "ft_n_per_mm"),
    "ra_um": ("surface", "ra_um"),
    "chip_thickness_mm": ("chip", "thickness_mm"),
}
ORDER_BRACKET = (1e-3, 12.0)  # observed orders outside this are reported as not found
# A second-order-at-best SPH scheme with contact and plasticity: an observed order outside
# this range means the runs are not in the asymptotic range, and the extrapolate is flagged.
CREDIBLE_ORDER = (0.5, 4.0)


@dataclass
class Richardson:
    """Observed order `p` and extrapolate `value` from the three finest runs, or a `reason`."""

    order: float | None
    value: float | None
    reason: str | None = None


def observed_order(dx: Sequence[float], f: Sequence[float]) -> Richardson:
    """Richardson from three spacings `dx` (any order) and values `f` (module docstring)."""
    pts = sorted(zip(dx, f, strict=True))
    if len(pts) != 3:
        raise ValueError("observed_order needs exactly three (dx, f) pairs")
    (h1, f1), (h2, f2), (h3, f3) = pts
    if any(v is None or not math.isfinite(v) for v in (f1, f2, f3)):
        return Richardson(None, None, "a value is missing or not finite")
    if not (0.0 < h1 < h2 < h3):
        return Richardson(None, None, "the three spacings must be distinct and positive")
    d21, d32 = f2 - f1, f3 - f2
    if d21 == 0.0 and d32 == 0.0:
        return Richardson(None, f1, "the three values are equal: converged to the last digit")
    if d21 == 0.0 or d21 * d32 < 0.0:
        return Richardson(None, None, "oscillatory convergence: the differences change sign")
    ratio = d32 / d21

    def g(p: float) -> float:
        return (h3**p - h2**p) / (h2**p - h1**p)

    lo, hi = ORDER_BRACKET
    g0 = math.log(h3 / h2) / math.log(h2 / h1)  # the p → 0 limit of g
    if ratio <= g0 or ratio <= g(lo):
        return Richardson(
            None, None, "the finer runs differ more than the coarser ones: not yet asymptotic"
        )
    if ratio >= g(hi):
        return Richardson(None, None, f"observed order above {hi:g}: not a power law")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if g(mid) < ratio:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-12:
            break
    p = 0.5 * (lo + hi)
    note = None
    if not CREDIBLE_ORDER[0] <= p <= CREDIBLE_ORDER[1]:
        note = (
            f"observed order {p:.2f} outside {CREDIBLE_ORDER[0]:g}–{CREDIBLE_ORDER[1]:g}: "
            "not in the asymptotic range, the extrapolate is not trustworthy"
        )
    return Richardson(p, f1 + (f1 - f2) / ((h2 / h1) ** p - 1.0), note)


def _pct(value: float | None, reference: float | None) -> float | None:
    if value is None or reference is None or reference == 0.0:
        return None
    return 100.0 * (value - reference) / abs(reference)


@dataclass
class ConvergenceRun:
    """One resolution: its metrics, cost and errors (signed %, None where not defined)."""

    ppc: int
    dx_um: float
    particles: int
    status: str  # "ok" | "unstable"
    values: dict[str, float | None]
    wall_s: float | None
    pu_per_s: float | None
    steps: int | None
    energy_error_pct: float | None = None
    diagnosis: dict | None = None
    error_vs_finest_pct: dict[str, float | None] = field(default_factory=dict)
    error_vs_extrapolate_pct: dict[str, float | None] = field(default_factory=dict)

    @property
    def error_pct(self) -> float | None:
        """The estimated error of this run's F_c: |vs extrapolate| if there is one, else |vs finest|."""
        e = self.error_vs_extrapolate_pct.get("fc_n_per_mm")
        if e is None:
            e = self.error_vs_finest_pct.get("fc_n_per_mm")
        return None if e is None else abs(e)

    @classmethod
    def from_dict(cls, d: dict) -> ConvergenceRun:
        """A run back from `to_dict()` (bench/convergence.py merges runs made in parallel)."""
        return cls(
            ppc=int(d["ppc"]),
            dx_um=float(d["dx_um"]),
            particles=int(d["particles"]),
            status=d["status"],
            values={q: d.get(q) for q in QUANTITIES},
            wall_s=d.get("wall_s"),
            pu_per_s=d.get("pu_per_s"),
            steps=d.get("steps"),
            energy_error_pct=d.get("energy_error_pct"),
            diagnosis=d.get("diagnosis"),
        )

    def to_dict(self) -> dict:
        return {
            "ppc": self.ppc,
            "dx_um": self.dx_um,
            "particles": self.particles,
            "status": self.status,
            **self.values,
            "wall_s": self.wall_s,
            "pu_per_s": self.pu_per_s,
            "steps": self.steps,
            "energy_error_pct": self.energy_error_pct,
            "error_pct": self.error_pct,
            "error_vs_finest_pct": dict(self.error_vs_finest_pct),
            "error_vs_extrapolate_pct": dict(self.error_vs_extrapolate_pct),
            "diagnosis": self.diagnosis,
        }


@dataclass
class ConvergenceStudy:
    """All runs of one scene, finest last, with the Richardson estimate of each quantity."""

    scene: dict
    runs: list[ConvergenceRun]
    richardson: dict[str, Richardson]

    @property
    def observed_order(self) -> float | None:
        """The observed order of F_c (the product's headline figure)."""
        return self.richardson["fc_n_per_mm"].order

    @property
    def extrapolated(self) -> dict[str, float | None]:
        return {q: r.value if r.order is not None else None for q, r in self.richardson.items()}

    def to_dict(self) -> dict:
        """JSON-safe: `{"runs": [...], "observed_order", "extrapolated", "orders", "notes"}`."""
        return json_safe(
            {
                "scene": self.scene,
                "runs": [r.to_dict() for r in self.runs],
                "observed_order": self.observed_order,
                "extrapolated": self.extrapolated,
                "orders": {q: r.order for q, r in self.richardson.items()},
                "notes": {q: r.reason for q, r in self.richardson.items() if r.reason},
            }
        )


def _get(result: dict, path: tuple[str, str]) -> float | None:
    v = (result.get(path[0]) or {}).get(path[1])
    return float(v) if isinstance(v, (int, float)) and math.isfinite(v) else None


def analyse(scene: dict, runs: list[ConvergenceRun]) -> ConvergenceStudy:
    """Errors of each run against the finest successful run and the Richardson extrapolate."""
    runs = sorted(runs, key=lambda r: r.ppc)
    ok = [r for r in runs if r.status == "ok"]
    richardson: dict[str, Richardson] = {}
    for q in QUANTITIES:
        good = [r for r in ok if r.values.get(q) is not None]
        finest = good[-1].values[q] if good else None
        if len(good) >= 3:
            three = good[-3:]
            rich = observed_order([r.dx_um for r in three], [r.values[q] for r in three])
        else:
            rich = Richardson(None, None, f"{len(good)} successful run(s): Richardson needs three")
        richardson[q] = rich
        extrapolate = rich.value if rich.order is not None else None
        for r in runs:
            r.error_vs_finest_pct[q] = _pct(r.values.get(q), finest)
            r.error_vs_extrapolate_pct[q] = _pct(r.values.get(q), extrapolate)
    return ConvergenceStudy(scene=scene, runs=runs, richardson=richardson)


def run_one(
    scene: dict, ppc: int, progress: Callable | None = None, simulate=None
) -> ConvergenceRun:
    """Simulate `scene` at `ppc`; an unstable run is kept with its diagnosis, not raised."""
    if simulate is None:
        from solver import simulate
    sc = load_scene(apply_parameters(scene, {"resolution.particles_per_chip": int(ppc)}))
    dx_um = sc.data["cut"]["uncut_chip_thickness_mm"] * 1e3 / int(ppc)
    t0 = time.perf_counter()
    try:
        d = simulate(sc, progress).to_dict()
    except InstabilityError as exc:
        return ConvergenceRun(
            ppc=int(ppc),
            dx_um=dx_um,
            particles=sc.estimate_particles(),
            status="unstable",
            values={q: None for q in QUANTITIES},
            wall_s=time.perf_counter() - t0,
            pu_per_s=None,
            steps=exc.diagnosis.get("step"),
            diagnosis=exc.diagnosis,
        )
    health = d.get("health") or {}
    return ConvergenceRun(
        ppc=int(ppc),
        dx_um=dx_um,
        particles=int(health.get("particles") or sc.estimate_particles()),
        status="ok",
        values={q: _get(d, path) for q, path in QUANTITIES.items()},
        wall_s=health.get("wall_s"),
        pu_per_s=health.get("pu_per_s"),
        steps=health.get("steps"),
        energy_error_pct=(d.get("energy") or {}).get("balance_error_pct"),
    )


def convergence_study(
    scene: dict,
    ppc: Sequence[int] = DEFAULT_PPC,
    *,
    max_particles: int | None = None,
    progress: Callable[[int, int, int, float, dict], Any] | None = None,
    simulate=None,
) -> ConvergenceStudy:
    """Run `scene` at each particles-per-chip value and analyse (module docstring).

    Every resolution is validated before the first run (a `SceneError` names the field);
    `max_particles` caps the finest run. `progress(index, count, ppc, fraction, info)` is
    called from each run's progress. `simulate` replaces `solver.simulate` (tests).
    """
    levels = sorted({int(p) for p in ppc})
    if len(levels) < 2:
        raise SceneError("ppc", "a convergence study needs at least two distinct resolutions")
    for p in levels:
        load_scene(
            apply_parameters(scene, {"resolution.particles_per_chip": p}),
            max_particles=max_particles,
        )
    normalised = load_scene(scene).to_dict()
    runs = []
    for i, p in enumerate(levels):
        cb = None
        if progress is not None:

            def cb(frac, info, i=i, p=p):
                return progress(i, len(levels), p, frac, info)

        runs.append(run_one(scene, p, cb, simulate))
    return analyse(normalised, runs)


def table_text(study: ConvergenceStudy) -> str:
    """The plain-text table of `kerf convergence` (errors vs the extrapolate, else the finest)."""
    head = (
        f"{'ppc':>4} {'dx µm':>7} {'particles':>9} {'F_c N/mm':>9} {'F_t N/mm':>9} "
        f"{'Ra µm':>7} {'chip mm':>8} {'wall s':>8} {'PU/s':>9} {'E bal %':>8} "
        f"{'err F_c %':>9} {'vs finest %':>11}"
    )

    def fmt(v: Any, spec: str, width: int) -> str:
        sign = "+" if spec.startswith("+") else ""
        body = f"{sign}{width}{spec.lstrip('+')}"
        return f"{v:{body}}" if isinstance(v, (int, float)) else f"{'—':>{width}}"

    lines = [head]
    for r in study.runs:
        v = r.values
        line = (
            f"{r.ppc:>4} {r.dx_um:>7.2f} {r.particles:>9} {fmt(v['fc_n_per_mm'], '.2f', 9)} "
            f"{fmt(v['ft_n_per_mm'], '.2f', 9)} {fmt(v['ra_um'], '.3f', 7)} "
            f"{fmt(v['chip_thickness_mm'], '.4f', 8)} {fmt(r.wall_s, '.1f', 8)} "
            f"{fmt(r.pu_per_s, '.3g', 9)} {fmt(r.energy_error_pct, '.2f', 8)} "
            f"{fmt(r.error_pct, '.2f', 9)} {fmt(r.error_vs_finest_pct.get('fc_n_per_mm'), '+.2f', 11)}"
        )
        if r.status != "ok":
            line += f"  unstable: {(r.diagnosis or {}).get('check')}"
        lines.append(line)
    p = study.observed_order
    rich = study.richardson["fc_n_per_mm"]
    if p is not None:
        lines.append(f"F_c: observed order p = {p:.2f}, extrapolate {rich.value:.2f} N/mm")
        if rich.reason:
            lines.append(f"F_c: {rich.reason}")
    else:
        lines.append(
            f"F_c: no Richardson extrapolate ({rich.reason}); errors are vs the finest run"
        )
    return "\n".join(lines)
