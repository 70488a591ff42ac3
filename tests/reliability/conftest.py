"""Fixtures of the reliability tests: their own PostgreSQL and Redis servers, short leases.

The servers are started here from the installed binaries (``KERF_TEST_PG_BIN``,
``KERF_TEST_REDIS_BIN``) on free loopback ports, once per session, so that a test may
restart them; the machine's shared servers are never restarted.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from reliability_helpers import FAULT_SETTINGS, PostgresServer, RedisServer  # noqa: E402


@pytest.fixture(scope="session")
def own_redis(tmp_path_factory: pytest.TempPathFactory) -> Iterator[RedisServer]:
    server = RedisServer(tmp_path_factory.mktemp("redis"))
    server.start()
    yield server
    server.stop()


@pytest.fixture(scope="session")
def own_postgres() -> Iterator[PostgresServer]:
    # not under pytest's basetemp: that is 0700 root, and the cluster runs as postgres
    workdir = Path(tempfile.mkdtemp(prefix="kerf-rel-pg-"))
    server = PostgresServer(workdir)
    server.init()
    import db

    db.upgrade(server.url)
    yield server
    try:
        server.stop("immediate")
    except Exception:
        pass
    shutil.rmtree(workdir, ignore_errors=True)


@pytest.fixture
def fresh_scaleout(own_postgres: PostgresServer, own_redis: RedisServer, kerf_env, tmp_path):
    """Empty tables, empty Redis; this process's KERF_* settings point at both servers."""
    import redis
    from sqlalchemy import text

    from db.models import Base
    from db.session import make_engine

    engine = make_engine(own_postgres.url)
    with engine.begin() as conn:
        names = ", ".join(f'"{t.name}"' for t in Base.metadata.sorted_tables)
        conn.execute(text(f"TRUNCATE {names} RESTART IDENTITY CASCADE"))
    engine.dispose()
    client = redis.Redis.from_url(own_redis.url)
    client.flushall()
    client.close()
    values = {
        "database_url": own_postgres.url,
        "broker_url": own_redis.url,
        "data_dir": str(tmp_path / "kerf-data"),
        **FAULT_SETTINGS,
    }
    settings = kerf_env(**values)
    return settings, values
