"""Reachability of the database and the broker, for `/health`."""

from __future__ import annotations

from typing import Any

from kombu import Connection
from sqlalchemy import create_engine, text
from sqlalchemy.engine import Engine

import api
from db.settings import Settings


def _redact(url: str) -> str:
    if "@" in url and "://" in url:
        scheme, rest = url.split("://", 1)
        return f"{scheme}://***@{rest.rsplit('@', 1)[1]}"
    return url


def database(engine: Engine) -> dict[str, Any]:
    try:
        with engine.connect() as conn:
            conn.execute(text("SELECT 1"))
        return {"ok": True, "url": _redact(str(engine.url))}
    except Exception as exc:  # reachability is the answer, not an error of this request
        return {"ok": False, "url": _redact(str(engine.url)), "error": str(exc)[:300]}


def broker(url: str) -> dict[str, Any]:
    try:
        if url.startswith("sqla+"):
            # kombu's SQLAlchemy transport "connects" without touching its database: ask it
            engine = create_engine(url.removeprefix("sqla+"))
            try:
                with engine.connect() as conn:
                    conn.execute(text("SELECT 1"))
            finally:
                engine.dispose()
        else:
            with Connection(url, connect_timeout=3) as conn:
                conn.ensure_connection(max_retries=1, timeout=3)
        return {"ok": True, "url": _redact(url)}
    except Exception as exc:
        return {"ok": False, "url": _redact(url), "error": str(exc)[:300]}


def check(engine: Engine, settings: Settings) -> dict[str, Any]:
    db_state = database(engine)
    broker_state = broker(settings.broker_url)
    ok = db_state["ok"] and broker_state["ok"]
    return {
        "status": "ok" if ok else "degraded",
        "version": api.__version__,
        "database": db_state,
        "broker": broker_state,
    }
