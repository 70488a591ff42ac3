"""The FastAPI app: every route of the public contract under `/api/v1`, `/health`, the dashboard.

``create_app(settings)`` builds a self-contained app (its own engine), so tests can run several
against different databases. ``listen_host`` is where the server listens: with
``KERF_TOKEN_REQUIRED=auto`` tokens are required when that is beyond loopback.
"""

from __future__ import annotations

from fastapi import APIRouter, FastAPI
from fastapi.middleware.cors import CORSMiddleware
from sqlalchemy.orm import sessionmaker

import api
from api import auth, errors, limits
from api.routes import (
    catalog,
    convergence,
    designs,
    fidelity,
    health,
    runs,
    schedules,
    studies,
    web,
)
from db.session import make_engine
from db.settings import Settings, get_settings

API_PREFIX = "/api/v1"


def create_app(settings: Settings | None = None, *, listen_host: str | None = None) -> FastAPI:
    settings = settings or get_settings()
    settings.ensure_data_dir()
    app = FastAPI(
        title="Kerf",
        version=api.__version__,
        summary="Taguchi orthogonal-array studies of SPH orthogonal-cutting simulations",
        openapi_url="/openapi.json",
    )
    engine = make_engine(settings.database_url, **_pool_options(settings.database_url))
    app.state.settings = settings
    app.state.engine = engine
    app.state.sessionmaker = sessionmaker(bind=engine, expire_on_commit=False)
    app.state.listen_host = listen_host
    app.state.token_required = auth.token_required(settings.token_required, listen_host)

    errors.install(app)
    if settings.cors_origins:
        app.add_middleware(
            CORSMiddleware,
            allow_origins=list(settings.cors_origins),
            allow_methods=["GET", "POST", "PUT", "PATCH", "DELETE", "OPTIONS"],
            allow_headers=["Authorization", "Content-Type"],
        )

    # outermost last: the concurrency queue, then the body cap, then CORS and the routes
    app.add_middleware(limits.BodySizeLimit, max_bytes=limits.MAX_BODY_BYTES)
    app.add_middleware(limits.ConcurrencyLimit, limit=limits.concurrency_for(settings.database_url))

    app.include_router(health.router)
    v1 = APIRouter(prefix=API_PREFIX)
    for module in (health, catalog, designs, studies, fidelity, runs, schedules, convergence):
        v1.include_router(module.router)
    app.include_router(v1)
    web.mount(app)
    _document_error_shape(app)
    return app


def _pool_options(database_url: str) -> dict:
    """A pool larger than the concurrency limit: a request never waits for a connection."""
    return {
        "pool_size": limits.POOL_SIZE,
        "max_overflow": limits.POOL_OVERFLOW,
        "pool_timeout": limits.POOL_TIMEOUT_S,
    }


def _document_error_shape(app: FastAPI) -> None:
    """The 422 body in /openapi.json is Kerf's (``errors.py``): ``detail`` is one readable
    line, the pydantic list is under ``errors`` (FastAPI documents ``detail`` as the list)."""
    from fastapi.openapi.utils import get_openapi

    def openapi() -> dict:
        if app.openapi_schema is None:
            schema = get_openapi(
                title=app.title,
                version=app.version,
                summary=app.summary,
                routes=app.routes,
            )
            schemas = schema.get("components", {}).get("schemas", {})
            if "HTTPValidationError" in schemas:
                schemas["HTTPValidationError"] = {
                    "title": "HTTPValidationError",
                    "type": "object",
                    "required": ["detail"],
                    "properties": {
                        "detail": {"type": "string", "title": "Detail"},
                        "errors": {"type": "array", "items": {"type": "object"}},
                    },
                }
            app.openapi_schema = schema
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
