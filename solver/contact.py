"""Penalty contact with regularised Coulomb friction against the rigid tool (physics.md §4).

For every workpiece particle closer than d0 to the tool surface (signed distance d, outward
tool normal n at the closest point), the force on the particle (per unit width) is
  F_n = α_c (m_i/Δt²)(d0 − d) n                     (penalty, Niu et al. 2019)
  F_t = −min(μ|F_n|, m_i|v_t|/Δt) t̂,  v_rel = v_i − v_tool,  v_t = v_rel − (v_rel·n) n,
  t̂ = v_t/|v_t|                                    (Coulomb with stick; the stick bound
                                                     removes at most all of v_t in one step)
v_t is the true projection onto the tangent plane at the closest point, so friction acts
along an inclined rake face and around the fillet. The tool feels −Σ(F_n + F_t).

Which v_t (`physics.friction_predicted_slip`, on by default): the slip the step would end with
without friction, v_rel* = v_rel + Δt a (a: this step's pair acceleration), the trial state of a
return mapping (false: the particle's velocity at the start of the step, as printed):
the stick bound m|v_t*|/Δt then stops the particle's slip at the end of the step (true stick)
and t̂ opposes the slip the step produces. With the start-of-step v_t a particle that the
chip drags along a face is stopped and re-dragged every step, so its friction is the drag
m|v_t|/Δt (a stress ρ dx v_t/Δt, proportional to the sliding speed and to 1/Δt) rather than
μ|F_n|, and a v_t reversed by the pair forces within the step gets friction along its motion
(docs/validation.md, "Friction at low sliding speed"). Friction heat on the predicted slip: the
friction force times the mean of the start and end slip along t̂ (the work the force does on
the relative motion over the step, as for ΔKE = F·(v0 + v1)/2 Δt); it is negative in a step
that reverses the slip, where the force does net work on the particle (the ledger keeps it).
"""

import math

from numba import njit

from solver import tool as tl

# ledger indices (J per metre of width, since t = 0), shared with step.py / driver.py
L_TOOL_WORK = 0
L_PLASTIC = 1
L_FRICTION = 2
L_VISCOUS = 3
L_CONTACT = 4
L_SIZE = 5


@njit(cache=True, fastmath=False)
def contact_force(x, y, vx, vy, m, tool, dt, d0, stiffness, mu, predicted=False, ax=0.0, ay=0.0):
    """(F_x, F_y, friction power, F_n·v_rel, depth d) on one particle, per metre of width; zero
    force when d ≥ d0. `predicted`: friction on v_rel + Δt (ax, ay) (module docstring)."""
    d, nx, ny = tl.signed_distance(x, y, tool)
    if d >= d0:
        return 0.0, 0.0, 0.0, 0.0, d
    fn = stiffness * m / (dt * dt) * (d0 - d)
    rvx = vx - tool[tl.T_VX]
    rvy = vy - tool[tl.T_VY]
    vn = rvx * nx + rvy * ny
    # the slip friction acts on: the predicted one, or the start-of-step one as printed
    wx, wy, wn = rvx, rvy, vn
    if predicted:
        wx = rvx + dt * ax
        wy = rvy + dt * ay
        wn = wx * nx + wy * ny
    tx = wx - wn * nx
    ty = wy - wn * ny
    vt = math.sqrt(tx * tx + ty * ty)
    ftx = 0.0
    fty = 0.0
    ft = 0.0
    power = 0.0
    if vt > 0.0:
        ft = min(mu * fn, m * vt / dt)
        ftx = -ft * tx / vt
        fty = -ft * ty / vt
        if predicted:
            # slip along t̂ at the start (v_rel·t̂) and at the end (|v_t*| − F_t Δt/m) of the step
            slip_start = (rvx * tx + rvy * ty) / vt
            power = ft * 0.5 * (slip_start + vt - ft * dt / m)
        else:
            power = ft * vt
    return fn * nx + ftx, fn * ny + fty, power, fn * vn, d
