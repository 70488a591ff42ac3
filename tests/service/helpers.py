"""Real worker processes for the service tests, and waiting on the database."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy import select

from db.models import Observation, Run, RunResult
from db.session import session_scope
from db.settings import Settings

# A scene that runs in seconds: 4 particles across a 0.2 mm chip, a 0.05 mm cut (~250
# particles). Fast cutting speeds keep the step count small (steps ~ length (c + v) / (v CFL h)).
TINY_SCENE: dict[str, Any] = {
    "resolution": {"particles_per_chip": 4},
    "cut": {"length_mm": 0.05, "uncut_chip_thickness_mm": 0.2},
}
L4_REQUEST: dict[str, Any] = {
    "name": "L4 rake/friction/speed",
    "array": "L4",
    "mode": "simulated",
    "replicates": 1,
    "factors": [
        {"name": "A", "parameter": "tool.rake_deg", "unit": "deg", "levels": [0.0, 10.0]},
        {"name": "B", "parameter": "friction", "unit": "", "levels": [0.2, 0.4]},
        {"name": "C", "parameter": "cut.speed_m_min", "unit": "m/min", "levels": [2000.0, 3000.0]},
    ],
    "response": {"output": "forces.fc_n_per_mm", "characteristic": "smaller_is_better"},
    "scene": TINY_SCENE,
}


def l4_request_cut(length_mm: float) -> dict[str, Any]:
    """L4_REQUEST with a longer cut: for a test that must act while a run is running, each
    run lasts several progress writes (the 0.05 mm cut is over in ~0.1 s on a fast core)."""
    scene = {**TINY_SCENE, "cut": {**TINY_SCENE["cut"], "length_mm": length_mm}}
    return {**L4_REQUEST, "scene": scene}


def require_solver() -> None:
    """Skip only when ``solver.simulate`` (its time loop) is missing from the tree."""
    import solver

    if not hasattr(solver, "simulate"):
        pytest.skip("solver.simulate not available: solver has no simulate()")
    try:
        import solver.driver  # noqa: F401
    except ImportError as exc:
        pytest.skip(f"solver.simulate not available: {exc}")


class WorkerProcess:
    """One ``celery worker --pool solo`` subprocess with its own log file."""

    def __init__(self, settings: Settings, name: str, log_dir: Path, role: str = "solver") -> None:
        from worker.embedded import child_env, worker_command

        self.name = name
        self.log_path = log_dir / f"{name}.log"
        log_dir.mkdir(parents=True, exist_ok=True)
        settings.ensure_data_dir()
        with open(self.log_path, "ab") as out:
            self.process = subprocess.Popen(
                worker_command(role, hostname=f"{name}@%h"),
                env=child_env(settings),
                cwd=str(settings.data_dir),
                stdout=out,
                stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL,
                start_new_session=True,
            )

    @property
    def pid(self) -> int:
        return self.process.pid

    def alive(self) -> bool:
        return self.process.poll() is None

    def kill(self) -> None:
        """SIGKILL, no chance to ack, release or clean up: a lost machine."""
        os.kill(self.process.pid, signal.SIGKILL)
        self.process.wait(timeout=10)

    def stop(self, grace_s: float = 10.0) -> None:
        if not self.alive():
            return
        os.killpg(self.process.pid, signal.SIGTERM)
        try:
            self.process.wait(timeout=grace_s)
        except subprocess.TimeoutExpired:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait(timeout=10)

    def log_tail(self, chars: int = 4000) -> str:
        try:
            return self.log_path.read_text(errors="replace")[-chars:]
        except FileNotFoundError:
            return ""


def wait_for(
    predicate: Callable[[], Any],
    timeout_s: float,
    interval_s: float = 0.2,
    what: str = "condition",
    logs: Callable[[], str] | None = None,
) -> Any:
    deadline = time.monotonic() + timeout_s
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            detail = f"\n--- worker logs ---\n{logs()}" if logs else ""
            raise AssertionError(f"timed out after {timeout_s:.0f} s waiting for {what}{detail}")
        time.sleep(interval_s)


def run_states(url: str, study_id: int) -> list[tuple[int, str, float]]:
    with session_scope(url) as s:
        rows = s.execute(
            select(Run.number, Run.status, Run.progress)
            .where(Run.study_id == study_id)
            .order_by(Run.number)
        ).all()
    return [tuple(r) for r in rows]


def all_final(url: str, study_id: int) -> bool:
    states = run_states(url, study_id)
    return bool(states) and all(s in ("done", "failed", "cancelled") for _, s, _ in states)


def counts(url: str, run_id: int) -> tuple[int, int]:
    """(result rows, simulated observation rows) of a run."""
    with session_scope(url) as s:
        results = len(s.scalars(select(RunResult.id).where(RunResult.run_id == run_id)).all())
        observations = len(
            s.scalars(
                select(Observation.id).where(
                    Observation.run_id == run_id, Observation.source == "simulated"
                )
            ).all()
        )
    return results, observations


def simulated_values(url: str, study_id: int) -> dict[int, list[float]]:
    with session_scope(url) as s:
        rows = s.execute(
            select(Run.number, Observation.replicate, Observation.value)
            .join(Observation, Observation.run_id == Run.id)
            .where(Run.study_id == study_id, Observation.source == "simulated")
            .order_by(Run.number, Observation.replicate)
        ).all()
    values: dict[int, list[float]] = {}
    for number, _rep, value in rows:
        values.setdefault(number, []).append(value)
    return values


def create_study(session: Any, request: dict[str, Any], **kwargs: Any) -> Any:
    """``worker.studies.create_study`` with the design the API would plan for ``request``."""
    from api.services.designs import plan
    from worker.studies import create_study as create
    from worker.studies import validate_request

    validate_request(request, kwargs.get("settings"))
    return create(session, request, design=plan(request), **kwargs)
