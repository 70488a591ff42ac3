"""`POST /studies/{id}/launch`: queue the pending simulated runs through `worker.tasks`."""

from __future__ import annotations

from typing import Any

from sqlalchemy.orm import Session

from api.errors import ApiError
from api.services.studies import get_study


def broker_unavailable(exc: Exception) -> ApiError:
    return ApiError(
        503,
        f"broker: the runs could not be queued ({type(exc).__name__}: {exc}); they stay pending",
    )


def launch(session: Session, study_id: int) -> dict[str, Any]:
    study = get_study(session, study_id)
    if study.mode != "simulated":
        raise ApiError(
            409,
            f"mode: study {study_id} is measured; enter its data with "
            f"PUT /studies/{study_id}/runs/{{number}}/observations",
        )
    waiting = [r.number for r in study.runs if r.kind == "normal" and r.status == "pending"]
    session.rollback()  # the task helper opens its own transaction
    from worker import tasks

    try:
        count = tasks.enqueue_study(study_id)
    except Exception as exc:  # the broker, not the request: the runs stay pending
        raise broker_unavailable(exc) from exc
    session.expire_all()
    study = get_study(session, study_id)
    return {
        "study_id": study_id,
        "status": study.status,
        "queued": waiting,
        "queued_count": count,
        "runs": [{"id": r.id, "number": r.number, "status": r.status} for r in study.runs],
    }
