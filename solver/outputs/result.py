"""`RunResult`: what one run hands back — named metric groups, arrays, snapshots.

`to_dict()` is the JSON body the service stores (docs/interfaces.md fixes its keys); every
non-finite number becomes None there, so the dict always survives `json.dumps(allow_nan=False)`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from solver.json_safe import json_safe

GROUPS = (
    "forces",
    "chip",
    "surface",
    "temperatures",
    "plastic_strain",
    "energy",
    "health",
)


@dataclass
class RunResult:
    """One run's results. Metric groups are plain dicts with the keys of docs/interfaces.md.

    `series` = {"time_s", "fc_n_per_mm", "ft_n_per_mm"} (1-D arrays); `profile` = {"x_mm",
    "y_um", "mean_line_um"}; `snapshots` = {field: PNG bytes}; `vtk` = {field or "particles":
    VTK text} when asked for.
    """

    tier: str
    scene: dict
    forces: dict
    chip: dict
    surface: dict
    temperatures: dict
    plastic_strain: dict
    energy: dict
    health: dict
    series: dict = field(default_factory=dict)
    profile: dict = field(default_factory=dict)
    snapshots: dict = field(default_factory=dict)
    vtk: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        out: dict = {"status": "ok", "tier": self.tier, "scene": self.scene}
        for name in GROUPS:
            out[name] = getattr(self, name)
        out.update(self.extra)
        return json_safe(out)

    def forces_csv(self) -> str:
        """`time_s,fc_n_per_mm,ft_n_per_mm` (the service's forces.csv)."""
        return _csv(self.series, ("time_s", "fc_n_per_mm", "ft_n_per_mm"))

    def surface_csv(self) -> str:
        """`x_mm,y_um,mean_line_um` (the service's surface.csv)."""
        return _csv(self.profile, ("x_mm", "y_um", "mean_line_um"))


def _csv(columns: dict, names: tuple[str, ...]) -> str:
    arrays = [np.asarray(columns.get(n, []), dtype=np.float64) for n in names]
    rows = [",".join(names)]
    for values in zip(*arrays, strict=False):
        rows.append(",".join("" if not math.isfinite(v) else repr(float(v)) for v in values))
    return "\n".join(rows) + "\n"
