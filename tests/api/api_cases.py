"""Shared cases of the API tests.

``PULL_OFF``: taguchi.md §6, Yang & El-Haik (2003), Example 14.6 — L9, pull-off force, larger
is better, two noise levels per run.
"""

from __future__ import annotations

from sqlalchemy import func, select

from db.models import Factor, Observation, Run, Schedule, Study
from doe.datasets import YANG_EL_HAIK_PULL_OFF

TABLES = (Study, Factor, Run, Observation, Schedule)


def counts(engine) -> dict[str, int]:
    """Rows per table: compared before and after a refused request (nothing written)."""
    with engine.connect() as conn:
        return {t.__tablename__: conn.scalar(select(func.count()).select_from(t)) for t in TABLES}


PULL_OFF = [list(run) for run in YANG_EL_HAIK_PULL_OFF]  # taguchi.md §6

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
