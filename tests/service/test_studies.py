"""Study service functions on SQLite and PostgreSQL: one transaction, validated early."""

from __future__ import annotations

import copy

import pytest
from sqlalchemy import func, select

import doe
import solver
from api.services.analysis import study_design
from db.models import Factor, Observation, Run, Study
from db.session import session_scope
from tests.service.helpers import L4_REQUEST, create_study
from worker.studies import (
    StudyError,
    add_confirmation_runs,
    cancel_study,
    record_observations,
    study_observations,
    study_summary,
)


def _count(url: str, model: type) -> int:
    with session_scope(url) as s:
        return s.scalar(select(func.count()).select_from(model))


def test_create_study_writes_design_factors_and_runs(db_url: str) -> None:
    with session_scope(db_url) as s:
        study = create_study(s, copy.deepcopy(L4_REQUEST))
        study_id = study.id
    with session_scope(db_url) as s:
        study = s.get(Study, study_id)
        assert (study.array, study.mode, study.status) == ("L4", "simulated", "draft")
        assert [f.name for f in study.factors] == ["A", "B", "C"]
        assert [f.column for f in study.factors] == [1, 2, 3]
        assert [f.levels for f in study.factors][0] == [0.0, 10.0]
        # the runs are the L4 rows, levels as values (Taguchi's standard L4)
        rows = doe.get_array("L4").rows
        assert [r.number for r in study.runs] == [1, 2, 3, 4]
        for run, row in zip(study.runs, rows, strict=True):
            expected = {f.name: f.levels[int(row[f.column - 1]) - 1] for f in study.factors}
            assert run.levels == expected
            assert (run.status, run.kind, run.replicate_count) == ("pending", "normal", 1)
        # the design is rebuilt identically for the analysis
        assert study_design(study).run_table() == [
            {"number": r.number, "levels": r.levels} for r in study.runs
        ]


def test_bad_level_is_refused_and_nothing_is_written(db_url: str) -> None:
    request = copy.deepcopy(L4_REQUEST)
    request["factors"][1]["levels"] = [0.2, -5.0]  # a negative friction coefficient
    with pytest.raises(solver.SceneError) as err, session_scope(db_url) as s:
        create_study(s, request)
    assert "friction" in str(err.value)
    assert _count(db_url, Study) == 0 and _count(db_url, Run) == 0 and _count(db_url, Factor) == 0


def test_design_that_does_not_fit_is_a_doe_error(db_url: str) -> None:
    request = copy.deepcopy(L4_REQUEST)
    request["factors"].append({"name": "D", "parameter": "tool.clearance_deg", "levels": [6, 9]})
    with pytest.raises(doe.DoeError), session_scope(db_url) as s:
        create_study(s, request)  # four 2-level factors do not fit an L4 (3 columns)
    assert _count(db_url, Study) == 0


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"mode": "guessed"}, "mode"),
        ({"replicates": 0}, "replicates"),
        ({"response": {"characteristic": "smaller_is_better"}}, "response.output"),
    ],
)
def test_request_errors_name_the_field(sqlite_url: str, change: dict, field: str) -> None:
    request = {**copy.deepcopy(L4_REQUEST), **change}
    with pytest.raises(StudyError) as err, session_scope(sqlite_url) as s:
        create_study(s, request)
    assert err.value.field == field
    assert str(err.value).startswith(f"{field}: ")


def test_simulated_factor_needs_a_parameter(sqlite_url: str) -> None:
    request = copy.deepcopy(L4_REQUEST)
    del request["factors"][2]["parameter"]
    with (
        pytest.raises(StudyError, match=r"factors\[2\]\.parameter"),
        session_scope(sqlite_url) as s,
    ):
        create_study(s, request)


def test_run_limit(sqlite_url: str, kerf_env) -> None:
    settings = kerf_env(max_runs_per_study=7)
    request = {**copy.deepcopy(L4_REQUEST), "replicates": 2}
    with pytest.raises(StudyError, match="exceeds the limit of 7"), session_scope(sqlite_url) as s:
        create_study(s, request, settings=settings)


def test_measured_study_observations_and_status(db_url: str) -> None:
    request = copy.deepcopy(L4_REQUEST)
    request.update(mode="measured", replicates=2)
    request.pop("scene")
    with session_scope(db_url) as s:
        study = create_study(s, request)
        study_id = study.id
    values = {1: [1.0, 1.2], 2: [2.0, 2.1], 3: [0.5, 0.7], 4: [1.5, 1.4]}
    with session_scope(db_url) as s:
        study = s.get(Study, study_id)
        for run in study.runs[:3]:
            record_observations(s, run, values[run.number], entered_by="shop floor")
    with session_scope(db_url) as s:
        study = s.get(Study, study_id)
        summary = study_summary(s, study)
        assert summary["status"] == "running" and summary["runs_done"] == 3
        assert summary["progress"] == pytest.approx(0.75)
        # re-entering replaces, never duplicates
        record_observations(s, study.runs[3], [9.0])
        record_observations(s, study.runs[3], values[4])
    with session_scope(db_url) as s:
        study = s.get(Study, study_id)
        assert study.status == "done"
        assert study_observations(study) == [values[n] for n in (1, 2, 3, 4)]
        assert s.scalar(select(func.count()).select_from(Observation)) == 8
        analysis = doe.analyze(study_design(study), study_observations(study), "smaller_is_better")
        assert analysis.to_dict()["optimum"]["levels"]


def test_observation_values_are_checked(sqlite_url: str) -> None:
    with session_scope(sqlite_url) as s:
        study = create_study(s, copy.deepcopy(L4_REQUEST))
        run = study.runs[0]
        with pytest.raises(StudyError, match=r"values\[1\]: must be a finite number"):
            record_observations(s, run, [1.0, float("nan")])
        with pytest.raises(StudyError, match=r"values\[0\]"):
            record_observations(s, run, ["abc"])
        with pytest.raises(StudyError, match="values"):
            record_observations(s, run, [])


def test_confirmation_runs_and_cancel(db_url: str) -> None:
    with session_scope(db_url) as s:
        study = create_study(s, copy.deepcopy(L4_REQUEST))
        runs = add_confirmation_runs(
            s, study.id, {"A": 10.0, "B": 0.2, "C": 120.0}, count=2, prediction={"predicted_sn": -3}
        )
        assert [(r.number, r.kind) for r in runs] == [(5, "confirmation"), (6, "confirmation")]
        assert study.confirmation["predicted_sn"] == -3
        assert study.confirmation["run_numbers"] == [5, 6]
        with pytest.raises(StudyError, match="levels: missing a level for C"):
            add_confirmation_runs(s, study.id, {"A": 10.0, "B": 0.2})
        assert cancel_study(s, study.id) == 6
    with session_scope(db_url) as s:
        statuses = set(s.scalars(select(Run.status)))
        assert statuses == {"cancelled"}
        assert s.scalars(select(Study.status)).one() == "cancelled"


def test_a_study_is_queued_longest_run_first(db_url: str) -> None:
    """worker.tasks.longest_first: the L9's runs in descending order of expected
    particle-updates (particles × steps of the scene at the study's tier), so the short runs
    fill in at the end; the estimate follows the scene (slow speed and thin chip cost most)."""
    from worker.runs import expected_particle_updates
    from worker.tasks import longest_first

    request = {
        "name": "L9 speed/feed",
        "array": "L9",
        "mode": "simulated",
        "tier": "draft",
        "factors": [
            {"name": "rake", "parameter": "tool.rake_deg", "levels": [0.0, 3.0, 7.0]},
            {"name": "speed", "parameter": "cut.speed_m_min", "levels": [60.0, 120.0, 240.0]},
            {
                "name": "feed",
                "parameter": "cut.uncut_chip_thickness_mm",
                "levels": [0.07, 0.10, 0.13],
            },
        ],
        "response": {"output": "surface.ra_um", "characteristic": "smaller_is_better"},
    }
    with session_scope(db_url) as s:
        study = create_study(s, request)
        runs = {r.id: r for r in study.runs}
        pairs = [(r.id, 1) for r in study.runs]
        ordered = longest_first(s, study, pairs)
        cost = [expected_particle_updates(study, runs[run_id]) for run_id, _ in ordered]
        assert sorted(ordered) == sorted(pairs)
        assert cost == sorted(cost, reverse=True) and cost[0] > 5 * cost[-1]
        first, last = runs[ordered[0][0]].levels, runs[ordered[-1][0]].levels
        assert (first["speed"], first["feed"]) == (60.0, 0.07)
        assert (last["speed"], last["feed"]) == (240.0, 0.13)


def test_each_replicate_runs_its_own_lattice_seed(db_url: str) -> None:
    """worker.runs.scene_for: replicate r of a run gets resolution.lattice_seed = the base
    scene's seed + r − 1 (replicate 1 is the scene as given); the factor levels are applied
    to every replicate alike."""
    from worker.runs import scene_for

    request = {**copy.deepcopy(L4_REQUEST), "replicates": 3}
    with session_scope(db_url) as s:
        study = create_study(s, request)
        run = study.runs[0]
        scenes = [scene_for(study, run, r) for r in (1, 2, 3)]
        assert [sc.get("resolution", {}).get("lattice_seed", 0) for sc in scenes] == [0, 1, 2]
        assert {sc["tool"]["rake_deg"] for sc in scenes} == {run.levels["A"]}
    seeded = copy.deepcopy(request)
    seeded["scene"].setdefault("resolution", {})["lattice_seed"] = 7
    with session_scope(db_url) as s:
        study = create_study(s, seeded)
        run = study.runs[0]
        assert scene_for(study, run)["resolution"]["lattice_seed"] == 7
        assert scene_for(study, run, 3)["resolution"]["lattice_seed"] == 9
