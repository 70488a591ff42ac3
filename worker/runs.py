"""Executing one replicate of a run: claim it, keep its lease, run the solver, store once.

The replicate row (``RunReplicate``) is the unit of ownership: one task per (run, replicate).
A task claims it with a conditional UPDATE (only from pending/queued, or from running with an
expired lease): exactly one claimant wins. While the solver works, a heartbeat thread and the
progress callback renew the lease; a worker that dies stops renewing and the reaper
(``worker.maintenance``) returns the replicate to the queue. Every write after the claim is
conditional on still owning the replicate, and the result is an upsert on (run, replicate): a
duplicate delivery or a late zombie stores nothing twice.
"""

from __future__ import annotations

import logging
import os
import socket
import threading
import time
import uuid
from datetime import timedelta
from typing import Any

from kombu.exceptions import OperationalError as KombuOperationalError
from sqlalchemy import Engine, and_, func, or_, select, update
from sqlalchemy.exc import DBAPIError, InterfaceError, OperationalError
from sqlalchemy.orm import Session

from db.arrays import pack_arrays, pack_blobs
from db.models import Observation, Run, RunReplicate, RunResult, Study, utcnow
from db.session import get_engine, get_sessionmaker
from db.settings import Settings, get_settings
from db.upsert import upsert
from worker.replicates import refresh_run, refresh_run_and_study

log = logging.getLogger(__name__)


def is_infrastructure_error(exc: BaseException) -> bool:
    """A lost database or broker connection (retried), not a fault of the run (recorded).

    An ``IntegrityError`` is a ``DBAPIError`` too, but retrying it cannot help.
    """
    if isinstance(exc, (OperationalError, InterfaceError)):
        return True
    if isinstance(exc, DBAPIError):
        return bool(exc.connection_invalidated)
    if isinstance(exc, (ConnectionError, TimeoutError, KombuOperationalError)):
        return True
    try:
        import redis.exceptions
    except ImportError:  # pragma: no cover
        return False
    return isinstance(exc, (redis.exceptions.ConnectionError, redis.exceptions.TimeoutError))


class RunAbandoned(Exception):
    """Raised from the progress callback: the run was cancelled or another worker owns it now."""


def new_worker_id() -> str:
    """Who holds a claim: host, process and a fresh token (a retry of the same task is new)."""
    return f"{socket.gethostname()}:{os.getpid()}:{uuid.uuid4().hex[:8]}"


def dot_path(data: Any, path: str) -> Any:
    """``dot_path(result, "surface.ra_um")``: the value at a dot path, ``None`` when absent."""
    for key in path.split("."):
        if not isinstance(data, dict) or key not in data:
            return None
        data = data[key]
    return data


# --- claim and lease ---------------------------------------------------------------------


def _mine(run_id: int, replicate: int) -> Any:
    return and_(RunReplicate.run_id == run_id, RunReplicate.replicate == replicate)


def claim_replicate(
    session: Session, run_id: int, replicate: int, worker_id: str, settings: Settings
) -> bool:
    """Take the replicate if it is pending/queued or its holder's lease expired; one wins."""
    now = utcnow()
    result = session.execute(
        update(RunReplicate)
        .where(
            _mine(run_id, replicate),
            or_(
                RunReplicate.status.in_(("pending", "queued")),
                and_(RunReplicate.status == "running", RunReplicate.lease_expires_at < now),
            ),
        )
        .values(
            status="running",
            worker_id=worker_id,
            lease_expires_at=now + timedelta(seconds=settings.lease_seconds),
            started_at=func.coalesce(RunReplicate.started_at, now),
            progress=0.0,  # a new attempt starts from the beginning of the cut
            eta_s=None,
            diagnosis=None,
            updated_at=now,
        )
        .execution_options(synchronize_session=False)
    )
    return result.rowcount == 1


def _owned(run_id: int, replicate: int, worker_id: str) -> Any:
    return and_(
        _mine(run_id, replicate),
        RunReplicate.worker_id == worker_id,
        RunReplicate.status == "running",
    )


def renew_lease(
    engine: Engine,
    run_id: int,
    replicate: int,
    worker_id: str,
    lease_seconds: float,
    progress: float | None = None,
    eta_s: float | None = None,
) -> bool:
    """Extend the lease (and write progress, also the run's) in its own short transaction;
    False if the replicate is not ours any more."""
    now = utcnow()
    values: dict[str, Any] = {
        "lease_expires_at": now + timedelta(seconds=lease_seconds),
        "updated_at": now,
    }
    if progress is not None:
        values["progress"] = min(max(float(progress), 0.0), 1.0)
        values["eta_s"] = None if eta_s is None else max(float(eta_s), 0.0)
    with Session(engine) as session, session.begin():
        result = session.execute(
            update(RunReplicate)
            .where(_owned(run_id, replicate, worker_id))
            .values(**values)
            .execution_options(synchronize_session=False)
        )
        owned = result.rowcount == 1
        if owned and progress is not None:
            refresh_run(session, run_id)
    return owned


class Heartbeat:
    """Renews the replicate's lease every ``heartbeat_seconds`` from a daemon thread.

    The solver's progress callback renews it too; the thread covers stretches between callbacks
    (compilation on the first run, a slow step). ``lost`` turns True when the replicate is no
    longer ours (cancelled, or the reaper gave it away), and the progress callback then stops
    the run.
    """

    def __init__(
        self, engine: Engine, run_id: int, replicate: int, worker_id: str, settings: Settings
    ) -> None:
        self.engine, self.run_id, self.replicate = engine, run_id, replicate
        self.worker_id = worker_id
        self.lease_seconds = settings.lease_seconds
        self.interval_s = settings.heartbeat_seconds
        self.lost = False
        self._stop = threading.Event()
        self._thread = threading.Thread(
            target=self._loop, name=f"lease-{run_id}-{replicate}", daemon=True
        )

    def __enter__(self) -> Heartbeat:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(timeout=self.interval_s + 5)

    def renew(self, progress: float | None = None, eta_s: float | None = None) -> bool:
        return renew_lease(
            self.engine,
            self.run_id,
            self.replicate,
            self.worker_id,
            self.lease_seconds,
            progress=progress,
            eta_s=eta_s,
        )

    def abandoned(self) -> RunAbandoned:
        self.lost = True
        return RunAbandoned(
            f"run {self.run_id} replicate {self.replicate} is no longer owned by {self.worker_id}"
        )

    def _loop(self) -> None:
        while not self._stop.wait(self.interval_s):
            try:
                if not self.renew():
                    self.lost = True
                    return
            except (OperationalError, DBAPIError) as exc:  # a blip: the lease has slack
                log.warning("run %s: lease renewal failed: %s", self.run_id, exc)


class ProgressReporter:
    """The solver's ``progress(fraction, info)`` callback: throttled writes, stops when lost."""

    def __init__(self, heartbeat: Heartbeat, min_interval_s: float) -> None:
        self.heartbeat = heartbeat
        self.min_interval_s = min_interval_s
        self._last_write = 0.0

    def __call__(self, fraction: float, info: dict[str, Any] | None = None) -> None:
        hb = self.heartbeat
        if hb.lost:
            raise hb.abandoned()
        now = time.monotonic()
        if now - self._last_write < self.min_interval_s:
            return
        self._last_write = now
        try:
            owned = hb.renew(progress=fraction, eta_s=(info or {}).get("eta_s"))
        except (OperationalError, DBAPIError) as exc:
            log.warning("run %s: progress write failed: %s", hb.run_id, exc)
            return
        if not owned:
            raise hb.abandoned()


# --- store -------------------------------------------------------------------------------


def _result_row(run_id: int, replicate: int, result: Any, worker_id: str) -> dict[str, Any]:
    data = result.to_dict()
    scene = data.pop("scene", None)
    snapshots = dict(getattr(result, "snapshots", None) or {})
    main_snapshot = snapshots.get("plastic_strain") or next(iter(snapshots.values()), None)
    return {
        "run_id": run_id,
        "replicate": replicate,
        "tier": data.get("tier"),
        "fc_n_per_mm": dot_path(data, "forces.fc_n_per_mm"),
        "ft_n_per_mm": dot_path(data, "forces.ft_n_per_mm"),
        "ra_um": dot_path(data, "surface.ra_um"),
        "rz_um": dot_path(data, "surface.rz_um"),
        "chip_thickness_mm": dot_path(data, "chip.thickness_mm"),
        "shear_angle_deg": dot_path(data, "chip.shear_angle_deg"),
        "max_chip_k": dot_path(data, "temperatures.max_chip_k"),
        "particles": dot_path(data, "health.particles"),
        "steps": dot_path(data, "health.steps"),
        "wall_s": dot_path(data, "health.wall_s"),
        "result": data,
        "scene": scene,
        "series_npz": pack_arrays(getattr(result, "series", None)),
        "profile_npz": pack_arrays(getattr(result, "profile", None)),
        "snapshot_png": main_snapshot,
        "snapshots_npz": pack_blobs(snapshots),
        "worker_id": worker_id,
        "created_at": utcnow(),
    }


def store_result(
    session: Session,
    run_id: int,
    replicate: int,
    result: Any,
    response_output: str,
    worker_id: str,
) -> float | None:
    """Upsert the replicate's result and its simulated observation; returns the value.

    Both rows are keyed by (run, replicate[, source]): storing the same replicate twice leaves
    one result and one observation.
    """
    row = _result_row(run_id, replicate, result, worker_id)
    upsert(session, RunResult, row, ["run_id", "replicate"])
    value = dot_path(row["result"], response_output)
    if value is not None:
        upsert(
            session,
            Observation,
            {
                "run_id": run_id,
                "replicate": replicate,
                "value": float(value),
                "source": "simulated",
                "entered_by": f"worker {worker_id}",
                "entered_at": utcnow(),
            },
            ["run_id", "replicate", "source"],
        )
    return value


# --- the task body -----------------------------------------------------------------------


def _still_owned(
    session: Session, run_id: int, replicate: int, worker_id: str, settings: Settings
) -> bool:
    now = utcnow()
    result = session.execute(
        update(RunReplicate)
        .where(_owned(run_id, replicate, worker_id))
        .values(lease_expires_at=now + timedelta(seconds=settings.lease_seconds), updated_at=now)
        .execution_options(synchronize_session=False)
    )
    return result.rowcount == 1


def _finish(session: Session, run_id: int, replicate: int, worker_id: str, **values: Any) -> bool:
    """The replicate's final state, if still ours; then the run's and the study's summary."""
    now = utcnow()
    result = session.execute(
        update(RunReplicate)
        .where(_owned(run_id, replicate, worker_id))
        .values(lease_expires_at=None, finished_at=now, updated_at=now, **values)
        .execution_options(synchronize_session=False)
    )
    if result.rowcount != 1:
        return False
    refresh_run_and_study(session, run_id)
    return True


def _lost_to(session: Session, run_id: int, replicate: int) -> str:
    status = session.scalar(select(RunReplicate.status).where(_mine(run_id, replicate)))
    return "cancelled" if status == "cancelled" else "abandoned"


def scene_for(study: Study, run: Run, replicate: int = 1) -> dict[str, Any]:
    """The scene of one replicate of a run: the study's base scene with the run's factor
    levels applied, and `resolution.lattice_seed` advanced by replicate − 1. The solver is
    deterministic, so identical replicates would repeat one value; each replicate instead
    starts from its own jittered lattice (solver/workpiece.py `jitter`, ≤ 1e-3 dx) and the
    replicates sample the cut's run-to-run scatter. Replicate 1 is the scene as given."""
    import solver

    overrides: dict[str, Any] = {
        f.parameter: run.levels[f.name]
        for f in study.factors
        if f.parameter and f.name in run.levels
    }
    scene = solver.apply_parameters(study.base_scene or {}, overrides)
    if replicate > 1:
        resolution = scene.get("resolution")
        seed = resolution.get("lattice_seed", 0) if isinstance(resolution, dict) else 0
        if isinstance(seed, int) and not isinstance(seed, bool):  # else load_scene refuses it
            scene = solver.apply_parameters(
                scene, {"resolution.lattice_seed": seed + replicate - 1}
            )
    return scene


def expected_particle_updates(study: Study, run: Run) -> float:
    """The run's cost estimate (solver Scene.estimate_particle_updates at the study's tier);
    0 for a scene the solver refuses (that run fails at once)."""
    import solver

    try:
        scene = solver.load_scene(scene_for(study, run), tier=study.tier)
    except (solver.SceneError, solver.CardError):
        return 0.0
    return scene.estimate_particle_updates()


def execute_replicate(
    run_id: int,
    replicate: int,
    *,
    worker_id: str | None = None,
    settings: Settings | None = None,
) -> str:
    """Claim replicate ``replicate`` of run ``run_id``, simulate it and store its result once.

    Returns what happened: ``"done"``, ``"failed"``, ``"cancelled"``, ``"abandoned"`` (lost the
    replicate to cancellation or another worker mid-way) or ``"skipped"`` (not claimable:
    somebody else holds it, or it is finished). Physics failures end in ``"failed"`` and are
    not raised; database and broker errors are raised for the task to retry.
    """
    import solver

    settings = settings or get_settings()
    worker_id = worker_id or new_worker_id()
    engine = get_engine(settings.database_url)
    maker = get_sessionmaker(settings.database_url)

    with maker.begin() as session:
        if not claim_replicate(session, run_id, replicate, worker_id, settings):
            return "skipped"
        refresh_run_and_study(session, run_id)
    with maker() as session:
        run = session.get(Run, run_id)
        response_output, tier = run.study.response_output, run.study.tier
        scene_dict = scene_for(run.study, run, replicate)

    diagnosis: dict[str, Any]
    with Heartbeat(engine, run_id, replicate, worker_id, settings) as heartbeat:
        try:
            scene = solver.load_scene(scene_dict, tier=tier, max_particles=settings.max_particles)
            reporter = ProgressReporter(heartbeat, settings.progress_min_interval_s)
            result = solver.simulate(scene, progress=reporter)
            with maker.begin() as session:
                # Renewing first locks the row (PostgreSQL) and proves we still own it;
                # a non-owner returns here and stores nothing. Result, observation and the
                # replicate's end are one transaction: stored means finished.
                if not _still_owned(session, run_id, replicate, worker_id, settings):
                    return _lost_to(session, run_id, replicate)
                value = store_result(session, run_id, replicate, result, response_output, worker_id)
                if value is not None:
                    _finish(session, run_id, replicate, worker_id, status="done", progress=1.0)
                    log.info("run %s replicate %s: done", run_id, replicate)
                    return "done"
                diagnosis = {
                    "check": "response",
                    "message": f"the result has no value at {response_output!r}",
                }
                _finish(session, run_id, replicate, worker_id, status="failed", diagnosis=diagnosis)
                return "failed"
        except RunAbandoned:
            with maker() as session:
                return _lost_to(session, run_id, replicate)
        except solver.InstabilityError as exc:
            diagnosis = dict(exc.diagnosis or {}) or {"check": "instability", "message": str(exc)}
        except (solver.SceneError, solver.CardError) as exc:
            diagnosis = {"check": "scene", "field": exc.field, "message": str(exc)}
        except solver.SolverError as exc:
            diagnosis = {"check": "solver", "message": str(exc)}
        except Exception as exc:
            if is_infrastructure_error(exc):
                _release(maker, run_id, replicate, worker_id)
                raise
            # anything else is a bug, and deterministic: retrying would loop forever
            log.exception("run %s replicate %s: unexpected error", run_id, replicate)
            diagnosis = {"check": "error", "message": f"{type(exc).__name__}: {exc}"}

    with maker.begin() as session:
        if not _finish(session, run_id, replicate, worker_id, status="failed", diagnosis=diagnosis):
            return _lost_to(session, run_id, replicate)
    log.info("run %s replicate %s: failed (%s)", run_id, replicate, diagnosis.get("check"))
    return "failed"


def _release(maker: Any, run_id: int, replicate: int, worker_id: str) -> None:
    """Best effort after an infrastructure error: hand the replicate back for a retry."""
    try:
        with maker.begin() as session:
            session.execute(
                update(RunReplicate)
                .where(_owned(run_id, replicate, worker_id))
                .values(status="queued", lease_expires_at=None, worker_id=None)
            )
            refresh_run(session, run_id)
    except Exception as exc:  # the database is the thing that failed: the lease will expire
        log.warning("run %s: could not release after an error: %s", run_id, exc)
