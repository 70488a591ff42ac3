"""Access and caps: tokens (hashed, shown once, revocable, scoped), every route closed beyond
loopback but /health, CORS only for configured origins, secrets only from the environment;
caps against resource exhaustion with clear errors; no user-built path reaches the disk."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from reliability_helpers import KERF, REPO_ROOT, kerf_env, l4_study
from sqlalchemy import select
from sqlalchemy.orm import Session

from api import auth
from api.limits import MAX_BODY_BYTES
from api.main import create_app
from db.models import ApiToken


@pytest.fixture
def make_client(sqlite_url, kerf_env, tmp_path):
    apps = []

    def make(listen_host: str = "127.0.0.1", **overrides) -> TestClient:
        overrides.setdefault("broker_url", f"sqla+sqlite:///{tmp_path / 'broker.sqlite'}")
        settings = kerf_env(database_url=sqlite_url, **overrides)
        client = TestClient(create_app(settings, listen_host=listen_host))
        client.__enter__()
        apps.append(client)
        return client

    yield make
    for client in apps:
        client.__exit__(None, None, None)
        client.app.state.engine.dispose()


def bearer(raw: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {raw}"}


def test_every_route_but_health_needs_a_token_beyond_loopback(make_client) -> None:
    client = make_client("0.0.0.0", token_required="auto")
    schema = client.app.openapi()
    checked = 0
    for path, methods in schema["paths"].items():
        concrete = path.replace("{name}", "L9")
        for key in ("study_id", "run_id", "number", "schedule_id"):
            concrete = concrete.replace("{" + key + "}", "1")
        for method in methods:
            response = client.request(method.upper(), concrete, json={})
            if path in ("/health", "/api/v1/health"):
                assert response.status_code == 200, (method, path)
            else:
                assert response.status_code == 401, (method, path, response.status_code)
                assert response.headers["www-authenticate"] == "Bearer"
            checked += 1
    assert checked >= 20


def test_tokens_hashed_shown_once_revocable_and_read_cannot_write(make_client, tmp_path) -> None:
    client = make_client("0.0.0.0", token_required="auto")
    with Session(client.app.state.engine) as session:
        read = auth.create_token(session, "dashboard", "read")
        write = auth.create_token(session, "mes", "write")
        stored = session.scalars(select(ApiToken)).all()
    # hashed at rest: the raw token is nowhere in the database
    assert {t.token_hash for t in stored} == {
        hashlib.sha256(raw.encode()).hexdigest() for raw in (read, write)
    }
    db_bytes = Path(client.app.state.engine.url.database).read_bytes()
    assert read.encode() not in db_bytes and write.encode() not in db_bytes
    # the read token reads and cannot write, on every write route
    assert client.get("/api/v1/studies", headers=bearer(read)).status_code == 200
    created = client.post("/api/v1/studies", json=l4_study(), headers=bearer(write))
    assert created.status_code == 201, created.text
    study_id = created.json()["id"]
    for method, path, body in [
        ("POST", "/api/v1/studies", l4_study()),
        ("PUT", f"/api/v1/studies/{study_id}/runs/1/observations", {"values": [1.0]}),
        ("POST", f"/api/v1/studies/{study_id}/launch", None),
        ("POST", f"/api/v1/studies/{study_id}/cancel", None),
        ("POST", f"/api/v1/studies/{study_id}/confirm", None),
        ("POST", "/api/v1/schedules", {"cron": "0 2 * * *", "template": l4_study()}),
        ("PATCH", "/api/v1/schedules/1", {"enabled": False}),
    ]:
        response = client.request(method, path, json=body, headers=bearer(read))
        assert response.status_code == 403, (method, path, response.text)
    # revoked: refused at once
    with Session(client.app.state.engine) as session:
        assert auth.revoke_token(session, "mes") == 1
    assert client.get("/api/v1/studies", headers=bearer(write)).status_code == 401


def test_token_cli_shows_the_token_once(tmp_path) -> None:
    env = kerf_env(data_dir=tmp_path / "data")
    created = subprocess.run(
        [str(KERF), "token", "create", "robot", "--scope", "read"],
        env=env, capture_output=True, text=True, timeout=120, check=True,
    )  # fmt: skip
    raw = created.stdout.strip()
    assert raw.startswith("kerf_") and "shown only once" in created.stderr
    listed = subprocess.run(
        [str(KERF), "token", "list"], env=env, capture_output=True, text=True, timeout=120
    )
    assert "robot" in listed.stdout and raw not in listed.stdout + listed.stderr
    revoked = subprocess.run(
        [str(KERF), "token", "revoke", "robot"], env=env, capture_output=True, text=True,
        timeout=120,
    )  # fmt: skip
    assert revoked.returncode == 0, revoked.stderr
    listed = subprocess.run(
        [str(KERF), "token", "list"], env=env, capture_output=True, text=True, timeout=120
    )
    assert "revoked" in listed.stdout


def test_cors_only_for_configured_origins(make_client) -> None:
    client = make_client(cors_origins="https://mes.example.com")
    ok = client.get("/api/v1/arrays", headers={"Origin": "https://mes.example.com"})
    assert ok.headers.get("access-control-allow-origin") == "https://mes.example.com"
    other = client.get("/api/v1/arrays", headers={"Origin": "https://evil.example.com"})
    assert "access-control-allow-origin" not in other.headers
    preflight = client.options(
        "/api/v1/studies",
        headers={"Origin": "https://evil.example.com", "Access-Control-Request-Method": "POST"},
    )
    assert preflight.status_code == 400
    assert "access-control-allow-origin" not in preflight.headers


def test_secrets_only_from_the_environment() -> None:
    """No password in the code or the shipped config; settings read no file (no .env)."""
    from db.settings import Settings

    assert Settings.model_config.get("env_file") in (None, ())
    assert Settings.model_config.get("secrets_dir") is None
    pattern = r"(postgres(ql)?(\+psycopg)?|redis)://[^@/\s\"']+:[^@/\s\"']+@"
    found = subprocess.run(
        ["grep", "-rEn", pattern, "api", "db", "worker", "solver", "doe", "web", "pyproject.toml"],
        cwd=REPO_ROOT, capture_output=True, text=True,
    )  # fmt: skip
    assert found.stdout == "", found.stdout


def test_health_redacts_credentials(make_client, tmp_path) -> None:
    client = make_client(broker_url="redis://kerf:s3cret@127.0.0.1:1/0")
    body = client.get("/health").json()
    assert "s3cret" not in json.dumps(body)


# --- caps --------------------------------------------------------------------------------


def test_body_size_cap(make_client) -> None:
    client = make_client()
    big = {"name": "x" * (MAX_BODY_BYTES + 10)}
    response = client.post("/api/v1/studies", json=big)
    assert response.status_code == 413 and "limit" in response.json()["detail"]

    def chunks():
        yield b'{"name": "'
        for _ in range(MAX_BODY_BYTES // 65536 + 2):
            yield b"y" * 65536
        yield b'"}'

    chunked = client.post(
        "/api/v1/studies", content=chunks(), headers={"Content-Type": "application/json"}
    )
    assert chunked.status_code == 413


def test_deeply_nested_body_is_a_clear_error(make_client) -> None:
    client = make_client()
    body = '{"name": "deep", "factors": [], "scene": ' + "[" * 50_000 + "]" * 50_000 + "}"
    response = client.post(
        "/api/v1/studies", content=body, headers={"Content-Type": "application/json"}
    )
    assert 400 <= response.status_code < 500, response.text[:300]


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"resolution": {"particles_per_chip": 100}, "cut": {"length_mm": 20.0}}, "resolution"),
        ({"cut": {"length_mm": 1000.0}}, "cut.length_mm"),
        ({"resolution": {"particles_per_chip": 10_000}}, "resolution.particles_per_chip"),
    ],
)
def test_particle_and_cut_length_caps(make_client, change, field) -> None:
    client = make_client(max_particles=50_000)
    body = l4_study()
    body["scene"] = change
    response = client.post("/api/v1/studies", json=body)
    assert response.status_code == 422, response.text
    assert field in response.json()["detail"]


def test_runs_per_study_cap(make_client) -> None:
    client = make_client(max_runs_per_study=10)
    body = l4_study()
    body["replicates"] = 3  # 4 runs x 3 replicates = 12 > 10
    response = client.post("/api/v1/studies", json=body)
    assert response.status_code == 422 and "replicates" in response.json()["detail"]
    assert client.get("/api/v1/studies?limit=100000").status_code == 422


def test_observation_magnitude_cap(make_client) -> None:
    client = make_client()
    body = {
        "name": "m",
        "array": "L4",
        "mode": "measured",
        "factors": [{"name": n, "levels": [1, 2]} for n in "AB"],
        "response": {"output": "y", "characteristic": "larger_is_better"},
    }
    study = client.post("/api/v1/studies", json=body).json()
    for value in (1e200, 1e-200, -1e300):
        response = client.put(
            f"/api/v1/studies/{study['id']}/runs/1/observations", json={"values": [value]}
        )
        assert response.status_code == 422 and "magnitude" in response.json()["detail"]


def test_no_user_path_reaches_the_file_system(make_client) -> None:
    client = make_client()
    for path in (
        "/static/../../../etc/passwd",
        "/static/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
        "/api/v1/materials/..%2F..%2F..%2Fetc%2Fpasswd",
        "/api/v1/arrays/..%2F..%2Fpyproject.toml",
        "/api/v1/runs/1/snapshot.png?field=../../../../etc/passwd",
    ):
        response = client.get(path)
        assert response.status_code in (400, 404, 422), (path, response.status_code)
        assert "root:" not in response.text
    body = l4_study()
    body["scene"] = {**body["scene"], "material": "../../../../etc/passwd"}
    response = client.post("/api/v1/studies", json=body)
    assert response.status_code == 422 and "material" in response.json()["detail"]


def test_load_generator_refuses_non_loopback() -> None:
    done = subprocess.run(
        [sys.executable, str(REPO_ROOT / "bench" / "load.py"), "--url", "http://10.1.2.3:8000"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode != 0 and "loopback" in done.stderr
