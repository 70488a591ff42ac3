"""Elastic P-wave speed (physics.md §8): a piston drives a step in velocity into a wide block;
its half-amplitude point must travel at c = √((K + 4G/3)/ρ0) within 2 %.

Plane strain, a block 70 dx long and 120 dx wide: on the centre line the state at the front
is uniaxial strain (the release waves from the piston corners, radius c·t, reach the centre
line at the second probe ~29 dx behind the front), so the front speed is the P-wave speed,
not the bar speed.
"""

import numpy as np

from solver import fields as f
from solver.block import Block
from solver.timestep import wave_speed_m_s
from solver.workpiece import rectangle
from tests.solver.test_physics_gradient import elastic_material

DX = 1e-4
V_PISTON = 1.0  # m/s: strain 1.7e-4, linear


def arrival_time(times, v, level):
    k = int(np.argmax(v >= level))
    assert k > 0 and v[k] >= level
    return times[k - 1] + (level - v[k - 1]) * (times[k] - times[k - 1]) / (v[k] - v[k - 1])


def test_elastic_wave_speed_within_2_percent():
    mat = elastic_material()
    nx, ny = 70, 120
    state = rectangle(0.0, 0.0, nx, ny, DX, mat)
    x, y = state[f.X], state[f.Y]
    piston = x < 3 * DX
    state[f.FIXED, piston] = 1.0
    state[f.VX, piston] = V_PISTON
    b = Block(state, mat, DX)
    mid = np.abs(y - 0.5 * ny * DX) < 0.6 * DX  # the two centre rows
    probes = [np.flatnonzero(mid & (np.abs(x - xp) < 0.6 * DX)) for xp in (15.5 * DX, 50.5 * DX)]
    c = wave_speed_m_s(mat)
    t_end = 62 * DX / c
    times, v1, v2 = [0.0], [0.0], [0.0]
    while b.time_s < t_end:
        b.run_until(b.time_s + 0.5 * b.dt_s)  # one step
        times.append(b.time_s)
        v1.append(state[f.VX, probes[0]].mean())
        v2.append(state[f.VX, probes[1]].mean())
    times, v1, v2 = map(np.array, (times, v1, v2))
    t1 = arrival_time(times, v1, 0.5 * V_PISTON)
    t2 = arrival_time(times, v2, 0.5 * V_PISTON)
    measured = (x[probes[1]].mean() - x[probes[0]].mean()) / (t2 - t1)
    error = measured / c - 1.0
    print(
        f"P-wave speed: measured {measured:.1f} m/s, analytic {c:.1f} m/s, error {100 * error:+.2f} %"
    )
    assert abs(error) < 0.02
    # behind the front the particle velocity is the piston's (momentum balance ρ c v = σ)
    assert abs(v1[-1] / V_PISTON - 1.0) < 0.1
