"""The run's health checks (physics.md §6, §7): an unstable run stops with a diagnosis, and a
failed (D ≥ 1) particle carries no deviatoric stress and no tension."""

import numpy as np
import pytest

import solver
from solver import chunk as ch
from solver import fields as f
from solver import material_params as mp
from solver import step as st
from solver.constitutive import constitutive_pass
from solver.driver import CHUNKS, CuttingRun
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


def test_failed_particle_is_not_stretched_below_its_reference_density():
    """Pulled apart (tr ∇v > 0), a failed particle keeps ρ ≥ ρ0 — the crack opens between
    particles — while an intact one expands by continuity, ρ(1 − Δt tr ∇v)."""
    mat = card_to_params(get_card("A2024T351-JC"))
    rho0 = mat[mp.RHO0]
    state = np.zeros((f.N_STATE, 3))
    state[f.RHO] = rho0
    state[f.RHO, 2] = 1.02 * rho0  # compressed and failed: continuity as usual
    state[f.MASS] = 1.0
    work = np.zeros((f.N_WORK, 3))
    work[f.GXX] = 1e5  # 1/s: Δt tr ∇v = 1e-4
    opts = np.zeros(st.O_SIZE)
    opts[st.O_DAMAGE] = 1.0
    dmg = np.array([1.0, 0.0, 1.0])
    constitutive_pass(state, work, np.zeros(1), dmg, mat, opts, 1e-9)
    assert state[f.RHO, 0] == rho0 and state[f.P, 0] == 0.0
    assert state[f.RHO, 1] == pytest.approx(rho0 * (1.0 - 1e-4), rel=1e-12)
    assert state[f.RHO, 2] == pytest.approx(1.02 * rho0 * (1.0 - 1e-4), rel=1e-12)
    assert state[f.P, 2] > 0.0


@pytest.fixture()
def damage_run():
    scene = solver.load_scene(
        {
            "material": "A2024T351-JC",
            "physics": {"damage": True},
            "cut": {"length_mm": 0.05},
            "resolution": {"particles_per_chip": 4},
        }
    )
    r = CuttingRun(scene)
    r.warm_up()
    return r


@pytest.mark.parametrize("threads", [1, 2])
def test_detached_fragment_leaving_the_box_is_eroded_with_its_energy(damage_run, threads):
    run = damage_run
    run.use_threads(threads, min_particles=0)  # two half-pair blocks: the side rows resized too
    s = run.state
    n0 = s.shape[1]
    free = s[f.FIXED] == 0.0
    top_row = np.flatnonzero(free & (s[f.Y] > s[f.Y].max() - 0.5 * run.dx))
    top = top_row[np.argsort(s[f.X, top_row])[top_row.size // 2]]  # mid top row, not held
    near = np.argsort(np.hypot(s[f.X] - s[f.X, top], s[f.Y] - s[f.Y, top]))[:3]
    s[f.Y, near] += 1.0  # a metre up, out of the box, together: one fragment
    s[f.VY, near] = 50.0
    s[f.E_INT, near] = 2.0e4
    mass = s[f.MASS, near].sum()
    _, why = run._chunk(run.t_end)
    assert why == ch.LOST
    run._check(why)  # no diagnosis: the fragment is removed
    assert run.state.shape[1] == n0 - 3 and run.particles_eroded == 3
    assert run.side.shape[-1] == (n0 - 3 if threads > 1 else 1)
    assert run.ns.vl.shape[0] == n0 - 3 and run.penetration.size == n0 - 3
    assert run.eroded["kinetic"] == pytest.approx(0.5 * mass * 50.0**2)
    assert run.eroded["internal"] == pytest.approx(mass * 2.0e4)
    assert np.all(run.state[f.Y] < 0.5)
    n_done, why = run._chunk(0.5 * run.t_end / CHUNKS)  # the cut goes on with the rest
    assert n_done > 0 and why == ch.DONE
    rec = run.record()
    assert rec["particles"] == n0 and rec["particles_eroded"] == 3
    assert rec["energy"]["eroded_kinetic_j_per_m"] == pytest.approx(0.5 * mass * 50.0**2)


def test_material_linked_to_the_base_leaving_the_box_is_still_lost(damage_run):
    run = damage_run
    run.state[f.Y] += 1.0  # the whole workpiece, held base included: not a fragment
    _, why = run._chunk(run.t_end)
    with pytest.raises(solver.InstabilityError) as e:
        run._check(why)
    assert e.value.diagnosis["check"] == "particles_lost"
    assert run.particles_eroded == 0


def test_fragments_are_the_components_without_a_held_particle(damage_run):
    run = damage_run
    s = run.state
    free = np.flatnonzero(s[f.FIXED] == 0.0)
    lone = free[np.argmax(s[f.Y, free])]
    s[f.Y, lone] += 10.0 * run.h  # above the workpiece, apart from it, still inside the box
    label, anchored = run.fragments()
    detached = ~anchored[label]
    assert detached[lone] and np.count_nonzero(detached) == 1
    inside = free[np.argsort(s[f.Y, free])[free.size // 2]]
    run.dmg[inside] = 1.0  # failed in place: it bonds to nothing, its neighbours stay bonded
    label, anchored = run.fragments()
    detached = ~anchored[label]
    assert detached[inside] and np.count_nonzero(detached) == 2
    assert run.state_dict()["bonded"].sum() == s.shape[1] - 2
