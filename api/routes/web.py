"""The dashboard: `web/static/index.html` at `/`, everything else of `web/static/` under `/static/`."""

from __future__ import annotations

from pathlib import Path

from fastapi import APIRouter, FastAPI
from fastapi.responses import FileResponse, HTMLResponse
from fastapi.staticfiles import StaticFiles

STATIC_DIR = Path(__file__).resolve().parents[2] / "web" / "static"

router = APIRouter(include_in_schema=False)


@router.get("/", response_model=None)
def index() -> FileResponse | HTMLResponse:
    page = STATIC_DIR / "index.html"
    if page.is_file():
        return FileResponse(page, media_type="text/html")
    return HTMLResponse(
        "<!doctype html><title>Kerf</title><p>The dashboard is not installed "
        "(web/static/index.html is missing). The API is at <a href='/docs'>/docs</a>.</p>"
    )


def mount(app: FastAPI) -> None:
    app.include_router(router)
    # check_dir=False: the app starts (API only) even where the dashboard is not built
    app.mount("/static", StaticFiles(directory=STATIC_DIR, check_dir=False), name="static")
