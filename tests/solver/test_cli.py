"""`kerf simulate`: argument handling, exit codes, JSON on stdout, files under --out."""

import io
import json

import numpy as np
import pytest

import solver
from solver import cli


def run(argv, **kw):
    out, err = io.StringIO(), io.StringIO()
    code = cli.main(argv, stdout=out, stderr=err)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "scene.json"
    path.write_text(
        json.dumps({"cut": {"length_mm": 0.1}, "resolution": {"particles_per_chip": 4}})
    )
    return path


def fake_result(scene):
    t = np.linspace(0, 1e-5, 5)
    return solver.RunResult(
        tier=scene.tier,
        scene=scene.to_dict(),
        forces={"fc_n_per_mm": 200.0, "ft_n_per_mm": float("nan"), "fc_std_n_per_mm": 1.0, "ft_std_n_per_mm": None,
                "fc_n": 200.0, "ft_n": None, "steady_window_s": [5e-6, 1e-5]},
        chip={"thickness_mm": 0.2, "compression_ratio": 2.0, "shear_angle_deg": 26.6, "segmented": False,
              "h1_mm": 0.2, "h2_mm": 0.2, "pitch_mm": None},
        surface={"ra_um": 0.4, "rq_um": 0.5, "rz_um": 2.0, "ra_nominal_um": None, "outliers_removed": 0, "note": None},
        temperatures={"max_chip_k": None, "max_tool_contact_k": float("inf")},
        plastic_strain={"min": 0.0, "max": 2.0},
        energy={"tool_work_j_per_mm": 1.0, "internal_j_per_mm": 0.9, "kinetic_j_per_mm": 0.05,
                "dissipated_j_per_mm": 0.02, "balance_error_pct": 3.0},
        health={"steps": 100, "particles": 288, "dt_min_s": 1e-9, "dt_max_s": 1e-9, "wall_s": 0.5,
                "pu_per_s": 57600.0, "nan_count": 0, "max_penetration_um": 0.0, "particles_lost": 0},
        series={"time_s": t, "fc_n_per_mm": t * 0 + 200.0, "ft_n_per_mm": t * 0 + 80.0},
        profile={"x_mm": np.array([0.1, 0.2]), "y_um": np.array([0.1, -0.1]), "mean_line_um": np.zeros(2)},
        snapshots={"plastic_strain": b"\x89PNG fake"},
    )  # fmt: skip


@pytest.fixture
def fake_solver(monkeypatch):
    calls = []

    def simulate(scene, progress):
        calls.append(scene)
        for k in range(1, 11):
            progress(k / 10, {"time_s": k * 1e-6, "steps": 10 * k, "eta_s": 10 - k})
        return fake_result(scene)

    monkeypatch.setattr(cli, "_simulate", simulate)
    return calls


def test_json_output_is_one_object_without_nan(scene_file, fake_solver):
    code, out, err = run(["simulate", str(scene_file), "--json", "--tier", "draft"])
    assert code == 0
    d = json.loads(out)  # exactly one JSON document
    assert out.count("\n") == 1
    assert d["forces"]["fc_n_per_mm"] == 200.0 and d["forces"]["ft_n_per_mm"] is None
    assert d["temperatures"]["max_tool_contact_k"] is None
    assert d["surface"]["ra_um"] == 0.4
    assert {"steps", "particles", "wall_s", "pu_per_s"} <= set(d["health"])
    assert (
        fake_solver[0].tier == "draft"
        and fake_solver[0].data["resolution"]["particles_per_chip"] == 6
    )
    assert "100.0 %" in err and "steps 100" in err and "ETA" in err


def test_human_summary_and_out_files(scene_file, fake_solver, tmp_path):
    code, out, err = run([str(scene_file), "--out", str(tmp_path / "o")])
    assert code == 0 and "Fc 200 N/mm" in out and "Ra 0.4 µm" in out
    names = {p.name for p in (tmp_path / "o").iterdir()}
    assert names == {"forces.csv", "surface.csv", "result.json", "plastic_strain.png"}
    assert json.loads((tmp_path / "o" / "result.json").read_text())["tier"] == "custom"


@pytest.mark.parametrize(
    "scene, field",
    [
        ({"tool": {"rake_deg": 80}}, "tool.rake_deg"),
        ({"cut": {"sped_m_min": 80}}, "cut.sped_m_min"),
        ({"material": "Unobtainium"}, "material"),
        ({"resolution": {"particles_per_chip": 2}}, "resolution.particles_per_chip"),
    ],
)
def test_invalid_scene_exit_2_names_the_field(tmp_path, fake_solver, scene, field):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(scene))
    code, out, err = run([str(path), "--json"])
    assert code == 2
    assert f"{field}: " in err
    d = json.loads(out)
    assert d["status"] == "invalid" and d["field"] == field
    assert not fake_solver


def test_unreadable_and_malformed_files(tmp_path):
    code, _, err = run([str(tmp_path / "missing.json")])
    assert code == 2 and "scene: cannot read" in err
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    code, _, err = run([str(bad)])
    assert code == 2 and "not valid JSON" in err


def test_bad_arguments_exit_2(scene_file, capsys):
    assert cli.main([str(scene_file), "--tier", "ultra"]) == 2
    assert "invalid choice" in capsys.readouterr().err
    assert cli.main([]) == 2


def test_max_particles_refusal(scene_file, fake_solver):
    code, _, err = run([str(scene_file), "--max-particles", "10"])
    assert code == 2 and "288 particles" in err


def test_instability_exit_3_with_diagnosis(scene_file, monkeypatch, tmp_path):
    def unstable(scene, progress):
        raise solver.InstabilityError(
            {"check": "nan", "message": "non-finite value", "time_s": 2e-6, "step": 77,
             "where": {"particle": 3, "x_mm": float("nan"), "y_mm": 0.1}}
        )  # fmt: skip

    monkeypatch.setattr(cli, "_simulate", unstable)
    code, out, err = run([str(scene_file), "--json", "--out", str(tmp_path / "u")])
    assert code == 3
    d = json.loads(out)
    assert d["status"] == "unstable"
    assert d["diagnosis"]["check"] == "nan" and d["diagnosis"]["step"] == 77
    assert d["diagnosis"]["where"]["x_mm"] is None
    assert "non-finite value" in err and '"check": "nan"' in err
    assert json.loads((tmp_path / "u" / "result.json").read_text())["status"] == "unstable"


def test_solver_failure_exit_1(scene_file, monkeypatch):
    def broken(scene, progress):
        raise ImportError("No module named 'solver.driver'")

    monkeypatch.setattr(cli, "_simulate", broken)
    code, out, err = run([str(scene_file), "--json"])
    assert code == 1 and json.loads(out)["status"] == "failed"


def test_progress_bar_on_a_pipe_prints_deciles():
    stream = io.StringIO()
    bar = cli.ProgressBar(stream)
    for k in range(1, 101):
        bar(k / 100, {"time_s": k * 1e-7, "steps": k, "eta_s": 100 - k})
    lines = stream.getvalue().splitlines()
    assert (
        len(lines) == 11
        and "1.0 %" in lines[0]
        and lines[-1].startswith("[" + "#" * cli.BAR_WIDTH + "]")
    )
