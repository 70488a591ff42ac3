"""Fixtures of the API tests: the real app on a fresh SQLite file and on PostgreSQL.

The app and the worker's service functions must see the same database, so each client also
points the process-wide settings (``KERF_*``) at it; the PostgreSQL database is created for
this test session alone (row counts before/after stay exact while other suites use the
shared test database) and dropped at the end. ``sqlite_url`` and ``kerf_env`` come from
tests/conftest.py.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator
from pathlib import Path

import kombu.pools
import pytest
from fastapi.testclient import TestClient
from sqlalchemy import create_engine, text
from sqlalchemy.engine import make_url

import db
from api.main import create_app
from db import session as db_session
from db.models import Base
from db.settings import Settings

DEFAULT_PG = "postgresql+psycopg://postgres@127.0.0.1:5432/kerf_test"


@pytest.fixture(scope="session")
def postgres_url() -> Iterator[str]:
    # the same server as tests/conftest.py (a real one: a test that cannot reach it fails)
    url = make_url(os.environ.get("KERF_TEST_DATABASE_URL") or DEFAULT_PG)
    name = f"kerf_api_{uuid.uuid4().hex[:10]}"
    admin = create_engine(url.set(database="postgres"), isolation_level="AUTOCOMMIT")
    try:
        with admin.connect() as conn:
            conn.execute(text(f'CREATE DATABASE "{name}"'))
    except Exception as exc:
        pytest.fail(f"PostgreSQL at {url} does not answer: {exc}")
    test_url = url.set(database=name).render_as_string(hide_password=False)
    db.upgrade(test_url)
    try:
        yield test_url
    finally:
        db_session.dispose_engines()
        with admin.connect() as conn:
            conn.execute(text(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)'))
        admin.dispose()


def empty(url: str) -> None:
    """Empty every table of this session's own PostgreSQL database."""
    engine = create_engine(url)
    names = ", ".join(f'"{t.name}"' for t in Base.metadata.sorted_tables)
    with engine.begin() as conn:
        conn.execute(text(f"TRUNCATE {names} RESTART IDENTITY CASCADE"))
    engine.dispose()


@pytest.fixture(params=["sqlite", "postgres"])
def backend(request: pytest.FixtureRequest) -> str:
    """The database URL of the parametrised back end (each test runs on both)."""
    if request.param == "postgres":
        url = request.getfixturevalue("postgres_url")
        empty(url)
        return url
    return request.getfixturevalue("sqlite_url")


@pytest.fixture
def make_settings(kerf_env, tmp_path: Path):
    """``make_settings(database_url, **overrides)``: process-wide ``KERF_*`` settings for the
    test (the worker's service functions read them too), with the SQLite broker in tmp_path."""

    def apply(database_url: str, **overrides: object) -> Settings:
        values = {
            "database_url": database_url,
            "broker_url": f"sqla+sqlite:///{tmp_path / 'broker.sqlite'}",
            "token_required": "false",
            **overrides,
        }
        settings = kerf_env(**values)
        # kerf_env's Celery reconfiguration closes kombu's process-wide connection pool but
        # leaves it registered; a second test on the same broker URL would get that closed pool
        kombu.pools.reset()
        return settings

    return apply


@pytest.fixture
def settings(backend: str, make_settings) -> Settings:
    return make_settings(backend)


@pytest.fixture
def client(settings: Settings) -> Iterator[TestClient]:
    app = create_app(settings)
    with TestClient(app) as test_client:
        yield test_client
    app.state.engine.dispose()


@pytest.fixture
def engine(client: TestClient):
    return client.app.state.engine
