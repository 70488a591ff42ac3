"""Runs as tasks, one per run x replicate: idempotent store, a worker SIGKILLed mid-run,
cancellation, partial progress.

(Several runs in a row in one ``--pool solo`` worker: ``test_study_end_to_end``.)

Real solver runs on a tiny draft scene, real ``celery worker --pool solo`` subprocesses, real
PostgreSQL + Redis (and the embedded SQLite stack). Timing is shortened with settings only.
"""

from __future__ import annotations

import copy
import math
import time
from pathlib import Path

import pytest
from sqlalchemy import select, update

from api.services.runs import get_run
from api.services.runs import summary as run_summary
from db.arrays import unpack_arrays
from db.models import Observation, Run, RunReplicate, RunResult, Study, utcnow
from db.session import session_scope
from tests.service.helpers import (
    L4_REQUEST,
    WorkerProcess,
    counts,
    create_study,
    l4_request_cut,
    require_solver,
    wait_for,
)
from worker.runs import dot_path, execute_replicate
from worker.tasks import enqueue_run

pytestmark = [pytest.mark.slow]

RUN_TIMEOUT_S = 600  # the first run in a fresh process may compile the kernels (minutes)
MID_RUN_CUT_MM = 1.0  # a run a test acts on while it runs: ~1 s on a fast core, not ~0.1 s


def _study(url: str, request: dict | None = None) -> tuple[int, list[int]]:
    with session_scope(url) as s:
        study = create_study(s, copy.deepcopy(request or L4_REQUEST))
        return study.id, [r.id for r in study.runs]


def _run(url: str, run_id: int) -> Run:
    with session_scope(url) as s:
        return s.get(Run, run_id)


def _replicates(url: str, run_id: int) -> list[RunReplicate]:
    with session_scope(url) as s:
        return list(
            s.scalars(
                select(RunReplicate)
                .where(RunReplicate.run_id == run_id)
                .order_by(RunReplicate.replicate)
            )
        )


def test_same_task_twice_stores_one_result(stack) -> None:
    """A duplicate delivery (after the run finished, or after its first worker was lost
    between storing and finishing) leaves one result row and one observation."""
    require_solver()
    url = stack.database_url
    _, run_ids = _study(url)
    run_id = run_ids[0]
    assert execute_replicate(run_id, 1, settings=stack) == "done"
    assert counts(url, run_id) == (1, 1)
    with session_scope(url) as s:
        first = s.scalars(select(RunResult).where(RunResult.run_id == run_id)).one()
        obs = s.scalars(select(Observation).where(Observation.run_id == run_id)).one()
        assert obs.value == pytest.approx(dot_path(first.result, "forces.fc_n_per_mm"), rel=1e-12)
        assert obs.value == pytest.approx(first.fc_n_per_mm, rel=1e-12)
        assert "scene" not in first.result and first.scene["tool"]["rake_deg"] == 0.0
        series = unpack_arrays(first.series_npz)
        assert set(series) >= {"time_s", "fc_n_per_mm", "ft_n_per_mm"}
        assert series["time_s"].typecode == "d" and len(series["time_s"]) > 1
        first_value = obs.value

    # delivered again after it finished: the claim refuses, nothing is written
    assert execute_replicate(run_id, 1, settings=stack) == "skipped"
    assert counts(url, run_id) == (1, 1)

    # a result already stored under a replicate that is running on a lost worker (storing and
    # finishing are one transaction, so only a hand-edited or restored row looks like this):
    # the rerun upserts, it does not add
    with session_scope(url) as s:
        s.execute(
            update(RunReplicate)
            .where(RunReplicate.run_id == run_id)
            .values(status="running", lease_expires_at=utcnow(), worker_id="host:1:lost")
        )
    assert execute_replicate(run_id, 1, settings=stack) == "done"
    assert counts(url, run_id) == (1, 1)
    with session_scope(url) as s:
        value = s.scalars(select(Observation.value).where(Observation.run_id == run_id)).one()
    assert value == pytest.approx(first_value, rel=1e-9)  # the same deterministic result


def test_worker_sigkilled_mid_run_is_requeued_and_completed_once(scaleout, tmp_path) -> None:
    """PostgreSQL + Redis, a run of two replicates (two tasks): SIGKILL the worker while its
    replicate is running with progress > 0; the other worker finishes the other replicate, the
    lease expires, the reaper re-queues the lost one, the other worker completes it; each
    replicate stored once."""
    require_solver()
    settings = scaleout(
        lease_seconds=3,
        heartbeat_seconds=0.5,
        maintenance_seconds=1,
        progress_min_interval_s=0.1,
    )
    url = settings.database_url
    _, run_ids = _study(url, {**l4_request_cut(MID_RUN_CUT_MM), "replicates": 2})
    run_id = run_ids[0]
    logs = tmp_path / "logs"
    maintenance = WorkerProcess(settings, "maintenance", logs, role="maintenance")
    victim = WorkerProcess(settings, "victim", logs)
    rescuer = None

    def victims_replicate() -> RunReplicate | None:
        return next(
            (
                r
                for r in _replicates(url, run_id)
                if r.status == "running" and f":{victim.pid}:" in (r.worker_id or "")
            ),
            None,
        )

    try:
        assert enqueue_run(run_id) == 2
        wait_for(
            victims_replicate,
            RUN_TIMEOUT_S,
            interval_s=0.05,
            what="the victim's claim",
            logs=victim.log_tail,
        )
        # the second worker warms up meanwhile and takes the other replicate's message
        rescuer = WorkerProcess(settings, "rescuer", logs)
        lost = wait_for(
            lambda: (r := victims_replicate()) is not None and r.progress > 0 and r,
            RUN_TIMEOUT_S,
            interval_s=0.05,
            what="the victim's replicate running with progress",
            logs=victim.log_tail,
        )
        victim.kill()
        killed_at = time.monotonic()
        run = _run(url, run_id)
        assert run.status == "running" and 0 < run.progress < 1.0
        assert counts(url, run_id)[0] <= 1  # the victim's replicate stored nothing
        done = wait_for(
            lambda: (r := _run(url, run_id)).status in ("done", "failed") and r,
            RUN_TIMEOUT_S,
            what="the run completed by the second worker",
            logs=lambda: rescuer.log_tail() + maintenance.log_tail(),
        )
        assert done.status == "done", done.diagnosis
        assert time.monotonic() - killed_at >= 1.0  # it waited for the lease, not a redelivery
        assert done.attempts == 1  # one lost worker
        attempts = {r.replicate: r.attempts for r in _replicates(url, run_id)}
        assert attempts == {lost.replicate: 1, 3 - lost.replicate: 0}
    finally:
        for process in (victim, rescuer, maintenance):
            if process is not None:
                process.stop()
    assert counts(url, run_id) == (2, 2)
    with session_scope(url) as s:
        holders = s.execute(
            select(RunResult.replicate, RunResult.worker_id).where(RunResult.run_id == run_id)
        ).all()
    assert {rep: holder.split(":")[1] for rep, holder in holders} == {
        1: str(rescuer.pid),
        2: str(rescuer.pid),
    }


def test_cancel_stops_a_running_run_and_the_worker_goes_on(embedded, tmp_path: Path) -> None:
    """Cancellation: the progress callback sees the run cancelled and stops the solver; the
    run stores nothing and the same worker takes the next run."""
    require_solver()
    from worker.studies import cancel_study

    settings = embedded(progress_min_interval_s=0.1)
    url = settings.database_url
    study_id, run_ids = _study(url, l4_request_cut(MID_RUN_CUT_MM))
    _, next_ids = _study(url)
    worker = WorkerProcess(settings, "solo-cancel", tmp_path / "logs")
    try:
        assert enqueue_run(run_ids[0])
        wait_for(
            lambda: (r := _run(url, run_ids[0])).status == "running" and r.progress > 0,
            RUN_TIMEOUT_S,
            interval_s=0.05,
            what="the run running with progress",
            logs=worker.log_tail,
        )
        with session_scope(url) as s:
            cancel_study(s, study_id)
        cancelled_at = time.monotonic()
        assert enqueue_run(next_ids[0])
        wait_for(
            lambda: _run(url, next_ids[0]).status == "done",
            RUN_TIMEOUT_S,
            what="the next run done",
            logs=worker.log_tail,
        )
        assert "'cancelled'" in worker.log_tail(50000)
        assert time.monotonic() - cancelled_at < RUN_TIMEOUT_S
    finally:
        worker.stop()
    assert _run(url, run_ids[0]).status == "cancelled"
    assert counts(url, run_ids[0]) == (0, 0)
    assert counts(url, next_ids[0]) == (1, 1)


def test_physics_failure_is_recorded_not_retried(stack) -> None:
    """A scene the solver refuses at run time: failed with the field's diagnosis, no result."""
    url = stack.database_url
    _, run_ids = _study(url)
    with session_scope(url) as s:
        run = s.get(Run, run_ids[0])
        run.levels = {**run.levels, "B": -1.0}  # a negative friction coefficient
    assert execute_replicate(run_ids[0], 1, settings=stack) == "failed"
    run = _run(url, run_ids[0])
    assert run.status == "failed" and _replicates(url, run_ids[0])[0].lease_expires_at is None
    assert run.diagnosis["check"] == "scene" and run.diagnosis["field"] == "friction"
    assert run.diagnosis["replicate"] == 1
    assert counts(url, run_ids[0]) == (0, 0)
    # a redelivery does not rerun it
    assert execute_replicate(run_ids[0], 1, settings=stack) == "skipped"


def test_infrastructure_errors_are_told_from_run_errors(tmp_path: Path) -> None:
    """Real failures: a database that does not answer and a broker that does not answer are
    retried; an integrity error (or a bug) is not."""
    import redis
    from sqlalchemy import create_engine, text
    from sqlalchemy.exc import IntegrityError

    from worker.runs import is_infrastructure_error

    dead_pg = create_engine("postgresql+psycopg://postgres@127.0.0.1:1/none")
    with pytest.raises(Exception) as pg_err:
        with dead_pg.connect() as conn:
            conn.execute(text("SELECT 1"))
    assert is_infrastructure_error(pg_err.value)
    with pytest.raises(Exception) as redis_err:
        redis.Redis(host="127.0.0.1", port=1, socket_connect_timeout=1).ping()
    assert is_infrastructure_error(redis_err.value)
    lite = create_engine(f"sqlite:///{tmp_path / 'x.sqlite'}")
    with lite.begin() as conn:
        conn.execute(text("CREATE TABLE t (id INTEGER PRIMARY KEY)"))
        conn.execute(text("INSERT INTO t VALUES (1)"))
    with pytest.raises(IntegrityError) as integrity:
        with lite.begin() as conn:
            conn.execute(text("INSERT INTO t VALUES (1)"))
    assert not is_infrastructure_error(integrity.value)
    assert not is_infrastructure_error(ValueError("a bug"))


def test_each_replicate_is_its_own_task(stack) -> None:
    """Replicates are tasks of their own: enqueueing a run sends one message per replicate;
    a stored replicate shows as partial progress of its run and of the study; the run is done
    when every replicate is; a redelivered replicate stores nothing twice."""
    require_solver()
    from tests.service.conftest import queued_messages
    from worker.studies import study_summary

    url = stack.database_url
    study_id, run_ids = _study(url, {**copy.deepcopy(L4_REQUEST), "replicates": 2})
    run_id = run_ids[0]
    assert enqueue_run(run_id) == 2 and queued_messages(stack) == 2
    assert [r.status for r in _replicates(url, run_id)] == ["queued", "queued"]

    assert execute_replicate(run_id, 2, settings=stack) == "done"
    run = _run(url, run_id)
    assert (run.status, run.progress) == ("running", 0.5)
    assert [r.status for r in _replicates(url, run_id)] == ["queued", "done"]
    with session_scope(url) as s:
        study = s.get(Study, study_id)
        summary = study_summary(s, study)
        assert study.status == "running"
        assert summary["progress"] == pytest.approx(0.5 / 4)  # half of one run of four
        reps = s.scalars(select(Observation.replicate).where(Observation.run_id == run_id)).all()
    assert reps == [2] and counts(url, run_id) == (1, 1)

    assert execute_replicate(run_id, 2, settings=stack) == "skipped"  # a duplicate message
    assert execute_replicate(run_id, 1, settings=stack) == "done"
    run = _run(url, run_id)
    assert (run.status, run.progress, run.eta_s, run.finished_at is not None) == (
        "done",
        1.0,
        0.0,
        True,
    )
    with session_scope(url) as s:
        values = s.execute(
            select(Observation.replicate, Observation.value)
            .where(Observation.run_id == run_id)
            .order_by(Observation.replicate)
        ).all()
    assert [rep for rep, _ in values] == [1, 2] and counts(url, run_id) == (2, 2)
    # each replicate starts from its own lattice (seed = replicate − 1), so the two sample the
    # cut's scatter instead of repeating one value; replicate 1 is the scene as given
    with session_scope(url) as s:
        run = get_run(s, run_id)  # results in replicate order
        seeds = [r.scene["resolution"]["lattice_seed"] for r in run.results]
        fc = [r.fc_n_per_mm for r in run.results]
        body = run_summary(run)
    assert seeds == [0, 1]
    assert [(r["replicate"], r["lattice_seed"]) for r in body["results"]] == [(1, 0), (2, 1)]
    assert fc == [v for _, v in values]
    assert values[0][1] != values[1][1]
    assert all(math.isfinite(v) for _, v in values)


def test_a_message_from_before_replicate_tasks_is_resent_per_replicate(stack) -> None:
    """``run_simulation(run_id)`` without a replicate (queued under schema 0001, one task per
    run) simulates nothing itself: it sends one task per waiting replicate."""
    from tests.service.conftest import queued_messages
    from worker.tasks import run_simulation

    url = stack.database_url
    _, run_ids = _study(url, {**copy.deepcopy(L4_REQUEST), "replicates": 3})
    assert run_simulation.apply(args=(run_ids[0], None)).get() == "re-sent as 3 replicate task(s)"
    assert queued_messages(stack) == 3
    assert [r.status for r in _replicates(url, run_ids[0])] == ["queued"] * 3
    assert counts(url, run_ids[0]) == (0, 0)
