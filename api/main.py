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
from api import auth, errors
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
    engine = make_engine(settings.database_url)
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

    app.include_router(health.router)
    v1 = APIRouter(prefix=API_PREFIX)
    for module in (health, catalog, designs, studies, fidelity, runs, schedules, convergence):
        v1.include_router(module.router)
    app.include_router(v1)
    web.mount(app)
    return app
