"""The error classes: field/reason text, diagnosis shape, pickling across processes."""

import json
import pickle

import solver


def test_field_errors_read_field_colon_reason():
    for cls in (solver.SceneError, solver.CardError):
        err = cls("tool.rake_deg", "50 is outside [-30, 45]")
        assert isinstance(err, solver.SolverError)
        assert (err.field, err.reason) == ("tool.rake_deg", "50 is outside [-30, 45]")
        assert str(err) == "tool.rake_deg: 50 is outside [-30, 45]"
        again = pickle.loads(pickle.dumps(err))
        assert type(again) is cls and str(again) == str(err)


def test_instability_diagnosis_is_complete_and_json_safe():
    err = solver.InstabilityError(
        {
            "check": "nan",
            "message": "NaN in velocity",
            "time_s": 1.5e-7,
            "step": 812,
            "where": {"particle": 41, "x_mm": float("nan"), "y_mm": 0.2},
        }
    )
    d = err.diagnosis
    assert set(d) >= {"check", "message", "time_s", "step", "where"}
    assert d["where"] == {"particle": 41, "x_mm": None, "y_mm": 0.2}
    json.dumps(d, allow_nan=False)
    assert "nan" in str(err) and "812" in str(err)
    assert pickle.loads(pickle.dumps(err)).diagnosis == d
    partial = solver.InstabilityError({"check": "dt_collapse"})
    assert partial.diagnosis["where"] == {"particle": None, "x_mm": None, "y_mm": None}
    assert partial.diagnosis["time_s"] is None


def test_package_exports():
    names = {
        "Scene", "load_scene", "apply_parameters", "SCENE_PARAMETERS", "list_cards", "get_card",
        "RunResult", "SolverError", "SceneError", "CardError", "InstabilityError", "simulate",
    }  # fmt: skip
    assert names <= set(solver.__all__)
    for name in names:
        assert getattr(solver, name) is not None
    assert callable(solver.simulate)
