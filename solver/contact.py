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
def contact_force(x, y, vx, vy, m, tool, dt, d0, stiffness, mu):
    """(F_x, F_y, friction power |F_t||v_t|, F_n·v_rel, depth d) on one particle, per metre of
    width; zero force when d ≥ d0."""
    d, nx, ny = tl.signed_distance(x, y, tool)
    if d >= d0:
        return 0.0, 0.0, 0.0, 0.0, d
    fn = stiffness * m / (dt * dt) * (d0 - d)
    rvx = vx - tool[tl.T_VX]
    rvy = vy - tool[tl.T_VY]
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
    return fn * nx + ftx, fn * ny + fty, ft * vt, fn * vn, d
