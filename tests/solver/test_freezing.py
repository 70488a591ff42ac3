"""Particle freezing (issue #6, solver/driver.py, solver/freezing.py): the criterion, that
frozen particles are skipped but stay neighbours, that they thaw as the tool comes near and in
the step a wave reaches their guard band, and that the bookkeeping (reordering frozen
particles last) changes nothing when nothing is frozen."""

import numpy as np
import pytest

import solver
from solver import chunk as ch
from solver import fields as f
from solver import freezing
from solver import material_params as mp
from solver import step as st
from solver import tool as tl
from solver.driver import CuttingRun
from solver.thermal import THERMAL_CONDUCTION

CREEP_M_S = 1e-12  # a speed far below any threshold: "at rest" means exactly at rest


def small_run(freeze=True, length_mm=0.3):
    # 0.3 mm of cut: the far zone ahead spans several cells, so the one-cell buffer leaves some
    scene = solver.apply_parameters(
        dict(solver.DEFAULT_SCENE),
        {"physics.freeze": freeze, "resolution.particles_per_chip": 4},
    )
    scene["cut"]["length_mm"] = length_mm
    run = CuttingRun(solver.load_scene(scene))
    run.warm_up()
    return run


def edge_distance(run):
    """Distance along the cut from the edge (the freezing criterion's D is measured in x)."""
    return np.abs(run.state[f.X] - run.tool[tl.T_CX])


def advance(run, fraction, refreeze=True):
    """Run the driver's chunk loop (with its reordering, freezing and thawing) to `fraction`
    of the cut; `refreeze` False: decide the frozen set once, at the start."""
    run._reorder()
    t_stop = fraction * run.t_end
    while run.clock[ch.C_T] < t_stop:
        n_done, why = run._chunk(min(t_stop, run.clock[ch.C_T] + 0.01 * run.t_end))
        run._sample(n_done, hold=why == ch.THAW)
        run._check(why)
        if refreeze and why != ch.THAW:
            run._reorder()


def by_origin(run):
    """The state with the particles in one order whatever the reordering (by x0, y0)."""
    s = run.state
    return s[:, np.lexsort((s[f.Y0], s[f.X0]))]


def distance_to(run, others: np.ndarray) -> np.ndarray:
    """Each particle's distance to the nearest particle of the boolean mask `others`."""
    s = run.state
    dx = s[f.X][:, None] - s[f.X][others][None, :]
    dy = s[f.Y][:, None] - s[f.Y][others][None, :]
    return np.hypot(dx, dy).min(axis=1) if others.any() else np.full(s.shape[1], np.inf)


def assert_buffered(run, mask, qualifies, some_far=False):
    """Frozen ⊆ qualifying; nothing within r_list of a non-qualifying particle is frozen; and
    everything qualifying farther than two cell diagonals from one is (the 3 × 3-cell rule;
    `some_far`: the scene has such particles)."""
    assert not (mask & ~qualifies).any()
    d = distance_to(run, ~qualifies)
    assert not mask[d < run.ns.r_list].any()
    far = qualifies & (d > 2.0 * np.sqrt(2.0) * run.ns.grid[2])
    assert far.any() or not some_far
    assert mask[far].all() and mask.any()


def test_only_far_particles_exactly_at_rest_freeze():
    run = small_run()
    d = edge_distance(run)
    # at the start the tool is at the right end: everything far from it lies ahead
    far = (run.state[f.X] < run.tool[tl.T_CX] - run.freeze_distance) & (d > run.freeze_distance)
    assert far.any() and (~far).any()
    assert_buffered(run, run.frozen_mask(), far, some_far=True)  # at rest, elastic
    s = run.state
    i_far = int(np.argmax(d))
    s[f.VX, i_far] = CREEP_M_S  # moving, however slowly
    j_far = int(np.argsort(d)[-2])
    s[f.EPS_P_RATE, j_far] = 1.0  # yielding
    k_far = int(np.argsort(d)[-40])
    run.work[f.GXY, k_far] = 1e-12  # straining: its stress changes
    mask = run.frozen_mask()
    quiet = far & ~np.isin(np.arange(d.size), [i_far, j_far, k_far])
    assert not mask[i_far] and not mask[j_far] and not mask[k_far]
    # nor their neighbours within r_list: those will be pushed or strained
    assert_buffered(run, mask, quiet)
    run.freeze_on = False
    assert not run.frozen_mask().any()


def test_a_frozen_block_thaws_when_a_neighbour_starts_to_move():
    """A frozen particle's own velocity is zero and its stress held, so by its own state it
    always qualifies; a wave reaching its active neighbours must thaw it."""
    run = small_run()
    run._reorder()
    frozen = np.arange(run.state.shape[1]) >= run.n_active
    assert frozen.any()
    s = run.state
    d = distance_to(run, frozen)
    edge = int(np.argmin(np.where(frozen, np.inf, d)))  # the active particle next to the block
    assert d[edge] < run.ns.r_list
    s[f.VY, edge] = CREEP_M_S
    mask = run.frozen_mask()
    reached = frozen & (np.hypot(s[f.X] - s[f.X, edge], s[f.Y] - s[f.Y, edge]) < run.ns.r_list)
    assert reached.any() and not mask[reached].any()
    assert mask[frozen & ~reached].any()  # the rest of the block stays frozen


def test_chip_particles_never_freeze_but_the_machined_part_does():
    run = small_run()
    s = run.state
    s[f.X] = run.tool[tl.T_CX] + 2.0 * run.freeze_distance  # every particle far behind, at rest
    chip = s[f.Y0] >= run.cut_line
    mask = run.frozen_mask()
    assert chip.any() and (~chip).any()
    assert not mask[chip].any()  # would-be chip: never
    # the machined workpiece below the cut line: frozen, but not within r_list of the chip
    assert_buffered(run, mask, ~chip)
    s[f.EPS_P, 0] = 0.1
    s[f.X, 0] = run.tool[tl.T_CX] - 2.0 * run.freeze_distance  # deformed, ahead: not frozen
    assert not run.frozen_mask()[0]


def test_frozen_particles_are_skipped_and_go_last():
    run = small_run()
    run._reorder()
    n = run.state.shape[1]
    assert 0 < run.n_active < n
    frozen_before = run.state[:, run.n_active :].copy()
    active_before = run.state[:, : run.n_active].copy()
    advance_steps = run._chunk(run.clock[ch.C_T] + 0.01 * run.t_end)[0]  # one driver chunk
    assert advance_steps > 0
    # the frozen tail is bit-for-bit unchanged, the active head has moved on
    assert np.array_equal(run.state[:, run.n_active :], frozen_before)
    assert not np.array_equal(run.state[:, : run.n_active], active_before)
    # after a chunk of tool travel the frozen ones are still beyond the physical margin
    margin = run.freeze_distance - run.chunk_travel_m
    assert np.all(edge_distance(run)[run.n_active :] > margin)


def test_an_accelerated_or_warmed_particle_is_not_at_rest():
    """v = 0 for one instant is not rest: a particle being accelerated (the wave's front),
    and with conduction one off room temperature, must not freeze."""
    run = small_run()
    s, w = run.state, run.work
    run._reorder()
    n_frozen = s.shape[1] - run.n_active
    w[f.AX, run.n_active :] = 1e-9
    assert not run.frozen_mask().any()
    w[f.AX] = 0.0
    assert np.count_nonzero(run.frozen_mask()) == n_frozen
    # with conduction, rest means exactly room temperature
    temp = np.full(s.shape[1], run.mat[mp.T_ROOM])
    opts = run.opts.copy()
    opts[st.O_THERMAL] = THERMAL_CONDUCTION
    assert freezing.rest_mask(s, w, temp, run.mat, opts).all()
    temp[3] += 1e-9
    rest = freezing.rest_mask(s, w, temp, run.mat, opts)
    assert not rest[3] and rest[np.arange(s.shape[1]) != 3].all()
    run.opts[st.O_REINIT] = 10.0  # the MLS re-initialisation resets densities at rest: none
    assert not run.frozen_mask().any()


def test_particles_thaw_as_the_tool_approaches():
    run = small_run()
    before = run.frozen_mask()
    run.tool[tl.T_CX] -= 0.5 * run.length  # the edge jumps half the workpiece ahead
    after = run.frozen_mask()
    assert np.count_nonzero(after) < np.count_nonzero(before)
    assert np.all(edge_distance(run)[before & ~after] <= run.freeze_distance)


@pytest.mark.parametrize("fraction", [0.3])
def test_nothing_frozen_gives_bit_identical_results(fraction):
    off = small_run(freeze=False, length_mm=0.05)
    on = small_run(freeze=True, length_mm=0.05)
    on.freeze_distance = 1.0  # 1 m: nothing is ever far enough
    advance(off, fraction)
    advance(on, fraction)
    assert on.n_active == on.state.shape[1]
    assert np.array_equal(off.state, on.state)
    assert off.particle_updates == on.particle_updates > 0


def test_the_guard_band_is_every_active_neighbour_of_the_frozen():
    run = small_run()
    run._reorder()
    n = run.state.shape[1]
    frozen = np.arange(n) >= run.n_active
    guard = np.zeros(n, dtype=bool)
    guard[run.guard] = True
    assert frozen.any() and guard.any() and not (guard & frozen).any()
    d = distance_to(run, frozen)
    # every particle a frozen one can see (within r_list) is frozen or a guard
    assert guard[~frozen & (d < run.ns.r_list)].all()
    # and a guard lies within the 3 × 3 cells of a frozen particle: two cell diagonals at most
    assert np.all(d[guard] <= 2.0 * np.sqrt(2.0) * run.ns.grid[2])
    assert run.guard.dtype == np.int64
    run.freeze_on = False
    run._reorder()
    assert run.n_active == n and run.guard.size == 0


def test_a_guard_leaving_rest_ends_the_chunk_and_thaws_the_cells_next_to_it():
    run = small_run()
    run._reorder()
    frozen_before = np.count_nonzero(np.arange(run.state.shape[1]) >= run.n_active)
    g = int(run.guard[0])
    x_g, y_g = run.state[f.X, g], run.state[f.Y, g]
    run.state[f.VY, g] = CREEP_M_S  # a wave reaches the guard band
    n_done, why = run._chunk(run.clock[ch.C_T] + 0.01 * run.t_end)
    assert why == ch.THAW and n_done == 1  # in the step it happened, not a chunk later
    run._sample(n_done, hold=True)
    assert run.series == [] and len(run._held) == 1  # the rows wait for the rest of the chunk
    run._check(why)
    assert run.thaws == 1
    frozen = np.arange(run.state.shape[1]) >= run.n_active
    assert 0 < np.count_nonzero(frozen) < frozen_before  # thawed near the guard only
    near = np.hypot(run.state[f.X] - x_g, run.state[f.Y] - y_g) < run.ns.r_list
    assert not frozen[near].any()
    # the rest of the chunk, and its force rows joined to the held ones as one chunk's samples
    t_stop = run.clock[ch.C_T] + 0.01 * run.t_end
    while run.clock[ch.C_T] < t_stop:
        n_done, why = run._chunk(t_stop)
        run._sample(n_done, hold=why == ch.THAW)
        run._check(why)
    assert run._held == [] and len(run.series) == 4  # SAMPLES_PER_CHUNK


def guard_switched_off(run):
    """The rule before the guard band: the frozen set waits for the next chunk boundary."""
    reorder = run._reorder

    def without_guard(thaw_only=False):
        reorder(thaw_only)
        run.guard = freezing.no_guard()

    run._reorder = without_guard


def test_the_first_wave_is_not_reflected_by_the_frozen_far_field():
    """At the start the far field is at rest and freezes; the tool's first touch sends an
    elastic wave across the workpiece in a few hundred steps, far less than a chunk. A frozen
    block that waits for the chunk boundary to thaw reflects it as a rigid wall (0.73 m/s =
    0.37 v_c apart from the unfrozen run at 2 % of this cut); thawed by its guards in the step
    the disturbance arrives, the run is the unfrozen one to the last bit."""
    fraction = 0.02
    off = small_run(freeze=False)
    advance(off, fraction)
    runs = {}
    for guarded in (True, False):
        on = small_run(freeze=True)
        if not guarded:
            guard_switched_off(on)
        on._reorder()
        assert on.n_active < on.state.shape[1]  # the far field starts frozen
        advance(on, fraction, refreeze=False)
        runs[guarded] = by_origin(on)
        assert on.particle_updates < off.particle_updates  # frozen particles were skipped
    ref = by_origin(off)
    v_c = off.scene.si["cutting_speed_m_s"]
    dv = np.hypot(runs[False][f.VX] - ref[f.VX], runs[False][f.VY] - ref[f.VY])
    assert dv.max() > 0.1 * v_c  # the scene does send the wave into the block
    assert np.array_equal(runs[True], ref)
