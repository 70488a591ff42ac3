"""The pair passes as vectorised gathers over the full list, against the solver's scalar
half-pair passes (issue #7; a measurement, not a solver path).

    python bench/gather_vectorised.py [--ppc 6 13 30] [--threads 1 2] [--calls 200] [--json]

The solver's pair passes (solver/step.py, solver/artificial_stress.py) compile to scalar code.
The half-pair passes add each pair's terms to both particles, and a loop that scatters into
`work[..., j]` cannot be vectorised (two pairs of one vector may write the same j). A pass over
the full list that only gathers from j and sums into i can be, with the pair loops' `reassoc`
(solver/fastmath.py), at twice the pair work; the question is whether the vectors pay for it.
The solver's own full-list passes are not vectorised either: Numba's default error model
("python") tests every division for a zero divisor and raises ZeroDivisionError, and that
branch in a helper the loop calls (kernel_pair, monaghan_pi, xsph_weight) keeps LLVM from
vectorising the loop. Compiled again with `error_model="numpy"` (IEEE inf/NaN on a zero
divisor; `numpy_model` below, the same Python functions with their compiled helpers
likewise), they are:

- force: `st.force_pass` itself (AVX-512 gathers, `vgather`, counted in the assembly);
- smoothing: `smoothed_artificial_stress` on the full list itself;
- gradient: `st.gradient_pass` stays scalar that way (its loop compacts the Verlet list into
  the step's list, a conditional store), so `gradient_gather` below splits it in two loops:
  the compaction (scalar), then W, ∇W, M_i and G_i over the compacted list (vectorised),
  with the solver's kernel_pair and finish_gradient.

Each case builds the default scene at `--ppc` particles per chip, brings it to contact
(bench/cutting.py), sets random velocities (of the free particles; the held ones keep theirs),
stresses and densities (fixed seed) so that no sum is trivially zero, checks each variant
against the solver's full-list pass as compiled (relative difference of each row, round-off
expected), then times the variants and the solver's full-list and half-pair passes, each
called `--calls` times, best of five. A benchmark: it prints figures and never fails on time.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import re
import sys
import time
import types
import warnings
from datetime import UTC, datetime
from pathlib import Path

import numba
import numpy as np
from numba import njit, prange
from numba.core.registry import CPUDispatcher

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cutting  # noqa: E402

from solver import fields as f  # noqa: E402
from solver import step as st  # noqa: E402
from solver.artificial_stress import smoothed_artificial_stress  # noqa: E402
from solver.fastmath import PAIR_FASTMATH  # noqa: E402
from solver.kernel import kernel_pair, sigma_2d  # noqa: E402
from solver.neighbours import bin_particles, gather_neighbours, list_radius  # noqa: E402

ERROR_MODEL = "numpy"
_AGAIN: dict = {}


def numpy_model(fn):
    """The solver's compiled function `fn` compiled again under `error_model="numpy"`, with
    every compiled function its code names (the helpers it calls, and theirs) likewise: the
    same Python code, the same arithmetic. Not cached: an entry under the solver's own file
    and name would sit beside the solver's."""
    key = (fn.py_func.__module__, fn.py_func.__qualname__)
    if key not in _AGAIN:
        names = dict(fn.py_func.__globals__)
        for name in fn.py_func.__code__.co_names:
            if isinstance(names.get(name), CPUDispatcher) and names[name] is not fn:
                names[name] = numpy_model(names[name])
        py = types.FunctionType(
            fn.py_func.__code__, names, fn.py_func.__name__, fn.py_func.__defaults__
        )
        options = {k: v for k, v in fn.targetoptions.items() if k not in ("cache", "nopython")}
        _AGAIN[key] = njit(**options, error_model=ERROR_MODEL)(py)
    return _AGAIN[key]


force_gather = numpy_model(st.force_pass)
smoothing_gather = numpy_model(smoothed_artificial_stress)
_kernel_pair = numpy_model(kernel_pair)
_finish_gradient = numpy_model(st.finish_gradient)

GRADIENT_ROWS = (f.GXX, f.GXY, f.GYX, f.GYY, f.LXX, f.LXY, f.LYY)
SMOOTHING_ROWS = (f.RXX, f.RYY, f.RXY)
FORCE_ROWS = (f.AX, f.AY, f.DE, f.VISC_DE, f.XSPH_X, f.XSPH_Y)


@njit(fastmath=PAIR_FASTMATH, parallel=True, error_model=ERROR_MODEL)
def gradient_gather(state, work, vl, vnn, nbr, nnb, nb_dwr, nb_w, opts):
    """st.gradient_pass (kernel correction and L_i kept, no surface correction), the list
    compacted first and the sums taken over the compacted list."""
    n = state.shape[1]
    h = opts[st.O_H]
    inv_h = 1.0 / h
    sigma = sigma_2d(h)
    r2_max = 4.0 * h * h
    for i in prange(n):
        xi = state[f.X, i]
        yi = state[f.Y, i]
        vxi = state[f.VX, i]
        vyi = state[f.VY, i]
        k = 0
        for a in range(vnn[i]):
            j = vl[i, a]
            dx = xi - state[f.X, j]
            dy = yi - state[f.Y, j]
            if dx * dx + dy * dy < r2_max:
                nbr[i, k] = j
                k += 1
        nnb[i] = k
        m00 = 0.0
        m01 = 0.0
        m11 = 0.0
        g00 = 0.0
        g01 = 0.0
        g10 = 0.0
        g11 = 0.0
        for b in range(k):
            j = nbr[i, b]
            dx = xi - state[f.X, j]
            dy = yi - state[f.Y, j]
            wij, dwr = _kernel_pair(math.sqrt(dx * dx + dy * dy), inv_h, sigma)
            nb_dwr[i, b] = dwr
            nb_w[i, b] = wij
            vol = state[f.MASS, j] / state[f.RHO, j]
            gx = vol * dx * dwr
            gy = vol * dy * dwr
            m00 -= dx * gx
            m01 -= dx * gy
            m11 -= dy * gy
            dvx = state[f.VX, j] - vxi
            dvy = state[f.VY, j] - vyi
            g00 += dvx * gx
            g01 += dvx * gy
            g10 += dvy * gx
            g11 += dvy * gy
        _finish_gradient(state, work, i, m00, m01, m11, g00, g01, g10, g11, True, True)


def gathers(fn) -> int | None:
    """AVX gather instructions in the compiled function (0: LLVM kept it scalar); None where
    Numba loaded it from its cache, which keeps no assembly."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "Inspection disabled for cached code"
        listings = fn.inspect_asm()
    if not listings:
        return None
    return sum(len(re.findall(r"vgather", asm)) for asm in listings.values())


def best_ms(fn, calls: int) -> float:
    fn()
    best = math.inf
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - t0) / calls)
    return best * 1e3


def stir(run, seed: int = 0) -> None:
    """Random velocities of the free particles (±10 m/s; the held ones keep theirs, so the
    force passes still skip their held pairs), deviatoric stresses and pressures (±500 MPa)
    and densities (±2 %): every sum of the pair passes is then far from zero."""
    rng = np.random.default_rng(seed)
    s = run.state
    n = s.shape[1]
    free = s[f.FIXED] == 0.0
    s[f.VX, free] = rng.uniform(-10.0, 10.0, int(free.sum()))
    s[f.VY, free] = rng.uniform(-10.0, 10.0, int(free.sum()))
    for row in (f.SXX, f.SYY, f.SXY, f.P):
        s[row] = rng.uniform(-5e8, 5e8, n)
    s[f.RHO] = s[f.RHO] * rng.uniform(0.98, 1.02, n)


def rel_diff(a: np.ndarray, b: np.ndarray) -> float:
    """The largest |a − b| of the rows relative to each row's largest |b|."""
    scale = np.abs(b).max(axis=1, keepdims=True)
    return float((np.abs(a - b) / np.where(scale > 0, scale, 1.0)).max())


class FullLists:
    """Full-list arrays beside the run's half-list ones (the run sizes its own for half)."""

    def __init__(self, run):
        n = run.state.shape[1]
        width = 3 * run.ns.width
        self.vl = np.zeros((n, width), np.int32)
        self.vnn = np.zeros(n, np.int32)
        self.nbr = np.zeros((n, width), np.int32)
        self.nnb = np.zeros(n, np.int32)
        self.nb_dwr = np.zeros((n, width))
        self.nb_w = np.zeros((n, width))

    def gather(self, run) -> None:
        s, ns, o = run.state, run.ns, run.opts
        r_list = list_radius(o[st.O_H], o[st.O_DX])
        bin_particles(s, ns.grid, ns.cell_start, ns.cell_count, ns.cell_particles, ns.particle_cell)
        gather_neighbours(
            s, ns.grid, ns.cell_start, ns.cell_particles, ns.particle_cell, self.vl, self.vnn,
            r_list, -1, False,
        )  # fmt: skip
        gather_neighbours(
            s, ns.grid, ns.cell_start, ns.cell_particles, ns.particle_cell, ns.vl, ns.vnn,
            r_list, -1, True,
        )  # fmt: skip


def prepare(ppc: int, threads: int):
    """The default cut at `ppc`, at contact, stirred, with its half and full Verlet lists."""
    numba.set_num_threads(threads)
    run = cutting.make_run(None, ppc)
    cutting.advance_to_contact(run, 20)
    stir(run)
    full = FullLists(run)
    full.gather(run)
    return run, full


SOLVER = (st.gradient_pass, smoothed_artificial_stress, st.force_pass)
GATHER = (gradient_gather, smoothing_gather, force_gather)
PASSES = ("gradient", "smoothing", "force")
ROWS = (GRADIENT_ROWS, SMOOTHING_ROWS, FORCE_ROWS)


def full_passes(run, full, passes) -> tuple:
    """The three full-list passes `passes` (SOLVER or GATHER: the same arguments) of `run` on
    `full`'s lists, as callables."""
    gradient, smoothing, force = passes
    s, w, o = run.state, run.work, run.opts
    fl = (full.nbr, full.nnb, full.nb_dwr, full.nb_w)
    h, eps = o[st.O_H], o[st.O_ART_STRESS]
    return (
        lambda: gradient(s, w, full.vl, full.vnn, *fl, o),
        lambda: smoothing(s, w, run.side, run.pk, full.nbr, full.nnb, full.nb_w, h, eps, False),
        lambda: force(s, w, run.temp, *fl, run.mat, o),
    )


def half_passes(run) -> tuple:
    """The solver's half-pair passes of `run` (what chunk.run_chunk calls), as callables."""
    s, w, o, ns = run.state, run.work, run.opts, run.ns
    h, eps, pf = o[st.O_H], o[st.O_ART_STRESS], int(o[st.O_PREFETCH])

    def smoothing():
        smoothed_artificial_stress(
            s, w, run.side, run.pk, ns.nbr, ns.nnb, ns.nb_w, h, eps, True, -1, pf
        )

    return (
        lambda: st.gradient_pass_half(s, w, run.side, run.pk, *ns.lists(), o),
        smoothing,
        lambda: st.force_pass_half(s, w, run.side, run.temp, *ns.lists()[2:], run.mat, o),
    )


def check(run, full) -> dict:
    """Each vectorised pass against the solver's full-list pass as compiled, in step order
    (each pass reads what the one before wrote): the largest relative difference of its rows,
    whether the gradient passes' lists are equal, and the smallest row scale of the solver's
    results (above 0: no row compared was all zeros)."""
    w = run.work
    checks = {}
    scales = []
    for name, rows, solver_pass, gather_pass in zip(
        PASSES, ROWS, full_passes(run, full, SOLVER), full_passes(run, full, GATHER), strict=True
    ):
        solver_pass()
        ref = w[list(rows)].copy()
        ref_list = full.nnb.copy()
        scales.append(np.abs(ref).max(axis=1).min())
        gather_pass()
        checks[name] = rel_diff(w[list(rows)], ref)
        if name == "gradient":
            checks["gradient_lists_equal"] = bool((full.nnb == ref_list).all())
        w[list(rows)] = ref  # the next pass reads the solver's own result
    checks["smallest_row_scale"] = float(min(scales))
    return checks


def measure(ppc: int, threads: int, calls: int) -> dict:
    run, full = prepare(ppc, threads)
    checks = check(run, full)
    times = {}
    for name, half, solver_full, gather in zip(
        PASSES, half_passes(run), full_passes(run, full, SOLVER), full_passes(run, full, GATHER),
        strict=True,
    ):  # fmt: skip
        times[name] = {
            "half": best_ms(half, calls),
            "full": best_ms(solver_full, calls),
            "gather": best_ms(gather, calls),
        }
    total = {k: sum(times[p][k] for p in times) for k in ("half", "full", "gather")}
    return {
        "ppc": ppc,
        "particles": int(run.state.shape[1]),
        "threads": threads,
        "pairs_half": int(run.ns.nnb.sum()),
        "pairs_full": int(full.nnb.sum()),
        "ms_per_call": times,
        "ms_total": total,
        "gather_over_half": total["gather"] / total["half"],
        "rel_diff_vs_solver_full": checks,
        "vector_gathers": {
            **{name: gathers(fn) for name, fn in zip(PASSES, GATHER, strict=True)},
            "solver_force_pass": gathers(st.force_pass),
            "solver_force_half_block": gathers(st.force_half_block),
        },
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ppc", type=int, nargs="*", default=[6, 13, 30])
    ap.add_argument("--threads", type=int, nargs="*", default=[1, 2])
    ap.add_argument("--calls", type=int, default=200)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    cases = []
    for ppc in args.ppc:
        for threads in args.threads:
            r = measure(ppc, threads, args.calls)
            cases.append(r)
            t = r["ms_per_call"]
            print(
                f"ppc {ppc:3d} {r['particles']:7d} particles {threads} thr  ms per call "
                f"half / full / gather: "
                + "  ".join(
                    f"{p} {t[p]['half']:.3f} / {t[p]['full']:.3f} / {t[p]['gather']:.3f}" for p in t
                )
                + f"  sum gather/half {r['gather_over_half']:.3f}",
                file=sys.stderr,
            )
    if args.json:
        print(
            json.dumps(
                {
                    "cases": cases,
                    "machine": platform.node(),
                    "cpu": cpu_model(),
                    "date": datetime.now(UTC).isoformat(timespec="seconds"),
                    "command": "python bench/gather_vectorised.py "
                    + " ".join(argv or sys.argv[1:]),
                }
            )
        )
    return 0


def cpu_model() -> str:
    """/proc/cpuinfo's model name (the platform's processor string elsewhere)."""
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


if __name__ == "__main__":
    raise SystemExit(main())
