"""The time loop on a free set of particles, without a tool: the verification scenes
(physics.md §8: elastic wave in a bar, Gray 2001 oscillating plate, heat diffusion, rigid
motion) run the same compiled kernels as a cut, only without contact and reordering (so a
particle keeps its index and can be probed).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from solver import chunk as ch
from solver import contact as ct
from solver import fields as f
from solver import step as st
from solver.driver import PARALLEL_MIN_PARTICLES, chunk_side, options
from solver.freezing import no_guard
from solver.kernel import SUPPORT
from solver.neighbours import NeighbourSearch, make_grid
from solver.packed import pair_buffer
from solver.prefetch import prefetch_distance
from solver.thermal import THERMAL_CONDUCTION, THERMAL_OFF
from solver.timestep import heat_dt_limit, stable_dt, wave_speed_m_s

DEFAULT_PHYSICS = {
    "artificial_stress": False,
    "artificial_stress_smoothing": False,
    # as the cutting default (scene_fields.py); a Block has no friction (μ = 0) to apply it to
    "friction_predicted_slip": True,
    "xsph": False,
    "density_reinit_interval": 0,
    "kernel_correction": True,
    # the verification scenes keep the plain symmetric pair force unless a test asks for the
    # corrected one (cutting scenes default to it: scene_fields.py)
    "momentum_correction": False,
    # the quadratic-MLS gradient at free-surface particles (step.surface_gradient; needs the
    # momentum correction; full-list passes). Verification scenes only: its surface operator is
    # ~2.4× stiffer than the linear one and at CFL 0.3 a cut creates energy with it (A2024
    # draft: balance error −39 %; docs/validation.md, "Oscillating plate"), so scenes do not offer it
    "surface_correction": False,
    "artificial_viscosity_alpha": 1.0,
    "artificial_viscosity_beta": 1.0,
    "contact_stiffness": 1.0,
    "cfl": 0.3,
}


class Block:
    """A set of particles (`state`, fields.N_STATE × N) advanced by `chunk.run_chunk`."""

    def __init__(self, state, mat, dx_m, smoothing_ratio=1.5, thermal=THERMAL_OFF, temperature_k=None,
                 box_margin_m=None, **physics) -> None:  # fmt: skip
        self.state = state
        self.mat = np.asarray(mat, dtype=np.float64)
        self.dx = dx_m
        self.h = smoothing_ratio * dx_m
        n = state.shape[1]
        self.work = np.zeros((f.work_rows(physics.get("surface_correction", False)), n))
        self.temp = (
            np.asarray(temperature_k, dtype=np.float64) if thermal != THERMAL_OFF else np.zeros(1)
        )
        self.dmg = np.zeros(1)
        margin = box_margin_m if box_margin_m is not None else 20.0 * self.h
        # cells numbered row by row: a block's extent says little about its body's shape (the
        # Taylor bar, 7.6 mm wide and 25 mm tall, stands on a wall 30 mm wide)
        grid = make_grid(
            state[f.X].min() - margin, state[f.X].max() + margin, state[f.Y].min() - margin,
            state[f.Y].max() + margin, self.h, dx_m,
        )  # fmt: skip
        phys = {**DEFAULT_PHYSICS, **physics}
        c = wave_speed_m_s(self.mat)
        heat_dt = heat_dt_limit(dx_m, self.mat) if thermal == THERMAL_CONDUCTION else math.inf
        self.opts = options(self.h, dx_m, phys, thermal, False, 0.0, 0.0, c, heat_dt)
        self.opts[st.O_CONTACT] = 0.0
        self.ns = NeighbourSearch(
            n, grid, smoothing_ratio, dx_m, half=bool(ch.half_lists(self.opts))
        )
        # prefetch hints where the step's arrays stream from memory (prefetch.py)
        self.opts[st.O_PREFETCH] = prefetch_distance(self.state, self.work, *self.ns.lists())
        v_max = float(np.hypot(state[f.VX], state[f.VY]).max())
        dt0 = stable_dt(phys["cfl"], self.h, c, v_max, heat_dt)
        self.clock = np.array([0.0, dt0, 0.0, dt0])
        self.ledger = np.zeros(ct.L_SIZE)
        self.penetration = np.zeros(n)
        self.tool = np.zeros(16)
        self.buffers = [np.zeros(256) for _ in range(4)]

    @property
    def time_s(self) -> float:
        return float(self.clock[ch.C_T])

    @property
    def dt_s(self) -> float:
        return float(self.clock[ch.C_DT])

    def run_until(self, t_stop_s: float) -> None:
        """Advance until t ≥ t_stop_s (whole steps)."""
        threads = numba.get_num_threads()
        numba.set_num_threads(1 if self.state.shape[1] < PARALLEL_MIN_PARTICLES else threads)
        try:
            self._run_until(t_stop_s)
        finally:
            numba.set_num_threads(threads)

    def _run_until(self, t_stop_s: float) -> None:
        side = chunk_side(self.state.shape[1])  # the threads are fixed for this call
        pk = pair_buffer(self.state.shape[1])
        while self.clock[ch.C_T] < t_stop_s:
            ns = self.ns
            _, why = ch.run_chunk(
                self.state, self.work, self.temp, self.dmg, ns.grid, ns.cell_start, ns.cell_count,
                ns.cell_particles, ns.particle_cell, *ns.lists(), self.mat, self.opts,
                self.tool, self.ledger, self.penetration, self.clock, t_stop_s, *self.buffers,
                side, pk, no_guard(),
            )  # fmt: skip
            if why == ch.NEIGHBOUR_OVERFLOW and ns.grow():
                continue
            if why not in (ch.DONE, ch.BUFFER_FULL):
                raise RuntimeError(f"verification block stopped: reason {why}")

    def gradients(self) -> np.ndarray:
        """Bin, gather and run the gradient pass on the current state; returns work[GXX:GYY+1]."""
        ns = self.ns
        ns.bin(self.state)
        st.gradient_pass(self.state, self.work, *ns.lists(), self.opts)
        return self.work[f.GXX : f.GYY + 1].copy()


def interior(state, dx_m, smoothing_ratio, layers=None) -> np.ndarray:
    """Mask of particles at least one kernel support (2h, or `layers`·dx) inside the bounding box."""
    d = (layers if layers is not None else SUPPORT * smoothing_ratio) * dx_m
    x, y = state[f.X], state[f.Y]
    return (x > x.min() + d) & (x < x.max() - d) & (y > y.min() + d) & (y < y.max() - d)
