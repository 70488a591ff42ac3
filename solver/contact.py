"""Penalty contact with regularised Coulomb friction against the rigid tool (physics.md §4).

For every workpiece particle closer than d0 to the tool surface (signed distance d, outward
tool normal n at the closest point), the force on the particle (per unit width) is
  F_n = α_c (m_i/Δt²)(d0 − d) n                     (penalty, Niu et al. 2019)
  F_t = −min(μ|F_n|, m_i|v_t|/Δt) t̂,  v_rel = v_i − v_tool,  v_t = v_rel − (v_rel·n) n,
  t̂ = v_t/|v_t|                                    (Coulomb with stick; the stick bound
                                                     removes at most all of v_t in one step)
v_t is the true projection onto the tangent plane at the closest point, so friction acts
along an inclined rake face and around the fillet. The tool feels −Σ(F_n + F_t).
"""

import math

from numba import njit, prange

from solver import fields as f
from solver import tool as tl

# ledger indices (J per metre of width, since t = 0), shared with step.py / driver.py
L_TOOL_WORK = 0
L_PLASTIC = 1
L_FRICTION = 2
L_VISCOUS = 3
L_CONTACT = 4
L_SIZE = 5


@njit(cache=True, fastmath=False, parallel=True)
def apply_contact(state, work, tool, dt, d0, stiffness, mu, penetration):
    """Add contact accelerations to work[AX/AY]; returns (Σ F_x, Σ F_y on the particles,
    tool work rate, friction power, normal-force power on the relative motion), all per m.

    `penetration[i]` keeps the deepest penetration −d each particle has reached (m).
    """
    n = state.shape[1]
    fx_sum = 0.0
    fy_sum = 0.0
    tool_power = 0.0
    friction_power = 0.0
    normal_power = 0.0
    vtx = tool[tl.T_VX]
    vty = tool[tl.T_VY]
    for i in prange(n):
        work[f.FRIC_Q, i] = 0.0
        if state[f.FIXED, i] != 0.0:
            continue
        d, nx, ny = tl.signed_distance(state[f.X, i], state[f.Y, i], tool)
        if d >= d0:
            continue
        if -d > penetration[i]:
            penetration[i] = -d
        m = state[f.MASS, i]
        fn = stiffness * m / (dt * dt) * (d0 - d)
        fnx = fn * nx
        fny = fn * ny
        rvx = state[f.VX, i] - vtx
        rvy = state[f.VY, i] - vty
        vn = rvx * nx + rvy * ny
        tx = rvx - vn * nx
        ty = rvy - vn * ny
        vt = math.sqrt(tx * tx + ty * ty)
        ftx = 0.0
        fty = 0.0
        ft = 0.0
        if vt > 0.0:
            ft = min(mu * fn, m * vt / dt)
            ftx = -ft * tx / vt
            fty = -ft * ty / vt
        fxi = fnx + ftx
        fyi = fny + fty
        work[f.AX, i] += fxi / m
        work[f.AY, i] += fyi / m
        work[f.FRIC_Q, i] = ft * vt
        fx_sum += fxi
        fy_sum += fyi
        tool_power += fxi * vtx + fyi * vty
        friction_power += ft * vt
        normal_power += fnx * rvx + fny * rvy
    return fx_sum, fy_sum, tool_power, friction_power, normal_power
