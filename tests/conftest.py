"""Shared fixtures: real PostgreSQL and Redis (``tests/run.sh`` exports where they are).

Without ``KERF_TEST_DATABASE_URL`` / ``KERF_TEST_REDIS_URL`` (a bare ``pytest``) the machine's
own servers are used: ``postgresql+psycopg://postgres@127.0.0.1:5432/kerf_test`` (created if
missing) and ``redis://127.0.0.1:6379/7``. A test that needs one that does not answer fails;
it is never replaced by a mock.

Fixtures (stable, the API tests use them too):

- ``sqlite_url``: a fresh migrated SQLite database file in ``tmp_path``.
- ``pg_url``: the PostgreSQL test database, migrated to head and emptied before the test.
- ``redis_url``: the Redis test database, flushed before the test.
- ``db_url``: parametrised over ``sqlite`` and ``postgres`` (a test runs once on each).
- ``kerf_env``: a function ``kerf_env(database_url=..., broker_url=..., **settings)`` that sets
  ``KERF_*`` variables for the test, resets the cached settings, engines and Celery app, and
  undoes it all afterwards. Returns the new ``Settings``.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

DEFAULT_TEST_DATABASE_URL = "postgresql+psycopg://postgres@127.0.0.1:5432/kerf_test"
DEFAULT_TEST_REDIS_URL = "redis://127.0.0.1:6379/7"

REPO_ROOT = Path(__file__).resolve().parent.parent

# Settings the test session must not inherit from the developer's shell.
for _name in [n for n in os.environ if n.startswith("KERF_") and not n.startswith("KERF_TEST_")]:
    del os.environ[_name]
os.environ.setdefault("NUMBA_CACHE_DIR", str(REPO_ROOT / ".venv" / "numba-cache"))


def test_database_url() -> str:
    return os.environ.get("KERF_TEST_DATABASE_URL") or DEFAULT_TEST_DATABASE_URL


def test_redis_url() -> str:
    return os.environ.get("KERF_TEST_REDIS_URL") or DEFAULT_TEST_REDIS_URL


def _ensure_pg_database(url: str) -> None:
    from sqlalchemy import create_engine, text
    from sqlalchemy.engine import make_url

    target = make_url(url)
    admin = create_engine(target.set(database="postgres"), isolation_level="AUTOCOMMIT")
    try:
        with admin.connect() as conn:
            exists = conn.scalar(
                text("SELECT 1 FROM pg_database WHERE datname = :n"), {"n": target.database}
            )
            if not exists:
                conn.execute(text(f'CREATE DATABASE "{target.database}"'))
    finally:
        admin.dispose()


def _reset_process_state() -> None:
    from db.session import dispose_engines
    from db.settings import reset_settings

    reset_settings()
    dispose_engines()
    try:
        from worker.app import configure
    except ImportError:  # worker not importable: nothing to reset
        return
    configure()


@pytest.fixture(scope="session")
def _pg_migrated() -> str:
    import db

    url = test_database_url()
    try:
        _ensure_pg_database(url)
    except Exception as exc:  # a real server is required: fail loudly, do not skip
        pytest.fail(f"PostgreSQL at {url} does not answer: {exc}")
    db.upgrade(url)
    return url


def truncate_all(url: str) -> None:
    """Empty every Kerf table (keeps the schema and ``alembic_version``)."""
    from sqlalchemy import text

    from db.models import Base
    from db.session import make_engine

    engine = make_engine(url)
    try:
        with engine.begin() as conn:
            names = ", ".join(f'"{t.name}"' for t in Base.metadata.sorted_tables)
            if conn.dialect.name == "postgresql":
                conn.execute(text(f"TRUNCATE {names} RESTART IDENTITY CASCADE"))
            else:
                for table in reversed(Base.metadata.sorted_tables):
                    conn.execute(table.delete())
    finally:
        engine.dispose()


@pytest.fixture
def pg_url(_pg_migrated: str) -> Iterator[str]:
    """The migrated PostgreSQL test database, emptied before the test."""
    truncate_all(_pg_migrated)
    yield _pg_migrated
    from db.session import dispose_engines

    dispose_engines()


@pytest.fixture
def sqlite_url(tmp_path: Path) -> Iterator[str]:
    """A fresh SQLite database file, migrated to head."""
    import db

    url = f"sqlite:///{tmp_path / 'kerf.sqlite'}"
    db.upgrade(url)
    yield url
    from db.session import dispose_engines

    dispose_engines()


@pytest.fixture(params=["sqlite", "postgres"])
def db_url(request: pytest.FixtureRequest) -> str:
    """Each test using it runs twice: on SQLite and on PostgreSQL."""
    if request.param == "sqlite":
        return request.getfixturevalue("sqlite_url")
    return request.getfixturevalue("pg_url")


@pytest.fixture
def redis_url() -> str:
    """The Redis test database, flushed before the test."""
    import redis

    url = test_redis_url()
    client = redis.Redis.from_url(url)
    try:
        client.flushdb()
    except redis.exceptions.ConnectionError as exc:
        pytest.fail(f"Redis at {url} does not answer: {exc}")
    finally:
        client.close()
    return url


@pytest.fixture
def kerf_env(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> Iterator[Callable[..., object]]:
    """Set ``KERF_*`` settings for this test (and the worker subprocesses it starts)."""

    def apply(**values: object) -> object:
        from db.settings import get_settings

        values.setdefault("data_dir", str(tmp_path / "kerf-data"))
        for key, value in values.items():
            monkeypatch.setenv(f"KERF_{key.upper()}", str(value))
        _reset_process_state()
        return get_settings()

    yield apply
    monkeypatch.undo()
    _reset_process_state()
