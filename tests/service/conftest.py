"""The two deployments the service tests run on.

``stack`` is parametrised: ``embedded`` (SQLite + kombu's SQLAlchemy transport on SQLite) and
``scaleout`` (PostgreSQL + Redis). It returns the ``Settings`` the test, and any worker process
it starts, use.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from db.settings import Settings


def make_stack(kind: str, request: pytest.FixtureRequest, tmp_path: Path, **overrides) -> Settings:
    kerf_env = request.getfixturevalue("kerf_env")
    if kind == "embedded":
        url = request.getfixturevalue("sqlite_url")
        broker = f"sqla+sqlite:///{tmp_path / 'broker.sqlite'}"
    else:
        url = request.getfixturevalue("pg_url")
        broker = request.getfixturevalue("redis_url")
    return kerf_env(database_url=url, broker_url=broker, **overrides)


@pytest.fixture(params=["embedded", "scaleout"])
def stack(request: pytest.FixtureRequest, tmp_path: Path) -> Settings:
    return make_stack(request.param, request, tmp_path)


@pytest.fixture
def scaleout(request: pytest.FixtureRequest, tmp_path: Path):
    """``scaleout(**settings)``: PostgreSQL + Redis with these settings overridden."""
    return lambda **overrides: make_stack("scaleout", request, tmp_path, **overrides)


@pytest.fixture
def embedded(request: pytest.FixtureRequest, tmp_path: Path):
    """``embedded(**settings)``: SQLite + the SQLAlchemy broker with these settings."""
    return lambda **overrides: make_stack("embedded", request, tmp_path, **overrides)


def queued_messages(settings: Settings, queue: str = "kerf") -> int:
    """How many messages wait in ``queue`` on the settings' broker (read from the broker)."""
    if settings.broker_is_redis:
        import redis

        client = redis.Redis.from_url(settings.broker_url)
        try:
            return int(client.llen(queue))
        finally:
            client.close()
    from sqlalchemy import create_engine, inspect, text

    engine = create_engine(settings.broker_url.removeprefix("sqla+"))
    try:
        if "kombu_message" not in inspect(engine).get_table_names():
            return 0
        with engine.connect() as conn:
            return int(
                conn.scalar(
                    text(
                        "SELECT count(*) FROM kombu_message m JOIN kombu_queue q"
                        " ON m.queue_id = q.id WHERE q.name = :q AND m.visible"
                    ),
                    {"q": queue},
                )
            )
    finally:
        engine.dispose()
