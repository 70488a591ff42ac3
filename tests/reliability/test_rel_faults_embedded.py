"""The embedded stack: `kerf serve` (SQLite, kombu's SQLAlchemy broker, supervised worker)
stopped with SIGTERM in the middle of a study and started again on the same data directory."""

from __future__ import annotations

import os
import signal
from pathlib import Path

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
        # 2 mm of cut: runs of seconds, not the 0.1 mm default's ~0.2 s, which the worker's warm
        # shutdown finished all of (the messages it had already taken) before the stop landed
        study = l4_study(length_mm=2.0)
        created = httpx.post(f"{base}/api/v1/studies", json=study, timeout=60)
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


def _children_of(pid: int) -> set[int]:
    found = set()
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            if int(fields[1]) == pid and fields[0] != "Z":
                found.add(int(entry.name))
    return found


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_kerf_serve_sigkilled_leaves_no_orphan_workers(tmp_path) -> None:
    """`kerf serve` killed with SIGKILL: its worker processes (own sessions) get SIGTERM from
    the kernel (PR_SET_PDEATHSIG) and exit, instead of running on beside the next serve."""
    env = kerf_env(data_dir=tmp_path / "kerf-data", **FAULT_SETTINGS)
    port = free_port()
    serve = kerf_serve("serve", env, tmp_path / "logs", port)
    children: set[int] = set()
    try:
        wait_healthy(f"http://127.0.0.1:{port}", serve)
        # one solver worker and the maintenance worker (KERF_WORKERS=1)
        children = wait_for(
            lambda: len(c := _children_of(serve.pid)) >= 2 and c, 60, "the worker processes"
        )
        serve.kill()
        wait_for(
            lambda: not any(_alive(p) for p in children),
            120,
            "the workers to exit after kerf serve was SIGKILLed",
            logs=serve.log,
        )
    finally:
        for pid in children:
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)
