"""`POST /designs/preview`: the array, columns and run table a study body would get."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from api.deps import ReadAccess
from api.schemas import PreviewIn
from api.services import designs

router = APIRouter(tags=["designs"], dependencies=[ReadAccess])


@router.post("/designs/preview", summary="Preview the design of a study body")
def preview_design(body: PreviewIn) -> dict[str, Any]:
    return designs.preview(body)
