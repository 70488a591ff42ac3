"""Solver throughput on the default Ti6Al4V cut (issue #7): PU/s, wall time per mm of cut,
memory per particle and the share of time per kernel.

    python bench/cutting.py [--tier draft standard fine] [--ppc 30] [--steps 400]
                            [--threads 2] [--profile] [--whole] [--json]

Each case builds the default scene (`solver.DEFAULT_SCENE`, full physics: contact, friction,
adiabatic heating, kernel correction and the corrected pair force, artificial stress, XSPH; MLS
re-initialisation only if the scene asks for it, off by default) at a
tier or at an explicit particles-per-chip `--ppc`, compiles (or loads) the loop with a
zero-step call, then times `--steps` steps of the compiled chunk (`solver.chunk.run_chunk`,
no Python in the loop) at the start of the cut (freezing off). At the start most particles
are elastic and unstressed, which is the cheap case of the constitutive pass (no return
mapping, R = 0): `--whole` also runs each case's whole cut through `solver.simulate` and
reports its average PU/s over a developed chip. PU/s = particles × steps / wall s,
compilation excluded. "s per mm" = wall s per step × steps per mm of tool travel at the
scene's initial Δt. Memory: the bytes of every array the run allocates (state, work,
neighbour lists, cells, buffers) per particle, and the process's peak RSS.

`--profile` replays the same steps pass by pass from Python (bin, gradient + neighbour
gather, constitutive, force, motion, density re-init when on) with a timer around each compiled
pass: the share of time per kernel. Python-call overhead is included there, so its total is
a little above the chunked run.
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import sys
import time
from datetime import UTC, datetime

import numba
import numpy as np

import solver
from solver import chunk as ch
from solver import step as st
from solver import tool as tl
from solver.artificial_stress import smoothed_artificial_stress
from solver.constitutive import constitutive_pass
from solver.density_reinit import reinitialise_density
from solver.driver import PARALLEL_MIN_PARTICLES, CuttingRun
from solver.neighbours import bin_particles, gather_neighbours, list_radius
from solver.timestep import stable_dt


def make_run(tier: str | None, ppc: int | None, length_mm: float | None = None) -> CuttingRun:
    """The default scene; particle freezing off, so every particle is updated every step
    (its saving is measured end to end by bench/savings.py)."""
    scene = solver.apply_parameters(dict(solver.DEFAULT_SCENE), {"physics.freeze": False})
    if ppc is not None:
        scene = solver.apply_parameters(scene, {"resolution.particles_per_chip": ppc})
    if length_mm is not None:
        scene["cut"]["length_mm"] = length_mm
    return CuttingRun(solver.load_scene(scene, tier=tier, max_particles=2_000_000))


def run_bytes(run: CuttingRun) -> int:
    arrays = [run.state, run.work, run.temp, run.dmg, run.penetration, *run.buffers]
    ns = run.ns
    arrays += [ns.cell_start, ns.cell_count, ns.cell_particles, ns.particle_cell, *ns.lists()]
    arrays.append(run.side)  # the half-pair passes' rows, one block per thread
    arrays.append(run.pk)  # and their packed rows (packed.pair_buffer)
    return sum(a.nbytes for a in arrays)


def advance_to_contact(run: CuttingRun, steps: int = 50) -> None:
    """Compile (or load) the loop, then run a few steps. The timed steps are at the start of
    the cut: every pass runs for every particle (contact is evaluated for all of them), only
    the plastic branch of the radial return is taken by fewer particles than in a chip."""
    run.warm_up()
    timed_steps(run, steps)
    run._reorder()


def timed_steps(run: CuttingRun, steps: int) -> tuple[int, float, float]:
    """`steps` steps of the compiled chunk; returns (steps done, wall s, process CPU s)."""
    done = 0
    t0 = time.perf_counter()
    c0 = time.process_time()
    while done < steps:
        t_stop = run.clock[ch.C_T] + (steps - done) * run.clock[ch.C_DT] * 0.999
        n_done, why = run._chunk(t_stop)
        run._check(why)
        done += n_done
    return done, time.perf_counter() - t0, time.process_time() - c0


def profile_steps(run: CuttingRun, steps: int) -> dict[str, float]:
    """The body of chunk.run_chunk pass by pass, with a timer per compiled pass (seconds)."""
    ns = run.ns
    s, w, o = run.state, run.work, run.opts
    reinit = int(o[st.O_REINIT])
    r_list = list_radius(o[st.O_H], o[st.O_DX])
    half_skin = 0.5 * (r_list - 2.0 * o[st.O_H])
    moved = half_skin
    times = dict.fromkeys(
        [
            "bin+gather",
            "gradient",
            "constitutive",
            "as_smoothing",
            "force",
            "motion+contact",
            "density_reinit",
        ],
        0.0,
    )
    half = bool(ch.half_lists(o))  # as chunk.run_chunk chooses
    side, pk = run.side, run.pk
    if half:

        def gradient_pass(*a):
            st.gradient_pass_half(a[0], a[1], side, pk, *a[2:])

        def force_pass(*a):
            st.force_pass_half(a[0], a[1], side, *a[2:])
    else:
        gradient_pass, force_pass = st.gradient_pass, st.force_pass
    for k in range(steps):
        dt = run.clock[ch.C_DT]
        t = time.perf_counter()
        if moved >= half_skin:
            bin_particles(
                s, ns.grid, ns.cell_start, ns.cell_count, ns.cell_particles, ns.particle_cell
            )
            gather_neighbours(
                s, ns.grid, ns.cell_start, ns.cell_particles, ns.particle_cell, ns.vl, ns.vnn,
                r_list, -1, half,
            )  # fmt: skip
            moved = 0.0
        t1 = time.perf_counter()
        gradient_pass(s, w, *ns.lists(), o)
        t2 = time.perf_counter()
        constitutive_pass(s, w, run.temp, run.dmg, run.mat, o, dt)
        t2s = time.perf_counter()
        if o[st.O_ART_STRESS] > 0.0 and o[st.O_AS_SMOOTH] != 0.0:
            smoothed_artificial_stress(
                s, w, side, pk, ns.nbr, ns.nnb, ns.nb_w, o[st.O_H], o[st.O_ART_STRESS], half, -1,
                int(o[st.O_PREFETCH]),
            )  # fmt: skip
        t3 = time.perf_counter()
        force_pass(s, w, run.temp, ns.nbr, ns.nnb, ns.nb_dwr, ns.nb_w, run.mat, o)
        t4 = time.perf_counter()
        v_max, u_max = st.motion_pass(s, w, run.temp, o, run.tool, run.penetration, run.mat, dt)[:2]
        moved += u_max * dt
        t5 = time.perf_counter()
        if reinit > 0 and (k + 1) % reinit == 0:
            reinitialise_density(s, w, ns.nbr, ns.nnb, o[st.O_H])
        t6 = time.perf_counter()
        for name, a, b in zip(
            times, (t, t1, t2, t2s, t3, t4, t5), (t1, t2, t2s, t3, t4, t5, t6), strict=True
        ):
            times[name] += b - a
        run.tool[tl.T_CX] += run.tool[tl.T_VX] * dt  # the tool moves as in run_chunk
        run.tool[tl.T_CY] += run.tool[tl.T_VY] * dt
        run.clock[ch.C_T] += dt
        run.clock[ch.C_DT] = stable_dt(
            o[st.O_CFL], o[st.O_H], o[st.O_WAVE_SPEED], v_max, o[st.O_HEAT_DT]
        )
    return times


def whole_cut(tier, ppc, threads) -> dict:
    """The whole cut through `solver.simulate` (freezing off): the average over a developed
    chip, shear zone and contact, which the timed steps at the start of the cut do not have."""
    scene = solver.apply_parameters(dict(solver.DEFAULT_SCENE), {"physics.freeze": False})
    if ppc is not None:
        scene = solver.apply_parameters(scene, {"resolution.particles_per_chip": ppc})
    scene = solver.load_scene(scene, tier=tier, max_particles=2_000_000)
    numba.set_num_threads(threads)
    r = solver.simulate(scene).to_dict()
    h = r["health"]
    return {
        "tier": tier,
        "ppc": scene.data["resolution"]["particles_per_chip"],
        "particles": h["particles"],
        "threads": threads if h["particles"] >= PARALLEL_MIN_PARTICLES else 1,
        "steps": h["steps"],
        "wall_s": h["wall_s"],
        "pu_per_s": h["pu_per_s"],
        "s_per_mm_of_cut": h["wall_s"] / scene.data["cut"]["length_mm"],
        "fc_n_per_mm": r["forces"]["fc_n_per_mm"],
    }


def measure(tier, ppc, steps, threads, profile, length_mm=None, min_updates=0, repeats=1) -> dict:
    """Time `steps` steps (at least `min_updates` particle-updates: a small case gets more
    steps, so that every case is timed over the same work and not over a few tens of
    milliseconds), `repeats` times in a row; the figures are those of the median timing, and
    every timing's PU/s is kept."""
    run = make_run(tier, ppc, length_mm)
    n = run.state.shape[1]
    run.use_threads(threads, min_particles=0)  # the threads asked for, whatever the size
    advance_to_contact(run)
    steps = max(steps, -(-min_updates // n))
    timings = sorted(
        (timed_steps(run, steps) for _ in range(max(1, repeats))), key=lambda t: t[1] / t[0]
    )
    done, wall, cpu = timings[len(timings) // 2]
    v = run.scene.si["cutting_speed_m_s"]
    steps_per_mm = 1e-3 / (v * run.clock[ch.C_DT0])
    out = {
        "tier": tier,
        "ppc": run.scene.data["resolution"]["particles_per_chip"],
        "particles": n,
        "threads": run.gauge.wanted,
        "threads_reduced_readings": run.gauge.reduced_readings,  # chunks the load took one
        "steps": done,
        "wall_s": wall,
        "pu_per_s": n * done / wall,
        "cpu_s": cpu,
        "pu_per_cpu_s": n * done / cpu,
        "s_per_mm_of_cut": wall / done * steps_per_mm,
        "bytes_per_particle": run_bytes(run) / n,
        "timings_pu_per_s": [n * d / w for d, w, _ in timings],
    }
    if profile:
        times = profile_steps(run, max(50, steps // 4))
        total = sum(times.values())
        out["profile_share"] = {k: v / total for k, v in times.items()}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tier", nargs="*", default=None, choices=["draft", "standard", "fine"])
    ap.add_argument("--ppc", type=int, nargs="*", default=None)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--threads", type=int, default=numba.config.NUMBA_NUM_THREADS)
    ap.add_argument("--profile", action="store_true")
    ap.add_argument("--whole", action="store_true", help="also run each case's whole cut")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    cases = [(t, None) for t in (a.tier or [])] + [(None, p) for p in (a.ppc or [])]
    if not cases:
        cases = [(t, None) for t in ("draft", "standard", "fine")]
    rows = []
    for tier, ppc in cases:
        r = measure(tier, ppc, a.steps, a.threads, a.profile)
        rows.append(r)
        line = (
            f"{tier or '-':8s} ppc {r['ppc']:3d}  {r['particles']:7d} particles  "
            f"{r['threads']} thr  {r['steps']} steps  {r['wall_s']:.2f} s  "
            f"{r['pu_per_s']:.3e} PU/s ({r['pu_per_cpu_s']:.2e}/CPU s)  {r['s_per_mm_of_cut']:.0f} s/mm  "
            f"{r['bytes_per_particle']:.0f} B/particle"
        )
        print(line, file=sys.stderr if a.json else sys.stdout)
        if a.whole:
            r["whole_cut"] = w = whole_cut(tier, ppc, a.threads)
            print(
                f"    whole cut: {w['steps']} steps {w['wall_s']:.1f} s {w['pu_per_s']:.3e} PU/s "
                f"({w['threads']} thr) {w['s_per_mm_of_cut']:.0f} s per mm of cut, "
                f"F_c {w['fc_n_per_mm']:.1f} N/mm",
                file=sys.stderr if a.json else sys.stdout,
                flush=True,
            )
        if a.profile:
            shares = "  ".join(f"{k} {v:.0%}" for k, v in r["profile_share"].items())
            print("    " + shares, file=sys.stderr if a.json else sys.stdout)
    meta = {
        "machine": platform.node(),
        "cpu": platform.processor() or platform.machine(),
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "command": " ".join(["python", "bench/cutting.py", *(argv or sys.argv[1:])]),
        "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "numba_threading_layer": numba.config.THREADING_LAYER,
    }
    if a.json:
        print(json.dumps({"runs": rows, **meta}))
    else:
        print(f"peak RSS {meta['peak_rss_mib']:.0f} MiB  {meta['date']}")
    return 0


if __name__ == "__main__":
    np.seterr(all="ignore")
    raise SystemExit(main())
