"""Every bad input is a 4xx whose detail names the field and says why; nothing is written."""

from __future__ import annotations

import pytest
from api_cases import PULL_OFF, counts, simulated_body, study_body


def detail_of(response) -> str:
    body = response.json()
    assert isinstance(body["detail"], str), body
    return body["detail"]


def with_factor(body: dict, index: int, **changes) -> dict:
    body["factors"][index] = {**body["factors"][index], **changes}
    return body


BAD_STUDIES = {
    "unknown top-level field": (
        study_body(colour="red"),
        422,
        ["colour", "unknown field"],
    ),
    "unknown field in a factor": (
        with_factor(study_body(), 1, weight=2),
        422,
        ["factors[1].weight", "unknown field"],
    ),
    "unknown field in the response": (
        study_body(response={"output": "x", "characteristic": "larger_is_better", "goal": 1}),
        422,
        ["response.goal", "unknown field"],
    ),
    "missing name": (
        {k: v for k, v in study_body().items() if k != "name"},
        422,
        ["name", "required"],
    ),
    "one level only": (
        with_factor(study_body(), 0, levels=[1]),
        422,
        ["factors[0].levels"],
    ),
    "repeated levels": (
        with_factor(study_body(), 2, levels=[1, 1, 2]),
        422,
        ["factors[2].levels", "distinct"],
    ),
    "unknown characteristic": (
        study_body(response={"output": "x", "characteristic": "bigger_is_better"}),
        422,
        ["response.characteristic"],
    ),
    "replicates zero": (study_body(replicates=0), 422, ["replicates"]),
    "nominal-is-best with one replicate": (
        study_body(replicates=1, response={"output": "x", "characteristic": "nominal_is_best"}),
        422,
        ["replicates", "at least 2"],
    ),
    "a level that is neither number nor name": (
        with_factor(study_body(), 0, levels=[1, {"a": 1}, 3]),
        422,
        ["factors[0].levels[1]: must be a number or a string"],
    ),
    "a column the array does not have": (with_factor(study_body(), 0, column=9), 422, ["column"]),
    "a body that is not an object": ([1, 2], 422, ["body"]),
    "duplicate factor names": (
        with_factor(study_body(), 1, name="A"),
        422,
        ["factors[1].name", "duplicate"],
    ),
    "interaction of an unknown factor": (
        study_body(interactions=[["A", "Z"]], array=None),
        422,
        ["interactions[0][1]", "'Z'"],
    ),
    "3-level factors in a 2-level array": (study_body(array="L4"), 422, []),
    "unknown array": (study_body(array="L7"), 422, []),
    "five 3-level factors in L9": (
        {
            **study_body(),
            "factors": [{"name": n, "levels": [1, 2, 3]} for n in "ABCDE"],
        },
        422,
        [],
    ),
    "simulated factor without a parameter": (
        with_factor(simulated_body(), 1, parameter=None),
        422,
        ["factors[1].parameter", "required"],
    ),
    "unknown scene parameter": (
        with_factor(simulated_body(), 0, parameter="tool.colour"),
        422,
        ["factors[0].parameter", "unknown scene parameter", "tool.colour"],
    ),
    "same parameter twice": (
        with_factor(simulated_body(), 2, parameter="tool.rake_deg"),
        422,
        ["factors[2].parameter", "already set"],
    ),
    "a level the solver refuses": (
        with_factor(simulated_body(), 0, levels=[0, 5, 60]),
        422,
        ["tool.rake_deg"],
    ),
    "a base scene the solver refuses": (
        simulated_body(scene={"resolution": {"particles_per_chip": 2}}),
        422,
        ["resolution.particles_per_chip"],
    ),
    "an unknown scene field": (
        simulated_body(scene={"tool": {"colour": "red"}}),
        422,
        ["tool.colour"],
    ),
    "an unknown material card": (
        with_factor(
            simulated_body(),
            2,
            parameter="material",
            levels=["Ti6Al4V-JC-Johnson", "AISI4340-JC", "Unobtainium"],
        ),
        422,
        ["material"],
    ),
}


@pytest.mark.parametrize("case", list(BAD_STUDIES), ids=list(BAD_STUDIES))
def test_bad_study_is_refused_and_nothing_written(client, engine, case):
    body, status, words = BAD_STUDIES[case]
    before = counts(engine)
    response = client.post("/api/v1/studies", json=body)
    assert response.status_code == status, response.text
    detail = detail_of(response)
    assert ":" in detail, detail  # "<field>: <reason>"
    for word in words:
        assert word in detail, (word, detail)
    assert counts(engine) == before


def test_too_many_particles_is_refused(backend, make_settings):
    from fastapi.testclient import TestClient

    from api.main import create_app

    settings = make_settings(backend, max_particles=500)
    with TestClient(create_app(settings)) as client:
        before = counts(client.app.state.engine)
        response = client.post("/api/v1/studies", json=simulated_body())
        assert response.status_code == 422, response.text
        assert "resolution.particles_per_chip" in detail_of(response)
        assert "500" in detail_of(response)
        assert counts(client.app.state.engine) == before


def test_malformed_json(client, engine):
    before = counts(engine)
    response = client.post(
        "/api/v1/studies",
        content=b'{"name": "x", "factors": [',
        headers={"Content-Type": "application/json"},
    )
    assert response.status_code == 422
    assert "malformed JSON" in detail_of(response)
    assert counts(engine) == before


def test_not_json_at_all(client):
    response = client.post(
        "/api/v1/studies", content=b"name=x", headers={"Content-Type": "text/plain"}
    )
    assert 400 <= response.status_code < 500
    assert "body" in detail_of(response)


@pytest.fixture
def measured_study(client) -> int:
    response = client.post("/api/v1/studies", json=study_body())
    assert response.status_code == 201, response.text
    return response.json()["id"]


BAD_OBSERVATIONS = {
    "empty list": ({"values": []}, 422, ["values"]),
    "not a number": ({"values": [1.0, "lots"]}, 422, ["values[1]"]),
    "infinite": ({"values": [1.0, "Infinity"]}, 422, ["values"]),
    "unknown field": ({"values": [1.0], "unit": "N"}, 422, ["unit", "unknown field"]),
    "missing values": ({}, 422, ["values", "required"]),
}


@pytest.mark.parametrize("case", list(BAD_OBSERVATIONS), ids=list(BAD_OBSERVATIONS))
def test_bad_observations(client, engine, measured_study, case):
    body, status, words = BAD_OBSERVATIONS[case]
    before = counts(engine)
    response = client.put(f"/api/v1/studies/{measured_study}/runs/1/observations", json=body)
    assert response.status_code == status, response.text
    for word in words:
        assert word in detail_of(response), (word, detail_of(response))
    assert counts(engine) == before


def test_observations_for_a_run_that_does_not_exist(client, engine, measured_study):
    before = counts(engine)
    response = client.put(
        f"/api/v1/studies/{measured_study}/runs/10/observations", json={"values": [1.0, 2.0]}
    )
    assert response.status_code == 404
    assert "number" in detail_of(response) and "no run 10" in detail_of(response)
    response = client.put("/api/v1/studies/999999/runs/1/observations", json={"values": [1.0]})
    assert response.status_code == 404
    assert "study 999999" in detail_of(response)
    assert counts(engine) == before


def test_analysis_names_the_runs_without_observations(client, measured_study):
    client.put(f"/api/v1/studies/{measured_study}/runs/1/observations", json={"values": [9.5, 20]})
    response = client.get(f"/api/v1/studies/{measured_study}/analysis")
    assert response.status_code == 409
    assert "runs 2, 3, 4, 5, 6, 7, 8, 9" in detail_of(response)


@pytest.mark.parametrize(
    ("params", "words"),
    [
        ({"on": "median"}, ["on"]),
        ({"alpha": "2"}, ["alpha"]),
        ({"alpha": "often"}, ["alpha"]),
    ],
)
def test_bad_analysis_query(client, measured_study, params, words):
    response = client.get(f"/api/v1/studies/{measured_study}/analysis", params=params)
    assert response.status_code == 422
    for word in words:
        assert word in detail_of(response)


def test_unknown_pool_term_is_named(client, measured_study):

    for number, values in enumerate(PULL_OFF, start=1):
        client.put(
            f"/api/v1/studies/{measured_study}/runs/{number}/observations", json={"values": values}
        )
    response = client.get(f"/api/v1/studies/{measured_study}/analysis", params={"pool": "Q"})
    assert response.status_code == 422
    assert "Q" in detail_of(response)


def test_launch_of_a_measured_study_is_refused(client, measured_study):
    response = client.post(f"/api/v1/studies/{measured_study}/launch")
    assert response.status_code == 409
    assert "mode" in detail_of(response)


def test_unknown_ids_are_404(client):
    for path in ("/api/v1/studies/424242", "/api/v1/runs/424242", "/api/v1/arrays/L7"):
        response = client.get(path)
        assert response.status_code == 404, path
        assert detail_of(response)
    response = client.get("/api/v1/studies/not-a-number")
    assert response.status_code == 422
    assert "study_id" in detail_of(response)


BAD_SCHEDULES = {
    "bad cron": ({"cron": "every tuesday", "template": study_body()}, ["cron"]),
    "bad template": (
        {"cron": "0 2 * * *", "template": with_factor(study_body(), 0, levels=[1])},
        ["template.factors[0].levels"],
    ),
    "template the design refuses": (
        {"cron": "0 2 * * *", "template": study_body(array="L4")},
        ["template."],
    ),
    "unknown field": ({"cron": "0 2 * * *", "template": study_body(), "when": 1}, ["when"]),
}


@pytest.mark.parametrize("case", list(BAD_SCHEDULES), ids=list(BAD_SCHEDULES))
def test_bad_schedule(client, engine, case):
    body, words = BAD_SCHEDULES[case]
    before = counts(engine)
    response = client.post("/api/v1/schedules", json=body)
    assert response.status_code == 422, response.text
    for word in words:
        assert word in detail_of(response), (word, detail_of(response))
    assert counts(engine) == before
