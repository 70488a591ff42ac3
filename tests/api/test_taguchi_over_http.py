"""taguchi.md §6 entered over HTTP, as a process engineer would: reproduce every figure.

Runs on SQLite and on PostgreSQL (the ``client`` fixture is parametrised over both).
"""

from __future__ import annotations

import math

import pytest
from api_cases import PULL_OFF, study_body


def enter_example(client) -> int:
    response = client.post("/api/v1/studies", json=study_body())
    assert response.status_code == 201, response.text
    study = response.json()
    assert study["array"] == "L9"
    assert [r["number"] for r in study["runs"]] == list(range(1, 10))
    assert study["runs"][0]["levels"] == {"A": 1, "B": 1, "C": 1, "D": 1}
    assert study["runs"][4]["levels"] == {"A": 2, "B": 2, "C": 3, "D": 1}
    for number, values in enumerate(PULL_OFF, start=1):
        put = client.put(
            f"/api/v1/studies/{study['id']}/runs/{number}/observations", json={"values": values}
        )
        assert put.status_code == 200, put.text
        assert [o["value"] for o in put.json()["observations"]] == values
    return study["id"]


def rows_by_source(body: dict) -> dict[str, dict]:
    return {row["source"]: row for row in body["anova"]["rows"]}


def test_example_14_6_unpooled_and_pooled(client):
    study_id = enter_example(client)
    study = client.get(f"/api/v1/studies/{study_id}").json()
    assert study["status"] == "done"
    assert study["runs"][0]["sn"] == pytest.approx(21.68, abs=0.005)
    assert all(o["source"] == "measured" for o in study["runs"][0]["observations"])

    unpooled = client.get(f"/api/v1/studies/{study_id}/analysis").json()
    assert unpooled["sn_per_run"][0] == pytest.approx(21.68, abs=0.005)
    rows = rows_by_source(unpooled)
    for name, ss in {"A": 6.1128, "B": 2.7057, "C": 8.4751, "D": 1.2080}.items():
        assert rows[name]["ss"] == pytest.approx(ss, abs=5e-4), name
        assert rows[name]["dof"] == 2
    assert unpooled["anova"]["total"]["ss"] == pytest.approx(18.5016, abs=5e-4)
    assert unpooled["anova"]["total"]["dof"] == 8
    assert unpooled["anova"]["error"]["dof"] == 0  # saturated: F and p absent
    assert rows["A"]["f"] is None and rows["A"]["p"] is None

    pooled = client.get(f"/api/v1/studies/{study_id}/analysis", params={"pool": "D"}).json()
    rows = rows_by_source(pooled)
    error = pooled["anova"]["error"]
    assert error["dof"] == 2
    assert error["ms"] == pytest.approx(0.6040, abs=5e-4)
    assert rows["D"]["pooled"] is True
    for name, f in {"A": 5.060, "B": 2.240, "C": 7.016}.items():
        assert rows[name]["f"] == pytest.approx(f, abs=5e-3), name
        assert rows[name]["pooled"] is False
    for name, pct in {"A": 26.51, "B": 8.09, "C": 39.28}.items():
        assert rows[name]["pure_contribution_pct"] == pytest.approx(pct, abs=0.01), name
    assert error["pure_contribution_pct"] == pytest.approx(26.12, abs=0.01)

    tables = pooled["response_tables"]["sn"]
    assert tables["B"]["means"][1] - tables["B"]["means"][2] == pytest.approx(0.01, abs=0.006)
    optimum = pooled["optimum"]
    assert {k: optimum["levels"][k] for k in "ABC"} == {"A": 3, "B": 2, "C": 3}
    assert optimum["predicted_sn"] == pytest.approx(27.3350, abs=5e-4)
    assert optimum["ci_half_width"] == pytest.approx(2.9491, abs=5e-4)
    assert optimum["confirmation_ci_half_width"] == pytest.approx(4.4586, abs=5e-4)


def test_raw_analysis_uses_every_replicate(client):
    study_id = enter_example(client)
    raw = client.get(f"/api/v1/studies/{study_id}/analysis", params={"on": "raw"})
    assert raw.status_code == 200, raw.text
    body = raw.json()
    values = [v for run in PULL_OFF for v in run]
    mean = sum(values) / len(values)
    total_ss = sum((v - mean) ** 2 for v in values)
    assert body["anova"]["total"]["dof"] == len(values) - 1
    assert body["anova"]["total"]["ss"] == pytest.approx(total_ss, rel=1e-9)
    # with 18 values the error is not saturated: pure error from the replicates
    assert body["anova"]["error"]["dof"] == 17 - 8
    assert all(math.isfinite(r["f"]) for r in body["anova"]["rows"])


def test_confirmation_run_verdict(client):
    study_id = enter_example(client)
    confirm = client.post(f"/api/v1/studies/{study_id}/confirm", json={"pool": "D"})
    assert confirm.status_code == 202, confirm.text
    plan = confirm.json()
    assert len(plan["runs"]) == 1
    run = plan["runs"][0]
    assert run["number"] == 10
    assert {k: run["levels"][k] for k in "ABC"} == {"A": 3, "B": 2, "C": 3}
    lo, hi = plan["confirmation"]["interval"]
    assert (hi - lo) / 2 == pytest.approx(4.4586, abs=5e-4)
    assert plan["confirmation"]["verdict"] == "pending"

    # the shop floor measures the confirmation run: 25.2 and 24.1 N give S/N ≈ 27.8 dB
    put = client.put(
        f"/api/v1/studies/{study_id}/runs/10/observations", json={"values": [25.2, 24.1]}
    )
    assert put.status_code == 200, put.text
    study = client.get(f"/api/v1/studies/{study_id}").json()
    assert [r["number"] for r in study["runs"]] == list(range(1, 10))  # rows only
    confirmation = study["confirmation"]
    assert confirmation["observed_sn"] == pytest.approx(put.json()["sn"])
    assert confirmation["verdict"] == "inside"
    # the analysis is still over the nine rows only
    again = client.get(f"/api/v1/studies/{study_id}/analysis", params={"pool": "D"}).json()
    assert again["optimum"]["predicted_sn"] == pytest.approx(27.3350, abs=5e-4)

    # a second confirmation run at the same optimum: the interval for two runs is narrower
    more = client.post(f"/api/v1/studies/{study_id}/confirm", json={"pool": "D"})
    assert more.status_code == 202, more.text
    assert [r["number"] for r in more.json()["runs"]] == [10, 11]
    lo2, hi2 = more.json()["confirmation"]["interval"]
    ci, c1 = 2.9491, 4.4586
    assert (hi2 - lo2) / 2 == pytest.approx((ci**2 + (c1**2 - ci**2) / 2) ** 0.5, abs=5e-4)
    assert more.json()["confirmation"]["verdict"] == "pending"


def test_export_csv_has_every_observation(client):
    study_id = enter_example(client)
    response = client.get(f"/api/v1/studies/{study_id}/export.csv")
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/csv")
    lines = response.text.strip().splitlines()
    assert lines[0].startswith("study_id,run,kind,A,B,C,D,status,replicate,source,value,sn")
    assert len(lines) == 1 + 18
    assert lines[1].split(",")[8:11] == ["1", "measured", "9.5"]
