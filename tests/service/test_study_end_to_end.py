"""A simulated L4 study end to end, scale-out (two workers, PostgreSQL + Redis) and embedded
(the supervisor ``kerf serve`` runs, SQLite + the SQLAlchemy broker): the same observations to
1e-9 relative, the same analysis."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest

import doe
from db.models import Study
from db.session import session_scope
from db.settings import Settings
from tests.service.helpers import (
    L4_REQUEST,
    WorkerProcess,
    all_final,
    require_solver,
    run_states,
    simulated_values,
    wait_for,
)
from worker.embedded import Supervisor
from worker.studies import create_study, study_design, study_observations, study_summary
from worker.tasks import enqueue_study

pytestmark = [pytest.mark.slow, pytest.mark.postgres, pytest.mark.redis]

STUDY_TIMEOUT_S = 600


def _launch(settings: Settings) -> int:
    with session_scope(settings.database_url) as s:
        study_id = create_study(s, copy.deepcopy(L4_REQUEST), settings=settings).id
    assert enqueue_study(study_id) == 4
    return study_id


def _finish(settings: Settings, study_id: int, logs) -> dict:
    url = settings.database_url
    wait_for(
        lambda: all_final(url, study_id),
        STUDY_TIMEOUT_S,
        interval_s=0.5,
        what="the L4 study",
        logs=logs,
    )
    assert [s for _, s, _ in run_states(url, study_id)] == ["done"] * 4, logs()
    with session_scope(url) as s:
        study = s.get(Study, study_id)
        summary = study_summary(s, study)
        analysis = doe.analyze(
            study_design(study), study_observations(study), study.response_characteristic
        ).to_dict()
    assert summary["status"] == "done" and summary["progress"] == 1.0
    return {"values": simulated_values(url, study_id), "analysis": analysis}


def _close(a, b, rel: float = 1e-9) -> bool:
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_close(a[k], b[k], rel) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_close(x, y, rel) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and isinstance(b, float):
        return math.isclose(a, b, rel_tol=rel, abs_tol=1e-12) or (math.isnan(a) and math.isnan(b))
    return a == b


def test_l4_study_scaleout_and_embedded_agree(scaleout, embedded, tmp_path: Path) -> None:
    require_solver()
    # --- scale-out: two solver workers + the maintenance process on PostgreSQL + Redis
    pg = scaleout(maintenance_seconds=2)
    pg_study = _launch(pg)
    logs = tmp_path / "logs"
    workers = [WorkerProcess(pg, f"solver-{i}", logs) for i in (1, 2)]
    workers.append(WorkerProcess(pg, "maintenance", logs, role="maintenance"))
    try:
        scaled = _finish(pg, pg_study, lambda: "\n".join(w.log_tail(3000) for w in workers))
        assert all(w.alive() for w in workers)
    finally:
        for w in workers:
            w.stop()

    # --- embedded default: the supervisor of `kerf serve` on SQLite + the SQLAlchemy broker
    lite = embedded(maintenance_seconds=2)
    lite_study = _launch(lite)
    supervisor = Supervisor(lite, workers=1, log_dir=tmp_path / "embedded-logs").start()
    try:
        local = _finish(
            lite,
            lite_study,
            lambda: "\n".join(
                p.read_text(errors="replace")[-3000:]
                for p in (tmp_path / "embedded-logs").glob("*.log")
            ),
        )
    finally:
        supervisor.stop()
    assert supervisor.pids == []

    assert sorted(scaled["values"]) == [1, 2, 3, 4]
    for number, values in scaled["values"].items():
        assert len(values) == 1 and math.isfinite(values[0])
        assert local["values"][number] == pytest.approx(values, rel=1e-9, abs=0)
    # the four runs differ (the factors do something), and the analysis is the same
    assert len({round(v[0], 9) for v in scaled["values"].values()}) > 1
    assert _close(scaled["analysis"], local["analysis"], rel=1e-9)
