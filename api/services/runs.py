"""One run: its summary and its stored arrays as CSV (forces, surface) and its snapshot."""

from __future__ import annotations

import csv
import io
from typing import Any

from sqlalchemy import select
from sqlalchemy.orm import Session, selectinload

from api.errors import ApiError, not_found
from api.services.serialize import observation_body, run_values, sn_of
from db.arrays import unpack_arrays, unpack_blobs
from db.models import Run, RunResult

FORCES_COLUMNS = ("time_s", "fc_n_per_mm", "ft_n_per_mm")
SURFACE_COLUMNS = ("x_mm", "y_um", "mean_line_um")


def get_run(session: Session, run_id: int) -> Run:
    run = session.scalar(
        select(Run)
        .where(Run.id == run_id)
        .options(
            selectinload(Run.results),
            selectinload(Run.observations),
            selectinload(Run.replicates),
            selectinload(Run.study),
        )
    )
    if run is None:
        raise not_found("run", run_id)
    return run


def _result_of(run: Run, replicate: int) -> RunResult:
    for result in run.results:
        if result.replicate == replicate:
            return result
    have = ", ".join(str(r.replicate) for r in run.results) or "none yet"
    raise ApiError(
        404,
        f"replicate: run {run.id} has no stored result for replicate {replicate} (have: {have})",
    )


def summary(run: Run) -> dict[str, Any]:
    results = []
    for r in run.results:
        body = dict(r.result or {})
        body.pop("scene", None)
        resolution = (r.scene or {}).get("resolution") or {}
        # the replicate's lattice (worker.runs.scene_for): with it the run can be re-simulated
        seed = {"lattice_seed": resolution.get("lattice_seed", 0)}
        results.append({"replicate": r.replicate, "tier": r.tier, **seed, **body})
    first = results[0] if results else None
    return {
        "id": run.id,
        "study_id": run.study_id,
        "number": run.number,
        "kind": run.kind,
        "levels": dict(run.levels),
        "replicate_count": run.replicate_count,
        "status": run.status,
        "progress": run.progress,
        "progress_pct": round(100.0 * (run.progress or 0.0), 1),
        "eta_s": run.eta_s,
        "attempts": run.attempts,
        "diagnosis": run.diagnosis,
        "started_at": run.started_at,
        "finished_at": run.finished_at,
        "observations": [observation_body(o) for o in run.observations],
        "sn": sn_of(run_values(run), run.study.response_characteristic),
        # one task each (simulated runs): where the run's progress and attempts come from
        "replicates": [
            {
                "replicate": r.replicate,
                "status": r.status,
                "progress": r.progress,
                "eta_s": r.eta_s,
                "attempts": r.attempts,
                "diagnosis": r.diagnosis,
                "started_at": r.started_at,
                "finished_at": r.finished_at,
            }
            for r in run.replicates
        ],
        "result": first,
        "results": results,
        "health": (first or {}).get("health"),
    }


def _csv(archive: bytes | None, columns: tuple[str, ...], what: str, run: Run) -> str:
    if not archive:
        raise ApiError(404, f"{what}: run {run.id} has no stored {what} (status {run.status})")
    data = unpack_arrays(archive)
    names = [c for c in columns if c in data]
    arrays = [data[c] for c in names]
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(names)
    for row in zip(*arrays, strict=False):
        writer.writerow([repr(float(v)) for v in row])
    return out.getvalue()


def forces_csv(run: Run, replicate: int) -> str:
    return _csv(_result_of(run, replicate).series_npz, FORCES_COLUMNS, "forces", run)


def surface_csv(run: Run, replicate: int) -> str:
    return _csv(_result_of(run, replicate).profile_npz, SURFACE_COLUMNS, "surface", run)


def snapshot_png(run: Run, replicate: int, field: str | None = None) -> bytes:
    result = _result_of(run, replicate)
    if field:
        pictures = unpack_blobs(result.snapshots_npz)
        if field not in pictures:
            have = ", ".join(sorted(pictures)) or "none"
            raise ApiError(404, f"field: run {run.id} has no {field!r} snapshot (have: {have})")
        return pictures[field]
    if not result.snapshot_png:
        raise ApiError(404, f"snapshot: run {run.id} replicate {replicate} has no snapshot")
    return result.snapshot_png
