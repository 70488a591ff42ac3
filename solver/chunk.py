"""N time steps in one compiled call (physics.md §7): the step loop with no Python in it.

The driver calls `run_chunk` about a hundred times per cut (≈ 1 % of the cut each) and does its
checks, progress and particle reordering in between. Per step (step.py): when due, bin the
particles and gather the Verlet list (neighbours.py); the gradient pass (this step's pairs,
W, ∇W, velocity gradient); constitutive update; force pass; contact + motion; MLS density
re-initialisation every `O_REINIT` steps (0: never, the default); tool motion; new Δt. Every
step writes one row of the force/time buffers. With O_HALF_PAIRS the gradient and force passes
run on the half list, each pair once, one block of particles per thread (step.py's half-pair
passes). The Verlet list is rebuilt at the start of
each chunk (the driver reorders particles between chunks) and whenever the sum of the steps'
largest displacements reaches half the skin.
"""

from numba import njit

from solver import contact as ct
from solver import step as st
from solver import tool as tl
from solver.artificial_stress import smoothed_artificial_stress
from solver.constitutive import constitutive_pass
from solver.density_reinit import reinitialise_density
from solver.freezing import guard_stirred
from solver.neighbours import bin_particles, gather_neighbours, list_radius
from solver.timestep import stable_dt

# clock = float64 [t, dt, steps, initial dt]
C_T = 0
C_DT = 1
C_STEP = 2
C_DT0 = 3

# why run_chunk returned
DONE = 0  # reached t_stop
BUFFER_FULL = 1
LOST = 2  # a particle left the neighbour grid
NEIGHBOUR_OVERFLOW = 3  # the Verlet list is full (neighbours.NeighbourSearch.grow)
DT_COLLAPSE = 4  # Δt below 1e-3 of the initial one, or not finite
DT_COLLAPSE_RATIO = 1e-3
THAW = 5  # a guard of the frozen particles left rest (freezing.py): thaw before the next step


@njit(cache=True, fastmath=False)
def half_lists(opts):
    """Whether the step runs the half-pair passes on half lists (each pair once): O_HALF_PAIRS
    on and no MLS density re-initialisation, which reads the full list."""
    return opts[st.O_HALF_PAIRS] != 0.0 and int(opts[st.O_REINIT]) == 0


@njit(cache=True, fastmath=False)
def run_chunk(
    state,
    work,
    temp,
    dmg,
    grid,
    cell_start,
    cell_count,
    cell_particles,
    particle_cell,
    vl,
    vnn,
    nbr,
    nnb,
    nb_dwr,
    nb_w,
    mat,
    opts,
    tool,
    ledger,
    penetration,
    clock,
    t_stop,
    buf_t,
    buf_fc,
    buf_ft,
    buf_dt,
    side,
    pk,
    guard,
    n_active=-1,
):
    """Advance until clock[C_T] ≥ t_stop; returns (steps done, reason). Only the particles
    i < n_active are advanced (the driver puts frozen ones last); n_active < 0: all. `side`:
    the half-pair passes' rows, one block per thread (step.half_side_buffer); `pk`: the
    gradient and smoothing passes' packed rows of every particle (packed.pair_buffer); `guard`:
    the frozen particles' guard band (freezing.py; `freezing.no_guard()` when none is frozen)."""
    h = opts[st.O_H]
    r_list = list_radius(h, opts[st.O_DX])
    half_skin = 0.5 * (r_list - 2.0 * h)
    reinit = int(opts[st.O_REINIT])
    half = half_lists(opts)
    smooth_as = opts[st.O_ART_STRESS] > 0.0 and opts[st.O_AS_SMOOTH] != 0.0
    s = 0
    moved = half_skin  # max displacement bound since the list was built: rebuild first
    while clock[C_T] < t_stop:
        if s >= buf_t.shape[0]:
            return s, BUFFER_FULL
        dt = clock[C_DT]
        if not (moved < half_skin):  # (also when moved is NaN)
            lost = bin_particles(state, grid, cell_start, cell_count, cell_particles, particle_cell)
            if lost > 0:
                return s, LOST
            most = gather_neighbours(
                state, grid, cell_start, cell_particles, particle_cell, vl, vnn, r_list, n_active,
                half,
            )  # fmt: skip
            if most > vl.shape[1]:
                return s, NEIGHBOUR_OVERFLOW  # before this step changed anything: widen, resume
            moved = 0.0
        if half:
            st.gradient_pass_half(
                state, work, side, pk, vl, vnn, nbr, nnb, nb_dwr, nb_w, opts, n_active
            )
        else:
            st.gradient_pass(state, work, vl, vnn, nbr, nnb, nb_dwr, nb_w, opts, n_active)
        w_plastic = constitutive_pass(state, work, temp, dmg, mat, opts, dt, n_active)
        if smooth_as:
            smoothed_artificial_stress(
                state, work, side, pk, nbr, nnb, nb_w, h, opts[st.O_ART_STRESS], half, n_active,
                int(opts[st.O_PREFETCH]),
            )  # fmt: skip
        if half:
            st.force_pass_half(state, work, side, temp, nbr, nnb, nb_dwr, nb_w, mat, opts, n_active)
        else:
            st.force_pass(state, work, temp, nbr, nnb, nb_dwr, nb_w, mat, opts, n_active)
        v_max, u_max, w_viscous, fx, fy, w_tool, w_friction, w_normal = st.motion_pass(
            state, work, temp, opts, tool, penetration, mat, dt, n_active
        )
        moved += u_max * dt
        ledger[ct.L_TOOL_WORK] += w_tool
        ledger[ct.L_FRICTION] += w_friction
        ledger[ct.L_CONTACT] -= w_normal
        ledger[ct.L_PLASTIC] += w_plastic
        ledger[ct.L_VISCOUS] += w_viscous
        step = int(clock[C_STEP]) + 1
        if reinit > 0 and step % reinit == 0:
            # on the positions just advanced, with this step's list (moves ≪ h within a step)
            reinitialise_density(state, work, nbr, nnb, h, n_active)
        tool[tl.T_CX] += tool[tl.T_VX] * dt
        tool[tl.T_CY] += tool[tl.T_VY] * dt
        clock[C_T] += dt
        clock[C_STEP] += 1.0
        buf_t[s] = clock[C_T]
        buf_fc[s] = -fx
        buf_ft[s] = -fy
        buf_dt[s] = dt
        s += 1
        new_dt = stable_dt(opts[st.O_CFL], h, opts[st.O_WAVE_SPEED], v_max, opts[st.O_HEAT_DT])
        if not (new_dt > DT_COLLAPSE_RATIO * clock[C_DT0]):
            return s, DT_COLLAPSE
        clock[C_DT] = new_dt
        if guard.shape[0] > 0 and guard_stirred(state, work, temp, mat, opts, guard):
            return s, THAW
    return s, DONE
