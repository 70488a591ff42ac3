"""After the loop: turn the final state and the run record into a `RunResult`.

`build_result(scene, state, geometry, record)` is called once by the driver with SI arrays
(docs/interfaces.md); `write_outputs(result, out_dir)` writes the files of `kerf simulate
--out`: forces.csv, surface.csv, result.json, one PNG per snapshot and particles.vtp when asked.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from solver.json_safe import json_safe
from solver.outputs.accuracy import tier_accuracy
from solver.outputs.chip import chip_mask, chip_metrics
from solver.outputs.energy import energy_ledger
from solver.outputs.forces import steady_forces
from solver.outputs.result import RunResult
from solver.outputs.roughness import surface_metrics
from solver.outputs.snapshots import snapshot_pngs, state_vtk

__all__ = ["RunResult", "build_result", "json_safe", "write_outputs"]


def _num(value, scale: float = 1.0) -> float | None:
    try:
        v = float(value) * scale
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _finite_range(values) -> tuple[float | None, float | None]:
    if values is None:
        return None, None
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v)]
    return (float(v.min()), float(v.max())) if v.size else (None, None)


def _nonfinite_count(state: dict) -> int:
    count = 0
    for value in state.values():
        arr = np.asarray(value)
        if arr.dtype.kind == "f":
            count += int(np.count_nonzero(~np.isfinite(arr)))
    return count


def _updates(record: dict, particles: int, steps: int) -> float:
    updates = record.get("particle_updates")
    return float(updates) if updates is not None else float(particles * steps)


def _frozen_pct(record: dict, particles: int, steps: int) -> float:
    """Share of the particle-steps skipped because the particle was frozen, %."""
    total = record.get("particle_steps") or particles * steps  # fewer after erosion
    return 100.0 * (1.0 - _updates(record, particles, steps) / total) if total > 0 else 0.0


def _health(state: dict, record: dict) -> dict:
    steps = int(record.get("steps") or 0)
    particles = int(record.get("particles") or len(state["x_m"]))
    wall = _num(record.get("wall_s"))
    nan_count = max(int(record.get("nan_count") or 0), _nonfinite_count(state))
    return {
        "steps": steps,
        "particles": particles,
        "dt_min_s": _num(record.get("dt_min_s")),
        "dt_max_s": _num(record.get("dt_max_s")),
        "wall_s": wall,
        "compile_s": _num(record.get("compile_s")),
        # particle-updates actually computed (frozen particles are skipped, driver.py)
        "pu_per_s": _updates(record, particles, steps) / wall if wall and wall > 0 else None,
        "frozen_pct": _frozen_pct(record, particles, steps),
        # threads the cut was split over, and how many chunks ran on fewer (machine busy)
        "threads": int(record.get("threads") or 1),
        "threads_reduced_readings": int(record.get("threads_reduced_readings") or 0),
        "nan_count": nan_count,
        "max_penetration_um": _num(record.get("max_penetration_m"), 1e6),
        "particles_lost": int(record.get("particles_lost") or 0),
        # removed with their detached fragment (damage on; driver.py "Erosion")
        "particles_eroded": int(record.get("particles_eroded") or 0),
    }


def build_result(scene, state: dict, geometry: dict, record: dict) -> RunResult:
    """Metrics of physics.md §6 from the final state (SI) and the run record."""
    si = scene.si
    h_uc = si["uncut_chip_thickness_m"]
    v_c = si["cutting_speed_m_s"]
    start = geometry.get("tool_start_x_m", geometry["workpiece_x_max_m"])
    engage_s = max(0.0, (start - geometry["workpiece_x_max_m"]) / v_c)
    forces, series = steady_forces(
        record.get("time_s", []),
        record.get("fc_n_per_m", []),
        record.get("ft_n_per_m", []),
        v_c,
        h_uc,
        scene.data["cut"]["width_mm"],
        engage_s,
    )
    chip = chip_mask(state, geometry)
    surface, profile = surface_metrics(state, geometry, chip, h_uc, scene.data["output"])
    temperature = state.get("temperature_k")
    t_chip = _finite_range(np.asarray(temperature)[chip] if temperature is not None else None)[1]
    eps_min, eps_max = _finite_range(state.get("eps_p"))
    snapshots = snapshot_pngs(state, record, scene.data["output"]["snapshots"], geometry["dx_m"])
    vtk = {"particles": state_vtk(state)} if scene.data["output"]["vtk"] else {}
    return RunResult(
        tier=scene.tier,
        scene=scene.to_dict(),
        forces=forces,
        chip=chip_metrics(state, geometry, h_uc),
        surface=surface,
        temperatures={
            "max_chip_k": t_chip,
            "max_tool_contact_k": _num(record.get("max_tool_contact_temperature_k")),
        },
        plastic_strain={"min": eps_min, "max": eps_max},
        energy=energy_ledger(record.get("energy") or {}),
        health=_health(state, record),
        series=series,
        profile=profile,
        snapshots=snapshots,
        vtk=vtk,
        extra={"accuracy": tier_accuracy(scene.tier, bool(scene.data["physics"]["damage"]))},
    )


def write_outputs(result: RunResult, out_dir) -> list[Path]:
    """Write the run's files into `out_dir` (created); returns the paths written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in (
        ("forces.csv", result.forces_csv()),
        ("surface.csv", result.surface_csv()),
        ("result.json", json.dumps(result.to_dict(), indent=2, allow_nan=False) + "\n"),
    ):
        (out / name).write_text(text, encoding="utf-8")
        written.append(out / name)
    for field, png in result.snapshots.items():
        (out / f"{field}.png").write_bytes(png)
        written.append(out / f"{field}.png")
    for name, text in result.vtk.items():
        (out / f"{name}.vtp").write_text(text, encoding="utf-8")
        written.append(out / f"{name}.vtp")
    return written
