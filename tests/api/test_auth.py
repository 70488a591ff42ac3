"""Bearer tokens: required beyond loopback, scoped, hashed at rest, revocable; /health open."""

from __future__ import annotations

import hashlib

import pytest
from api_cases import study_body
from fastapi.testclient import TestClient
from sqlalchemy import select
from sqlalchemy.orm import Session

from api import auth
from api.main import create_app
from db.models import ApiToken


@pytest.fixture
def open_app(sqlite_url, make_settings):
    """An app listening on all interfaces with KERF_TOKEN_REQUIRED=auto."""
    settings = make_settings(sqlite_url, token_required="auto")
    app = create_app(settings, listen_host="0.0.0.0")
    with TestClient(app) as client:
        yield client


def new_token(client: TestClient, name: str, scope: str) -> str:
    with Session(client.app.state.engine) as session:
        return auth.create_token(session, name, scope)


def bearer(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


def test_loopback_needs_no_token(sqlite_url, make_settings):
    settings = make_settings(sqlite_url, token_required="auto")
    with TestClient(create_app(settings, listen_host="127.0.0.1")) as client:
        assert client.app.state.token_required is False
        assert client.get("/api/v1/studies").status_code == 200
        assert client.post("/api/v1/studies", json=study_body()).status_code == 201


@pytest.mark.parametrize(
    ("setting", "host", "required"),
    [
        ("auto", "0.0.0.0", True),
        ("auto", "192.168.1.20", True),
        ("auto", "::", True),
        ("auto", "127.0.0.1", False),
        ("auto", "::1", False),
        ("auto", "localhost", False),
        ("true", "127.0.0.1", True),
        ("false", "0.0.0.0", False),
    ],
)
def test_when_tokens_are_required(setting, host, required):
    assert auth.token_required(setting, host) is required


def test_beyond_loopback_a_token_is_required(open_app):
    assert open_app.get("/health").status_code == 200  # always open
    assert open_app.get("/api/v1/health").status_code == 200
    # the dashboard itself loads, so that it can ask for a token when the API answers 401
    assert open_app.get("/").status_code == 200
    assert open_app.get("/static/api.js").status_code == 200
    for method, path in [
        ("GET", "/api/v1/studies"),
        ("GET", "/api/v1/arrays"),
        ("POST", "/api/v1/studies"),
        ("GET", "/api/v1/schedules"),
    ]:
        response = open_app.request(method, path, json=study_body())
        assert response.status_code == 401, path
        assert "token" in response.json()["detail"]
        assert response.headers["www-authenticate"] == "Bearer"
    response = open_app.get("/api/v1/studies", headers=bearer("kerf_not-a-real-token"))
    assert response.status_code == 401


def test_read_scope_cannot_write(open_app):
    read = new_token(open_app, "dashboard", "read")
    write = new_token(open_app, "mes", "write")
    assert open_app.get("/api/v1/studies", headers=bearer(read)).status_code == 200
    denied = open_app.post("/api/v1/studies", json=study_body(), headers=bearer(read))
    assert denied.status_code == 403
    assert "scope read" in denied.json()["detail"]
    created = open_app.post("/api/v1/studies", json=study_body(), headers=bearer(write))
    assert created.status_code == 201
    study_id = created.json()["id"]
    put = open_app.put(
        f"/api/v1/studies/{study_id}/runs/1/observations",
        json={"values": [1.0, 2.0]},
        headers=bearer(read),
    )
    assert put.status_code == 403
    put = open_app.put(
        f"/api/v1/studies/{study_id}/runs/1/observations",
        json={"values": [1.0, 2.0]},
        headers=bearer(write),
    )
    assert put.status_code == 200
    assert put.json()["observations"][0]["by"] == "mes"  # who entered it


def test_tokens_are_hashed_at_rest_and_revocable(open_app):
    raw = new_token(open_app, "robot", "write")
    assert raw.startswith("kerf_") and len(raw) > 40
    with Session(open_app.app.state.engine) as session:
        rows = session.scalars(select(ApiToken)).all()
        assert len(rows) == 1
        stored = rows[0]
        assert stored.token_hash == hashlib.sha256(raw.encode()).hexdigest()
        assert raw not in (stored.token_hash, stored.name, stored.note or "")
        listed = auth.list_tokens(session)
        assert listed[0]["name"] == "robot" and "token_hash" not in listed[0]
    assert open_app.get("/api/v1/studies", headers=bearer(raw)).status_code == 200
    with Session(open_app.app.state.engine) as session:
        assert session.scalars(select(ApiToken)).one().last_used_at is not None
        assert auth.revoke_token(session, "robot") == 1
    assert open_app.get("/api/v1/studies", headers=bearer(raw)).status_code == 401
    with Session(open_app.app.state.engine) as session:
        assert auth.revoke_token(session, "robot") == 0


def test_token_names_and_scopes_are_checked(open_app):
    from api.errors import ApiError

    new_token(open_app, "twice", "read")
    with Session(open_app.app.state.engine) as session:
        with pytest.raises(ApiError, match="exists"):
            auth.create_token(session, "twice", "write")
        with pytest.raises(ApiError, match="scope"):
            auth.create_token(session, "admin", "root")


def test_cors_only_for_configured_origins(sqlite_url, make_settings):
    settings = make_settings(sqlite_url, cors_origins="https://mes.example.com")
    with TestClient(create_app(settings)) as client:
        allowed = client.get("/api/v1/arrays", headers={"Origin": "https://mes.example.com"})
        assert allowed.headers.get("access-control-allow-origin") == "https://mes.example.com"
        other = client.get("/api/v1/arrays", headers={"Origin": "https://evil.example.com"})
        assert "access-control-allow-origin" not in other.headers
        preflight = client.options(
            "/api/v1/studies",
            headers={
                "Origin": "https://evil.example.com",
                "Access-Control-Request-Method": "POST",
            },
        )
        assert preflight.status_code == 400


def test_no_cors_without_configured_origins(client):
    response = client.get("/api/v1/arrays", headers={"Origin": "https://mes.example.com"})
    assert response.status_code == 200
    assert "access-control-allow-origin" not in response.headers
