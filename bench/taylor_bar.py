"""PySPH's plane-strain Taylor bar on Kerf's compiled step (issue #7; physics.md §8).

    python bench/taylor_bar.py --scale 4 --steps 400 --threads 2 --json
    python bench/taylor_bar.py --scale 2 --time-us 25          # to a simulated time instead

The scene is `bench/pysph_taylor/scene.py` (the example's lattice with dx / scale, cubic
spline h = 1.5 dx): a steel bar at 200 m/s onto a rigid wall, perfectly plastic (a
Johnson–Cook card with A = 600 MPa, B = C = 0, thermal off), Mie–Grüneisen, artificial
viscosity α = β = 0.5 with the example's c = 4699 m/s, XSPH 0.5, no kernel correction, no
artificial stress. The wall is ⌈2h/dx⌉ rows of fixed particles (state[FIXED] = 1, v = 0)
across the example's plate, x ∈ [−2w, 2w]; they take part in every pass (Kerf has no wall
force), PySPH's one row of plate particles only as sources of the Monaghan wall force.

It runs `solver.chunk.run_chunk` — the loop `solver.block.Block.run_until` runs — directly, so
that a run is exactly S steps: one untimed step (compiles, or loads the Numba cache), then S
timed steps. PU/s = bar particles × S / wall seconds (the wall particles are not counted).
Below `solver.driver.PARALLEL_MIN_PARTICLES` it runs on one thread, as Block does. A benchmark:
it prints figures, it never fails on time. The last line with ``--json`` is one JSON object.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bench.pysph_taylor import scene as sc  # noqa: E402
from solver import chunk as ch  # noqa: E402
from solver import fields as f  # noqa: E402
from solver import step as st  # noqa: E402
from solver.block import Block  # noqa: E402
from solver.driver import PARALLEL_MIN_PARTICLES, chunk_side  # noqa: E402
from solver.freezing import no_guard  # noqa: E402
from solver.materials import card_to_params, validate_card  # noqa: E402
from solver.packed import pair_buffer  # noqa: E402
from solver.timestep import stable_dt  # noqa: E402

BULK_MODULUS_PA = sc.DENSITY_KG_M3 * sc.MG_C0_M_S**2  # ρ0 c0², the Hugoniot's small-strain K


def steel_card() -> dict:
    """The example's steel as an inline card: perfectly plastic, Mie–Grüneisen."""
    k, g = BULK_MODULUS_PA, sc.SHEAR_MODULUS_PA
    return validate_card(
        {
            "name": "taylor-bar-steel (PySPH example)",
            "density_kg_m3": sc.DENSITY_KG_M3,
            "youngs_modulus_gpa": 9.0 * k * g / (3.0 * k + g) / 1e9,
            "poisson_ratio": (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g)),
            "specific_heat_j_kgk": 477.0,  # unused: thermal off
            "flow_stress": {
                "model": "johnson_cook",
                "A_mpa": sc.YIELD_STRESS_PA / 1e6,
                "B_mpa": 0.0,
                "n": 1.0,
                "C": 0.0,
                "m": 1.0,
                "melt_temperature_k": 1793.0,
            },
            "eos": {
                "model": "mie_gruneisen",
                "c0_m_s": sc.MG_C0_M_S,
                "s1": sc.MG_S1,
                "gamma0": sc.MG_GAMMA0,
            },
        }
    )


def taylor_bar_state(dx_m: float, rho0: float) -> tuple[np.ndarray, int]:
    """state array: the bar (indices < n_bar) moving at −200 m/s, then the fixed wall rows."""
    bx, by = sc.bar_positions(dx_m)
    row = sc.wall_x(dx_m)
    layers = sc.wall_layers()
    wx = np.tile(row, layers)
    wy = -dx_m * np.repeat(np.arange(layers), row.size)
    n_bar = bx.size
    state = np.zeros((f.N_STATE, n_bar + wx.size))
    state[f.X] = np.concatenate([bx, wx])
    state[f.Y] = np.concatenate([by, wy])
    state[f.X0] = state[f.X]
    state[f.Y0] = state[f.Y]
    state[f.RHO] = rho0
    state[f.MASS] = rho0 * dx_m * dx_m
    state[f.VY, :n_bar] = -sc.IMPACT_SPEED_M_S
    state[f.FIXED, n_bar:] = 1.0
    return state, n_bar


def taylor_bar_block(scale: float) -> tuple[Block, int]:
    """The Block of the scene, its artificial-viscosity sound speed and Δt set to the example's."""
    dx = sc.spacing_m(scale)
    mat = card_to_params(steel_card())
    state, n_bar = taylor_bar_state(dx, sc.DENSITY_KG_M3)
    block = Block(
        state, mat, dx, sc.SMOOTHING_RATIO,
        xsph=True, kernel_correction=False, artificial_stress=False,
        artificial_viscosity_alpha=sc.AV_ALPHA, artificial_viscosity_beta=sc.AV_BETA, cfl=sc.CFL,
    )  # fmt: skip
    # Π_ij and the step rule both read O_WAVE_SPEED: the example's c, not Kerf's √((K+4G/3)/ρ0)
    block.opts[st.O_WAVE_SPEED] = sc.SOUND_SPEED_M_S
    dt0 = stable_dt(sc.CFL, block.h, sc.SOUND_SPEED_M_S, sc.IMPACT_SPEED_M_S, math.inf)
    block.clock[:] = [0.0, dt0, 0.0, dt0]
    return block, n_bar


def advance(block: Block, steps: int, t_stop_s: float = math.inf) -> int:
    """Run `steps` steps (or fewer, to t_stop_s) in compiled calls; returns steps done. A
    neighbour list that fills up (the bar compresses at the wall) is widened and the loop
    goes on from the same step (NeighbourSearch.grow)."""
    buffers = [np.zeros(steps) for _ in range(4)]
    ns = block.ns
    side = chunk_side(block.state.shape[1])
    pk = pair_buffer(block.state.shape[1])
    done = 0
    while done < steps:
        n, why = ch.run_chunk(
            block.state, block.work, block.temp, block.dmg, ns.grid, ns.cell_start, ns.cell_count,
            ns.cell_particles, ns.particle_cell, *ns.lists(), block.mat, block.opts, block.tool,
            block.ledger, block.penetration, block.clock, t_stop_s, *(b[done:] for b in buffers),
            side, pk, no_guard(),
        )  # fmt: skip
        done += int(n)
        if why == ch.NEIGHBOUR_OVERFLOW and ns.grow():
            continue
        if why not in (ch.DONE, ch.BUFFER_FULL):
            raise RuntimeError(f"Taylor bar stopped after {done} steps: run_chunk reason {why}")
        if why == ch.DONE:
            break
    return done


def run(scale: float, steps: int, threads: int, time_us: float | None = None) -> dict:
    """One warm-up step, then `steps` timed steps (or steps up to `time_us`); the figures."""
    block, n_bar = taylor_bar_block(scale)
    n = block.state.shape[1]
    used = 1 if n < PARALLEL_MIN_PARTICLES else threads
    numba.set_num_threads(used)
    t0 = time.perf_counter()
    advance(block, 1)
    compile_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    if time_us is None:
        done = advance(block, steps)
    else:
        cap = int(2.0 * time_us * 1e-6 / block.dt_s) + 16
        done = advance(block, cap, time_us * 1e-6)
    wall_s = time.perf_counter() - t0
    s = block.state
    if not np.isfinite(s).all():
        raise RuntimeError("non-finite value in the Taylor bar state")
    dx = block.dx
    length0, width0 = sc.initial_extent_m(dx)
    shape = sc.bar_shape(s[f.X, :n_bar], s[f.Y, :n_bar], dx, length0, width0)
    return {
        "particles": n_bar,
        "steps": done,
        "wall_s": wall_s,
        "pu_per_s": n_bar * done / wall_s,
        "code": "kerf",
        "scale": scale,
        "threads": used,
        "wall_particles": n - n_bar,
        "compile_s": compile_s,
        "dt0_s": float(block.clock[ch.C_DT0]),
        "time_s": block.time_s,
        **shape,
        "max_plastic_strain": float(s[f.EPS_P, :n_bar].max()),
    }


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scale", type=float, default=1.0, help="divide the example's dx by K")
    ap.add_argument("--steps", type=int, default=400, help="timed steps after the warm-up step")
    ap.add_argument("--threads", type=int, default=numba.config.NUMBA_NUM_THREADS)
    ap.add_argument("--time-us", type=float, default=None, help="run to this time instead, µs")
    ap.add_argument("--json", action="store_true", help="end with one JSON line")
    args = ap.parse_args(argv)
    if args.steps < 1 or args.threads < 1:
        ap.error("--steps and --threads must be at least 1")
    r = run(args.scale, args.steps, args.threads, args.time_us)
    sc.report(r, f"warm-up step {r['compile_s']:.2f} s", args.json)
    return r


if __name__ == "__main__":
    main()
