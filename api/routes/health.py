"""`GET /health`: always open, says whether the database and the broker answer."""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse

from api.services import health

router = APIRouter(tags=["health"])


@router.get("/health", summary="Liveness, with database and broker reachability")
def get_health(request: Request) -> JSONResponse:
    body = health.check(request.app.state.engine, request.app.state.settings)
    return JSONResponse(body, status_code=200 if body["status"] == "ok" else 503)
