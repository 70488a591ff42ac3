"""Particle-scale velocity noise of a cut (a diagnostic of docs/validation.md's A2024 speed trend).

    python bench/velocity_noise.py SCENE.json [SCENE.json ...] [--tier draft]

Runs each scene and, at every chunk boundary of the second half of the cut, takes
δ_i = |v_i − ṽ_i| with ṽ_i = Σ_j V_j W_ij v_j / Σ_j V_j W_ij (the Shepard-smoothed velocity,
cubic spline of the run's h, self included) over the free particles; prints per scene, as one
JSON line, the rms of δ over the particles that move (|v| > 5 % of v_c) and over those at rest,
in m/s and over v_c. In a shear zone δ also holds the h² ∇²v part of the real flow, so it is
an upper bound of the noise there; in the workpiece at rest it is noise alone.
"""

import argparse
import json

import numpy as np

from solver import fields as f
from solver import load_scene
from solver.driver import CuttingRun

MOVING_SHARE_OF_VC = 0.05


def shepard_deviation(state, h):
    """δ_i for every particle (dense pair matrix: for draft-size scenes only)."""
    x, y = state[f.X], state[f.Y]
    vol = state[f.MASS] / state[f.RHO]
    q = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :]) / h
    w = np.where(q < 1, 1 - 1.5 * q * q + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
    w *= vol[None, :]
    ws = w.sum(axis=1)
    sx = (w @ state[f.VX]) / ws
    sy = (w @ state[f.VY]) / ws
    return np.hypot(state[f.VX] - sx, state[f.VY] - sy)


def measure(path: str, tier: str) -> dict:
    scene = load_scene(json.loads(open(path).read()), tier=tier)
    run = CuttingRun(scene)
    vc = scene.data["cut"]["speed_m_min"] / 60.0
    rows = []

    def sample(frac, _info):
        if frac < 0.5:
            return
        s = run.state
        d = shepard_deviation(s, run.h)
        free = s[f.FIXED] == 0.0
        moving = free & (np.hypot(s[f.VX], s[f.VY]) > MOVING_SHARE_OF_VC * vc)
        rest = free & ~moving
        rows.append((np.sqrt(np.mean(d[moving] ** 2)), np.sqrt(np.mean(d[rest] ** 2)),
                     moving.sum(), rest.sum()))  # fmt: skip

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
