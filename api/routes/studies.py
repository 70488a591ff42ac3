"""Studies: create, list, read, enter measured data, launch, confirm, analyse, export."""

from __future__ import annotations

from typing import Any, Literal

from fastapi import APIRouter, Query, Response, status

from api.deps import (
    MAX_ID,
    ReadAccess,
    RunNumber,
    SessionDep,
    SettingsDep,
    StudyId,
    WriteAccess,
    WriteToken,
    caller_name,
)
from api.schemas import ConfirmIn, ObservationsIn, StudyIn
from api.services import analysis, confirmation, export, launch, studies
from api.services.serialize import run_body

router = APIRouter(prefix="/studies", tags=["studies"])

StudyStatus = Literal["draft", "queued", "running", "done", "failed", "cancelled"]


@router.post("", status_code=status.HTTP_201_CREATED, dependencies=[WriteAccess])
def create_study(body: StudyIn, session: SessionDep, settings: SettingsDep) -> dict[str, Any]:
    study = studies.create_study(session, body, settings)
    session.commit()
    return studies.body_of(session, study.id)


@router.get("", dependencies=[ReadAccess])
def list_studies(
    session: SessionDep,
    status: StudyStatus | None = None,
    q: str | None = Query(default=None, max_length=200, description="name contains"),
    limit: int = Query(default=50, ge=1, le=500),
    offset: int = Query(default=0, ge=0, le=MAX_ID),
) -> dict[str, Any]:
    return studies.list_studies(session, status, q, limit, offset)


@router.get("/{study_id}", dependencies=[ReadAccess])
def get_study(study_id: StudyId, session: SessionDep) -> dict[str, Any]:
    return studies.body_of(session, study_id)


@router.put("/{study_id}/runs/{number}/observations")
def put_observations(
    study_id: StudyId,
    number: RunNumber,
    body: ObservationsIn,
    session: SessionDep,
    token: WriteToken,
) -> dict[str, Any]:
    by = body.by or caller_name(token)
    studies.put_observations(session, study_id, number, body.values, by)
    session.commit()
    session.expire_all()
    study = studies.get_study(session, study_id)
    return run_body(studies.get_run(study, number), study.response_characteristic)


@router.post("/{study_id}/launch", status_code=status.HTTP_202_ACCEPTED, dependencies=[WriteAccess])
def launch_study(study_id: StudyId, session: SessionDep) -> dict[str, Any]:
    return launch.launch(session, study_id)


@router.post("/{study_id}/cancel", dependencies=[WriteAccess])
def cancel_study(study_id: StudyId, session: SessionDep) -> dict[str, Any]:
    studies.get_study(session, study_id)
    cancelled = studies.cancel(session, study_id)
    session.commit()
    return {"study_id": study_id, "cancelled": cancelled}


@router.post(
    "/{study_id}/confirm", status_code=status.HTTP_202_ACCEPTED, dependencies=[WriteAccess]
)
def confirm_study(
    study_id: StudyId, session: SessionDep, body: ConfirmIn | None = None
) -> dict[str, Any]:
    return confirmation.confirm(session, study_id, body or ConfirmIn())


@router.get("/{study_id}/analysis", dependencies=[ReadAccess])
def get_analysis(
    study_id: StudyId,
    session: SessionDep,
    on: Literal["sn", "raw"] = "sn",
    pool: str = Query(default="none", max_length=500, description="none | auto | A,B"),
    alpha: float = Query(default=0.05, gt=0, lt=1),
) -> dict[str, Any]:
    return analysis.analyze(studies.get_study(session, study_id), on, pool, alpha)


@router.get("/{study_id}/export.csv", dependencies=[ReadAccess], response_class=Response)
def export_csv(study_id: StudyId, session: SessionDep) -> Response:
    study = studies.get_study(session, study_id)
    return Response(
        export.study_csv(study),
        media_type="text/csv",
        headers={"Content-Disposition": f'attachment; filename="study-{study_id}.csv"'},
    )
