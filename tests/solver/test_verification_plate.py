"""Gray, Monaghan & Swift (CMAME 190 (2001) 6641, §5.2) oscillating plate: a cantilever plate
clamped at one end, released with the first bending mode's velocity profile; its period must
match thin-plate theory.

physics.md §8 asks for 5 %; the cutting scenes' scheme does not reach it at affordable
resolution, with or without the momentum correction (the verification option
surface_correction does: below). The analytic period is the right one for this set-up: plane
strain (the solver keeps ε_zz = 0, so the bending modulus is E/(1 − ν²)), L = 0.2 m is the
free length from the clamp face at x = 0 (the fixed columns lie at x < 0), and the plate is
exactly H thick (particles at cell centres, ±H/2 the outer cell faces). It is not a clamp or
length effect: 8 clamp columns instead of 4 give the same +17.28 %, and L = 0.3 m at n = 10
gives +16.1 % (a clamp that acted as extra length ΔL would have dropped the error to ~11 %).

Period error in % (h = 1.5 dx, n = particles through H, artificial stress on unless said; one core,
2026-12-13; docs/validation.md, "Oscillating plate and the momentum correction"):

    n                          6       8       10      12      14      16      20      30
    default (uncorrected)      +31 %‡  +22.2   +17.3   +14.3   +12.4   —       +9.1 *  +7.6 *
    momentum_correction        +24.1   +15.2   +11.1   +8.9    +7.5    +6.6    +5.5 *  +4.5 *
    momentum_correction, AS off +20.9  +12.4   +8.5    +6.4    +5.1    +4.75 † +7.1 †  —
    default, AS off            —       —       +14.2   —       +9.8    —       —       —

‡ earlier record (its half period lies beyond the 0.65 T this harness runs).

Default: error ≈ 163 %/n + 1 %, first order in dx/H: the symmetric momentum sum, uncorrected,
is one-sided within 2h of the top and bottom faces where the bending stress is largest, while
the stress comes from the corrected velocity gradient; the force is not the derivative of the
stored strain energy (with AS off, KE + Σ V (S:S/4G + p²/2K) overshoots the initial KE by
+10 % at n = 10). The corrected pair force (step.force_pass, physics.momentum_correction) is
consistent with the stress (KE + strain energy within −0.8..0 % at n = 10, AS off) and its
error is second order, ≈ 700 %/n² + 1.4 % with AS off; the artificial stress softens the
tension side by a near-constant 2.4–3.2 %, so with it on (Gray's set-up) 5 % would take
n ≈ 25. * at n ≥ 20 the stress field carries grid-scale noise of the size of the bending
stress, growing with n: KE + strain energy ends 19–20 % (n = 20) and 39–45 % (n = 30) above
the initial KE in both forms, so these figures are not converged values (the +4.5 % at n = 30
does not meet §8 in any useful sense). † without AS the plate at n ≥ 16 loses 8–26 % of its energy to the
tensile instability after the first quarter period (AV dissipates it); AS stays on here.

Most of the corrected form's remaining error is the surface row's gradient (evaluated at its
neighbourhood's centroid, 0.42 dx inside at n = 10): with the quadratic surface gradient
(Block option surface_correction, test_surface_correction.py) the plate gives +3.98 % at n = 10
without AS and +4.95 % at n = 16 with it (docs/validation.md, "the oscillating plate within 5 %").

The default test holds the measured figure at n = 10 with a margin (< 20 %) so a regression
(e.g. the unstable stress/velocity ordering this test caught) fails it; the corrected form is
tested in test_momentum_correction.py. A figure of the table: `NUMBA_NUM_THREADS=1 python -c
"from tests.solver.test_verification_plate import oscillating_plate as p;
p(14, momentum_correction=True)"` (add artificial_stress=False for the third row).

ω² = E H² k⁴ / (12 ρ (1 − ν²)), kL = 1.875 (first cantilever mode), L = 0.2 m, H = 0.02 m,
E = 2 MPa, ν = 0.3975, ρ = 1000 kg/m³ (Gray's values). Initial v_y(x) = V_f c F(x)/F(L) with
F(x) = (cos kL + cosh kL)(cosh kx − cos kx) + (sin kL − sinh kL)(sinh kx − sin kx).
Artificial stress is on (it is what keeps the plate in one piece in tension).
"""

import math

import numpy as np

from solver import fields as f
from solver import material_params as mp
from solver.block import Block
from solver.outputs.energy import stored_elastic_energy
from solver.timestep import wave_speed_m_s
from solver.workpiece import rectangle
from tests.solver.test_physics_gradient import elastic_material

L, H = 0.2, 0.02
E, NU, RHO = 2e6, 0.3975, 1000.0
KL = 1.875
V_F = 0.005
PER_THICKNESS = 10


def mode_shape(x):
    k = KL / L
    return (math.cos(KL) + math.cosh(KL)) * (np.cosh(k * x) - np.cos(k * x)) + (
        math.sin(KL) - math.sinh(KL)
    ) * (np.sinh(k * x) - np.sin(k * x))


def oscillating_plate(per_thickness, **physics) -> dict:
    """Run the plate for 0.65 of the theoretical period; returns the period error (measured /
    theory − 1), the tip amplitude (m), the state, and per sample the kinetic energy KE, the
    internal energy Σ m e and the elastic strain energy W_el = Σ V (S:S/(4G) + p²/(2K)) (all
    J/m) — KE + Σ m e is what the scheme conserves, KE + W_el what the plate stores."""
    mat = elastic_material(rho=RHO, e=E, nu=NU)
    dx = H / per_thickness
    n_clamp = 4  # ≥ 2h/dx = 3 columns of clamp
    state = rectangle(-n_clamp * dx, -0.5 * H, int(round(L / dx)) + n_clamp, per_thickness, dx, mat)
    x = state[f.X]
    clamp = x < 0.0
    state[f.FIXED, clamp] = 1.0
    c = wave_speed_m_s(mat)
    state[f.VY, ~clamp] = V_F * c * mode_shape(x[~clamp]) / mode_shape(L)
    physics = {"artificial_stress": True, **physics}
    b = Block(state, mat, dx, box_margin_m=0.5 * L, **physics)
    tip = x > x.max() - 0.5 * dx
    omega = math.sqrt(E * H**2 * (KL / L) ** 4 / (12 * RHO * (1 - NU**2)))
    period = 2 * math.pi / omega
    m = state[f.MASS]

    def energies():
        w_el = stored_elastic_energy(
            m, state[f.RHO], state[f.P], state[f.SXX], state[f.SYY], state[f.SXY], state[f.SZZ],
            mat[mp.BULK], mat[mp.SHEAR],
        )  # fmt: skip
        ke = 0.5 * m * (state[f.VX] ** 2 + state[f.VY] ** 2)
        return ke.sum(), (m * state[f.E_INT]).sum(), w_el

    times, disp, energy = [0.0], [0.0], [energies()]
    y0 = state[f.Y, tip].mean()
    while b.time_s < 0.65 * period:
        b.run_until(b.time_s + period / 400)
        times.append(b.time_s)
        disp.append(state[f.Y, tip].mean() - y0)
        energy.append(energies())
    times, disp, energy = np.array(times), np.array(disp), np.array(energy)
    k_max = int(np.argmax(disp))
    down = np.flatnonzero((disp[:-1] > 0) & (disp[1:] <= 0) & (np.arange(len(disp) - 1) > k_max))
    assert down.size, "the tip never came back through its rest position"
    k = down[0]
    t_half = times[k] + disp[k] * (times[k + 1] - times[k]) / (disp[k] - disp[k + 1])
    error = 2 * t_half / period - 1.0
    ke, internal, w_el = energy.T
    print(f"plate n = {per_thickness} {physics}: period {2 * t_half:.4f} s, theory {period:.4f} s,"
          f" error {100 * error:+.2f} %; tip amplitude {disp.max() * 1e3:.2f} mm;"
          f" KE + Σme drift {100 * (ke[-1] + internal[-1] - ke[0]) / ke[0]:+.3f} %,"
          f" KE + W_el {100 * ((ke + w_el).min() / ke[0] - 1):+.2f}.."
          f"{100 * ((ke + w_el).max() / ke[0] - 1):+.2f} %")  # fmt: skip
    return {"error": error, "amplitude_m": disp.max(), "state": state, "ke": ke,
            "internal": internal, "w_el": w_el}  # fmt: skip


def test_oscillating_plate_period():
    run = oscillating_plate(PER_THICKNESS)
    assert 0.0 < run["error"] < 0.20  # measured +17.3 %; 5 % needs ≈ 40 particles/H (docstring)
    assert np.isfinite(run["state"]).all()
