"""Kerf's settings: one pydantic-settings class, every field overridable by a ``KERF_`` variable.

The embedded default needs no server: a SQLite database and kombu's SQLAlchemy transport on a
second SQLite file, both under ``data_dir``. Scale-out is configuration only: point
``KERF_DATABASE_URL`` at PostgreSQL and ``KERF_BROKER_URL`` at Redis.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="KERF_", extra="ignore")

    data_dir: Path = Path("./kerf-data")
    database_url: str = ""  # empty: sqlite:///<data_dir>/kerf.sqlite
    broker_url: str = ""  # empty: sqla+sqlite:///<data_dir>/broker.sqlite
    result_backend: str | None = None  # tasks write their results to the database themselves

    max_particles: int = 400_000
    max_runs_per_study: int = 500
    # A running task renews its lease every heartbeat_seconds; a run whose lease is older than
    # lease_seconds belongs to a dead worker and the reaper returns it to the queue.
    lease_seconds: float = 60.0
    heartbeat_seconds: float = 10.0
    max_attempts: int = 3  # worker losses before a run is failed with "worker lost N times"
    maintenance_seconds: float = 20.0  # beat period of the reaper + schedule firing
    # A run queued this long and never claimed has its message sent again: kombu's virtual
    # transports lose a message taken by a worker killed before it claimed the run. Duplicates
    # are harmless (the claim takes one), so this only needs to exceed a typical queue wait.
    resend_queued_after_s: float = 1800.0
    retry_backoff_max_s: float = 120.0
    progress_min_interval_s: float = 1.0  # throttle of progress writes from the solver callback
    # Redis/SQS visibility timeout: longer than the longest run, so a healthy run is never
    # re-delivered while it is still working (the lease covers dead workers).
    visibility_timeout_s: int = 12 * 3600

    workers: int = 1  # embedded worker processes started by `kerf serve`
    cors_origins: Annotated[list[str], NoDecode] = Field(default_factory=list)
    token_required: Literal["auto", "true", "false"] = "auto"

    @field_validator("cors_origins", mode="before")
    @classmethod
    def _split_origins(cls, value: object) -> object:
        if isinstance(value, str):
            return [o.strip() for o in value.split(",") if o.strip()]
        return value

    @field_validator("token_required", mode="before")
    @classmethod
    def _normalise_token_required(cls, value: object) -> object:
        if isinstance(value, bool):
            return "true" if value else "false"
        if isinstance(value, str):
            v = value.strip().lower()
            return {"1": "true", "yes": "true", "0": "false", "no": "false"}.get(v, v)
        return value

    @model_validator(mode="after")
    def _fill_defaults(self) -> Settings:
        self.data_dir = self.data_dir.expanduser().resolve()
        if not self.database_url:
            self.database_url = f"sqlite:///{self.data_dir / 'kerf.sqlite'}"
        if not self.broker_url:
            self.broker_url = f"sqla+sqlite:///{self.data_dir / 'broker.sqlite'}"
        return self

    def ensure_data_dir(self) -> Path:
        self.data_dir.mkdir(parents=True, exist_ok=True)
        return self.data_dir

    @property
    def broker_is_redis(self) -> bool:
        return self.broker_url.startswith(("redis://", "rediss://", "redis+socket://"))


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    """The process's settings, read once from the environment (``reset_settings()`` in tests)."""
    return Settings()


def reset_settings() -> None:
    """Forget the cached settings so the next ``get_settings()`` reads the environment again."""
    get_settings.cache_clear()
