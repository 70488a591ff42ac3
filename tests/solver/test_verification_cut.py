"""A tiny orthogonal cut end to end (physics.md §4, §6, §8): scene → time loop →
`build_result`. Ti6Al4V (TANH card), h_uc 0.1 mm at the 4-particle floor, 0.1 mm of cut at
600 m/min (so it takes ~7 000 steps, not 35 000)."""

import math

import numpy as np
import pytest

import solver


@pytest.fixture(scope="module")
def cut():
    scene = solver.load_scene(
        {"cut": {"length_mm": 0.1, "speed_m_min": 600.0}, "resolution": {"particles_per_chip": 4}}
    )
    calls = []
    result = solver.simulate(scene, progress=lambda frac, info: calls.append((frac, info)))
    return scene, result, calls


def test_tiny_cut_runs_with_forces_of_the_right_sign(cut):
    scene, result, calls = cut
    d = result.to_dict()
    h = d["health"]
    print(
        f"tiny cut: {h['particles']} particles, {h['steps']} steps, wall {h['wall_s']:.1f} s, "
        f"{h['pu_per_s']:.3g} PU/s; Fc {d['forces']['fc_n_per_mm']:.1f} N/mm, "
        f"Ft {d['forces']['ft_n_per_mm']:.1f} N/mm, energy balance {d['energy']['balance_error_pct']:+.2f} %"
    )
    assert h["nan_count"] == 0 and h["particles_lost"] == 0
    assert h["steps"] > 5000 and h["pu_per_s"] > 0
    fc, ft = d["forces"]["fc_n_per_mm"], d["forces"]["ft_n_per_mm"]
    # F_c resists the tool (> 0), the thrust pushes it off the workpiece (> 0); Ti6Al4V at
    # h_uc = 0.1 mm needs ~1–3 GPa of specific cutting energy, i.e. 100–300 N/mm
    assert 30.0 < fc < 400.0
    assert 0.0 < ft < fc
    series = result.series["fc_n_per_mm"]
    assert np.isfinite(series).all() and series.mean() > 0
    assert h["max_penetration_um"] < 25.0  # < dx
    assert abs(d["energy"]["balance_error_pct"]) < 10.0
    assert d["plastic_strain"]["max"] > 0.5  # the primary shear zone strains the chip heavily


def test_progress_is_reported_every_percent(cut):
    _, result, calls = cut
    fracs = [c[0] for c in calls]
    assert len(calls) == 100 and fracs == sorted(fracs) and fracs[-1] == pytest.approx(1.0)
    assert {"time_s", "steps", "eta_s"} <= set(calls[-1][1])
    assert calls[-1][1]["steps"] == result.to_dict()["health"]["steps"]


def test_progress_exception_stops_the_run():
    scene = solver.load_scene(
        {"cut": {"length_mm": 0.05, "speed_m_min": 600.0}, "resolution": {"particles_per_chip": 4}}
    )

    class Cancelled(Exception):
        pass

    def cancel(frac, info):
        if frac >= 0.03:
            raise Cancelled

    with pytest.raises(Cancelled):
        solver.simulate(scene, progress=cancel)


def test_temperature_rises_in_the_adiabatic_chip(cut):
    _, result, _ = cut
    t = result.to_dict()["temperatures"]
    assert t["max_chip_k"] is not None and 400.0 < t["max_chip_k"] < 1878.0
    assert math.isfinite(t["max_tool_contact_k"])


def test_internal_energy_is_plastic_viscous_and_elastic_without_artificial_stress():
    """With no artificial stress every term that changes e has a physical store: the internal
    energy equals plastic work + viscous heating + the elastic energy left in the stress field
    (outputs/energy.py), so the unaccounted part must vanish to the time integration's error.
    (With the artificial stress on, this cut's unaccounted part is −3.4 % of the tool work:
    the work of Gray 2001's R_ij, docs/validation.md.)"""
    scene = solver.load_scene(
        {
            "cut": {"length_mm": 0.1, "speed_m_min": 600.0},
            "resolution": {"particles_per_chip": 4},
            "physics": {"artificial_stress": False},
        }
    )
    e = solver.simulate(scene).to_dict()["energy"]
    print(e)
    assert e["elastic_stored_j_per_mm"] > 0.01 * e["tool_work_j_per_mm"]  # a loaded workpiece
    assert abs(e["unaccounted_internal_j_per_mm"]) < 0.01 * e["tool_work_j_per_mm"]
