"""Shared dependencies of the routes: the settings, a database session, the caller's token."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated

from fastapi import Depends, Path, Request
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer
from sqlalchemy.orm import Session

from api import auth
from api.errors import ApiError
from db.settings import Settings

_bearer = HTTPBearer(auto_error=False, description="a token from `kerf token create NAME`")


def get_settings(request: Request) -> Settings:
    return request.app.state.settings


def get_session(request: Request) -> Iterator[Session]:
    session: Session = request.app.state.sessionmaker()
    try:
        yield session
    except BaseException:
        session.rollback()
        raise
    finally:
        session.close()


SettingsDep = Annotated[Settings, Depends(get_settings)]
SessionDep = Annotated[Session, Depends(get_session)]
Credentials = Annotated[HTTPAuthorizationCredentials | None, Depends(_bearer)]


def _caller(request: Request, session: Session, credentials: HTTPAuthorizationCredentials | None):
    if credentials is None:
        if request.app.state.token_required:
            raise ApiError(
                401, "Authorization: a bearer token is required (kerf token create NAME)"
            )
        return None
    token = auth.lookup(session, credentials.credentials)
    if token is None:
        raise ApiError(401, "Authorization: unknown or revoked token")
    return token


def require_read(request: Request, session: SessionDep, credentials: Credentials):
    """Any valid token (or none where tokens are not required) may read."""
    return _caller(request, session, credentials)


def require_write(request: Request, session: SessionDep, credentials: Credentials):
    """Writing needs a token of scope ``write`` (or none where tokens are not required)."""
    token = _caller(request, session, credentials)
    if token is not None and token.scope != "write":
        raise ApiError(403, f"Authorization: token '{token.name}' has scope read; this needs write")
    return token


ReadAccess = Depends(require_read)
WriteAccess = Depends(require_write)
WriteToken = Annotated[object, Depends(require_write)]


def caller_name(token) -> str | None:
    return None if token is None else token.name


# ids are 32-bit integers in both databases: a larger number is a 422, not a driver overflow
MAX_ID = 2_147_483_647
StudyId = Annotated[int, Path(ge=1, le=MAX_ID, description="study id")]
RunId = Annotated[int, Path(ge=1, le=MAX_ID, description="run id")]
RunNumber = Annotated[int, Path(ge=1, le=MAX_ID, description="1-based run number")]
ScheduleId = Annotated[int, Path(ge=1, le=MAX_ID, description="schedule id")]
