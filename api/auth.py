"""Bearer tokens: created by `kerf token create NAME`, stored as SHA-256 hashes (db.models.ApiToken).

The raw token is printed once at creation and never stored: a stolen database gives no usable
token. Revoking keeps the row (with ``revoked_at``) so the name stays in the audit trail.
"""

from __future__ import annotations

import hashlib
import ipaddress
import secrets
from datetime import UTC, datetime, timedelta

from sqlalchemy import select
from sqlalchemy.orm import Session

from api.errors import ApiError
from db.models import ApiToken

SCOPES = ("read", "write")
PREFIX = "kerf_"


def hash_token(raw: str) -> str:
    return hashlib.sha256(raw.encode("utf-8")).hexdigest()


def is_loopback(host: str | None) -> bool:
    if host is None:
        return True
    host = host.strip("[]")
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def token_required(setting: str, listen_host: str | None) -> bool:
    """``KERF_TOKEN_REQUIRED``: true, false, or auto (required when listening beyond loopback)."""
    if setting == "true":
        return True
    if setting == "false":
        return False
    return not is_loopback(listen_host)


def create_token(session: Session, name: str, scope: str = "write") -> str:
    """Store a new token's hash; return the raw token (shown once)."""
    if scope not in SCOPES:
        raise ApiError(422, f"scope: must be one of {', '.join(SCOPES)}, not {scope!r}")
    name = name.strip()
    if not name or len(name) > 200:
        raise ApiError(422, "name: must be 1 to 200 characters")
    existing = session.scalar(
        select(ApiToken).where(ApiToken.name == name, ApiToken.revoked_at.is_(None))
    )
    if existing is not None:
        raise ApiError(409, f"name: a token named {name!r} exists; revoke it first")
    raw = PREFIX + secrets.token_urlsafe(32)
    session.add(ApiToken(name=name, scope=scope, token_hash=hash_token(raw)))
    session.commit()
    return raw


def list_tokens(session: Session) -> list[dict]:
    rows = session.scalars(select(ApiToken).order_by(ApiToken.created_at, ApiToken.id))
    return [
        {
            "name": t.name,
            "scope": t.scope,
            "created_at": t.created_at,
            "last_used_at": t.last_used_at,
            "revoked_at": t.revoked_at,
        }
        for t in rows
    ]


def revoke_token(session: Session, name: str) -> int:
    """Revoke every live token of that name; return how many."""
    rows = list(
        session.scalars(
            select(ApiToken).where(ApiToken.name == name, ApiToken.revoked_at.is_(None))
        )
    )
    now = datetime.now(UTC)
    for row in rows:
        row.revoked_at = now
    session.commit()
    return len(rows)


LAST_USED_RESOLUTION = timedelta(minutes=1)  # at most one write per token per minute


def lookup(session: Session, raw: str) -> ApiToken | None:
    """The live token with that raw value, or None; notes when it was last used."""
    token = session.scalar(select(ApiToken).where(ApiToken.token_hash == hash_token(raw)))
    if token is None or token.revoked_at is not None:
        return None
    now = datetime.now(UTC)
    if token.last_used_at is None or now - token.last_used_at > LAST_USED_RESOLUTION:
        token.last_used_at = now
        session.commit()
    return token
