"""Celery tasks and the enqueue functions the API calls.

The API enqueues only through ``enqueue_run``, ``enqueue_study`` and ``enqueue_confirmation``.
A queued run is marked ``queued`` and its message is sent inside the same transaction: if the
send fails the run stays ``pending``; if the commit fails after the send, the task still claims
the run (a pending run is claimable). One task per run covers all the run's replicates (the
lease is per run).
"""

from __future__ import annotations

import logging
from typing import Any
from uuid import uuid4

from celery import Task
from sqlalchemy import select, update
from sqlalchemy.orm import Session

from db.models import Run, Study, utcnow
from db.session import get_sessionmaker
from db.settings import get_settings
from worker.app import celery_app
from worker.runs import execute_run, is_infrastructure_error

log = logging.getLogger(__name__)


@celery_app.task(name="kerf.run_simulation", bind=True, max_retries=None, acks_late=True)
def run_simulation(self: Task, run_id: int, replicate: int | None = None) -> str:
    """Simulate run ``run_id`` (every replicate without a result, or only ``replicate``)."""
    try:
        return execute_run(run_id, replicate)
    except Exception as exc:
        if not is_infrastructure_error(exc):
            raise
        settings = get_settings()
        countdown = min(settings.retry_backoff_max_s, 2.0 ** min(self.request.retries, 10))
        log.warning("run %s: %s; retry in %.0f s", run_id, exc, countdown)
        raise self.retry(exc=exc, countdown=countdown) from exc


@celery_app.task(name="kerf.maintenance", bind=True, acks_late=False, ignore_result=True)
def maintenance(self: Task) -> dict[str, Any]:
    """Beat's periodic job: return runs of dead workers to the queue, fire due schedules."""
    from worker.maintenance import run_maintenance

    return run_maintenance()


def _send(run_id: int) -> None:
    run_simulation.apply_async(args=(run_id, None), task_id=f"kerf-run-{run_id}-{uuid4().hex[:12]}")


def enqueue_run(run_id: int) -> bool:
    """Queue one run (pending or queued) for simulation; False if it is in another state."""
    maker = get_sessionmaker()
    with maker.begin() as session:
        result = session.execute(
            update(Run)
            .where(Run.id == run_id, Run.status.in_(("pending", "queued")))
            .values(status="queued", queued_at=utcnow(), progress=0.0, eta_s=None)
            .execution_options(synchronize_session=False)
        )
        if result.rowcount != 1:
            return False
        _send(run_id)
    return True


def queue_study_runs(session: Session, study: Study) -> list[int]:
    """In the caller's transaction: mark the study's pending runs queued and send their tasks.

    The messages go out before the commit; a run whose message was sent but whose commit
    failed is still ``pending``, which a task may claim, so nothing is lost either way.
    """
    if study.mode != "simulated":
        return []
    run_ids = list(
        session.scalars(
            select(Run.id)
            .where(Run.study_id == study.id, Run.status == "pending")
            .order_by(Run.number)
        )
    )
    now = utcnow()
    if run_ids:
        session.execute(
            update(Run)
            .where(Run.id.in_(run_ids), Run.status == "pending")
            .values(status="queued", queued_at=now)
            .execution_options(synchronize_session=False)
        )
        if study.status in ("draft", "done", "failed", "cancelled"):
            study.status = "queued"
            study.finished_at = None
    study.launched_at = study.launched_at or now
    session.flush()
    for run_id in run_ids:
        _send(run_id)
    return run_ids


def enqueue_study(study_id: int) -> int:
    """Queue every pending run of a simulated study (one task per run × its replicates).

    Returns the number of runs queued. Measured studies have nothing to simulate: 0.
    """
    maker = get_sessionmaker()
    with maker.begin() as session:
        study = session.get(Study, study_id)
        if study is None:
            raise LookupError(f"study {study_id} does not exist")
        return len(queue_study_runs(session, study))


def enqueue_confirmation(
    study_id: int,
    levels: dict[str, Any],
    count: int = 1,
    prediction: dict[str, Any] | None = None,
) -> list[int]:
    """Add ``count`` confirmation runs at ``levels`` and queue them (simulated studies).

    ``prediction`` (``{"predicted_sn", "interval": [lo, hi], ...}`` from the analysis) is kept
    in ``study.confirmation`` for the verdict. Returns the new runs' ids.
    """
    from worker.studies import add_confirmation_runs

    maker = get_sessionmaker()
    with maker.begin() as session:
        runs = add_confirmation_runs(session, study_id, levels, count, prediction)
        run_ids = [r.id for r in runs]
        simulated = session.get(Study, study_id).mode == "simulated"
    if simulated:
        for run_id in run_ids:
            enqueue_run(run_id)
    return run_ids
