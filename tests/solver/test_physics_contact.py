"""Tool geometry and contact (physics.md §4): signed distance of the rounded wedge, penalty
normal force, and Coulomb friction along the TRUE tangent on an inclined rake face and on the
edge fillet (a projection onto x or y would fail these)."""

import math

import numpy as np
import pytest

from solver import tool as tl
from solver.contact import contact_force

RAKE, CLEARANCE, R = 15.0, 7.0, 20e-6
SPEED = 2.0
DX = 10e-6
D0 = 0.5 * DX
M = 4430.0 * DX * DX
DT = 1e-9


def make():
    return tl.make_tool(RAKE, CLEARANCE, R, 0.0, 0.0, SPEED)


def unit(deg):
    return np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])


def test_geometry_is_the_rounded_wedge():
    t = make()
    c = np.array([t[tl.T_CX], t[tl.T_CY]])
    n_r, d_r = unit(180.0 - RAKE), unit(90.0 - RAKE)
    n_f = unit(CLEARANCE - 90.0)
    # lowest point of the tool on the cut line at the edge x
    assert tl.signed_distance(0.0, -3e-6, t)[0] == pytest.approx(3e-6, rel=1e-9)
    assert tl.signed_distance(0.0, 0.0, t)[0] == pytest.approx(0.0, abs=1e-15)
    # a point 4 µm off the rake face, 50 µm up from the tangent point
    p = c + R * n_r + 50e-6 * d_r + 4e-6 * n_r
    s, nx, ny = tl.signed_distance(*p, t)
    assert s == pytest.approx(4e-6, rel=1e-9) and (nx, ny) == pytest.approx(tuple(n_r), abs=1e-12)
    # inside, 2 µm under the flank
    q = c + R * n_f + 40e-6 * unit(CLEARANCE) - 2e-6 * n_f
    s, nx, ny = tl.signed_distance(*q, t)
    assert s == pytest.approx(-2e-6, rel=1e-9) and (nx, ny) == pytest.approx(tuple(n_f), abs=1e-12)
    # on the fillet, any direction between the two normals
    for deg in (-100.0, -135.0, -170.0):
        u = unit(deg)
        s, nx, ny = tl.signed_distance(*(c + (R + 1e-6) * u), t)
        assert s == pytest.approx(1e-6, rel=1e-9) and (nx, ny) == pytest.approx(tuple(u), abs=1e-12)


# 1 nm inside the contact distance: shallow, so the penalty force is small enough for the
# Coulomb bound to bind
FACE_DISTANCE = D0 - 1e-9


def check_contact(point, normal, v_particle, slip):
    t = make()
    d = FACE_DISTANCE
    x, y = point + d * normal
    fx, fy, q, p_n, depth = contact_force(x, y, *v_particle, M, t, DT, D0, 1.0, 0.4)
    assert depth == pytest.approx(d, rel=1e-9)
    fn = M / DT**2 * (D0 - d)
    force = np.array([fx, fy])
    f_normal = force @ normal
    f_tang = force - f_normal * normal
    assert f_normal == pytest.approx(fn, rel=1e-9)  # pushes the particle out of the tool
    v_rel = np.asarray(v_particle) - np.array([-SPEED, 0.0])
    v_t = v_rel - (v_rel @ normal) * normal
    # friction along −v_t exactly: no normal part, parallel to the tangential slip
    cross = f_tang[0] * v_t[1] - f_tang[1] * v_t[0]
    assert abs(cross) < 1e-6 * np.linalg.norm(f_tang) * np.linalg.norm(v_t)
    assert f_tang @ v_t < 0.0
    expected = 0.4 * fn if slip else M * np.linalg.norm(v_t) / DT
    assert np.linalg.norm(f_tang) == pytest.approx(expected, rel=1e-9)
    assert q == pytest.approx(np.linalg.norm(f_tang) * np.linalg.norm(v_t), rel=1e-9)
    return force


@pytest.mark.parametrize("slip", [True, False])
def test_friction_on_the_inclined_rake_face(slip):
    t = make()
    c = np.array([t[tl.T_CX], t[tl.T_CY]])
    n_r, d_r = unit(180.0 - RAKE), unit(90.0 - RAKE)
    speed = 5.0 if slip else 1e-4  # chip sliding up the face / nearly stuck
    v = np.array([-SPEED, 0.0]) + speed * d_r + 0.3 * n_r  # with some normal motion too
    force = check_contact(c + R * n_r + 30e-6 * d_r, n_r, v, slip)
    # the chip sliding up the face drags the tool up: the reaction on the tool has +y
    assert -force[1] > 0.0 or not slip


@pytest.mark.parametrize("deg", [-120.0, -160.0])
def test_friction_on_the_fillet(deg):
    t = make()
    c = np.array([t[tl.T_CX], t[tl.T_CY]])
    n = unit(deg)
    tangent = np.array([-n[1], n[0]])
    v = np.array([0.0, 0.0]) + 0.5 * tangent  # workpiece at rest + a little slip, tool moving −x
    check_contact(c + R * n, n, v, slip=True)


def test_cutting_force_signs_on_the_rake_face():
    """A particle at rest pressed by the advancing rake face: the tool feels +x (resisting its
    −x motion: F_c > 0)."""
    t = make()
    c = np.array([t[tl.T_CX], t[tl.T_CY]])
    n_r, d_r = unit(180.0 - RAKE), unit(90.0 - RAKE)
    x, y = c + R * n_r + 30e-6 * d_r + 0.2 * D0 * n_r
    fx, fy, *_ = contact_force(x, y, 0.0, 0.0, M, t, DT, D0, 1.0, 0.3)
    assert -fx > 0.0  # F_c on the tool
    # no contact beyond d0
    assert contact_force(x - 2 * D0, y, 0.0, 0.0, M, t, DT, D0, 1.0, 0.3)[:2] == (0.0, 0.0)


def on_the_face(v_particle, a_pair, mu, predicted):
    """contact_force on the inclined rake face at FACE_DISTANCE."""
    t = make()
    c = np.array([t[tl.T_CX], t[tl.T_CY]])
    n_r, d_r = unit(180.0 - RAKE), unit(90.0 - RAKE)
    x, y = c + R * n_r + 30e-6 * d_r + FACE_DISTANCE * n_r
    return contact_force(x, y, *v_particle, M, t, DT, D0, 1.0, mu, predicted, *a_pair)


def predicted_contact(v_particle, a_pair, mu=0.4):
    """on_the_face with the predicted slip; returns (tangential force, slip at the end of the
    step, friction power, F_n, tangent d_r)."""
    n_r, d_r = unit(180.0 - RAKE), unit(90.0 - RAKE)
    fx, fy, q, _, _ = on_the_face(v_particle, a_pair, mu, True)
    force = np.array([fx, fy])
    f_tang = force - (force @ n_r) * n_r
    v_end = np.asarray(v_particle) + DT * (np.asarray(a_pair) + force / M)
    slip_end = (v_end - np.array([-SPEED, 0.0])) @ d_r
    return f_tang @ d_r, slip_end, q, M / DT**2 * (D0 - FACE_DISTANCE), d_r


def test_predicted_slip_sticks_a_particle_the_pair_forces_drag():
    """A particle at rest on the face (no slip at the start of the step) that its neighbours
    pull along the face: with the start-of-step slip it would get no friction at all; with the
    predicted slip the friction takes the whole pull and the particle ends the step stuck,
    as long as the pull is below μF_n; a larger pull slides it against exactly μF_n."""
    rest = np.array([-SPEED, 0.0])  # moving with the tool: no relative motion
    d_r = unit(90.0 - RAKE)
    fn = M / DT**2 * (D0 - FACE_DISTANCE)
    small = 0.5 * 0.4 * fn / M * d_r  # pull per mass, half the Coulomb bound
    f_t, slip_end, q, _, _ = predicted_contact(rest, small)
    assert f_t == pytest.approx(-0.5 * 0.4 * fn, rel=1e-9)  # takes the whole pull
    assert abs(slip_end) < 1e-9 * np.linalg.norm(small) * DT  # stuck at the end of the step
    assert q == pytest.approx(0.0, abs=1e-12 * fn)  # no slip: no friction heat
    large = 3.0 * 0.4 * fn / M * d_r
    f_t, slip_end, q, _, _ = predicted_contact(rest, large)
    assert f_t == pytest.approx(-0.4 * fn, rel=1e-9)  # Coulomb
    assert slip_end == pytest.approx(DT * 2.0 * 0.4 * fn / M, rel=1e-9)  # slides on
    # heat: μF_n times the mean slip over the step (0 at the start, slip_end at the end)
    assert q == pytest.approx(0.4 * fn * 0.5 * slip_end, rel=1e-9)
    # the start-of-step rule, as printed, gives this particle no friction whatever the pull
    fx, fy, *_ = on_the_face(rest, large, 0.4, False)
    assert np.array([fx, fy]) @ d_r == pytest.approx(0.0, abs=1e-9 * fn)


def test_predicted_slip_opposes_the_slip_the_step_produces():
    """A particle sliding down the face at the start whose pair forces reverse it within the
    step: the start-of-step rule pushes it along its new motion (friction up the face, the
    direction it now moves); the predicted slip opposes the motion the step ends with."""
    d_r = unit(90.0 - RAKE)
    v0 = np.array([-SPEED, 0.0]) - 0.1 * d_r  # sliding down the face at 0.1 m/s
    pull = (0.2 + 0.1) / DT * d_r * 3.0  # enough to end the step sliding up without friction
    f_t, slip_end, q, fn, _ = predicted_contact(v0, pull, mu=0.01)
    assert f_t < 0.0  # against the upward slip the step produces
    assert slip_end > 0.0
    fx, fy, *_ = on_the_face(v0, pull, 0.01, False)
    assert np.array([fx, fy]) @ d_r > 0.0  # the printed rule: along the motion it ends with
