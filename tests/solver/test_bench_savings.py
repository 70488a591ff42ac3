"""`bench/savings.py --same-state` (issue #6): each switch it flips on one run is the scene's
switch itself — the same entries of the step's options array, nothing else —, a flipped
option takes its work out of the step, and a restored snapshot replays the same steps to the
last bit. (The timings themselves are the host's, not tested.)"""

import numpy as np
import pytest

from solver import fields as f
from solver import step as st
from tests.solver.bench_scripts import load

PPC = 5  # a small scene: only the options and one short chunk are looked at


def stir(run):
    """The workpiece is at rest until the tool reaches it: random velocities (1 m/s), so that
    the pairs have velocity differences (XSPH's work) and the particles move."""
    rng = np.random.default_rng(3)
    run.state[f.VX] += rng.normal(0.0, 1.0, run.state.shape[1])
    run.state[f.VY] += rng.normal(0.0, 1.0, run.state.shape[1])


@pytest.mark.parametrize("name", list(load("savings").SAME_STATE))
def test_a_same_state_switch_sets_what_the_scenes_switch_sets(name):
    sv = load("savings")
    default = sv.switch_run(PPC, {}).opts
    expected = default.copy()
    for key, value in sv.SAME_STATE[name].items():
        assert default[key] != value  # the switch changes the default
        expected[key] = value
    np.testing.assert_array_equal(sv.switch_run(PPC, sv.SWITCHES[name]).opts, expected)


def test_xsph_off_on_the_running_cut_leaves_the_xsph_sums_zero_and_default_restores_it():
    sv = load("savings")
    run = sv.switch_run(PPC, {})
    cutting = load("cutting")
    cutting.advance_to_contact(run, 5)
    stir(run)
    default_opts = run.opts.copy()
    xsph = [f.XSPH_X, f.XSPH_Y]
    cutting.timed_steps(run, 5)
    assert np.abs(run.work[xsph]).max() > 0.0
    sv.set_switch(run, default_opts, "xsph off")
    assert run.opts[st.O_XSPH] == 0.0
    cutting.timed_steps(run, 5)
    assert not run.work[xsph].any()
    sv.set_switch(run, default_opts, "default")
    np.testing.assert_array_equal(run.opts, default_opts)
    cutting.timed_steps(run, 5)
    assert np.abs(run.work[xsph]).max() > 0.0


def test_a_restored_snapshot_replays_the_same_steps_bit_for_bit():
    sv = load("savings")
    cutting = load("cutting")
    run = sv.switch_run(PPC, {})
    cutting.advance_to_contact(run, 5)
    stir(run)
    start = sv.snapshot(run)
    cutting.timed_steps(run, 40)
    first = [a.copy() for a in (run.state, run.work, run.clock, run.ledger, run.tool)]
    assert not np.array_equal(first[0], start[0]["state"])  # the steps moved the particles
    sv.restore(run, start)
    np.testing.assert_array_equal(run.state, start[0]["state"])
    sv.set_switch(run, start[0]["opts"], "xsph off")  # another trajectory in between
    cutting.timed_steps(run, 40)
    sv.restore(run, start)
    cutting.timed_steps(run, 40)
    for a, b in zip(first, (run.state, run.work, run.clock, run.ledger, run.tool), strict=True):
        np.testing.assert_array_equal(a, b)
