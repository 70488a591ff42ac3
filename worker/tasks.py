"""Celery tasks and the enqueue functions the API calls.

The API enqueues only through ``enqueue_run``, ``enqueue_study`` and ``enqueue_confirmation``.
One task per run x replicate, keyed by (run, replicate) — architecture.md: "One
orthogonal-array row (x replicate) is one Celery task keyed by (study, run number,
replicate)". A queued replicate is marked ``queued`` and its message is sent inside the same
transaction: if the send fails the replicate stays ``pending``; if the commit fails after the
send, the task still claims it (a pending replicate is claimable).
"""

from __future__ import annotations

import logging
from typing import Any
from uuid import uuid4

from celery import Task
from sqlalchemy import select
from sqlalchemy.orm import Session

from db.models import Run, Study, utcnow
from db.session import get_sessionmaker
from db.settings import get_settings
from worker.app import celery_app
from worker.replicates import queue_replicates
from worker.runs import execute_replicate, expected_particle_updates, is_infrastructure_error

log = logging.getLogger(__name__)


@celery_app.task(name="kerf.run_simulation", bind=True, max_retries=None, acks_late=True)
def run_simulation(self: Task, run_id: int, replicate: int | None = None) -> str:
    """Simulate replicate ``replicate`` of run ``run_id``.

    ``replicate=None`` is a message from before one task per replicate (schema 0001): it is
    answered with one message per waiting replicate of the run.
    """
    if replicate is None:
        return f"re-sent as {enqueue_run(run_id)} replicate task(s)"
    try:
        return execute_replicate(run_id, replicate)
    except Exception as exc:
        if not is_infrastructure_error(exc):
            raise
        settings = get_settings()
        countdown = min(settings.retry_backoff_max_s, 2.0 ** min(self.request.retries, 10))
        log.warning("run %s replicate %s: %s; retry in %.0f s", run_id, replicate, exc, countdown)
        raise self.retry(exc=exc, countdown=countdown) from exc


@celery_app.task(name="kerf.maintenance", bind=True, acks_late=False, ignore_result=True)
def maintenance(self: Task) -> dict[str, Any]:
    """Beat's periodic job: return runs of dead workers to the queue, fire due schedules."""
    from worker.maintenance import run_maintenance

    return run_maintenance()


def _send(run_id: int, replicate: int) -> None:
    run_simulation.apply_async(
        args=(run_id, replicate), task_id=f"kerf-run-{run_id}-{replicate}-{uuid4().hex[:12]}"
    )


def enqueue_run(run_id: int) -> int:
    """Queue the run's pending/queued replicates, one task each; how many (0: nothing to do,
    e.g. a finished or a measured run)."""
    maker = get_sessionmaker()
    with maker.begin() as session:
        pairs = queue_replicates(session, [run_id])
        for pair in pairs:
            _send(*pair)
    return len(pairs)


def longest_first(
    session: Session, study: Study, pairs: list[tuple[int, int]]
) -> list[tuple[int, int]]:
    """The (run, replicate) pairs in the order to send them: the runs expected to take longest
    first (worker.runs.expected_particle_updates), ties in run order. Workers take messages in
    the order sent, one at a time, so this is the longest-processing-time-first rule: the
    short runs fill in at the end instead of one long run finishing alone (the default L9's
    60 m/min, 0.07 mm row is ~30 % of its particle-updates)."""
    ids = sorted({run_id for run_id, _ in pairs})
    if len(ids) < 2:
        return pairs
    runs = session.scalars(select(Run).where(Run.id.in_(ids)))
    cost = {run.id: expected_particle_updates(study, run) for run in runs}
    return sorted(pairs, key=lambda pair: -cost[pair[0]])


def queue_study_runs(session: Session, study: Study) -> list[int]:
    """In the caller's transaction: queue the replicates of the study's pending runs and send
    their tasks; the runs' ids.

    The messages go out before the commit; a replicate whose message was sent but whose commit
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
    pairs = longest_first(session, study, queue_replicates(session, run_ids))
    now = utcnow()
    if pairs and study.status in ("draft", "done", "failed", "cancelled"):
        study.status = "queued"
        study.finished_at = None
    study.launched_at = study.launched_at or now
    session.flush()
    for pair in pairs:
        _send(*pair)
    return sorted({run_id for run_id, _ in pairs})


def enqueue_study(study_id: int) -> int:
    """Queue every pending run of a simulated study (one task per run x replicate).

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
