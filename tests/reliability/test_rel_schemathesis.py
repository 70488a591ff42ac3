"""Schemathesis against `/openapi.json`: hostile input gives no server error, and every
response matches the schema (content type, body schema, headers).

The app runs on a seeded SQLite database (a measured L9 with its observations, a simulated
L4 not launched, a schedule) and half the generated ids are replaced by ids of those rows, so
the routes with ids reach real data and not only 404s. Bounded: ``max_examples`` per operation.
"""

from __future__ import annotations

import random
import time

import pytest
import schemathesis
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from reliability_helpers import l4_study
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
)

from doe.datasets import YANG_EL_HAIK_PULL_OFF

pytestmark = [pytest.mark.slow]

MEASURED = {
    "name": "seed measured",
    "array": "L9",
    "factors": [{"name": n, "levels": [1, 2, 3], "column": i + 1} for i, n in enumerate("ABCD")],
    "response": {"output": "pull_off_force_n", "characteristic": "larger_is_better"},
    "mode": "measured",
    "replicates": 2,
}
PULL_OFF = [list(run) for run in YANG_EL_HAIK_PULL_OFF]  # taguchi.md §6

SEEDED: dict[str, list[int]] = {}


@pytest.fixture(scope="module")
def seeded_app(tmp_path_factory):
    import db
    from api.main import create_app
    from db.settings import Settings, reset_settings

    tmp = tmp_path_factory.mktemp("schemathesis")
    url = f"sqlite:///{tmp / 'kerf.sqlite'}"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("KERF_DATABASE_URL", url)
        mp.setenv("KERF_BROKER_URL", f"sqla+sqlite:///{tmp / 'broker.sqlite'}")
        mp.setenv("KERF_DATA_DIR", str(tmp / "data"))
        mp.setenv("KERF_TOKEN_REQUIRED", "false")
        reset_settings()
        from worker.app import configure

        configure()
        db.upgrade(url)
        app = create_app(Settings())
        with TestClient(app) as client:
            measured = client.post("/api/v1/studies", json=MEASURED).json()
            for number, values in enumerate(PULL_OFF, start=1):
                put = client.put(
                    f"/api/v1/studies/{measured['id']}/runs/{number}/observations",
                    json={"values": values},
                )
                assert put.status_code == 200, put.text
            simulated = client.post("/api/v1/studies", json=l4_study("seed simulated"))
            assert simulated.status_code == 201, simulated.text
            schedule = client.post(
                "/api/v1/schedules",
                json={"cron": "0 2 * * *", "template": MEASURED, "launch": False},
            )
            assert schedule.status_code == 201, schedule.text
            SEEDED["study_id"] = [measured["id"], simulated.json()["id"]]
            SEEDED["run_id"] = [r["id"] for r in measured["runs"]]
            SEEDED["number"] = [1, 4, 9]
            SEEDED["schedule_id"] = [schedule.json()["id"]]
            SEEDED["name"] = ["L9", "L4", "Ti6Al4V-JC-Johnson"]
        yield app
        app.state.engine.dispose()
    reset_settings()


# POST /convergence runs several simulations inside the request (minutes each on this
# machine). Fuzzed with its particle cap set to 1, so that every scene the validator accepts
# is refused by the cap before any run starts: the route's input handling and error shape are
# checked here, its runs by tests/solver/test_convergence*.py.
INPUT_ONLY = {"POST /api/v1/convergence": ("api.routes.convergence.MAX_PARTICLES_SYNC", 1)}

CHECKS = [
    not_a_server_error,
    content_type_conformance,
    response_schema_conformance,
    response_headers_conformance,
]


def test_no_server_error_and_responses_match_the_schema(seeded_app) -> None:
    schema = schemathesis.openapi.from_asgi("/openapi.json", seeded_app)
    failures: list[str] = []
    operations = 0
    for result in schema.get_all_operations():
        operation = result.ok()
        operations += 1

        @given(case=operation.as_strategy())
        @settings(
            max_examples=10,
            deadline=None,
            derandomize=True,
            database=None,
            suppress_health_check=list(HealthCheck),
        )
        def check(case) -> None:
            params = case.path_parameters or {}
            rng = random.Random(repr(sorted(params.items())))
            for key in params:
                if key in SEEDED and rng.random() < 0.6:
                    params[key] = rng.choice(SEEDED[key])
            case.call_and_validate(checks=CHECKS)

        started = time.monotonic()
        try:
            with pytest.MonkeyPatch.context() as mp:
                if operation.label in INPUT_ONLY:
                    mp.setattr(*INPUT_ONLY[operation.label])
                check()
        except Exception as exc:  # collect every operation's failure, then report them all
            failures.append(f"{operation.label}: {str(exc)[:1500]}")
        print(f"{operation.label}: {time.monotonic() - started:.1f} s", flush=True)
    assert operations >= 15
    assert not failures, "\n\n".join(failures)
