"""The run's health checks (physics.md §6, §7): an unstable run stops with a diagnosis, and a
failed (D ≥ 1) particle carries no deviatoric stress and no tension."""

import numpy as np
import pytest

import solver
from solver import fields as f
from solver import material_params as mp
from solver import step as st
from solver.constitutive import constitutive_pass
from solver.driver import CuttingRun
from solver.materials import card_to_params, get_card


@pytest.fixture()
def run():
    scene = solver.load_scene({"cut": {"length_mm": 0.05}, "resolution": {"particles_per_chip": 4}})
    r = CuttingRun(scene)
    r.warm_up()
    return r


def test_nan_is_diagnosed_with_place_and_time(run):
    run.state[f.VX, 17] = np.nan
    with pytest.raises(solver.InstabilityError) as e:
        run._check(0)
    d = e.value.diagnosis
    assert d["check"] == "nan" and d["where"]["particle"] == 17
    assert d["where"]["x_mm"] == pytest.approx(run.state[f.X, 17] * 1e3)
    assert d["step"] == 0 and d["time_s"] == 0.0


def test_lost_particle_stops_the_chunk(run):
    run.state[f.Y, 5] = 1.0  # a metre above the workpiece: outside the grid
    n_done, why = run._chunk(run.t_end)
    assert n_done == 0
    with pytest.raises(solver.InstabilityError) as e:
        run._check(why)
    assert (
        e.value.diagnosis["check"] == "particles_lost"
        and e.value.diagnosis["where"]["particle"] == 5
    )


def test_deep_penetration_is_diagnosed(run):
    run.penetration[3] = 2.0 * run.dx
    with pytest.raises(solver.InstabilityError) as e:
        run._check(0)
    assert e.value.diagnosis["check"] == "penetration"


def test_failed_particle_keeps_no_deviator_and_no_tension():
    mat = card_to_params(get_card("A2024T351-JC"))
    state = np.zeros((f.N_STATE, 2))
    state[f.RHO] = mat[mp.RHO0] * 0.99  # stretched: the EOS gives tension
    state[f.MASS] = 1.0
    state[f.SXX] = 1e8
    state[f.SYY] = -1e8
    work = np.zeros((f.N_WORK, 2))
    opts = np.zeros(st.O_SIZE)
    opts[st.O_DAMAGE] = 1.0
    dmg = np.array([1.0, 0.0])  # particle 0 has failed
    constitutive_pass(state, work, np.zeros(1), dmg, mat, opts, 1e-9)
    assert state[f.SXX, 0] == 0.0 and state[f.SYY, 0] == 0.0 and state[f.P, 0] == 0.0
    assert state[f.SXX, 1] == 1e8 and state[f.P, 1] < 0.0  # the intact one keeps both
