"""The stability suite (physics.md §7; solver/stability_suite.py; docs/stability.md).

Every extreme scene has one acceptable outcome class — completed with finite results and an
energy error under the bound, refused up front with the reason, or diagnosed — never NaN or
silent nonsense. The refusals and the classifier are checked in milliseconds; the runs of the
suite (ppc 4, cut 0.05 mm each) are `slow`: a few seconds each on an idle 2-core machine,
minutes each on a loaded one (docs/stability.md gives the measured wall times).
"""

from __future__ import annotations

import math

import pytest

import solver
from solver import material_params as mp
from solver.scene import load_scene
from solver.stability_suite import ENERGY_BOUND_PCT, SCENES, classify, judge, scene_for
from solver.timestep import heat_dt_limit, stable_dt, wave_speed_m_s

REFUSED = {
    "ppc_3": "resolution.particles_per_chip",
    "rake_minus35": "tool.rake_deg",
    "speed_0_5": "cut.speed_m_min",
    "ti_damage_on": "physics.damage",
    "a2024_conduction": "physics.thermal",
}

# Measured outcomes of the runnable scenes (bench/stability.py at this same size, ppc 4 and a
# 0.05 mm cut; docs/stability.md). A scene not measured there is held to "not nonsense" only.
MEASURED: dict[str, str] = {
    name: "completed"
    for name in (
        "baseline_ppc4", "speed_1000", "rake_minus20", "rake_plus30", "ploughing_r100",
        "mu_0", "mu_1", "aisi4340", "ofhc_copper", "a2024_damage_off", "a2024_damage_on",
        "copper_conduction",
    )
}  # fmt: skip


@pytest.mark.parametrize("name", sorted(REFUSED))
def test_refused_up_front_with_the_field_and_reason(name):
    scene = scene_for(name)
    if name == "ppc_3":  # SMALL sets ppc 4; this entry's own value must win
        assert scene["resolution"]["particles_per_chip"] == 3
    o = classify(name, scene, simulate=_must_not_run)
    assert o.outcome == "refused"
    assert o.reason.startswith(REFUSED[name] + ": ") and len(o.reason) > len(REFUSED[name]) + 10


def _must_not_run(scene, progress=None):
    raise AssertionError("a refused scene must not reach the time loop")


def test_runnable_scenes_validate():
    for name in set(SCENES) - set(REFUSED):
        load_scene(scene_for(name))  # raises if the suite itself is malformed


def _result(**over):
    base = {
        "forces": {"fc_n_per_mm": 250.0, "ft_n_per_mm": 120.0},
        "energy": {"balance_error_pct": 3.0},
        "health": {
            "nan_count": 0,
            "dt_min_s": 1e-9,
            "dt_max_s": 2e-9,
            "wall_s": 1.0,
            "particles": 10,
            "steps": 5,
        },
    }
    for k, v in over.items():
        base[k] = {**base[k], **v}
    return base


def test_judge_names_every_kind_of_nonsense():
    assert judge(_result()) is None
    assert "non-finite" in judge(_result(health={"nan_count": 3}))
    assert "fc_n_per_mm" in judge(_result(forces={"fc_n_per_mm": None}))
    assert "fc_n_per_mm" in judge(_result(forces={"fc_n_per_mm": math.nan}))
    assert "exceeds the bound" in judge(
        _result(energy={"balance_error_pct": -ENERGY_BOUND_PCT - 1})
    )
    assert "no energy balance" in judge(_result(energy={"balance_error_pct": None}))


def _fake(outcome):
    def run(scene, progress=None):
        if outcome == "diagnosed":
            raise solver.InstabilityError({"check": "dt_collapse", "message": "Δt fell", "step": 9})
        if outcome == "crash":
            raise ZeroDivisionError("boom")
        body = _result(energy={"balance_error_pct": 90.0}) if outcome == "bad" else _result()
        return type("R", (), {"to_dict": lambda self: body})()

    return run


def test_classify_outcome_classes():
    scene = scene_for("baseline_ppc4")
    assert classify("x", scene, simulate=_fake("ok")).outcome == "completed"
    d = classify("x", scene, simulate=_fake("diagnosed"))
    assert d.outcome == "diagnosed" and d.reason.startswith("dt_collapse") and d.steps == 9
    assert classify("x", scene, simulate=_fake("bad")).outcome == "nonsense"
    crash = classify("x", scene, simulate=_fake("crash"))
    assert crash.outcome == "nonsense" and "ZeroDivisionError" in crash.reason


def test_heat_limit_never_binds_at_the_finest_resolution_the_validator_allows():
    # physics.md §7 names the heat limit 0.4 dx²/α; for the most diffusive card (OFHC copper)
    # at the finest scene (h_uc 5 µm, ppc 100: dx = 50 nm) it is still ~1.9x the CFL step.
    # Worked by hand: α = 386/(8960·383) = 1.12e-4 m²/s → 0.4·(5e-8)²/1.12e-4 = 8.9e-12 s.
    sc = load_scene(
        {
            "material": "OFHC-Cu-JC",
            "physics": {"thermal": "conduction"},
            "cut": {"uncut_chip_thickness_mm": 0.005},
            "resolution": {"particles_per_chip": 100},
        }
    )
    mat = sc.material_params
    dx = 0.005e-3 / 100
    heat = heat_dt_limit(dx, mat)
    assert heat == pytest.approx(0.4 * dx**2 * mat[mp.RHO0] * mat[mp.CP] / mat[mp.CONDUCTIVITY])
    cfl = stable_dt(0.3, 1.5 * dx, wave_speed_m_s(mat), sc.si["cutting_speed_m_s"], math.inf)
    assert heat > 1.5 * cfl  # the heat limit is a guard, not the step, on every allowed scene


RUNNABLE = sorted(set(SCENES) - set(REFUSED) - {"speed_10"})


@pytest.mark.slow
@pytest.mark.parametrize("name", RUNNABLE)
def test_extreme_scene_outcome(name):
    o = classify(name, scene_for(name))
    assert o.outcome != "nonsense", o.reason
    if name in MEASURED:
        assert o.outcome == MEASURED[name], o.reason
    if o.outcome == "completed":
        assert abs(o.energy_error_pct) <= ENERGY_BOUND_PCT
        assert 0 < o.dt_min_s <= o.dt_max_s
    else:
        assert o.outcome == "diagnosed" and o.diagnosis["check"]
