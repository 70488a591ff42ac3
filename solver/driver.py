"""`simulate(scene)`: scene → particle arrays → compiled time loop → `build_result`.

The path is one short function (`simulate`); the set-up helpers below it build the arrays.
The time loop runs in ~100 compiled chunks (`chunk.run_chunk`, ≈ 1 % of the cut each); between
chunks the driver checks the state (NaN/Inf, Δt collapse, penetration, lost particles —
`InstabilityError` with a diagnosis), reorders particles by cell, samples the force series and
calls `progress`. With damage on, a fragment that fracture has detached is removed when it
leaves the box (erosion, `CuttingRun._erode_detached`) instead of stopping the run.
`compile_s` (the zero-step first call, which compiles or loads the cache) is kept apart from
`wall_s`, so particle-updates per second exclude compilation.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

import numba
import numpy as np

from solver import chunk as ch
from solver import contact as ct
from solver import fields as f
from solver import material_params as mp
from solver import neighbours
from solver import step as st
from solver import tool as tl
from solver.errors import InstabilityError
from solver.fragments import bonded_components
from solver.freezing import guard_band, near_cells, no_guard, rest_mask
from solver.kernel import w
from solver.neighbours import NeighbourSearch, cell_order, make_grid
from solver.outputs.energy import stored_elastic_energy
from solver.packed import pair_buffer
from solver.prefetch import prefetch_distance
from solver.thermal import THERMAL_ADIABATIC, THERMAL_CONDUCTION, THERMAL_OFF
from solver.threads import CoreGauge
from solver.timestep import heat_dt_limit, stable_dt, wave_speed_m_s
from solver.workpiece import jitter, lattice

CHUNKS = 100  # progress every ~1 % of the cut
SAMPLES_PER_CHUNK = 4  # force samples per chunk (each the mean over its steps)
CONTACT_D0_DX = 0.5  # contact threshold d0 = dx/2
PENETRATION_LIMIT_DX = 1.0  # deeper than one spacing inside the tool is a failed contact
# Below this many particles a step is too short for the thread barriers to pay off; such
# scenes run on one thread. With OpenMP's default active wait, 288 and 1650 particles ran
# 10–40× faster on one thread than on two on the loaded 2-core machine; with the passive wait
# Kerf now sets (solver/threads.py) two threads were faster from 480 particles up on the same
# machine at load average ~9 (2026-12-13: 480 → 1.7–1.9e6 vs 0.8–1.2e6 PU/s, 1062 →
# 1.6–2.3e6 vs 0.8–1.0e6, 2850 → 1.3–1.4e6 vs 0.6e6). The floor keeps tiny verification
# scenes single-threaded.
# Since the half-pair passes (step.py) one thread does about half the pair work it did, which
# moved the break-even up (idle Intel Xeon, 2026-12-13, default Ti6Al4V, start of the cut, 1 vs
# 2 threads: 1 062 particles 2.9e6 vs 1.5e6 PU/s, 2 850 → 3.1e6 vs 2.7e6, 5 544 → 3.0e6 vs
# 3.6e6, 11 220 → 3.0e6 vs 4.5e6): below 4 000 particles a second thread is a loss.
# With libgomp's spin-then-sleep wait and the load gauge (solver/threads.py, 2026-12-14, idle,
# 3 000 steps) 1 062 particles ran 2.6–2.9e6 PU/s on one thread and 2.9–4.7e6 on two: a gain
# on average but not a dependable one, and the floor also keeps a small scene's result
# independent of the machine's core count (the half-pair blocks follow the threads).
PARALLEL_MIN_PARTICLES = 4000

# Particle freezing (`physics.freeze`, off by default: see scene_fields.py): at every chunk
# boundary a particle is frozen — kept as a neighbour, with its state, but not advanced — when it is
#   (1) far ahead of the edge and undeformed (x < x_edge − D, ε_p = 0), or far behind it and
#       part of the machined workpiece, never of the chip (x > x_edge + D, y0 below the cut
#       line), with D the scene's own shear-zone margin (4 h_uc + r_β: the workpiece already
#       ends there ahead of the final tool position, scene.workpiece_extent) plus one kernel
#       support and one chunk of tool travel;
#   (2) exactly at rest: v, a and ∇v zero, not yielding and, with conduction, at room
#       temperature (freezing.at_rest: the rates of such a particle among others at rest are
#       exactly zero, so skipping it changes nothing: the result is the unfrozen run's, to
#       the last bit or to the roundings of the sums' order — frozen particles go last);
#   and (3) no particle within a cell (≥ r_list) of it fails (1)–(2): a frozen particle's own
#       state cannot change, so its active neighbours decide (`frozen_mask`).
# Those active neighbours are the guard band (freezing.py): the step in which one of them
# leaves rest ends the chunk (chunk.THAW) and the frozen particles within a cell of it thaw
# before the next step (`_reorder(thaw_only=True)`); at the next chunk boundary the whole set
# is decided afresh. Chip particles (y0 above the cut line, or deformed ahead of the edge) are
# never frozen: a frozen chip fragment would be a rigid obstacle for the chip behind it.

# Erosion of detached fragments (`physics.damage` on only). Failed material (D ≥ 1) carries no
# tension (physics.md §3): it bonds to nothing, so fracture can cut material off the
# workpiece. Bonds are the pairs closer than the kernel support 2h between two particles that
# have not failed; a fragment is a connected set of bonded particles that holds no held
# (`fixed`) particle — loose failed particles are fragments of one. A fragment that reaches
# the edge of the box — at least 0.25 L behind the tool's start, or 1.5 cut lengths above the
# workpiece — can no longer act on the cut: it is removed whole, its kinetic, internal and
# stored elastic energy booked as `eroded` in the ledger, its particles counted in
# `health.particles_eroded`. Anything else that leaves the box (any particle without damage,
# or one still bonded to the held base) stops the run with the `particles_lost` diagnosis, as
# before. The machined surface is taken over the bonded material only (state "bonded",
# solver/outputs/roughness.py).
THERMAL_MODES = {
    "off": THERMAL_OFF,
    "adiabatic": THERMAL_ADIABATIC,
    "conduction": THERMAL_CONDUCTION,
}


def simulate(scene, progress: Callable[[float, dict], Any] | None = None, out_dir=None):
    """Run one orthogonal cut of a validated `solver.Scene`; returns a `solver.RunResult`."""
    from solver.outputs import build_result, write_outputs

    threads = numba.get_num_threads()
    run = CuttingRun(scene)  # the threads it runs on: CuttingRun.use_threads
    try:
        run.warm_up()
        run.advance_to_end(progress)
    finally:
        numba.set_num_threads(threads)
    result = build_result(scene, run.state_dict(), run.geometry(), run.record())
    if out_dir is not None:
        write_outputs(result, out_dir)
    return result


class CuttingRun:
    """The arrays of one cut and the loop over chunks (kept small: set-up, loop, hand-over)."""

    def __init__(self, scene) -> None:
        from solver.scene import SHEAR_ZONE_MARGIN_H_UC, fixed_layers, workpiece_extent

        d = scene.data
        si = scene.si
        phys = d["physics"]
        self.scene = scene
        self.mat = np.ascontiguousarray(scene.material_params, dtype=np.float64)
        length, height, dx = workpiece_extent(scene)
        self.dx = dx
        self.h = d["resolution"]["smoothing_ratio"] * dx
        self.length, self.height = length, height
        self.h_uc = si["uncut_chip_thickness_m"]
        self.cut_line = height - self.h_uc
        self.state = lattice(
            length, height, dx, self.mat[mp.RHO0], fixed_layers(d["resolution"]["smoothing_ratio"])
        )
        jitter(self.state, dx, d["resolution"]["lattice_seed"])
        n = self.state.shape[1]
        self.work = np.zeros((f.N_WORK, n))
        self.thermal = THERMAL_MODES[phys["thermal"]]
        self.damage_on = bool(phys["damage"]) and self.mat[mp.HAS_DAMAGE_DATA] == 1.0
        # no temperature / damage field when that physics is off: a 1-element placeholder
        self.temp = np.full(n if self.thermal != THERMAL_OFF else 1, self.mat[mp.T_ROOM])
        self.dmg = np.zeros(n if self.damage_on else 1)
        self.d0 = CONTACT_D0_DX * dx

        self.tool = tl.make_tool(
            d["tool"]["rake_deg"],
            d["tool"]["clearance_deg"],
            si["edge_radius_m"],
            self.cut_line,
            length,
            si["cutting_speed_m_s"],
        )
        clearance = self.d0 + tl.START_CLEARANCE_DX * dx
        tl.place_clear_of(self.tool, self.state[f.X], self.state[f.Y], clearance)
        self.tool_start_x = tl.edge_x(self.tool)
        travel = self.tool_start_x - (length - si["cut_length_m"])
        self.t_end = travel / si["cutting_speed_m_s"]

        margin = 4.0 * self.h
        grid = make_grid(
            -0.5 * length - margin,
            self.tool_start_x + si["edge_radius_m"] + 0.25 * length + margin,
            -0.5 * height - margin,
            height + 1.5 * si["cut_length_m"] + 4.0 * self.h_uc + margin,
            self.h,
            dx,
            # lines of cells across the workpiece's shorter extent (the body, not the box)
            columns_first=length > height,
        )
        c = wave_speed_m_s(self.mat)
        heat_dt = heat_dt_limit(dx, self.mat) if self.thermal == THERMAL_CONDUCTION else math.inf
        self.opts = options(
            self.h, dx, phys, self.thermal, self.damage_on, d["friction"], self.d0, c, heat_dt
        )
        self.ns = NeighbourSearch(
            n, grid, d["resolution"]["smoothing_ratio"], dx, half=bool(ch.half_lists(self.opts))
        )
        dt0 = stable_dt(phys["cfl"], self.h, c, si["cutting_speed_m_s"], heat_dt)
        self.clock = np.array([0.0, dt0, 0.0, dt0])
        self.ledger = np.zeros(ct.L_SIZE)
        self.penetration = np.zeros(n)
        steps_per_chunk = self.t_end / CHUNKS / dt0
        size = int(1.5 * steps_per_chunk) + 64
        self.buffers = [np.zeros(size) for _ in range(4)]
        self.series: list[np.ndarray] = []
        self.dt_min, self.dt_max = math.inf, 0.0
        self.compile_s = 0.0
        self.use_threads(numba.get_num_threads())
        # prefetch hints where the step's arrays stream from memory (prefetch.py)
        self.opts[st.O_PREFETCH] = prefetch_distance(self.state, self.work, *self.ns.lists())
        self.wall_s = 0.0
        self.max_contact_temp = -math.inf
        self.freeze_on = bool(phys["freeze"])
        self.chunk_travel_m = travel / CHUNKS  # tool travel between two freezing decisions
        self.n_active = n
        self.particle_updates = 0
        self.particle_steps = 0  # particles present × steps (frozen or not)
        self.particles_eroded = 0
        self.eroded = {"kinetic": 0.0, "internal": 0.0, "elastic": 0.0}
        self.eroded_max_penetration = 0.0
        self.freeze_distance = (
            SHEAR_ZONE_MARGIN_H_UC * self.h_uc + si["edge_radius_m"] + 2.0 * self.h
            + self.chunk_travel_m
        )  # fmt: skip
        self.guard = no_guard()  # the frozen particles' active neighbours (freezing.py)
        self.thaws = 0  # chunks ended early by a guard leaving rest
        self._held: list[list[np.ndarray]] = []  # force rows of chunks ended by a thaw

    # -- the loop ---------------------------------------------------------------------------
    def _chunk(self, t_stop: float) -> tuple[int, int]:
        numba.set_num_threads(self.gauge.threads_now())
        ns = self.ns
        return ch.run_chunk(
            self.state, self.work, self.temp, self.dmg, ns.grid, ns.cell_start, ns.cell_count, ns.cell_particles,
            ns.particle_cell, *ns.lists(), self.mat, self.opts, self.tool, self.ledger, self.penetration,
            self.clock, t_stop, *self.buffers, self.side, self.pk, self.guard, self.n_active,
        )  # fmt: skip

    def use_threads(self, threads: int, min_particles: int = PARALLEL_MIN_PARTICLES) -> None:
        """Run on up to `threads` threads (one below `min_particles`): that many blocks of the
        half-pair passes for the whole run, executed on as many threads as the load leaves
        free before each chunk (threads.CoreGauge; the trajectory does not depend on it).
        Call before the first chunk."""
        wanted = 1 if self.state.shape[1] < min_particles else max(1, int(threads))
        self.gauge = CoreGauge(wanted)
        self.side = st.half_side_buffer(wanted, self.state.shape[1])
        self.pk = pair_buffer(self.state.shape[1])

    def warm_up(self) -> None:
        """Compile (or load from the cache) the loop with a zero-step call: that is compile_s."""
        t0 = time.perf_counter()
        self._chunk(self.clock[ch.C_T])
        self.compile_s = time.perf_counter() - t0

    def advance_to_end(self, progress) -> None:
        t_wall = time.perf_counter()
        self._reorder()  # and freeze what the first chunk does not need
        for k in range(1, CHUNKS + 1):
            t_stop = self.t_end * k / CHUNKS
            while self.clock[ch.C_T] < t_stop:
                n_done, why = self._chunk(t_stop)
                self._sample(n_done, hold=why == ch.THAW)
                self._check(why)
            self._reorder()
            self.max_contact_temp = max(self.max_contact_temp, self._contact_temperature())
            self.wall_s = time.perf_counter() - t_wall
            if progress is not None:
                frac = k / CHUNKS
                eta = self.wall_s * (1.0 - frac) / frac
                progress(
                    frac,
                    {
                        "time_s": float(self.clock[ch.C_T]),
                        "steps": int(self.clock[ch.C_STEP]),
                        "eta_s": eta,
                    },
                )
        self.wall_s = time.perf_counter() - t_wall

    def _sample(self, n_done: int, hold: bool = False) -> None:
        """Count the chunk's particle-updates and add its force samples (SAMPLES_PER_CHUNK
        means) to the series; `hold`: the chunk was ended early by a thaw, so its rows wait
        for the rest of the chunk (the series keeps one sample rate whatever thaws)."""
        self.particle_updates += n_done * self.n_active
        self.particle_steps += n_done * self.state.shape[1]
        rows = [b[:n_done] for b in self.buffers]
        if hold:
            self._held.append([r.copy() for r in rows])  # the next call overwrites the buffers
            return
        if self._held:
            rows = [np.concatenate(c) for c in zip(*self._held, rows, strict=True)]
            self._held = []
        t, fc, ft, dt = rows
        n_rows = t.size
        if n_rows == 0:
            return
        self.dt_min = min(self.dt_min, float(dt.min()))
        self.dt_max = max(self.dt_max, float(dt.max()))
        for part in np.array_split(np.arange(n_rows), min(SAMPLES_PER_CHUNK, n_rows)):
            wgt = dt[part]
            self.series.append(
                np.array(
                    [
                        t[part[-1]],
                        np.sum(fc[part] * wgt) / wgt.sum(),
                        np.sum(ft[part] * wgt) / wgt.sum(),
                    ]
                )
            )

    def _check(self, why: int) -> None:
        s = self.state
        bad = ~np.isfinite(s).all(axis=0)
        if self.thermal != THERMAL_OFF:
            bad |= ~np.isfinite(self.temp)
        if bad.any():
            self._fail("nan", "non-finite value in the particle state", int(np.argmax(bad)))
        if why == ch.LOST and not self._erode_detached():
            out = self._outside_grid()
            self._fail("particles_lost", "a particle left the simulation box", out)
        if why == ch.NEIGHBOUR_OVERFLOW and not self.ns.grow():
            self._fail(
                "neighbour_overflow",
                f"a particle has more than {self.ns.width} neighbours"
                f"{' j > i (half list)' if self.ns.half else ''}, "
                f"{neighbours.COLLAPSE_FACTOR:g}× those of the undeformed lattice (particles collapsed)",
                None,
            )
        if why == ch.DT_COLLAPSE:
            self._fail(
                "dt_collapse",
                f"time step fell below {ch.DT_COLLAPSE_RATIO:g} of the initial {self.clock[ch.C_DT0]:.3e} s",
                int(np.argmax(np.hypot(s[f.VX], s[f.VY]))),
            )
        deepest = int(np.argmax(self.penetration))
        if self.penetration[deepest] > PENETRATION_LIMIT_DX * self.dx:
            self._fail(
                "penetration",
                f"a particle went {self.penetration[deepest] * 1e6:.2f} µm into the tool (limit {PENETRATION_LIMIT_DX} dx)",
                deepest,
            )
        if why == ch.THAW:
            self.thaws += 1
            self._reorder(thaw_only=True)

    def _outside_mask(self) -> np.ndarray:
        g = self.ns.grid
        s = self.state
        x_hi = g[0] + g[2] * g[3]
        y_hi = g[1] + g[2] * g[4]
        return ~((s[f.X] >= g[0]) & (s[f.X] < x_hi) & (s[f.Y] >= g[1]) & (s[f.Y] < y_hi))

    def _outside_grid(self) -> int | None:
        out = self._outside_mask()
        return int(np.argmax(out)) if out.any() else None

    def fragments(self) -> tuple[np.ndarray, np.ndarray]:
        """(label, anchored): the connected components of the bonds (pairs closer than 2h, the
        kernel support, of two particles with D < 1; module note on erosion), one label per
        particle, and per label whether the component holds a fixed particle. An unanchored
        component is a detached fragment."""
        s = self.state
        intact = self.dmg < 1.0 if self.damage_on else np.ones(s.shape[1], dtype=bool)
        label = bonded_components(s[f.X], s[f.Y], intact, 2.0 * self.h)
        anchored = np.zeros(label.max() + 1, dtype=bool)
        anchored[label[s[f.FIXED] != 0.0]] = True
        return label, anchored

    def _erode_detached(self) -> bool:
        """Remove the fragments that left the box, whole (module note on erosion); False,
        removing nothing, when damage is off or a particle outside the box is still bonded to
        the held base. Called when the loop stopped before a step (chunk.LOST): the state is
        consistent, and the next chunk call rebuilds the lists."""
        if not self.damage_on:
            return False
        outside = self._outside_mask()
        if not outside.any():
            return False
        label, anchored = self.fragments()
        if anchored[label[outside]].any():
            return False
        remove = np.isin(label, np.unique(label[outside]))
        s = self.state
        m = s[f.MASS, remove]
        speed2 = s[f.VX, remove] ** 2 + s[f.VY, remove] ** 2
        self.eroded["kinetic"] += float(0.5 * np.sum(m * speed2))
        self.eroded["internal"] += float(np.sum(m * s[f.E_INT, remove]))
        self.eroded["elastic"] += stored_elastic_energy(
            m, s[f.RHO, remove], s[f.P, remove], s[f.SXX, remove], s[f.SYY, remove],
            s[f.SXY, remove], s[f.SZZ, remove], self.mat[mp.BULK], self.mat[mp.SHEAR],
        )  # fmt: skip
        self.eroded_max_penetration = max(
            self.eroded_max_penetration, float(self.penetration[remove].max())
        )
        self.particles_eroded += int(np.count_nonzero(remove))
        keep = ~remove
        self.state = np.ascontiguousarray(s[:, keep])
        self.work = np.ascontiguousarray(self.work[:, keep])
        self.penetration = np.ascontiguousarray(self.penetration[keep])
        if self.thermal != THERMAL_OFF:
            self.temp = np.ascontiguousarray(self.temp[keep])
        self.dmg = np.ascontiguousarray(self.dmg[keep])
        n = self.state.shape[1]
        self.ns.resize(n)
        self.side = st.half_side_buffer(self.gauge.wanted, n)
        self.pk = pair_buffer(n)
        self._reorder()
        return True

    def _fail(self, check: str, message: str, particle: int | None) -> None:
        where = {"particle": particle, "x_mm": None, "y_mm": None}
        if particle is not None:
            where["x_mm"] = float(self.state[f.X, particle]) * 1e3
            where["y_mm"] = float(self.state[f.Y, particle]) * 1e3
        raise InstabilityError(
            {
                "check": check,
                "message": message,
                "time_s": float(self.clock[ch.C_T]),
                "step": int(self.clock[ch.C_STEP]),
                "where": where,
            }
        )

    def frozen_mask(self) -> np.ndarray:
        """The particles the next chunk may skip (module note on freezing); none when
        `physics.freeze` is off, or with the MLS density re-initialisation on (it resets the
        density of particles at rest too: a change the rest test cannot see).

        A particle qualifies by its own state (far from the edge and exactly at rest,
        freezing.at_rest), and is frozen only if no particle that does not qualify lies in its
        3 × 3 cells (cells of side ≥ r_list, so every particle within r_list is looked at). A
        frozen particle's own state is held, so it would go on qualifying however its
        surroundings change; it is its active neighbours that say when it must thaw: a wave
        arriving thaws the frozen cells next to it in the step it reaches them (the guard
        band, freezing.py)."""
        s = self.state
        if not self.freeze_on or int(self.opts[st.O_REINIT]) > 0:
            return np.zeros(s.shape[1], dtype=bool)
        ex = self.tool[tl.T_CX]
        ahead = (s[f.X] < ex - self.freeze_distance) & (s[f.EPS_P] == 0.0)
        behind = (s[f.X] > ex + self.freeze_distance) & (s[f.Y0] < self.cut_line)
        at_rest = rest_mask(s, self.work, self.temp, self.mat, self.opts)
        qualifies = (ahead | behind) & at_rest
        return qualifies & ~near_cells(~qualifies, *self._cells())

    def _cells(self) -> tuple[np.ndarray, np.ndarray, int, int]:
        """(cell column, cell row of each particle, columns, rows) of the neighbour grid."""
        g = self.ns.grid
        cx, cy = neighbours.cell_columns_rows(self.state, g)
        return cx, cy, int(g[neighbours.G_NX]), int(g[neighbours.G_NY])

    def _reorder(self, thaw_only: bool = False) -> None:
        """Sort the particles by cell, the frozen ones last (work too: a frozen particle's
        σ/ρ² and R stay those of its last active step), and mark the guard band. `thaw_only`
        (after chunk.THAW): keep frozen only what was frozen and still may be."""
        frozen = self.frozen_mask()
        if thaw_only:
            frozen &= np.arange(frozen.size) >= self.n_active
        perm = cell_order(self.state, self.ns.grid, frozen)
        self.n_active = int(frozen.size - np.count_nonzero(frozen))
        self.state[:] = self.state[:, perm]
        self.work[:] = self.work[:, perm]
        self.penetration[:] = self.penetration[perm]
        if self.thermal != THERMAL_OFF:
            self.temp[:] = self.temp[perm]
        if self.damage_on:
            self.dmg[:] = self.dmg[perm]
        if self.n_active == frozen.size:
            self.guard = no_guard()
        else:
            band = guard_band(frozen[perm], *self._cells())
            self.guard = np.flatnonzero(band).astype(np.int64)

    def _contact_temperature(self) -> float:
        if self.thermal == THERMAL_OFF:
            return -math.inf
        near = tl.near_tool(self.state[f.X], self.state[f.Y], self.tool, 2.0 * self.d0)
        return float(self.temp[near].max()) if near.any() else -math.inf

    # -- hand-over to solver.outputs ----------------------------------------------------------
    def state_dict(self) -> dict:
        s = self.state
        out = {
            "x_m": s[f.X], "y_m": s[f.Y], "x0_m": s[f.X0], "y0_m": s[f.Y0],
            "vx_m_s": s[f.VX], "vy_m_s": s[f.VY], "rho_kg_m3": s[f.RHO], "p_pa": s[f.P],
            "sxx_pa": s[f.SXX], "syy_pa": s[f.SYY], "sxy_pa": s[f.SXY], "szz_pa": s[f.SZZ],
            "eps_p": s[f.EPS_P], "mass_kg_per_m": s[f.MASS],
            "fixed": s[f.FIXED] != 0.0, "free_surface": s[f.FREE] != 0.0,
        }  # fmt: skip
        out = {k: np.array(v) for k, v in out.items()}
        if self.thermal != THERMAL_OFF:
            out["temperature_k"] = self.temp.copy()
        if self.damage_on:
            out["damage"] = self.dmg.copy()
            label, anchored = self.fragments()
            out["bonded"] = anchored[label]  # bonded to the held base (erosion note)
        return out

    def geometry(self) -> dict:
        d = self.scene.data
        return {
            "dx_m": self.dx,
            "h_m": self.h,
            "top_y_m": self.height,
            "cut_line_y_m": self.cut_line,
            "workpiece_x_min_m": 0.0,
            "workpiece_x_max_m": self.length,
            "tool_tip_x_m": tl.edge_x(self.tool),
            "tool_start_x_m": self.tool_start_x,
            "rake_deg": d["tool"]["rake_deg"],
            "clearance_deg": d["tool"]["clearance_deg"],
            "edge_radius_m": self.scene.si["edge_radius_m"],
        }

    def record(self) -> dict:
        s = self.state
        series = np.array(self.series) if self.series else np.zeros((0, 3))
        speed2 = s[f.VX] ** 2 + s[f.VY] ** 2
        sig_vm = np.sqrt(
            1.5 * (s[f.SXX] ** 2 + s[f.SYY] ** 2 + s[f.SZZ] ** 2 + 2.0 * s[f.SXY] ** 2)
        )
        snapshots = {"plastic_strain": (s[f.X].copy(), s[f.Y].copy(), s[f.EPS_P].copy())}
        snapshots["von_mises"] = (s[f.X].copy(), s[f.Y].copy(), sig_vm)
        if self.thermal != THERMAL_OFF:
            snapshots["temperature"] = (s[f.X].copy(), s[f.Y].copy(), self.temp.copy())
        steps = int(self.clock[ch.C_STEP])
        return {
            "time_s": series[:, 0],
            "fc_n_per_m": series[:, 1],
            "ft_n_per_m": series[:, 2],
            "steps": steps,
            "dt_min_s": self.dt_min,
            "dt_max_s": self.dt_max,
            "wall_s": self.wall_s,
            "threads": self.gauge.wanted,
            "threads_reduced_readings": self.gauge.reduced_readings,
            "compile_s": self.compile_s,
            "particles": s.shape[1] + self.particles_eroded,  # the scene's count
            "particles_eroded": self.particles_eroded,
            "particle_updates": self.particle_updates,
            "particle_steps": self.particle_steps,
            "pu_per_s": self.particle_updates / self.wall_s if self.wall_s > 0 else None,
            "nan_count": int((~np.isfinite(s)).any(axis=0).sum()),
            "max_penetration_m": max(float(self.penetration.max()), self.eroded_max_penetration),
            "particles_lost": 0,
            "max_tool_contact_temperature_k": self.max_contact_temp
            if math.isfinite(self.max_contact_temp)
            else None,
            "energy": {
                "tool_work_j_per_m": self.ledger[ct.L_TOOL_WORK],
                "internal_j_per_m": float(np.sum(s[f.MASS] * s[f.E_INT])),
                "kinetic_j_per_m": float(0.5 * np.sum(s[f.MASS] * speed2)),
                "plastic_work_j_per_m": self.ledger[ct.L_PLASTIC],
                "friction_work_j_per_m": self.ledger[ct.L_FRICTION],
                "viscous_j_per_m": self.ledger[ct.L_VISCOUS],
                "contact_j_per_m": self.ledger[ct.L_CONTACT],
                # what the removed fragments carried when they left (erosion)
                "eroded_kinetic_j_per_m": self.eroded["kinetic"],
                "eroded_internal_j_per_m": self.eroded["internal"],
                "eroded_elastic_j_per_m": self.eroded["elastic"],
                "elastic_j_per_m": stored_elastic_energy(
                    s[f.MASS],
                    s[f.RHO],
                    s[f.P],
                    s[f.SXX],
                    s[f.SYY],
                    s[f.SXY],
                    s[f.SZZ],
                    self.mat[mp.BULK],
                    self.mat[mp.SHEAR],
                ),
            },
            "snapshots": snapshots,
        }


def chunk_side(n: int) -> np.ndarray:
    """The half-pair passes' `side` rows for the threads Numba runs on now (Block, benches)."""
    return st.half_side_buffer(numba.get_num_threads(), n)


def options(h, dx, phys, thermal, damage_on, friction, d0, wave_speed, heat_dt) -> np.ndarray:
    """The float64 options array of step.py from the scene's physics switches."""
    o = np.zeros(st.O_SIZE)
    o[st.O_H] = h
    o[st.O_DX] = dx
    o[st.O_CFL] = phys["cfl"]
    o[st.O_AV_ALPHA] = phys["artificial_viscosity_alpha"]
    o[st.O_AV_BETA] = phys["artificial_viscosity_beta"]
    o[st.O_ART_STRESS] = 0.3 if phys["artificial_stress"] else 0.0
    o[st.O_AS_SMOOTH] = 1.0 if phys["artificial_stress_smoothing"] else 0.0
    o[st.O_XSPH] = 0.5 if phys["xsph"] else 0.0
    o[st.O_KERNEL_CORRECTION] = 1.0 if phys["kernel_correction"] else 0.0
    o[st.O_THERMAL] = thermal
    o[st.O_DAMAGE] = 1.0 if damage_on else 0.0
    o[st.O_CONTACT_STIFFNESS] = phys["contact_stiffness"]
    o[st.O_FRICTION] = friction
    o[st.O_FRICTION_PREDICTED] = 1.0 if phys["friction_predicted_slip"] else 0.0
    o[st.O_CONTACT_D0] = d0
    o[st.O_WAVE_SPEED] = wave_speed
    o[st.O_W_DX] = w(dx, h)
    o[st.O_HEAT_DT] = heat_dt
    o[st.O_REINIT] = phys["density_reinit_interval"]
    o[st.O_CONTACT] = 1.0
    # the corrected pair force is the dual of the corrected velocity gradient (step.force_pass):
    # without the kernel correction the consistent force is the plain symmetric one
    correct = phys["momentum_correction"] and phys["kernel_correction"]
    o[st.O_MOMENTUM_CORRECTION] = 1.0 if correct else 0.0
    # each pair evaluated once, one block of particles per thread (step.py's half-pair passes;
    # 0 takes the full-list passes: the same equations, kept for A/B timing and the tests)
    o[st.O_HALF_PAIRS] = 1.0
    # O_PREFETCH stays 0 here: CuttingRun and Block set it from the size of their arrays
    if phys.get("surface_correction", False):
        # the quadratic-MLS surface gradient (step.surface_gradient) runs in the full-list passes
        # and its pair force is the dual of the corrected form only
        if not correct:
            raise ValueError(
                "surface_correction needs momentum_correction and kernel_correction on"
            )
        o[st.O_SURFACE_CORRECTION] = 1.0
        o[st.O_HALF_PAIRS] = 0.0
    return o
