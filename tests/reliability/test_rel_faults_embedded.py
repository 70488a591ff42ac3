"""The embedded stack: `kerf serve` (SQLite, kombu's SQLAlchemy broker, supervised worker)
stopped with SIGTERM in the middle of a study and started again on the same data directory."""

from __future__ import annotations

import httpx
import pytest
from reliability_helpers import (
    FAULT_SETTINGS,
    Ledger,
    free_port,
    kerf_env,
    kerf_serve,
    l4_study,
    wait_for,
    wait_healthy,
)

pytestmark = [pytest.mark.slow]


def test_kerf_serve_stopped_and_started_mid_study(tmp_path) -> None:
    data_dir = tmp_path / "kerf-data"
    env = kerf_env(data_dir=data_dir, **FAULT_SETTINGS)
    logs = tmp_path / "logs"
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    first = kerf_serve("serve-1", env, logs, port)
    second = None
    try:
        wait_healthy(base, first)
        created = httpx.post(f"{base}/api/v1/studies", json=l4_study(), timeout=60)
        assert created.status_code == 201, created.text
        study_id = created.json()["id"]
        assert httpx.post(f"{base}/api/v1/studies/{study_id}/launch", timeout=60).status_code == 202

        def running():
            body = httpx.get(f"{base}/api/v1/studies/{study_id}", timeout=10).json()
            return any(r["status"] == "running" and r["progress"] > 0 for r in body["runs"])

        wait_for(running, 240, "a run running", logs=first.log)
        assert first.terminate(grace_s=90) == 0, first.log()
        ledger = Ledger(f"sqlite:///{data_dir / 'kerf.sqlite'}")
        try:
            assert not ledger.finished(study_id)  # stopped in the middle
            second = kerf_serve("serve-2", env, logs, port)
            wait_healthy(base, second)

            def done():
                body = httpx.get(f"{base}/api/v1/studies/{study_id}", timeout=10).json()
                return body["status"] == "done" and body

            body = wait_for(done, 420, "the study done after the restart", logs=second.log)
            assert [r["status"] for r in body["runs"]] == ["done"] * 4
            ledger.assert_complete_once(study_id)
        finally:
            ledger.dispose()
        assert second.terminate(grace_s=90) == 0, second.log()
    finally:
        for p in (first, second):
            if p is not None and p.alive():
                p.kill_group()
