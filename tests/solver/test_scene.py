"""Scene validation, defaults, tiers, the workpiece extent, factor parameters."""

import json
import math

import numpy as np
import pytest

import solver
from solver.scene import DEFAULT_SCENE, workpiece_extent


def test_defaults_of_physics_md():
    scene = solver.load_scene({})
    d = scene.data
    assert d["material"] == "Ti6Al4V-TANH-Niu2019"
    assert d["tool"] == {"rake_deg": 0.0, "clearance_deg": 11.0, "edge_radius_um": 20.0}
    assert d["cut"] == {
        "speed_m_min": 120.0,
        "uncut_chip_thickness_mm": 0.1,
        "length_mm": 0.5,
        "width_mm": 1.0,
    }
    assert d["friction"] == 0.3
    assert d["resolution"] == {"particles_per_chip": 10, "smoothing_ratio": 1.5, "lattice_seed": 0}
    assert d["physics"] == {
        "thermal": "adiabatic",
        "damage": False,
        "artificial_stress": True,
        "artificial_stress_smoothing": True,
        "friction_predicted_slip": True,
        "xsph": True,
        "density_reinit_interval": 0,
        "kernel_correction": True,
        "momentum_correction": True,
        "artificial_viscosity_alpha": 1.0,
        "artificial_viscosity_beta": 1.0,
        "contact_stiffness": 1.0,
        "cfl": 0.3,
        "eos": "linear",
        "freeze": False,
    }
    assert d["output"] == {
        "snapshots": ["plastic_strain"],
        "vtk": False,
        "outlier_rule_um": 0.5,
        "nose_radius_mm": None,
    }
    assert scene.tier == "standard"
    assert scene.card["name"] == "Ti6Al4V-TANH-Niu2019"
    assert scene.material_params.shape == (32,)
    assert DEFAULT_SCENE == d


def test_round_trip_and_json_safe():
    scene = solver.load_scene({"tool": {"rake_deg": 7}, "material": solver.get_card("OFHC-Cu-JC")})
    text = json.dumps(scene.to_dict(), allow_nan=False)
    again = solver.load_scene(json.loads(text))
    assert again.data == scene.data
    assert isinstance(scene.data["tool"]["rake_deg"], float)


@pytest.mark.parametrize("tier, ppc", [("draft", 6), ("standard", 10), ("fine", 20)])
def test_tier_sets_particles_per_chip(tier, ppc):
    scene = solver.load_scene({"resolution": {"particles_per_chip": 4}}, tier=tier)
    assert scene.tier == tier and scene.data["resolution"]["particles_per_chip"] == ppc


def test_custom_resolution_and_bad_tier():
    assert solver.load_scene({"resolution": {"particles_per_chip": 4}}).tier == "custom"
    assert solver.load_scene({"resolution": {"particles_per_chip": 6.0}}).tier == "draft"
    with pytest.raises(solver.SceneError) as err:
        solver.load_scene({}, tier="coarse")
    assert err.value.field == "tier"


@pytest.mark.parametrize(
    "scene, field, words",
    [
        ({"tool": {"rake_deg": 50}}, "tool.rake_deg", "outside"),
        ({"tool": {"rake_deg": -31}}, "tool.rake_deg", "outside"),
        ({"tool": {"clearance_deg": 0.5}}, "tool.clearance_deg", "outside"),
        ({"tool": {"edge_radius_um": 250}}, "tool.edge_radius_um", "outside"),
        ({"tool": {"rake": 5}}, "tool.rake", "rake_deg"),
        ({"cut": {"speed_m_min": 0.5}}, "cut.speed_m_min", "outside"),
        ({"cut": {"speed_m_min": "fast"}}, "cut.speed_m_min", "number"),
        ({"cut": {"speed_m_min": float("nan")}}, "cut.speed_m_min", "finite"),
        ({"cut": {"uncut_chip_thickness_mm": 3}}, "cut.uncut_chip_thickness_mm", "outside"),
        ({"cut": {"length_mm": 0.01}}, "cut.length_mm", "outside"),
        ({"cut": {"width_mm": 0}}, "cut.width_mm", "outside"),
        ({"friction": -0.1}, "friction", "outside"),
        ({"friction": True}, "friction", "number"),
        ({"frictoin": 0.2}, "frictoin", "friction"),
        ({"rake_deg": 5}, "rake_deg", "tool.rake_deg"),
        ({"tool": 5}, "tool", "object"),
        ({"resolution": {"particles_per_chip": 3}}, "resolution.particles_per_chip", "4"),
        ({"resolution": {"particles_per_chip": 6.5}}, "resolution.particles_per_chip", "whole"),
        ({"resolution": {"smoothing_ratio": 2.5}}, "resolution.smoothing_ratio", "outside"),
        ({"resolution": {"lattice_seed": -1}}, "resolution.lattice_seed", "outside"),
        ({"resolution": {"lattice_seed": 2.5}}, "resolution.lattice_seed", "whole"),
        ({"physics": {"thermal": "conductive"}}, "physics.thermal", "conduction"),
        ({"physics": {"damage": 1}}, "physics.damage", "true or false"),
        ({"physics": {"contact_stiffness": 0.05}}, "physics.contact_stiffness", "outside"),
        ({"physics": {"eos": "ideal_gas"}}, "physics.eos", "linear"),
        ({"output": {"snapshots": ["strain"]}}, "output.snapshots[0]", "plastic_strain"),
        ({"output": {"outlier_rule_um": 0}}, "output.outlier_rule_um", "outside"),
        ({"output": {"nose_radius_mm": -1}}, "output.nose_radius_mm", "outside"),
        ({"material": 3}, "material", "card"),
    ],
)
def test_bad_scenes_name_the_field(scene, field, words):
    with pytest.raises(solver.SceneError) as err:
        solver.load_scene(scene)
    assert err.value.field == field
    assert words in err.value.reason
    assert str(err.value).startswith(f"{field}: ")


def test_physics_checked_against_the_card():
    with pytest.raises(solver.SceneError, match="physics.damage: .*D1..D5"):
        solver.load_scene({"physics": {"damage": True}})
    solver.load_scene({"material": "A2024T351-JC", "physics": {"damage": True}})
    with pytest.raises(solver.SceneError, match="physics.thermal: .*conductivity"):
        solver.load_scene({"material": "AISI1045-JC-Jaspers", "physics": {"thermal": "conduction"}})
    solver.load_scene({"physics": {"thermal": "conduction"}})
    with pytest.raises(solver.SceneError, match="output.snapshots"):
        solver.load_scene({"physics": {"thermal": "off"}, "output": {"snapshots": ["temperature"]}})
    nomg = solver.get_card("OFHC-Cu-JC")
    del nomg["eos"]
    with pytest.raises(solver.SceneError, match="physics.eos"):
        solver.load_scene({"material": nomg, "physics": {"eos": "mie_gruneisen"}})
    mg = solver.load_scene({"physics": {"eos": "mie_gruneisen"}})
    assert mg.material_params[28] == 1.0


def test_unknown_card_in_scene_is_a_card_error():
    with pytest.raises(solver.CardError) as err:
        solver.load_scene({"material": "Ti6Al4V"})
    assert err.value.field == "material"
    with pytest.raises(solver.CardError) as err:
        solver.load_scene({"material": {**solver.get_card("OFHC-Cu-JC"), "poisson_ratio": 0.6}})
    assert err.value.field == "material.poisson_ratio"


def test_workpiece_extent_and_particle_estimate():
    scene = solver.load_scene({})
    length, height, dx = workpiece_extent(scene)
    h_uc, ppc = 0.1e-3, 10
    assert dx == pytest.approx(h_uc / ppc)
    assert height == pytest.approx(max(3 * h_uc, h_uc + 6 * dx))
    # cut 0.5 mm + 4 h_uc + edge radius 20 µm + 3 fixed columns of 10 µm
    assert length == pytest.approx(0.5e-3 + 0.4e-3 + 20e-6 + 3 * dx)
    assert math.isclose(length / dx, round(length / dx), abs_tol=1e-9)
    assert scene.estimate_particles() == 95 * 30
    fine = solver.load_scene({}, tier="fine")
    assert fine.estimate_particles() == 187 * 60  # (0.5 + 0.4 + 0.02 + 3·0.005) mm / 5 µm


def test_particle_update_estimate_by_hand_and_against_a_run():
    """Scene.estimate_particle_updates (the service's queue order): particles × travel / v_c /
    Δt0, travel = cut + edge radius + dx/4, Δt0 = CFL h/(c + v_c); and within 25 % of what a
    real (small) cut takes — the steps grow as the chip speeds up and Δt shrinks. (The default
    scene at the standard tier: 2 850 × 366 648 estimated, 2 850 × 366 860 run,
    docs/accuracy.md.)"""
    scene = solver.load_scene({})
    mat = scene.material_params
    from solver import material_params as mp

    c = math.sqrt((mat[mp.BULK] + 4 * mat[mp.SHEAR] / 3) / mat[mp.RHO0])
    dt = 0.3 * 1.5 * 10e-6 / (c + 2.0)
    travel = 0.5e-3 + 20e-6 + 0.25 * 10e-6
    assert scene.estimate_particle_updates() == pytest.approx(2850 * travel / 2.0 / dt, rel=1e-12)
    small = solver.load_scene(
        {
            "resolution": {"particles_per_chip": 4},
            "cut": {"length_mm": 0.05, "uncut_chip_thickness_mm": 0.2},
        }
    )
    health = solver.simulate(small).to_dict()["health"]
    done = health["particles"] * health["steps"]
    assert 0.8 < done / small.estimate_particle_updates() < 1.25


def test_max_particles_refused_with_estimate():
    with pytest.raises(solver.SceneError) as err:
        solver.load_scene({}, tier="fine", max_particles=1000)
    assert err.value.field == "resolution.particles_per_chip"
    assert "11220" in err.value.reason
    assert solver.load_scene({}, max_particles=2850).estimate_particles() == 2850


def test_apply_parameters_dot_paths():
    base = {"tool": {"rake_deg": 0}}
    out = solver.apply_parameters(
        base, {"tool.rake_deg": np.float64(7), "cut.speed_m_min": 60, "material": "OFHC-Cu-JC"}
    )
    assert base == {"tool": {"rake_deg": 0}}
    assert out == {"tool": {"rake_deg": 7.0}, "cut": {"speed_m_min": 60}, "material": "OFHC-Cu-JC"}
    assert type(out["tool"]["rake_deg"]) is float
    assert solver.load_scene(out).data["tool"]["rake_deg"] == 7.0
    with pytest.raises(solver.SceneError) as err:
        solver.apply_parameters(base, {"tool.rake": 7})
    assert err.value.field == "tool.rake" and "tool.rake_deg" in err.value.reason


def test_scene_parameters_for_the_factor_picker():
    params = {p["parameter"]: p for p in solver.SCENE_PARAMETERS}
    assert set(params) == {
        "tool.rake_deg",
        "tool.clearance_deg",
        "tool.edge_radius_um",
        "cut.speed_m_min",
        "cut.uncut_chip_thickness_mm",
        "friction",
        "material",
        "resolution.particles_per_chip",
    }
    for p in solver.SCENE_PARAMETERS:
        assert {"parameter", "label", "unit", "default", "min", "max", "kind"} <= set(p)
        if p["kind"] != "card":
            assert p["limit_min"] <= p["min"] <= p["default"] <= p["max"] <= p["limit_max"]
            solver.load_scene(solver.apply_parameters({}, {p["parameter"]: p["min"]}))
            solver.load_scene(solver.apply_parameters({}, {p["parameter"]: p["max"]}))
    assert "Ti6Al4V-TANH-Niu2019" in params["material"]["choices"]
    assert params["resolution.particles_per_chip"]["kind"] == "int"
    json.dumps(solver.SCENE_PARAMETERS, allow_nan=False)


def test_lattice_seed_jitters_only_the_free_particles():
    """resolution.lattice_seed: 0 is the lattice as built; k > 0 moves each free particle by
    at most LATTICE_JITTER_DX · dx in x and y, the same for the same k, different for another
    k; fixed particles, reference positions and masses stay as built."""
    from solver import fields as f
    from solver.driver import CuttingRun
    from solver.workpiece import LATTICE_JITTER_DX

    def state(seed):
        scene = solver.load_scene({"resolution": {"lattice_seed": seed}}, tier="draft")
        run = CuttingRun(scene)
        return run.state.copy(), run.dx

    built, dx = state(0)
    one, _ = state(1)
    again, _ = state(1)
    other, _ = state(2)
    assert solver.load_scene({}).data["resolution"]["lattice_seed"] == 0
    free = built[f.FIXED] == 0.0
    assert 0 < free.sum() < free.size
    np.testing.assert_array_equal(one, again)
    for row in (f.X, f.Y):
        moved = one[row] - built[row]
        assert np.all(moved[~free] == 0.0)
        assert np.all(np.abs(moved[free]) <= LATTICE_JITTER_DX * dx)
        assert np.abs(moved[free]).max() > 0.5 * LATTICE_JITTER_DX * dx  # it does jitter
        assert np.count_nonzero(other[row] != one[row]) == free.sum()
    untouched = [r for r in range(built.shape[0]) if r not in (f.X, f.Y)]
    np.testing.assert_array_equal(one[untouched], built[untouched])
