"""Shared cases of the API tests.

``PULL_OFF``: taguchi.md §6, Yang & El-Haik (2003), Example 14.6 — L9, pull-off force, larger
is better, two noise levels per run.
"""

from __future__ import annotations

from sqlalchemy import func, select

from db.models import Factor, Observation, Run, Schedule, Study

TABLES = (Study, Factor, Run, Observation, Schedule)


def counts(engine) -> dict[str, int]:
    """Rows per table: compared before and after a refused request (nothing written)."""
    with engine.connect() as conn:
        return {t.__tablename__: conn.scalar(select(func.count()).select_from(t)) for t in TABLES}


PULL_OFF = [
    [9.5, 20.0],
    [16.2, 24.2],
    [16.7, 23.3],
    [17.4, 23.2],
    [18.6, 27.5],
    [16.3, 22.5],
    [19.1, 24.3],
    [15.6, 23.2],
    [19.9, 22.6],
]

LEVELS = {"A": [1, 2, 3], "B": [1, 2, 3], "C": [1, 2, 3], "D": [1, 2, 3]}


def study_body(**overrides) -> dict:
    body = {
        "name": "pull-off force (Yang & El-Haik 14.6)",
        "array": "L9",
        "factors": [
            {"name": name, "levels": levels, "column": i + 1, "unit": ""}
            for i, (name, levels) in enumerate(LEVELS.items())
        ],
        "response": {"output": "pull_off_force_n", "characteristic": "larger_is_better"},
        "mode": "measured",
        "replicates": 2,
    }
    body.update(overrides)
    return body


def simulated_body(**overrides) -> dict:
    body = {
        "name": "rake and speed",
        "factors": [
            {"name": "rake", "levels": [0, 5, 10], "parameter": "tool.rake_deg", "unit": "deg"},
            {"name": "speed", "levels": [60, 120, 180], "parameter": "cut.speed_m_min"},
            {"name": "friction", "levels": [0.1, 0.3, 0.5], "parameter": "friction"},
        ],
        "response": {"output": "surface.ra_um", "characteristic": "smaller_is_better"},
        "mode": "simulated",
        "replicates": 1,
        "scene": {"cut": {"length_mm": 0.3}},
        "tier": "draft",
    }
    body.update(overrides)
    return body
