"""Smoke test of `bench/taylor_bar.py` (issue #7): the Kerf side of the PySPH Taylor-bar
comparison builds the example's lattice, runs a few steps and ends with its JSON line.

Three timed steps after the warm-up step are free flight (the bar starts 4 dx above the wall,
2h = 3 dx of kernel support): uniform velocity, no stress, so the state is a rigid translation
and Δt stays the initial CFL step — numbers a broken scene or a broken loop would not give.
"""

import json
import math

import pytest

from tests.solver.bench_scripts import load


def test_taylor_bar_bench_runs_steps_and_prints_the_json_line(capsys):
    bench = load("taylor_bar")
    bench.main(["--scale", "1", "--steps", "3", "--threads", "1", "--json"])
    r = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert {"particles", "steps", "wall_s", "pu_per_s"} <= r.keys()
    # PySPH's arange lattice at dx = 0.384848 mm: 21 columns × 67 rows (L/dx = 65.99998)
    assert r["particles"] == 21 * 67
    assert r["wall_particles"] == 3 * 80  # ⌈2h/dx⌉ = 3 rows across x ∈ [−2w, 2w]
    assert r["steps"] == 3
    assert math.isfinite(r["wall_s"]) and r["wall_s"] > 0.0
    assert r["pu_per_s"] == pytest.approx(r["particles"] * r["steps"] / r["wall_s"])
    dt0 = 0.3 * 1.5 * 0.000384848 / (4699.0 + 200.0)  # CFL h/(c + |v|) with the example's c
    assert r["dt0_s"] == pytest.approx(dt0, rel=1e-12)
    assert r["time_s"] == pytest.approx(4 * dt0, rel=1e-9)  # warm-up step + 3
    assert r["length_ratio"] == pytest.approx(1.0, abs=1e-9)
    assert r["width_ratio"] == pytest.approx(1.0, abs=1e-9)
    assert r["max_plastic_strain"] == 0.0
