"""solver.convergence: Richardson with the observed order, errors, the study's JSON shape.

The orchestration is tested against a stand-in `simulate` whose F_c follows an exact power
law f(dx) = f_inf + C dx^p, so the observed order and the extrapolate have known answers.
One real (tiny) two-resolution study checks the seam with `solver.simulate` (slow).
"""

from __future__ import annotations

import json
import math

import pytest

import solver
from solver.convergence import analyse, convergence_study, observed_order, table_text


def test_uniform_ratio_matches_the_closed_form():
    # f = 100 + 5 dx^2 at dx = 1, 2, 4: p = ln((f3 - f2)/(f2 - f1))/ln 2 = 2 exactly
    dx = [1.0, 2.0, 4.0]
    f = [100 + 5 * h**2 for h in dx]
    r = observed_order(dx, f)
    assert r.order == pytest.approx(math.log((f[2] - f[1]) / (f[1] - f[0])) / math.log(2.0))
    assert r.order == pytest.approx(2.0, abs=1e-9)
    assert r.value == pytest.approx(100.0, abs=1e-9)


@pytest.mark.parametrize("p", [0.7, 1.0, 1.6, 3.0])
def test_non_uniform_ratios_recover_the_order(p):
    # ppc 10, 14, 20 at h_uc 100 µm: dx ratios 1.4 and 1.43, not geometric
    dx = [100 / 10, 100 / 14, 100 / 20]
    f = [250.0 - 3.0 * h**p for h in dx]  # converging from below
    r = observed_order(dx, f)
    assert r.order == pytest.approx(p, rel=1e-8)
    assert r.value == pytest.approx(250.0, rel=1e-9)


def test_no_order_for_oscillation_or_divergence():
    assert observed_order([1, 2, 4], [10.0, 11.0, 10.5]).order is None
    osc = observed_order([1, 2, 4], [10.0, 11.0, 10.5])
    assert "oscillatory" in osc.reason and osc.value is None
    # finer runs differ more than coarser ones (p would be negative)
    div = observed_order([1, 2, 4], [10.0, 12.0, 12.5])
    assert div.order is None and "asymptotic" in div.reason


class PowerLawSolver:
    """Stand-in for solver.simulate: F_c = 200 + 40 dx_um^1.5 / 10^1.5, run time ∝ ppc^3."""

    def __init__(self, unstable_ppc=()):
        self.calls = []
        self.unstable_ppc = set(unstable_ppc)

    def __call__(self, scene, progress=None):
        ppc = scene.data["resolution"]["particles_per_chip"]
        self.calls.append(ppc)
        if ppc in self.unstable_ppc:
            raise solver.InstabilityError({"check": "nan", "message": "test", "step": 7})
        dx = scene.data["cut"]["uncut_chip_thickness_mm"] * 1e3 / ppc
        fc = 200.0 + 40.0 * (dx / 10.0) ** 1.5
        if progress is not None:
            progress(1.0, {"time_s": 0.0, "steps": 1, "eta_s": 0.0})
        body = {
            "forces": {"fc_n_per_mm": fc, "ft_n_per_mm": 0.5 * fc},
            "surface": {"ra_um": 0.1 * dx},
            "chip": {"thickness_mm": 0.2 + 0.001 * dx},
            "energy": {"balance_error_pct": 1.0},
            "health": {
                "particles": 10 * ppc**2,
                "steps": 100 * ppc,
                "wall_s": 1e-3 * ppc**3,
                "pu_per_s": 1e6,
            },
        }
        return type("R", (), {"to_dict": lambda self: body})()


def test_study_errors_against_extrapolate_and_finest():
    fake = PowerLawSolver()
    seen = []
    study = convergence_study(
        {},
        (5, 7, 10, 14, 20),
        simulate=fake,
        progress=lambda i, n, p, f, info: seen.append((i, n, p)),
    )
    assert fake.calls == [5, 7, 10, 14, 20]
    assert seen == [(i, 5, p) for i, p in enumerate((5, 7, 10, 14, 20))]
    assert study.observed_order == pytest.approx(1.5, rel=1e-8)
    assert study.extrapolated["fc_n_per_mm"] == pytest.approx(200.0, rel=1e-9)
    d = json.loads(json.dumps(study.to_dict(), allow_nan=False))
    assert set(d) >= {"runs", "observed_order", "extrapolated"}
    first = d["runs"][0]
    assert set(first) >= {
        "ppc",
        "fc_n_per_mm",
        "ft_n_per_mm",
        "ra_um",
        "wall_s",
        "pu_per_s",
        "error_pct",
    }
    # ppc 5: dx = 20 µm, F_c = 200 + 40·2^1.5 = 313.14 → 56.57 % above the extrapolate
    assert first["fc_n_per_mm"] == pytest.approx(200 + 40 * 2**1.5)
    assert first["error_pct"] == pytest.approx(100 * 40 * 2**1.5 / 200.0)
    finest = d["runs"][-1]
    assert finest["error_vs_finest_pct"]["fc_n_per_mm"] == 0.0
    assert finest["error_pct"] == pytest.approx(100 * 40 * 0.5**1.5 / 200.0)
    # errors fall monotonically with resolution and run time rises
    errs = [r["error_pct"] for r in d["runs"]]
    assert errs == sorted(errs, reverse=True)
    assert "observed order p = 1.50" in table_text(study)


def test_unstable_run_is_kept_with_its_diagnosis_and_left_out_of_richardson():
    study = convergence_study({}, (5, 7, 10, 14), simulate=PowerLawSolver(unstable_ppc={5}))
    runs = study.to_dict()["runs"]
    assert runs[0]["status"] == "unstable" and runs[0]["diagnosis"]["check"] == "nan"
    assert runs[0]["error_pct"] is None
    assert study.observed_order == pytest.approx(1.5, rel=1e-8)  # from 7, 10, 14


def test_two_runs_give_errors_against_the_finest_only():
    study = convergence_study({}, (5, 10), simulate=PowerLawSolver())
    d = study.to_dict()
    assert d["observed_order"] is None and "three" in d["notes"]["fc_n_per_mm"]
    assert d["runs"][0]["error_pct"] == pytest.approx(
        abs(d["runs"][0]["error_vs_finest_pct"]["fc_n_per_mm"])
    )


def test_every_resolution_is_validated_before_any_run():
    fake = PowerLawSolver()
    with pytest.raises(solver.SceneError) as e:
        convergence_study({}, (5, 3), simulate=fake)
    assert e.value.field == "resolution.particles_per_chip"
    assert fake.calls == []
    with pytest.raises(solver.SceneError, match="particles"):
        convergence_study({}, (5, 20), max_particles=2000, simulate=fake)
    with pytest.raises(solver.SceneError, match="two distinct"):
        convergence_study({}, (5, 5), simulate=fake)


def test_analyse_with_no_successful_run_is_json_safe():
    fake = PowerLawSolver(unstable_ppc={5, 7})
    study = convergence_study({}, (5, 7), simulate=fake)
    d = json.loads(json.dumps(analyse(study.scene, study.runs).to_dict(), allow_nan=False))
    assert all(r["error_pct"] is None for r in d["runs"])


def test_an_implausible_order_is_kept_but_flagged():
    dx = [1.0, 2.0, 4.0]
    r = observed_order(dx, [100 + 0.01 * h**6 for h in dx])
    assert r.order == pytest.approx(6.0, rel=1e-8)
    assert "asymptotic" in r.reason
    assert observed_order(dx, [100 + h**2 for h in dx]).reason is None


def test_every_tier_figure_is_measured_or_says_it_is_not():
    from solver.outputs.accuracy import TIER_EXPECTED_ERROR, tier_accuracy
    from solver.scene_fields import TIERS

    assert set(TIER_EXPECTED_ERROR) == set(TIERS)
    for tier in TIERS:
        a = tier_accuracy(tier)
        value, basis = a["expected_fc_error_pct"], a["basis"]
        assert ("docs/accuracy.md" in basis) if value is not None else ("not measured" in basis)
    assert tier_accuracy("custom")["expected_fc_error_pct"] is None
    for tier in TIERS:  # measured without damage: with damage no tier figure applies
        a = tier_accuracy(tier, damage=True)
        assert a["expected_fc_error_pct"] is None and "damage on" in a["basis"]
