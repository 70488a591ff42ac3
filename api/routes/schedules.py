"""Schedules: `GET/POST /schedules`, `GET/PATCH /schedules/{id}` (``{"enabled": false}`` pauses)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, status

from api.deps import ReadAccess, ScheduleId, SessionDep, SettingsDep, WriteAccess
from api.schemas import ScheduleIn, SchedulePatch
from api.services import schedules

router = APIRouter(prefix="/schedules", tags=["schedules"])


@router.get("", dependencies=[ReadAccess])
def list_schedules(session: SessionDep) -> list[dict[str, Any]]:
    return schedules.list_all(session)


@router.post("", status_code=status.HTTP_201_CREATED, dependencies=[WriteAccess])
def create_schedule(body: ScheduleIn, session: SessionDep, settings: SettingsDep) -> dict[str, Any]:
    return schedules.create(session, body, settings)


@router.get("/{schedule_id}", dependencies=[ReadAccess])
def get_schedule(schedule_id: ScheduleId, session: SessionDep) -> dict[str, Any]:
    return schedules.get(session, schedule_id)


@router.patch("/{schedule_id}", dependencies=[WriteAccess])
def patch_schedule(
    schedule_id: ScheduleId, body: SchedulePatch, session: SessionDep
) -> dict[str, Any]:
    return schedules.patch(session, schedule_id, body)
