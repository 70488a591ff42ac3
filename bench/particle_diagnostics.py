"""Particle-scale velocity noise and density drift of a cut (diagnostics of docs/validation.md's
A2024 speed trend).

    python bench/particle_diagnostics.py SCENE.json [SCENE.json ...] [--tier draft]

Runs each scene and, at every chunk boundary of the second half of the cut, over the free
particles:
- velocity noise δ_i = |v_i − ṽ_i|, ṽ_i = Σ_j V_j W_ij v_j / Σ_j V_j W_ij (the Shepard-smoothed
  velocity, cubic spline of the run's h, self included): rms over the particles that move
  (|v| > 5 % of v_c) and over those at rest, in m/s and over v_c. In a shear zone δ also holds
  the h² ∇²v part of the real flow, so it bounds the noise there; at rest it is noise alone;
- density drift (ρ_i − Σ_j m_j W_ij)/ρ0, the continuity density against the summation density
  of the particles' actual positions, mean and rms over the particles with a full kernel
  (Σ_j V_j W_ij > 0.97), moving and at rest, and their mean pressure p (MPa).
Prints one JSON line per scene (means over the samples).
"""

import argparse
import json
import math

import numpy as np
from numba import njit

from solver import fields as f
from solver import load_scene
from solver import material_params as mp
from solver.driver import CuttingRun
from solver.kernel import w

MOVING_SHARE_OF_VC = 0.05
FULL_KERNEL = 0.97


@njit(cache=True)
def kernel_matrix(x, y, h):
    """W_ij (solver.kernel.w) of every pair, dense: for draft-size scenes only."""
    n = x.size
    out = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            out[i, j] = w(math.hypot(x[i] - x[j], y[i] - y[j]), h)
    return out


def measure(path: str, tier: str) -> dict:
    scene = load_scene(json.loads(open(path).read()), tier=tier)
    run = CuttingRun(scene)
    vc = scene.data["cut"]["speed_m_min"] / 60.0
    rho0 = run.mat[mp.RHO0]
    rows = []

    def sample(frac, _info):
        if frac < 0.5:
            return
        s = run.state
        wm = kernel_matrix(s[f.X], s[f.Y], run.h)
        wv = wm * (s[f.MASS] / s[f.RHO])[None, :]
        shepard = wv.sum(axis=1)
        d = np.hypot(s[f.VX] - (wv @ s[f.VX]) / shepard, s[f.VY] - (wv @ s[f.VY]) / shepard)
        drift = (s[f.RHO] - wm @ s[f.MASS]) / rho0
        free = s[f.FIXED] == 0.0
        moving = free & (np.hypot(s[f.VX], s[f.VY]) > MOVING_SHARE_OF_VC * vc)
        rest = free & ~moving
        full = shepard > FULL_KERNEL
        mf, rf = moving & full, rest & full
        rows.append((
            np.sqrt(np.mean(d[moving] ** 2)), np.sqrt(np.mean(d[rest] ** 2)), moving.sum(),
            rest.sum(), drift[mf].mean(), np.sqrt(np.mean(drift[mf] ** 2)), drift[rf].mean(),
            np.sqrt(np.mean(drift[rf] ** 2)), s[f.P][mf].mean() / 1e6, s[f.P][rf].mean() / 1e6,
        ))  # fmt: skip

    run.warm_up()
    run.advance_to_end(sample)
    a = np.array(rows)
    return {
        "scene": path,
        "v_c_m_s": vc,
        "rms_moving_m_s": float(a[:, 0].mean()),
        "rms_rest_m_s": float(a[:, 1].mean()),
        "rms_moving_over_vc": float(a[:, 0].mean() / vc),
        "rms_rest_over_vc": float(a[:, 1].mean() / vc),
        "particles_moving": float(a[:, 2].mean()),
        "particles_rest": float(a[:, 3].mean()),
        "density_drift_moving_mean": float(a[:, 4].mean()),
        "density_drift_moving_rms": float(a[:, 5].mean()),
        "density_drift_rest_mean": float(a[:, 6].mean()),
        "density_drift_rest_rms": float(a[:, 7].mean()),
        "p_moving_full_kernel_mpa": float(a[:, 8].mean()),
        "p_rest_full_kernel_mpa": float(a[:, 9].mean()),
        "samples": len(rows),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="+")
    ap.add_argument("--tier", default="draft", choices=("draft", "standard", "fine"))
    args = ap.parse_args()
    for path in args.scenes:
        print(json.dumps(measure(path, args.tier)), flush=True)


if __name__ == "__main__":
    main()
