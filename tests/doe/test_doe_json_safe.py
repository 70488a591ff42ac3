"""No NaN or inf anywhere in to_dict, whatever the option (None instead)."""

import itertools
import json

import numpy as np
import pytest

import doe

DESIGNS = {
    "L9": lambda: doe.make_design([doe.Factor(n, [1, 2, 3]) for n in "ABCD"], array="L9"),
    "L8xAB": lambda: doe.make_design([doe.Factor(n, [1, 2]) for n in "ABC"], [("A", "B")], "L8"),
}


@pytest.mark.parametrize(
    ("design", "characteristic", "on", "pool"),
    list(itertools.product(DESIGNS, doe.CHARACTERISTICS, ["sn", "raw"], ["none", "auto", ["A"]])),
)
def test_analysis_to_dict_is_strict_json(design, characteristic, on, pool):
    d = DESIGNS[design]()
    rng = np.random.default_rng(len(characteristic))
    obs = [list(5 + rng.random(3)) for _ in range(d.runs)]
    body = doe.analyze(d, obs, characteristic=characteristic, on=on, pool=pool).to_dict()
    json.dumps(body, allow_nan=False)
    json.dumps(d.to_dict(), allow_nan=False)


def test_constant_data_is_json_safe():
    d = DESIGNS["L9"]()
    a = doe.analyze(d, [[2.0, 2.0]] * 9, characteristic="larger_is_better", pool=["D"])
    body = a.to_dict()
    json.dumps(body, allow_nan=False)
    assert body["anova"]["total"]["ss"] == 0.0
    assert all(r["f"] is None and r["contribution_pct"] is None for r in body["anova"]["rows"])
    assert any("S_T = 0" in n for n in body["notes"])
