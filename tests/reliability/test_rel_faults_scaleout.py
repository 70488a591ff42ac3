"""Faults on the scale-out stack (PostgreSQL + Redis, `kerf worker` processes), for real.

Each test runs a simulated L4 study (4 tiny runs), breaks something while a run is running
(progress > 0) and then asserts the study completes with every run stored exactly once:
one result row and one simulated observation per run, none left in "running".
Servers are this session's own (tests/reliability/conftest.py); leases are seconds long.
"""

from __future__ import annotations

import copy

import httpx
import pytest
import redis
from reliability_helpers import (
    Ledger,
    free_port,
    kerf_env,
    kerf_serve,
    kerf_worker,
    l4_study,
    maintenance_worker,
    wait_for,
    wait_healthy,
)

pytestmark = [pytest.mark.slow, pytest.mark.postgres, pytest.mark.redis]

START_S = 240  # a fresh worker imports Numba and loads the cached kernels: slow when loaded
STUDY_S = 420
# Each run must last several progress writes (FAULT_SETTINGS: one per 0.2 s at most) so the
# fault lands while it is running: the default 0.1 mm cut takes ~0.12 s on a fast core and
# was over before a poll saw it; 1 mm takes ~1 s there (by estimate ~2.5 s on the Zen 3 kind).
CUT_LENGTH_MM = 1.0


def _create_and_launch(settings) -> int:
    from db.session import session_scope
    from tests.service.helpers import create_study
    from worker.tasks import enqueue_study

    with session_scope(settings.database_url) as s:
        study_id = create_study(s, copy.deepcopy(l4_study(length_mm=CUT_LENGTH_MM))).id
    assert enqueue_study(study_id) == 4
    return study_id


def _logs(*processes):
    return lambda: "\n".join(p.log() for p in processes if p is not None)


def _stop_all(*processes) -> None:
    for p in processes:
        if p is not None:
            p.terminate(grace_s=20)


def test_worker_sigkilled_mid_run(fresh_scaleout, tmp_path) -> None:
    """SIGKILL the worker holding a running run; the lease expires, the reaper re-queues it,
    the other worker completes it; nothing stored twice."""
    settings, values = fresh_scaleout
    env = kerf_env(**values)
    logs = tmp_path / "logs"
    ledger = Ledger(settings.database_url)
    beat = maintenance_worker("maintenance", env, logs)
    workers = [kerf_worker(f"worker-{i}", env, logs) for i in (1, 2)]
    replacement = None
    try:
        study_id = _create_and_launch(settings)
        victim_run = wait_for(
            lambda: ledger.running(study_id, min_progress=0.0),
            START_S,
            "a run running with progress",
            interval_s=0.05,
            logs=_logs(beat, *workers),
        )
        pid = int(victim_run["worker_id"].split(":")[1])
        victim = next(w for w in workers if w.pid == pid)
        victim.kill()
        # the run is still "running" under a dead worker: only its lease can return it
        assert next(r for r in ledger.runs(study_id) if r["id"] == victim_run["id"])["status"] in (
            "running",
            "done",
        )
        replacement = kerf_worker("worker-3", env, logs)
        wait_for(
            lambda: ledger.finished(study_id),
            STUDY_S,
            "the study finished",
            logs=_logs(beat, *workers, replacement),
        )
        ledger.assert_complete_once(study_id)
        after = next(r for r in ledger.runs(study_id) if r["id"] == victim_run["id"])
        assert after["attempts"] >= 1, after  # the reaper took it back from the dead worker
        assert after["worker_id"] is None or str(pid) not in after["worker_id"]
    finally:
        _stop_all(beat, *workers, replacement)
        ledger.dispose()


def _break_a_running_study(fresh_scaleout, tmp_path, what: str, break_it) -> None:
    """One solver worker and the maintenance beat run an L4 study; `break_it()` runs while a
    run is running; the study must then finish with every run stored exactly once."""
    settings, values = fresh_scaleout
    env = kerf_env(**values)
    logs = tmp_path / "logs"
    ledger = Ledger(settings.database_url)
    beat = maintenance_worker("maintenance", env, logs)
    worker = kerf_worker("worker", env, logs)
    try:
        study_id = _create_and_launch(settings)
        wait_for(
            lambda: ledger.running(study_id, min_progress=0.0),
            START_S,
            "a run running with progress",
            interval_s=0.05,
            logs=_logs(beat, worker),
        )
        break_it(ledger, study_id)
        wait_for(
            lambda: ledger.finished(study_id),
            STUDY_S,
            f"the study finished after the {what}",
            logs=_logs(beat, worker),
        )
        ledger.assert_complete_once(study_id)
        assert worker.alive() and beat.alive()
    finally:
        _stop_all(beat, worker)
        ledger.dispose()


def test_redis_restarted_mid_study(fresh_scaleout, own_redis, tmp_path) -> None:
    """Redis (no persistence) restarted while a run is running: every queued message is
    gone; the worker reconnects, the stale queued runs are sent again, the study completes."""

    def restart_redis(ledger, study_id):
        waiting = [r for r in ledger.runs(study_id) if r["status"] == "queued"]
        own_redis.restart(down_s=2.0)
        client = redis.Redis.from_url(own_redis.url)
        lost = client.llen("kerf")
        client.close()
        assert lost == 0 and waiting, "the restart should have lost the queued messages"

    _break_a_running_study(fresh_scaleout, tmp_path, "Redis restart", restart_redis)


def test_postgres_restarted_mid_study(fresh_scaleout, own_postgres, tmp_path) -> None:
    """PostgreSQL restarted (fast shutdown: every connection cut) while a run is running:
    lease renewals and the store fail, the task is retried, the study completes once."""
    _break_a_running_study(
        fresh_scaleout,
        tmp_path,
        "PostgreSQL restart",
        lambda ledger, study_id: own_postgres.restart(down_s=3.0),
    )


def test_api_restarted_mid_study(fresh_scaleout, tmp_path) -> None:
    """`kerf serve --no-worker` SIGKILLed and started again while the workers run the study;
    a measured observation written through the new API process is kept; the study completes."""
    settings, values = fresh_scaleout
    env = kerf_env(**values)
    logs = tmp_path / "logs"
    ledger = Ledger(settings.database_url)
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    api = kerf_serve("api-1", env, logs, port, "--no-worker")
    beat = maintenance_worker("maintenance", env, logs)
    worker = kerf_worker("worker", env, logs)
    api2 = None
    try:
        wait_healthy(base, api)
        created = httpx.post(
            f"{base}/api/v1/studies", json=l4_study(length_mm=CUT_LENGTH_MM), timeout=60
        )
        assert created.status_code == 201, created.text
        study_id = created.json()["id"]
        launched = httpx.post(f"{base}/api/v1/studies/{study_id}/launch", timeout=60)
        assert launched.status_code == 202, launched.text

        def running_over_http():
            body = httpx.get(f"{base}/api/v1/studies/{study_id}", timeout=10).json()
            return any(r["status"] == "running" and r["progress"] > 0 for r in body["runs"])

        wait_for(running_over_http, START_S, "a run running", logs=_logs(api, worker))
        api.kill()
        api2 = kerf_serve("api-2", env, logs, port, "--no-worker")
        wait_healthy(base, api2)
        put = httpx.put(
            f"{base}/api/v1/studies/{study_id}/runs/1/observations",
            json={"values": [1.25], "by": "fault test"},
            timeout=30,
        )
        assert put.status_code == 200, put.text

        def done_over_http():
            body = httpx.get(f"{base}/api/v1/studies/{study_id}", timeout=10).json()
            return body["status"] == "done" and body

        body = wait_for(done_over_http, STUDY_S, "study done over HTTP", logs=_logs(api2, worker))
        assert all(r["status"] == "done" for r in body["runs"])
        analysis = httpx.get(f"{base}/api/v1/studies/{study_id}/analysis", timeout=60)
        assert analysis.status_code == 200, analysis.text
        ledger.assert_complete_once(study_id, measured={1: 1})
    finally:
        _stop_all(api, api2, beat, worker)
        ledger.dispose()
