"""`bench/savings.py` (issue #6): with `--same-state` each switch it flips on one run is the
scene's switch itself — the same entries of the step's options array, nothing else —, a
flipped option takes its work out of the step, and a restored snapshot replays the same steps
to the last bit; the freezing comparison pairs each seed's arms and merges the runs of several
outputs; the nudged arm moves the lattice by a rounding's size only. (The timings themselves
are the host's, not tested.)"""

import json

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


def fake_run(arm, seed, fc, wall=10.0):
    return {"arm": arm, "freeze": arm == "on", "seed": seed, "fc_n_per_mm": fc,
            "ft_n_per_mm": 0.5 * fc, "ra_um": 1.0, "chip_mm": 0.2, "wall_s": wall}  # fmt: skip


def test_the_freezing_arms_are_paired_seed_by_seed_and_merged(tmp_path, capsys):
    sv = load("savings")
    runs = {
        "on": [fake_run("on", 0, 101.0, 9.0), fake_run("on", 1, 99.0, 9.0)],
        "off": [fake_run("off", 0, 100.0), fake_run("off", 1, 100.0)],
        "nudged": [fake_run("nudged", 0, 98.0), fake_run("nudged", 1, 103.0)],
    }
    out = sv.freezing_summary(runs, None, "default", "draft")
    on = out["paired"]["on"]["fc_n_per_mm"]
    assert on["per_seed_pct"] == pytest.approx([1.0, -1.0])
    assert on["mean_abs_pct"] == pytest.approx(1.0)  # the means agree, the pairs do not
    assert out["diff_pct"]["fc_n_per_mm"] == pytest.approx(0.0)
    assert out["paired"]["nudged"]["fc_n_per_mm"]["mean_abs_pct"] == pytest.approx(2.5)
    assert out["time_saved_pct"] == pytest.approx(10.0)
    # a run that stopped has no pair; the other seed's pair stands
    runs["off"][1] = {"arm": "off", "freeze": False, "seed": 1, "diagnosis": {"check": "nan"}}
    assert sv.paired(runs, "on")["seeds"] == [0]
    # --merge: the runs of two --json outputs, summarised as one ensemble
    runs["off"][1] = fake_run("off", 1, 100.0)
    for k, seed in enumerate((0, 1)):
        part = {arm: [r for r in rs if r["seed"] == seed] for arm, rs in runs.items()}
        fz = {"scene": "default", "tier": "draft", "runs": part}
        (tmp_path / f"{k}.json").write_text("noise\n" + json.dumps({"freezing": fz}) + "\n")
    assert sv.main(["--merge", str(tmp_path / "0.json"), str(tmp_path / "1.json"), "--json"]) == 0
    merged = json.loads(capsys.readouterr().out.strip().splitlines()[-1])["freezing"]
    assert merged["seed_list"] == [0, 1]
    assert merged["paired"]["on"]["fc_n_per_mm"]["per_seed_pct"] == pytest.approx([1.0, -1.0])


def test_the_nudged_arm_moves_the_lattice_by_a_rounding_only():
    sv = load("savings")
    from solver.workpiece import lattice

    dx = 1e-5
    state = lattice(40 * dx, 20 * dx, dx, 4430.0, 3)
    before = state.copy()
    sv.nudge_lattice(state, dx, seed=0)
    moved = np.abs(state[[f.X, f.Y]] - before[[f.X, f.Y]])
    free = before[f.FIXED] == 0.0
    assert (before[f.FIXED] != 0.0).any() and np.all(moved[:, ~free] == 0.0)
    ulp = np.spacing(np.abs(before[[f.X, f.Y]]).max())  # the sum itself rounds
    assert np.mean(moved[:, free] > 0.0) > 0.9 and moved.max() <= sv.NUDGE_DX * dx + ulp
    assert sv.NUDGE_DX * dx < 1e-4 * np.abs(before[f.X]).max()  # far below the lattice jitter
    other = before.copy()
    sv.nudge_lattice(other, dx, seed=1)
    assert not np.array_equal(other, state)  # each seed its own nudge
    with pytest.raises(SystemExit):
        sv.main(["--only", "freeze", "--arms", "on,nudged"])  # off is what both are paired with
