"""The rigid tool as an exact shape (physics.md §4): rake face, edge fillet, flank.

Geometry, with the tool moving in −x and the chip flowing up the rake face:
- rake face direction (up from the edge) d_r = (sin γ, cos γ), outward normal
  n_r = (−cos γ, sin γ) (γ the rake angle: positive leans the face back, away from the cut);
- flank direction (back from the edge) d_f = (cos α, sin α), outward normal
  n_f = (sin α, −cos α) (α the clearance angle);
- the fillet of radius r_β is the circle tangent to both, centre C, meeting the rake face at
  C + r n_r and the flank at C + r n_f. The tool is the convex wedge between the two faces.
Signed distance of a point X, u = X − C (positive outside), the Voronoi regions of a convex
rounded wedge: u·d_r ≥ 0 → rake face, s = u·n_r − r; u·d_f ≥ 0 → flank, s = u·n_f − r
(both: the larger s); otherwise the fillet, s = |u| − r with normal u/|u|. The closest point
is X − s n. The lowest point of the tool is C − (0, r), which sits on the cut line.
"""

import math

import numpy as np
from numba import njit

# tool = float64 array
# the tool starts this many dx beyond the contact threshold d0 from the nearest particle
START_CLEARANCE_DX = 0.25

T_CX = 0  # fillet centre, m
T_CY = 1
T_R = 2  # edge radius, m
T_NRX = 3
T_NRY = 4
T_DRX = 5
T_DRY = 6
T_NFX = 7
T_NFY = 8
T_DFX = 9
T_DFY = 10
T_VX = 11  # tool velocity, m/s (−v_c)
T_VY = 12
T_SIZE = 13


def make_tool(rake_deg, clearance_deg, edge_radius_m, cut_line_y_m, edge_x_m, speed_m_s):
    """Tool array with its lowest point at (edge_x_m, cut_line_y_m), moving at −speed in x."""
    g = math.radians(rake_deg)
    a = math.radians(clearance_deg)
    if 90.0 - rake_deg - clearance_deg <= 0.0:
        raise ValueError("tool wedge angle 90° − rake − clearance must be positive")
    t = np.zeros(T_SIZE, dtype=np.float64)
    t[T_R] = edge_radius_m
    t[T_NRX], t[T_NRY] = -math.cos(g), math.sin(g)
    t[T_DRX], t[T_DRY] = math.sin(g), math.cos(g)
    t[T_NFX], t[T_NFY] = math.sin(a), -math.cos(a)
    t[T_DFX], t[T_DFY] = math.cos(a), math.sin(a)
    t[T_CX] = edge_x_m
    t[T_CY] = cut_line_y_m + edge_radius_m
    t[T_VX] = -speed_m_s
    return t


def edge_x(tool) -> float:
    """x of the tool's lowest point (the cutting edge position reported as tool_tip_x_m)."""
    return float(tool[T_CX])


@njit(cache=True, fastmath=False)
def signed_distance(x, y, tool):
    """(s, n_x, n_y): signed distance to the tool surface (m, > 0 outside) and the outward
    tool normal at the closest point (closest point = (x, y) − s n)."""
    ux = x - tool[T_CX]
    uy = y - tool[T_CY]
    r = tool[T_R]
    ur = ux * tool[T_DRX] + uy * tool[T_DRY]
    uf = ux * tool[T_DFX] + uy * tool[T_DFY]
    if ur < 0.0 and uf < 0.0:
        d = math.sqrt(ux * ux + uy * uy)
        if d > 0.0:
            return d - r, ux / d, uy / d
        # at the centre: any direction in the fillet arc; take the bisector of the normals
        bx = tool[T_NRX] + tool[T_NFX]
        by = tool[T_NRY] + tool[T_NFY]
        b = math.sqrt(bx * bx + by * by)
        return -r, bx / b, by / b
    s = -1e300
    nx = 0.0
    ny = 0.0
    if ur >= 0.0:
        s = ux * tool[T_NRX] + uy * tool[T_NRY] - r
        nx = tool[T_NRX]
        ny = tool[T_NRY]
    if uf >= 0.0:
        sf = ux * tool[T_NFX] + uy * tool[T_NFY] - r
        if sf > s:
            s = sf
            nx = tool[T_NFX]
            ny = tool[T_NFY]
    return s, nx, ny


@njit(cache=True, fastmath=False)
def min_signed_distance(x, y, tool):
    """The smallest signed distance of the points (x[i], y[i]) to the tool."""
    s_min = 1e300
    for i in range(x.shape[0]):
        s = signed_distance(x[i], y[i], tool)[0]
        if s < s_min:
            s_min = s
    return s_min


def place_clear_of(tool, x, y, gap_m):
    """Move the tool in +x until every point (x, y) is at least gap_m outside it."""
    for _ in range(50):
        s_min = min_signed_distance(x, y, tool)
        if s_min >= gap_m * (1.0 - 1e-6):
            return tool
        tool[T_CX] += (gap_m - s_min) + 1e-3 * gap_m
    return tool


@njit(cache=True, fastmath=False)
def near_tool(x, y, tool, distance_m):
    """Mask of the points closer than distance_m to the tool surface (or inside it)."""
    out = np.zeros(x.shape[0], dtype=np.bool_)
    for i in range(x.shape[0]):
        out[i] = signed_distance(x[i], y[i], tool)[0] < distance_m
    return out
