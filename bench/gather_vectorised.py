"""Gather-only pair passes written for LLVM's loop vectoriser, against the solver's half-pair
passes (issue #7; a prototype measurement, not a solver path).

    python bench/gather_vectorised.py [--ppc 6 13 30] [--threads 1 2] [--calls 300] [--json]

The solver's pair passes (solver/step.py, solver/artificial_stress.py) compile to scalar code:
the half-pair passes add each pair's terms to both particles, and a loop that scatters into
`work[..., j]` cannot be vectorised (two pairs of one vector may write the same j). A pass over
the full list that only gathers from j and sums into i can: with the pair loops' `reassoc`
(solver/fastmath.py) LLVM turns the loop over neighbours into AVX-512 gathers
(`vgatherdpd`, counted in each prototype's assembly below). Evaluating every pair from both
sides does twice the pair work; the question is whether the vectors pay for it.

Three prototypes for the default cut's physics (kernel correction, corrected pair force,
artificial stress from the smoothed stress, XSPH, no conduction, no surface correction),
built from the solver's own pair helpers (kernel_pair, monaghan_pi, pair_stress,
xsph_weight, finish_gradient) so that only the loop structure differs:

- `gradient_gather`: the full Verlet list compacted to the pairs closer than 2h (a scalar
  loop: a conditional store does not vectorise), then W, ∇W, M_i and G_i over that list;
- `smoothing_gather`: Σ_j V_j σ_j W_ij and Σ_j V_j W_ij (self term included);
- `force_gather`: the momentum, energy, viscous-work and XSPH sums of force_pass.

Each case builds the default scene at `--ppc` particles per chip, brings it to contact
(bench/cutting.py), sets random velocities, stresses and densities (fixed seed) so that no
sum is trivially zero, checks each prototype against the solver's full-list pass (relative
difference of each summed row, round-off expected), then times the prototypes and the
solver's full-list and half-pair passes, each called `--calls` times, best of five. A
benchmark: it prints figures and never fails on time.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import re
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

import numba
import numpy as np
from numba import njit, prange

sys.path.insert(0, str(Path(__file__).resolve().parent))
import cutting  # noqa: E402

from solver import fields as f  # noqa: E402
from solver import step as st  # noqa: E402
from solver.artificial_stress import artificial_stress, smoothed_artificial_stress  # noqa: E402
from solver.artificial_viscosity import monaghan_pi as _monaghan_pi  # noqa: E402
from solver.fastmath import PAIR_FASTMATH  # noqa: E402
from solver.kernel import kernel_pair as _kernel_pair  # noqa: E402
from solver.kernel import sigma_2d  # noqa: E402
from solver.kernel import w as kernel_w  # noqa: E402
from solver.neighbours import bin_particles, gather_neighbours, list_radius  # noqa: E402
from solver.xsph import xsph_weight as _xsph_weight  # noqa: E402

# The solver compiles with Numba's default error model ("python"): every division is tested
# for a zero divisor first, and that branch, in a helper the pair loop calls, keeps LLVM from
# vectorising the loop at all (0 gathers). The prototypes therefore use the solver's own
# helpers compiled again with error_model="numpy" (IEEE inf/NaN on a zero divisor): the same
# Python functions, the same arithmetic. Not cached: an entry under the solver's own file and
# name would sit beside the solver's.
ERROR_MODEL = "numpy"


def _again(helper):
    return njit(fastmath=PAIR_FASTMATH, error_model=ERROR_MODEL)(helper.py_func)


kernel_pair = _again(_kernel_pair)
monaghan_pi = _again(_monaghan_pi)
xsph_weight = _again(_xsph_weight)
pair_stress = _again(st.pair_stress)
finish_gradient = _again(st.finish_gradient)

GRADIENT_ROWS = (f.GXX, f.GXY, f.GYX, f.GYY, f.LXX, f.LXY, f.LYY)
SMOOTHING_ROWS = (f.RXX, f.RYY, f.RXY, f.RHO_NEW)  # the sums, before R(σ̄) is taken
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
            wij, dwr = kernel_pair(math.sqrt(dx * dx + dy * dy), inv_h, sigma)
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
        finish_gradient(state, work, i, m00, m01, m11, g00, g01, g10, g11, True, True)


@njit(fastmath=PAIR_FASTMATH, parallel=True, error_model=ERROR_MODEL)
def smoothing_gather(state, work, nbr, nnb, nb_w, w0):
    """The sums of artificial_stress.smoothed_stress_block on the full list, from the field
    rows."""
    for i in prange(state.shape[1]):
        a = state[f.MASS, i] / state[f.RHO, i] * w0
        p_i = state[f.P, i]
        sum_xx = a * (state[f.SXX, i] - p_i)
        sum_yy = a * (state[f.SYY, i] - p_i)
        sum_xy = a * state[f.SXY, i]
        sum_v = a
        for k in range(nnb[i]):
            j = nbr[i, k]
            b = state[f.MASS, j] / state[f.RHO, j] * nb_w[i, k]
            p_j = state[f.P, j]
            sum_xx += b * (state[f.SXX, j] - p_j)
            sum_yy += b * (state[f.SYY, j] - p_j)
            sum_xy += b * state[f.SXY, j]
            sum_v += b
        work[f.RXX, i] = sum_xx
        work[f.RYY, i] = sum_yy
        work[f.RXY, i] = sum_xy
        work[f.RHO_NEW, i] = sum_v


@njit(fastmath=PAIR_FASTMATH, parallel=True, error_model=ERROR_MODEL)
def force_gather(state, work, nbr, nnb, nb_dwr, nb_w, opts):
    """st.force_pass with artificial stress, XSPH and the corrected pair force on, no
    conduction, no surface correction, and no held-pair skip (a branch per pair)."""
    h = opts[st.O_H]
    c = opts[st.O_WAVE_SPEED]
    alpha = opts[st.O_AV_ALPHA]
    beta = opts[st.O_AV_BETA]
    inv_w_dx = 1.0 / opts[st.O_W_DX]
    eps_xsph = opts[st.O_XSPH]
    for i in prange(state.shape[1]):
        xi = state[f.X, i]
        yi = state[f.Y, i]
        vxi = state[f.VX, i]
        vyi = state[f.VY, i]
        rhoi = state[f.RHO, i]
        sxx_i = work[f.SIG_XX, i]
        syy_i = work[f.SIG_YY, i]
        sxy_i = work[f.SIG_XY, i]
        lxx_i = work[f.LXX, i]
        lxy_i = work[f.LXY, i]
        lyy_i = work[f.LYY, i]
        rxx_i = work[f.RXX, i]
        ryy_i = work[f.RYY, i]
        rxy_i = work[f.RXY, i]
        ax = 0.0
        ay = 0.0
        de = 0.0
        de_visc = 0.0
        xs_x = 0.0
        xs_y = 0.0
        for k in range(nnb[i]):
            j = nbr[i, k]
            dx = xi - state[f.X, j]
            dy = yi - state[f.Y, j]
            r2 = dx * dx + dy * dy
            dwr = nb_dwr[i, k]
            gx = dx * dwr
            gy = dy * dwr
            rhoj = state[f.RHO, j]
            vdx = vxi - state[f.VX, j]
            vdy = vyi - state[f.VY, j]
            rho_mean = 0.5 * (rhoi + rhoj)
            visc = monaghan_pi(vdx * dx + vdy * dy, r2, h, c, rho_mean, alpha, beta)
            wij = nb_w[i, k]
            fr = wij * inv_w_dx
            fr = fr * fr
            fr = fr * fr  # f_ij^n, n = 4
            mj = state[f.MASS, j]
            tx, ty, w_i, _ = pair_stress(
                gx, gy, vdx, vdy, visc, fr * (rxx_i + work[f.RXX, j]),
                fr * (ryy_i + work[f.RYY, j]), fr * (rxy_i + work[f.RXY, j]),
                sxx_i, syy_i, sxy_i, lxx_i, lxy_i, lyy_i,
                work[f.SIG_XX, j], work[f.SIG_YY, j], work[f.SIG_XY, j], work[f.LXX, j],
                work[f.LXY, j], work[f.LYY, j], True,
            )  # fmt: skip
            ax += mj * tx
            ay += mj * ty
            de -= mj * w_i
            de_visc += 0.5 * mj * visc * (vdx * gx + vdy * gy)
            q = xsph_weight(eps_xsph, rho_mean, wij)
            xs_x -= mj * q * vdx
            xs_y -= mj * q * vdy
        work[f.AX, i] = ax
        work[f.AY, i] = ay
        work[f.DE, i] = de
        work[f.VISC_DE, i] = de_visc
        work[f.XSPH_X, i] = xs_x
        work[f.XSPH_Y, i] = xs_y


def gathers(fn) -> int:
    """AVX gather instructions in the compiled prototype (0: LLVM kept it scalar)."""
    return sum(len(re.findall(r"vgather", asm)) for asm in fn.inspect_asm().values())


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
    """Random velocities (±10 m/s), deviatoric stresses and pressures (±500 MPa) and densities
    (±2 %): every sum of the pair passes is then far from zero."""
    rng = np.random.default_rng(seed)
    s = run.state
    n = s.shape[1]
    s[f.VX] = rng.uniform(-10.0, 10.0, n)
    s[f.VY] = rng.uniform(-10.0, 10.0, n)
    for row in (f.SXX, f.SYY, f.SXY, f.P):
        s[row] = rng.uniform(-5e8, 5e8, n)
    s[f.RHO] = s[f.RHO] * rng.uniform(0.98, 1.02, n)
    s[f.FIXED] = 0.0  # the prototype has no held-pair skip: compare on free particles only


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


def solver_full_passes(run, full):
    """The solver's own full-list passes of `run` on `full`'s lists, as three callables."""
    s, w, o = run.state, run.work, run.opts
    fl = (full.nbr, full.nnb, full.nb_dwr, full.nb_w)
    h, eps = o[st.O_H], o[st.O_ART_STRESS]
    return (
        lambda: st.gradient_pass(s, w, full.vl, full.vnn, *fl, o),
        lambda: smoothed_artificial_stress(
            s, w, run.side, run.pk, full.nbr, full.nnb, full.nb_w, h, eps, False
        ),
        lambda: st.force_pass(s, w, run.temp, *fl, run.mat, o),
    )


def check(run, full) -> dict:
    """Each prototype against the solver's full-list pass: the largest relative difference of
    its rows, whether the compacted lists are equal, and the smallest row scale of the
    solver's results (above 0: no row compared was all zeros)."""
    s, w, o = run.state, run.work, run.opts
    fl = (full.nbr, full.nnb, full.nb_dwr, full.nb_w)
    eps = o[st.O_ART_STRESS]
    gradient_full, smoothing_full, force_full = solver_full_passes(run, full)
    checks = {}
    scales = []
    gradient_full()
    ref = w[list(GRADIENT_ROWS)].copy()
    scales.append(np.abs(ref).max(axis=1).min())
    ref_list = full.nnb.copy()
    gradient_gather(s, w, full.vl, full.vnn, *fl, o)
    checks["gradient"] = rel_diff(w[list(GRADIENT_ROWS)], ref)
    checks["gradient_lists_equal"] = bool((full.nnb == ref_list).all())
    # the solver's smoothing pass replaces its sums by R(σ̄): compare the prototype's sums
    # through the same closing step
    smoothing_full()
    ref = w[[f.RXX, f.RYY, f.RXY]].copy()
    scales.append(np.abs(ref).max(axis=1).min())
    smoothing_gather(s, w, full.nbr, full.nnb, full.nb_w, kernel_w(0.0, o[st.O_H]))
    for i in range(s.shape[1]):
        d = w[f.RHO_NEW, i]
        w[f.RXX, i], w[f.RYY, i], w[f.RXY, i] = artificial_stress(
            w[f.RXX, i] / d, w[f.RYY, i] / d, w[f.RXY, i] / d, s[f.RHO, i], eps
        )
    checks["smoothing"] = rel_diff(w[[f.RXX, f.RYY, f.RXY]], ref)
    force_full()
    ref = w[list(FORCE_ROWS)].copy()
    scales.append(np.abs(ref).max(axis=1).min())
    force_gather(s, w, *fl, o)
    checks["force"] = rel_diff(w[list(FORCE_ROWS)], ref)
    checks["smallest_row_scale"] = float(min(scales))
    return checks


def measure(ppc: int, threads: int, calls: int) -> dict:
    run, full = prepare(ppc, threads)
    s, w, o, ns = run.state, run.work, run.opts, run.ns
    fl = (full.nbr, full.nnb, full.nb_dwr, full.nb_w)
    h, eps = o[st.O_H], o[st.O_ART_STRESS]
    w0 = kernel_w(0.0, h)
    solver_gradient_full, solver_smoothing_full, solver_force_full = solver_full_passes(run, full)
    checks = check(run, full)

    half = (ns.nbr, ns.nnb, ns.nb_dwr, ns.nb_w)
    times = {
        "gradient": {
            "half": best_ms(
                lambda: st.gradient_pass_half(s, w, run.side, run.pk, *ns.lists(), o), calls
            ),  # fmt: skip
            "full": best_ms(solver_gradient_full, calls),
            "gather": best_ms(lambda: gradient_gather(s, w, full.vl, full.vnn, *fl, o), calls),
        },
        "smoothing": {
            "half": best_ms(
                lambda: smoothed_artificial_stress(
                    s,
                    w,
                    run.side,
                    run.pk,
                    ns.nbr,
                    ns.nnb,
                    ns.nb_w,
                    h,
                    eps,
                    True,
                    -1,
                    int(o[st.O_PREFETCH]),
                ),  # fmt: skip
                calls,
            ),
            "full": best_ms(solver_smoothing_full, calls),
            "gather": best_ms(
                lambda: smoothing_gather(s, w, full.nbr, full.nnb, full.nb_w, w0), calls
            ),  # fmt: skip
        },
        "force": {
            "half": best_ms(
                lambda: st.force_pass_half(s, w, run.side, run.temp, *half, run.mat, o), calls
            ),
            "full": best_ms(solver_force_full, calls),
            "gather": best_ms(lambda: force_gather(s, w, *fl, o), calls),
        },
    }
    total = {k: sum(times[p][k] for p in times) for k in ("half", "full", "gather")}
    return {
        "ppc": ppc,
        "particles": int(s.shape[1]),
        "threads": threads,
        "pairs_half": int(ns.nnb.sum()),
        "pairs_full": int(full.nnb.sum()),
        "ms_per_call": times,
        "ms_total": total,
        "gather_over_half": total["gather"] / total["half"],
        "rel_diff_vs_solver_full": checks,
        "vector_gathers": {
            "gradient": gathers(gradient_gather),
            "smoothing": gathers(smoothing_gather),
            "force": gathers(force_gather),
            "solver_force_half": gathers(st.force_half_block),
        },
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ppc", type=int, nargs="*", default=[6, 13, 30])
    ap.add_argument("--threads", type=int, nargs="*", default=[1, 2])
    ap.add_argument("--calls", type=int, default=300)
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
                    "cpu": cutting_cpu(),
                    "date": datetime.now(UTC).isoformat(timespec="seconds"),
                    "command": "python bench/gather_vectorised.py "
                    + " ".join(argv or sys.argv[1:]),
                }
            )
        )
    return 0


def cutting_cpu() -> str:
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
