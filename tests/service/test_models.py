"""The schema on SQLite and PostgreSQL: Alembic to head from empty, constraints hold."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta

import pytest
from sqlalchemy import inspect, select
from sqlalchemy.exc import IntegrityError

import db
from db.models import ApiToken, Base, Observation, Run, RunResult, Schedule, Study
from db.session import make_engine, session_scope


def _study(**kw: object) -> Study:
    values = dict(
        name="s",
        array="L4",
        mode="simulated",
        response_output="surface.ra_um",
        response_characteristic="smaller_is_better",
        design={"array": "L4"},
    )
    values.update(kw)
    return Study(**values)


def test_upgrade_from_empty_creates_every_table(db_url: str) -> None:
    assert db.current_revision(db_url) == db.head_revision()
    engine = make_engine(db_url)
    try:
        tables = set(inspect(engine).get_table_names())
    finally:
        engine.dispose()
    assert {t.name for t in Base.metadata.sorted_tables} <= tables
    assert "alembic_version" in tables
    # a second upgrade is a no-op
    assert db.upgrade(db_url) == db.head_revision()


def test_schema_matches_models(db_url: str) -> None:
    from alembic.autogenerate import compare_metadata
    from alembic.runtime.migration import MigrationContext

    engine = make_engine(db_url)
    try:
        with engine.connect() as conn:
            ctx = MigrationContext.configure(conn, opts={"compare_type": True})
            assert compare_metadata(ctx, Base.metadata) == []
    finally:
        engine.dispose()


def test_unique_result_and_observation(db_url: str) -> None:
    with session_scope(db_url) as s:
        study = _study()
        study.runs.append(Run(number=1, levels={"A": 1}))
        s.add(study)
        s.flush()
        run_id = study.runs[0].id
        s.add(RunResult(run_id=run_id, replicate=1, result={}))
        s.add(Observation(run_id=run_id, replicate=1, value=1.0, source="simulated"))
        s.add(Observation(run_id=run_id, replicate=1, value=2.0, source="measured"))
    with pytest.raises(IntegrityError), session_scope(db_url) as s:
        s.add(RunResult(run_id=run_id, replicate=1, result={}))
    with pytest.raises(IntegrityError), session_scope(db_url) as s:
        s.add(Observation(run_id=run_id, replicate=1, value=3.0, source="simulated"))
    with pytest.raises(IntegrityError), session_scope(db_url) as s:
        s.add(Run(study_id=study.id, number=1, levels={}))


@pytest.mark.parametrize(
    "make",
    [
        lambda sid: Run(study_id=sid, number=9, levels={}, status="sleeping"),
        lambda sid: Run(study_id=sid, number=9, levels={}, kind="other"),
        lambda sid: Run(study_id=sid, number=9, levels={}, progress=1.5),
        lambda sid: Observation(run_id=-1, replicate=1, value=1.0, source="simulated"),
        lambda sid: ApiToken(name="t", token_hash="x" * 64, scope="admin"),
        lambda sid: _study(mode="guessed"),
    ],
    ids=["run-status", "run-kind", "progress", "observation-fk", "token-scope", "study-mode"],
)
def test_check_and_foreign_key_constraints(db_url: str, make) -> None:
    with session_scope(db_url) as s:
        study = _study()
        s.add(study)
    with pytest.raises(IntegrityError), session_scope(db_url) as s:
        s.add(make(study.id))


def test_timestamps_round_trip_as_aware_utc(db_url: str) -> None:
    when = datetime(2026, 1, 2, 3, 4, 5, 678901, tzinfo=UTC)
    with session_scope(db_url) as s:
        s.add(Schedule(name="n", cron="* * * * *", template={}, last_fired_at=when))
    with session_scope(db_url) as s:
        sched = s.scalars(select(Schedule)).one()
        assert sched.last_fired_at == when
        assert sched.last_fired_at.tzinfo is not None
        # comparisons in SQL are exact
        assert s.scalar(select(Schedule.id).where(Schedule.last_fired_at == when)) == sched.id
        later = when + timedelta(microseconds=1)
        assert s.scalar(select(Schedule.id).where(Schedule.last_fired_at < later)) == sched.id


def test_study_delete_cascades(db_url: str) -> None:
    with session_scope(db_url) as s:
        study = _study()
        study.runs.append(Run(number=1, levels={}))
        s.add(study)
        s.flush()
        s.add(Observation(run_id=study.runs[0].id, replicate=1, value=1.0, source="measured"))
    with session_scope(db_url) as s:
        s.delete(s.get(Study, study.id))
    with session_scope(db_url) as s:
        assert s.scalars(select(Run)).all() == []
        assert s.scalars(select(Observation)).all() == []
