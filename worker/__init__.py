"""Kerf worker: the Celery app, the run task, maintenance (lease reaper, schedules), supervisor.

``kerf worker`` is ``worker.cli_worker(argv)``: one ``celery worker --pool solo`` for the
configured broker, after bringing the database schema up to date. The equivalent command line::

    KERF_DATABASE_URL=... KERF_BROKER_URL=... \\
        celery -A worker.app:celery_app worker --pool solo --concurrency 1 -Q kerf -l INFO

``--beat`` adds the maintenance beat to this worker (use it on exactly one worker, or run
``celery -A worker.app:celery_app beat`` once; two beats are harmless, only wasteful).
"""

from __future__ import annotations

from collections.abc import Sequence


def worker_argv(
    extra: Sequence[str] = (), *, beat: bool = False, loglevel: str = "INFO"
) -> list[str]:
    """The ``celery worker`` arguments Kerf runs with (solo pool: never fork after Numba)."""
    from worker.app import TASK_QUEUE

    argv = [
        "worker",
        "--pool",
        "solo",
        "--concurrency",
        "1",
        "--queues",
        TASK_QUEUE,
        "--loglevel",
        loglevel,
        "--without-gossip",
        "--without-mingle",
    ]
    if beat:
        argv += ["--beat"]
    return argv + list(extra)


def cli_worker(argv: Sequence[str] | None = None, *, upgrade: bool = True) -> int:
    """Run one Celery worker in this process (blocks). ``argv``: extra ``celery worker`` options.

    Options understood here: ``--beat`` (also run the maintenance beat), ``--no-upgrade``.
    """
    args = list(argv or [])
    beat = "--beat" in args or "-B" in args
    args = [a for a in args if a not in ("--beat", "-B")]
    if "--no-upgrade" in args:
        args.remove("--no-upgrade")
        upgrade = False
    from db.settings import get_settings

    settings = get_settings()
    settings.ensure_data_dir()
    if upgrade:
        import db

        db.upgrade(settings.database_url)
    from worker.app import celery_app

    celery_app.worker_main(worker_argv(args, beat=beat))
    return 0


def cli_beat(argv: Sequence[str] | None = None) -> int:
    """Run the maintenance beat alone (``docker compose``'s ``beat`` service)."""
    from db.settings import get_settings
    from worker.app import celery_app

    get_settings().ensure_data_dir()
    celery_app.start(["beat", "--loglevel", "INFO", *list(argv or [])])
    return 0


__all__ = ["cli_beat", "cli_worker", "worker_argv"]
