"""`kerf simulate` through the real time loop on a tiny draft scene (ppc 4, 0.1 mm of cut)."""

import io
import json

import pytest

from solver import cli

pytestmark = pytest.mark.slow  # the first call compiles the loop (cached afterwards)

# 600 m/min keeps the step count small (steps ∝ length · (c + v) / (v · CFL · h))
TINY = {
    "cut": {"length_mm": 0.1, "speed_m_min": 600.0},
    "resolution": {"particles_per_chip": 4},
    "output": {"vtk": True},
}


def test_full_run_json_and_files(tmp_path):
    scene = tmp_path / "tiny.json"
    scene.write_text(json.dumps(TINY))
    out, err = io.StringIO(), io.StringIO()
    code = cli.main(
        ["simulate", str(scene), "--json", "--out", str(tmp_path / "run")], stdout=out, stderr=err
    )
    assert code in (0, 3), err.getvalue()
    d = json.loads(out.getvalue())
    if code == 3:  # a diagnosis is an allowed outcome, but it must be complete and JSON
        assert d["status"] == "unstable" and {"check", "message", "step", "where"} <= set(
            d["diagnosis"]
        )
        return
    assert d["status"] == "ok" and d["tier"] == "custom"
    assert d["health"]["particles"] == 288 and d["health"]["steps"] > 0
    assert d["health"]["pu_per_s"] > 0 and d["health"]["nan_count"] == 0
    assert d["forces"]["fc_n_per_mm"] > 0  # the tool is resisted
    assert "ra_um" in d["surface"]
    files = {p.name for p in (tmp_path / "run").iterdir()}
    assert {
        "forces.csv",
        "surface.csv",
        "result.json",
        "plastic_strain.png",
        "particles.vtp",
    } <= files
    assert "%" in err.getvalue()  # the progress bar
