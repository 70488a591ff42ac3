"""Settings: KERF_ variables, the embedded defaults under the data directory, resettable."""

from __future__ import annotations

from pathlib import Path

import pytest

from db.settings import Settings, get_settings, reset_settings
from worker.app import celery_config


def test_embedded_defaults_live_in_the_data_dir(tmp_path: Path) -> None:
    s = Settings(data_dir=tmp_path / "d")
    assert s.database_url == f"sqlite:///{tmp_path / 'd' / 'kerf.sqlite'}"
    assert s.broker_url == f"sqla+sqlite:///{tmp_path / 'd' / 'broker.sqlite'}"
    assert s.result_backend is None and s.workers == 1 and s.token_required == "auto"


def test_environment_overrides_and_reset(monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:
    monkeypatch.setenv("KERF_DATA_DIR", str(tmp_path))
    monkeypatch.setenv("KERF_BROKER_URL", "redis://h:6379/3")
    monkeypatch.setenv("KERF_LEASE_SECONDS", "5")
    monkeypatch.setenv("KERF_CORS_ORIGINS", "http://a.example, http://b.example")
    monkeypatch.setenv("KERF_TOKEN_REQUIRED", "1")
    reset_settings()
    try:
        s = get_settings()
        assert get_settings() is s  # cached
        assert s.broker_url == "redis://h:6379/3" and s.lease_seconds == 5.0
        assert s.cors_origins == ["http://a.example", "http://b.example"]
        assert s.token_required == "true"
        monkeypatch.setenv("KERF_LEASE_SECONDS", "7")
        reset_settings()
        assert get_settings().lease_seconds == 7.0
    finally:
        monkeypatch.undo()
        reset_settings()


def test_celery_delivery_settings(tmp_path: Path) -> None:
    redis_conf = celery_config(Settings(data_dir=tmp_path, broker_url="redis://h/0"))
    assert redis_conf["task_acks_late"] and redis_conf["task_reject_on_worker_lost"]
    assert redis_conf["worker_prefetch_multiplier"] == 1
    assert redis_conf["accept_content"] == ["json"] and redis_conf["task_serializer"] == "json"
    # longer than any run: a healthy run is never redelivered while it works
    assert redis_conf["broker_transport_options"]["visibility_timeout"] >= 6 * 3600
    lite = celery_config(Settings(data_dir=tmp_path))
    assert lite["broker_url"].startswith("sqla+sqlite:///")
    assert lite["beat_schedule"]["kerf-maintenance"]["task"] == "kerf.maintenance"
