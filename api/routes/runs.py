"""Runs: summary, forces and surface as CSV, the snapshot picture."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Query, Response

from api.deps import ReadAccess, RunId, SessionDep
from api.services import runs

router = APIRouter(prefix="/runs", tags=["runs"], dependencies=[ReadAccess])

Replicate = Query(default=1, ge=1, le=1000, description="which replicate's result")


@router.get("/{run_id}")
def get_run(run_id: RunId, session: SessionDep) -> dict[str, Any]:
    return runs.summary(runs.get_run(session, run_id))


@router.get("/{run_id}/forces.csv", response_class=Response)
def forces_csv(run_id: RunId, session: SessionDep, replicate: int = Replicate) -> Response:
    text = runs.forces_csv(runs.get_run(session, run_id), replicate)
    return Response(text, media_type="text/csv")


@router.get("/{run_id}/surface.csv", response_class=Response)
def surface_csv(run_id: RunId, session: SessionDep, replicate: int = Replicate) -> Response:
    text = runs.surface_csv(runs.get_run(session, run_id), replicate)
    return Response(text, media_type="text/csv")


@router.get("/{run_id}/snapshot.png", response_class=Response)
def snapshot_png(
    run_id: RunId,
    session: SessionDep,
    replicate: int = Replicate,
    field: str | None = Query(default=None, description="e.g. plastic_strain; default: main"),
) -> Response:
    png = runs.snapshot_png(runs.get_run(session, run_id), replicate, field)
    return Response(png, media_type="image/png")
