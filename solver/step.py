"""The fused per-step kernels of the updated-Lagrangian SPH solid scheme (physics.md §2, §3, §7).

One step is one derivative evaluation, ordered as symplectic Euler for the pair
(stress, velocity): the stress is advanced with the current velocity gradient, the velocity
with the new stress, the positions with the new velocity. (Advancing v and S both from the
old state is forward Euler for the elastic oscillator and grows without bound.)
1. when due, bin the particles and gather the Verlet list (neighbours.py);
2. `gradient_pass`: W and ∇W of the pairs of the Verlet list (neighbours.py, rebuilt only when
   the particles have moved by half its skin), reused by every pass, and the kernel-corrected
   velocity gradient (Bonet & Lok, CMAME 180 (1999) 97; physics.md §2), free-surface flag;
3. `constitutive.constitutive_pass`: continuity, Jaumann rate, radial return, heat source,
   damage, then p (EOS) and the artificial stress R of the new state;
4. `force_pass`: symmetric momentum equation (Gray, Monaghan & Swift 2001, eq. 3)
   dv_i/dt = Σ_j m_j (σ_i/ρ_i² + σ_j/ρ_j² − Π_ij I + f_ijⁿ (R_i + R_j)) · ∇_i W_ij,
   the energy equation in the matching pairwise form
   de_i/dt = ½ Σ_j m_j (v_j − v_i) · (σ_i/ρ_i² + σ_j/ρ_j² − Π_ij I + f_ijⁿ(R_i + R_j)) · ∇_i W_ij,
   (so that kinetic + internal energy changes only by the work of the contact forces),
   XSPH and Brookshaw conduction. With O_MOMENTUM_CORRECTION the stress term takes the
   corrected gradient of each side (Bonet & Lok 1999, in ρ² form; see force_pass);
   Π and R keep ∇_i W_ij;
5. `motion_pass`: tool contact (contact.py), v, x, e, conduction and friction heat.
Verification scenes may take the quadratic-MLS gradient at free-surface particles
(O_SURFACE_CORRECTION, `surface_gradient`) in the full-list passes; cuts do not (block.py).
Steps 2 and 4 run by default as the half-pair passes (`gradient_pass_half`, `force_pass_half`,
below): the same equations with each pair evaluated once; the full-list passes serve the MLS
re-initialisation, which reads the full list.
Fixed particles (state[FIXED] = 1) keep their prescribed velocity but otherwise take part;
the force passes skip the pairs of two fixed particles moving together (`held_pair`).
"""

import math

import numpy as np
from numba import njit, prange

from solver import fields as f
from solver import material_params as mp
from solver import packed as pkd
from solver.artificial_viscosity import monaghan_pi
from solver.contact import contact_force
from solver.fastmath import PAIR_FASTMATH
from solver.kernel import kernel_pair, sigma_2d
from solver.prefetch import prefetch, prefetch_columns
from solver.thermal import (
    FRICTION_HEAT_TO_WORKPIECE,
    THERMAL_CONDUCTION,
    THERMAL_OFF,
    brookshaw_pair,
)
from solver.tool import T_VX, T_VY
from solver.xsph import xsph_pair, xsph_weight

# opts = float64 array of the run's numerical options
O_H = 0  # smoothing length, m
O_DX = 1  # initial spacing, m
O_CFL = 2
O_AV_ALPHA = 3
O_AV_BETA = 4
O_ART_STRESS = 5  # ε of Gray 2001 (0 = off: no principal stresses computed at all)
O_XSPH = 6  # ε of XSPH (0 = off)
O_KERNEL_CORRECTION = 7  # 1 = on
O_THERMAL = 8  # thermal.THERMAL_OFF / _ADIABATIC / _CONDUCTION
O_DAMAGE = 9  # 1 = JC damage on
O_CONTACT_STIFFNESS = 10  # α_c
O_FRICTION = 11  # μ
O_CONTACT_D0 = 12  # contact threshold d0, m
O_WAVE_SPEED = 13  # c = √((K + 4G/3)/ρ0), m/s
O_W_DX = 14  # W(dx, h), for f_ij = W_ij / W(dx)
O_HEAT_DT = 15  # conduction time-step limit, s (inf when not conducting)
O_REINIT = 16  # MLS density re-initialisation interval in steps (0 = off)
O_CONTACT = 17  # 1 = a tool is present
O_MOMENTUM_CORRECTION = 18  # 1 = corrected-gradient momentum and energy equations (force_pass)
O_HALF_PAIRS = 19  # 1 = the half-pair passes (below), each pair once (driver.options: on)
O_SURFACE_CORRECTION = 20  # 1 = quadratic MLS gradient at free-surface particles
O_AS_SMOOTH = 21  # 1 = R from the kernel-smoothed stress (artificial_stress.py)
O_FRICTION_PREDICTED = 22  # 1 = friction on the predicted slip v_rel + Δt a (contact.py)
O_PREFETCH = 23  # prefetch distance of the half-pair passes, particles (0 = off; prefetch.py)
O_SIZE = 24

# Correction-matrix eigenvalue below which a particle counts as free surface (interior ≈ 1,
# a flat free surface ≈ 0.5), and the floor the matrix is lifted to before inversion.
FREE_SURFACE_LAMBDA = 0.75
CORRECTION_LAMBDA_FLOOR = 0.1
AS_EXPONENT = 4


@njit(cache=True, fastmath=PAIR_FASTMATH, parallel=True)
def gradient_pass(state, work, vl, vnn, nbr, nnb, nb_dwr, nb_w, opts, n_active=-1):
    """The step's neighbour list: the pairs of the Verlet list (vl, vnn) closer than 2h, with
    their W and (1/r)∂W/∂r, into nbr, nnb, nb_w, nb_dwr (reused by every later pass), and the
    velocity gradient
    (∇v)_i = [Σ_j V_j (v_j − v_i) ⊗ ∇_i W_ij] L_i, L_i = [Σ_j V_j (x_j − x_i) ⊗ ∇_i W_ij]⁻¹
    (lifted to eigenvalues ≥ CORRECTION_LAMBDA_FLOOR where near-singular); free-surface flag;
    L_i into work[LXX, LXY, LYY] when O_MOMENTUM_CORRECTION is on (also with the velocity
    gradient uncorrected). The Verlet list must be current (neighbours.gather_neighbours).
    Particles i ≥ n_active (frozen, driver.py) are skipped; n_active < 0: all."""
    n = state.shape[1] if n_active < 0 else n_active
    h = opts[O_H]
    correct = opts[O_KERNEL_CORRECTION] != 0.0
    keep_l = opts[O_MOMENTUM_CORRECTION] != 0.0
    surface = opts[O_SURFACE_CORRECTION] != 0.0  # (with keep_l: driver.options)
    inv_h = 1.0 / h
    sigma = sigma_2d(h)
    r2_max = 4.0 * h * h
    for i in prange(n):
        xi = state[f.X, i]
        yi = state[f.Y, i]
        vxi = state[f.VX, i]
        vyi = state[f.VY, i]
        m00 = 0.0
        m01 = 0.0
        m11 = 0.0
        g00 = 0.0
        g01 = 0.0
        g10 = 0.0
        g11 = 0.0
        k = 0
        for a in range(vnn[i]):
            j = vl[i, a]
            dx = xi - state[f.X, j]
            dy = yi - state[f.Y, j]
            r2 = dx * dx + dy * dy
            if r2 >= r2_max:
                continue
            wij, dwr = kernel_pair(math.sqrt(r2), inv_h, sigma)
            nbr[i, k] = j
            nb_dwr[i, k] = dwr
            nb_w[i, k] = wij
            k += 1
            vol = state[f.MASS, j] / state[f.RHO, j]
            gx = vol * dx * dwr
            gy = vol * dy * dwr
            m00 -= dx * gx
            m01 -= dx * gy
            m11 -= dy * gy
            dvx = state[f.VX, j] - vxi
            dvy = state[f.VY, j] - vyi
            g00 += dvx * gx
            g01 += dvx * gy
            g10 += dvy * gx
            g11 += dvy * gy
        nnb[i] = k
        finish_gradient(state, work, i, m00, m01, m11, g00, g01, g10, g11, correct, keep_l)
        if surface:  # (the SC rows exist only then: fields.work_rows)
            work[f.SC_ON, i] = 0.0
            if state[f.FREE, i] != 0.0:
                surface_gradient(state, work, i, nbr, nnb, nb_w)


@njit(cache=True, fastmath=PAIR_FASTMATH)
def finish_gradient(state, work, i, m00, m01, m11, g00, g01, g10, g11, correct, keep_l):
    """From the sums M_i = −Σ_j V_j (x_i − x_j) ⊗ ∇_i W_ij and G_i = Σ_j V_j (v_j − v_i) ⊗
    ∇_i W_ij: the free-surface flag (smallest eigenvalue of M_i), L_i = M_i⁻¹ lifted to
    eigenvalues ≥ CORRECTION_LAMBDA_FLOOR, and (∇v)_i = G_i L_i (or G_i uncorrected)."""
    half_tr = 0.5 * (m00 + m11)
    lam_min = half_tr - math.sqrt(0.25 * (m00 - m11) ** 2 + m01 * m01)
    state[f.FREE, i] = 1.0 if lam_min < FREE_SURFACE_LAMBDA else 0.0
    i00 = 1.0
    i01 = 0.0
    i11 = 1.0
    if correct or keep_l:
        lift = CORRECTION_LAMBDA_FLOOR - lam_min if lam_min < CORRECTION_LAMBDA_FLOOR else 0.0
        a = m00 + lift
        c = m11 + lift
        det = a * c - m01 * m01
        i00 = c / det
        i01 = -m01 / det
        i11 = a / det
        if keep_l:
            work[f.LXX, i] = i00
            work[f.LXY, i] = i01
            work[f.LYY, i] = i11
    if correct:
        work[f.GXX, i] = g00 * i00 + g01 * i01
        work[f.GXY, i] = g00 * i01 + g01 * i11
        work[f.GYX, i] = g10 * i00 + g11 * i01
        work[f.GYY, i] = g10 * i01 + g11 * i11
    else:
        work[f.GXX, i] = g00
        work[f.GXY, i] = g01
        work[f.GYX, i] = g10
        work[f.GYY, i] = g11


# Smallest pivot of the unit-diagonal 5 × 5 MLS moment matrix below which a free-surface particle
# keeps the linear correction (too few or too collinear neighbours); a flat free surface at
# h = 1.5 dx has 0.109, a ±0.2 dx jittered block's surface passes everywhere.
SC_PIVOT_MIN = 0.03


@njit(cache=True, fastmath=PAIR_FASTMATH)
def surface_gradient(state, work, i, nbr, nnb, nb_w):
    """Quadratic moving-least-squares velocity gradient of a free-surface particle i.

    The kernel-corrected gradient is exact for linear fields only; on a one-sided
    neighbourhood it evaluates a curved field at the neighbourhood's centroid, not at x_i (a
    bending plate's top row sees the strain of a point 0.42 dx inside at h = 1.5 dx, which
    leaves the plate ~10 % soft at 10 particles through the thickness: docs/validation.md).
    Here (∇v)_i = Σ_j V_j W_ij (v_j − v_i) ⊗ C_i p_ij with p_ij = (Δx, Δy, ½Δx², ΔxΔy, ½Δy²),
    Δ = x_j − x_i, A_i = Σ_j V_j W_ij p_ij p_ijᵀ and C_i the first two rows of A_i⁻¹: exact for
    quadratic fields (the finite-particle idea of Liu & Liu, Arch. Comput. Methods Eng. 17
    (2010) 25). C_i goes to work[SC0 …] for the matching pair force (pair vectors
    β_ij = W_ij C_i p_ij, force_pass)."""
    a = np.zeros((5, 5))
    rhs = np.zeros((5, 2))
    p = np.empty(5)
    xi = state[f.X, i]
    yi = state[f.Y, i]
    for k in range(nnb[i]):
        j = nbr[i, k]
        ddx = state[f.X, j] - xi
        ddy = state[f.Y, j] - yi
        wv = nb_w[i, k] * state[f.MASS, j] / state[f.RHO, j]
        p[0] = ddx
        p[1] = ddy
        p[2] = 0.5 * ddx * ddx
        p[3] = ddx * ddy
        p[4] = 0.5 * ddy * ddy
        dvx = state[f.VX, j] - state[f.VX, i]
        dvy = state[f.VY, j] - state[f.VY, i]
        for r in range(5):
            for c in range(5):
                a[r, c] += wv * p[r] * p[c]
            rhs[r, 0] += wv * p[r] * dvx
            rhs[r, 1] += wv * p[r] * dvy
    # scale to unit diagonal (Δ² terms are dx² smaller), invert by Gauss–Jordan without pivoting
    # (A is symmetric positive semi-definite); give up on a small pivot
    scale = np.empty(5)
    for r in range(5):
        if a[r, r] <= 0.0:
            return
        scale[r] = 1.0 / math.sqrt(a[r, r])
    for r in range(5):
        for c in range(5):
            a[r, c] *= scale[r] * scale[c]
    inv = np.eye(5)
    for col in range(5):
        piv = a[col, col]
        if piv < SC_PIVOT_MIN:
            return
        for c in range(5):
            a[col, c] /= piv
            inv[col, c] /= piv
        for r in range(5):
            if r != col:
                fac = a[r, col]
                if fac != 0.0:
                    for c in range(5):
                        a[r, c] -= fac * a[col, c]
                        inv[r, c] -= fac * inv[col, c]
    # A⁻¹ = S inv S; C = rows 0, 1
    for r in range(2):
        for c in range(5):
            work[f.SC0 + 5 * r + c, i] = scale[r] * inv[r, c] * scale[c]
    gxx = 0.0
    gxy = 0.0
    gyx = 0.0
    gyy = 0.0
    for c in range(5):
        c0 = work[f.SC0 + c, i]
        c1 = work[f.SC0 + 5 + c, i]
        gxx += c0 * rhs[c, 0]
        gxy += c1 * rhs[c, 0]
        gyx += c0 * rhs[c, 1]
        gyy += c1 * rhs[c, 1]
    work[f.GXX, i] = gxx
    work[f.GXY, i] = gxy
    work[f.GYX, i] = gyx
    work[f.GYY, i] = gyy
    work[f.SC_ON, i] = 1.0


@njit(cache=True, fastmath=PAIR_FASTMATH)
def surface_beta(work, i, wij, ddx, ddy):
    """β_ij = W_ij C_i p_ij (surface_gradient), Δ = (ddx, ddy) = x_j − x_i."""
    p2 = 0.5 * ddx * ddx
    p3 = ddx * ddy
    p4 = 0.5 * ddy * ddy
    bx = (work[f.SC0, i] * ddx + work[f.SC0 + 1, i] * ddy + work[f.SC0 + 2, i] * p2
          + work[f.SC0 + 3, i] * p3 + work[f.SC0 + 4, i] * p4)  # fmt: skip
    by = (work[f.SC0 + 5, i] * ddx + work[f.SC0 + 6, i] * ddy + work[f.SC0 + 7, i] * p2
          + work[f.SC0 + 8, i] * p3 + work[f.SC0 + 9, i] * p4)  # fmt: skip
    return wij * bx, wij * by


@njit(cache=True, fastmath=PAIR_FASTMATH)
def pair_stress(
    gx, gy, vdx, vdy, visc, rxx, ryy, rxy,
    sxx_i, syy_i, sxy_i, lxx_i, lxy_i, lyy_i,
    sxx_j, syy_j, sxy_j, lxx_j, lxy_j, lyy_j,
    momentum_correct, sc_i=False, bix=0.0, biy=0.0, sc_j=False, bjx=0.0, bjy=0.0,
):  # fmt: skip
    """The stress term of one pair, t_ij with dv_i/dt = Σ_j m_j t_ij, and the work rates w_i, w_j
    with de_i/dt = −Σ_j m_j w_ij and de_j/dt = −Σ_i m_i w_ji (force_pass's equations), from
    ∇_i W_ij = (gx, gy), v_i − v_j = (vdx, vdy), Π_ij, f_ijⁿ (R_i + R_j) = (rxx, ryy, rxy), σ/ρ²
    and L of both sides. t_ji = −t_ij, so one evaluation serves both particles of the pair
    (the half-pair passes). Plain form: w_ij = w_ji = ½ v_ij · t_ij. Corrected form:
    w_ij = v_ij · σ_i/ρ_i² L_i ∇_i W_ij + ½ v_ij · B_ij ∇_i W_ij, w_ji the same with σ_j L_j
    (B_ij = f_ijⁿ (R_i + R_j) − Π_ij I keeps the plain ∇_i W_ij)."""
    if momentum_correct:
        bxx = rxx - visc
        byy = ryy - visc
        bxy = rxy
        lix = lxx_i * gx + lxy_i * gy  # L_i ∇_i W_ij
        liy = lxy_i * gx + lyy_i * gy
        ljx = lxx_j * gx + lxy_j * gy  # L_j ∇_i W_ij
        ljy = lxy_j * gx + lyy_j * gy
        if sc_i:  # the quadratic-MLS pair vectors of free-surface particles (surface_gradient)
            lix = bix
            liy = biy
        if sc_j:
            ljx = bjx
            ljy = bjy
        sig_i_x = sxx_i * lix + sxy_i * liy  # σ_i/ρ_i² L_i ∇_i W_ij
        sig_i_y = sxy_i * lix + syy_i * liy
        sig_j_x = sxx_j * ljx + sxy_j * ljy  # σ_j/ρ_j² L_j ∇_i W_ij
        sig_j_y = sxy_j * ljx + syy_j * ljy
        bx = bxx * gx + bxy * gy
        by = bxy * gx + byy * gy
        tx = sig_i_x + sig_j_x + bx
        ty = sig_i_y + sig_j_y + by
        w_b = 0.5 * (vdx * bx + vdy * by)
        return tx, ty, vdx * sig_i_x + vdy * sig_i_y + w_b, vdx * sig_j_x + vdy * sig_j_y + w_b
    # σ_i/ρ_i² + σ_j/ρ_j² + f_ijⁿ (R_i + R_j) − Π_ij I on the plain ∇_i W_ij
    axx = sxx_i + sxx_j + rxx - visc
    ayy = syy_i + syy_j + ryy - visc
    axy = sxy_i + sxy_j + rxy
    tx = axx * gx + axy * gy
    ty = axy * gx + ayy * gy
    w = 0.5 * (vdx * tx + vdy * ty)
    return tx, ty, w, w


@njit(cache=True, fastmath=PAIR_FASTMATH)
def held_pair(state, j, vxi, vyi):
    """True when j is fixed with the same velocity as the fixed particle i: the pair's terms
    are then exactly zero for both particles' energy, viscous work and XSPH (every one is a
    product with v_i − v_j = 0, and Π_ij = 0 at v_ij · x_ij = 0), and its accelerations are
    discarded (fixed particles keep their velocity), so the force passes skip it. The callers
    ask only where i is fixed and nothing conducts (conduction needs T_i − T_j, not v_ij).
    In the default cut, mid-way, 13 % of the pairs at the draft tier and 8 % at standard (the
    clamped rows and end columns, at rest)."""
    return state[f.FIXED, j] != 0.0 and state[f.VX, j] == vxi and state[f.VY, j] == vyi


@njit(cache=True, fastmath=PAIR_FASTMATH, parallel=True)
def force_pass(state, work, temp, nbr, nnb, nb_dwr, nb_w, mat, opts, n_active=-1):
    """Accelerations, de/dt (and its viscous part), XSPH correction and conduction dT/dt of
    the particles i < n_active (all when n_active < 0).

    With O_MOMENTUM_CORRECTION the stress part of the pair term takes each particle's
    corrected gradient ∇̃_i W_ij = L_i ∇_i W_ij, L_i from the gradient pass (work[LXX..LYY]):
    dv_i/dt = Σ_j m_j [σ_i/ρ_i² L_i + σ_j/ρ_j² L_j + (−Π_ij I + f_ijⁿ (R_i + R_j))] ∇_i W_ij,
    antisymmetric in i ↔ j (∇_j W_ji = −∇_i W_ij), so Σ m_i dv_i/dt = 0 pair by pair (the
    corrected-gradient internal force of Bonet & Lok, CMAME 180 (1999) 97,
    f_i = Σ_j V_i V_j (σ_i ∇̃_i W_ij − σ_j ∇̃_j W_ji), here with m_j/ρ² for V_i V_j/m_i).
    Its energy equation is the stress power of the corrected velocity gradient,
    de_i/dt = Σ_j m_j (v_j − v_i) · σ_i/ρ_i² L_i ∇_i W_ij + ½ Σ_j m_j (v_j − v_i) · (−Π_ij I
              + f_ijⁿ (R_i + R_j)) ∇_i W_ij,
    = σ_i : (∇̃v)_i / ρ_i (with m_j/ρ_i for V_j) for the stress part, so that the pair's
    Σ m de/dt cancels its d(KE)/dt exactly. Π and R are pair stabilisers, not a consistent
    divergence: they keep ∇_i W_ij (with L_i ∇W the viscous pair work v_ij·L_i ∇_i W_ij Π_ij
    would lose its sign, i.e. AV could create energy). With O_SURFACE_CORRECTION a free-surface
    particle's L_i ∇_i W_ij is replaced by its quadratic-MLS pair vector β_ij (surface_gradient),
    the same dual pair. A frozen neighbour (j ≥ n_active) keeps
    the L_j and σ_j of its last active step (both 0 if it never was active)."""
    n = state.shape[1] if n_active < 0 else n_active
    h = opts[O_H]
    c = opts[O_WAVE_SPEED]
    alpha = opts[O_AV_ALPHA]
    beta = opts[O_AV_BETA]
    as_on = opts[O_ART_STRESS] > 0.0
    inv_w_dx = 1.0 / opts[O_W_DX]
    eps_xsph = opts[O_XSPH]
    conduct = opts[O_THERMAL] == THERMAL_CONDUCTION
    k_th = mat[mp.CONDUCTIVITY]
    momentum_correct = opts[O_MOMENTUM_CORRECTION] != 0.0
    surface = opts[O_SURFACE_CORRECTION] != 0.0  # (with momentum_correct: driver.options)
    for i in prange(n):
        xi = state[f.X, i]
        yi = state[f.Y, i]
        vxi = state[f.VX, i]
        vyi = state[f.VY, i]
        rhoi = state[f.RHO, i]
        sxx_i = work[f.SIG_XX, i]
        syy_i = work[f.SIG_YY, i]
        sxy_i = work[f.SIG_XY, i]
        lxx_i = work[f.LXX, i]  # L_i (used with momentum_correct only)
        lxy_i = work[f.LXY, i]
        lyy_i = work[f.LYY, i]
        ti = temp[i] if conduct else 0.0
        skip_held = state[f.FIXED, i] != 0.0 and not conduct
        sc_i = surface and work[f.SC_ON, i] != 0.0
        ax = 0.0
        ay = 0.0
        de = 0.0
        de_visc = 0.0
        xs_x = 0.0
        xs_y = 0.0
        heat = 0.0
        for k in range(nnb[i]):
            j = nbr[i, k]
            if skip_held and held_pair(state, j, vxi, vyi):
                continue
            dx = xi - state[f.X, j]
            dy = yi - state[f.Y, j]
            r2 = dx * dx + dy * dy
            dwr = nb_dwr[i, k]
            gx = dx * dwr
            gy = dy * dwr
            rhoj = state[f.RHO, j]
            vdx = vxi - state[f.VX, j]
            vdy = vyi - state[f.VY, j]
            rho_mean = 0.5 * (rhoi + rhoj)
            visc = monaghan_pi(vdx * dx + vdy * dy, r2, h, c, rho_mean, alpha, beta)
            rxx = 0.0  # f_ijⁿ (R_i + R_j)
            ryy = 0.0
            rxy = 0.0
            if as_on or eps_xsph > 0.0:
                wij = nb_w[i, k]
                if as_on:
                    fr = wij * inv_w_dx
                    fr = fr * fr
                    fr = fr * fr  # f_ij^n, n = 4
                    rxx = fr * (work[f.RXX, i] + work[f.RXX, j])
                    ryy = fr * (work[f.RYY, i] + work[f.RYY, j])
                    rxy = fr * (work[f.RXY, i] + work[f.RXY, j])
                if eps_xsph > 0.0:
                    xs_x -= xsph_pair(eps_xsph, state[f.MASS, j], rho_mean, vdx, wij)
                    xs_y -= xsph_pair(eps_xsph, state[f.MASS, j], rho_mean, vdy, wij)
            mj = state[f.MASS, j]
            sc_j = surface and work[f.SC_ON, j] != 0.0
            bix = 0.0
            biy = 0.0
            bjx = 0.0
            bjy = 0.0
            if sc_i or sc_j:
                wij = nb_w[i, k]
                if sc_i:
                    bix, biy = surface_beta(work, i, wij, -dx, -dy)  # β_ij
                if sc_j:
                    bjx, bjy = surface_beta(work, j, wij, dx, dy)  # β_ji, enters as −β_ji
                    bjx = -bjx
                    bjy = -bjy
            tx, ty, w_i, _ = pair_stress(
                gx, gy, vdx, vdy, visc, rxx, ryy, rxy, sxx_i, syy_i, sxy_i, lxx_i, lxy_i, lyy_i,
                work[f.SIG_XX, j], work[f.SIG_YY, j], work[f.SIG_XY, j], work[f.LXX, j],
                work[f.LXY, j], work[f.LYY, j], momentum_correct, sc_i, bix, biy, sc_j, bjx, bjy,
            )  # fmt: skip
            ax += mj * tx
            ay += mj * ty
            de -= mj * w_i
            de_visc += 0.5 * mj * visc * (vdx * gx + vdy * gy)
            if conduct:
                heat += brookshaw_pair(ti, temp[j], mj / rhoj, r2 * dwr, r2, h, k_th)
        work[f.AX, i] = ax
        work[f.AY, i] = ay
        work[f.DE, i] = de
        work[f.VISC_DE, i] = de_visc
        work[f.XSPH_X, i] = xs_x
        work[f.XSPH_Y, i] = xs_y
        work[f.DT_COND, i] = heat / (rhoi * mat[mp.CP]) if conduct else 0.0


# -- the half-pair passes ---------------------------------------------------------------------
# Each pair i < j is evaluated once and its terms go to both particles (t_ji = −t_ij,
# ∇_j W_ji = −∇_i W_ij): half the pair work of the full-list passes above, which evaluate every
# pair from both sides. Same equations, same operands; only the order of the sums differs
# (rounding). The chunk uses them unless the density re-initialisation (which reads the full
# list) is on; the list they leave in nbr/nnb holds each pair once, under its lower index. A
# frozen particle j ≥ n_active takes nothing from its pairs (its L_j, σ_j are kept).
# Threads: the particles (in cell order, so a block is a band of the workpiece) are cut into
# side.shape[0] contiguous blocks, one thread each. A term for a particle j of the block's own
# range is added in place; one for a j beyond it goes into that block's rows of `side`
# (HALF_SIDE_ROWS × n, zero between passes), which the closing loop adds in and clears, so no
# two threads write the same element. One block (one thread) never writes `side`.
HALF_SIDE_ROWS = 7
GRADIENT_SUMS = (f.LXX, f.LXY, f.LYY, f.GXX, f.GXY, f.GYX, f.GYY)  # M_i, G_i while summing
FORCE_SUMS = (f.AX, f.AY, f.DE, f.VISC_DE, f.XSPH_X, f.XSPH_Y, f.DT_COND)
# the gradient pass's sums in the packed rows while summing (packed.py): sum q at SUM0 + q
G_LXX, G_LXY, G_LYY, G_GXX, G_GXY, G_GYX, G_GYY = range(pkd.SUM0, pkd.SUM0 + HALF_SIDE_ROWS)
# the rows the force pass reads of both particles of a pair, besides its sums: what it
# prefetches ahead (prefetch.py)
FORCE_PF_STATE = (f.X, f.Y, f.VX, f.VY, f.RHO, f.MASS, f.FIXED)
FORCE_PF_WORK = FORCE_SUMS + (f.SIG_XX, f.SIG_YY, f.SIG_XY, f.LXX, f.LXY, f.LYY)
FORCE_PF_WORK = FORCE_PF_WORK + (f.RXX, f.RYY, f.RXY)


def half_side_buffer(threads: int, n: int) -> np.ndarray:
    """The zeroed `side` rows of the half-pair passes: one block per thread ((1, 7, 1) for one
    thread, which never writes them)."""
    return (
        np.zeros((threads, HALF_SIDE_ROWS, n)) if threads > 1 else np.zeros((1, HALF_SIDE_ROWS, 1))
    )


@njit(cache=True, fastmath=PAIR_FASTMATH)
def gradient_half_block(
    state, work, side_b, pk, vl, vnn, nbr, nnb, nb_dwr, nb_w, opts, n, lo, hi
):  # fmt: skip
    """The pairs of the particles lo ≤ i < hi: their W, ∇W into nbr/nnb/nb_w/nb_dwr, the sums
    M_i and G_i of both particles into pk's sums (j < hi; then into work[GRADIENT_SUMS]) or
    side_b (j ≥ hi); the inputs from pk (packed.GRADIENT_INPUTS)."""
    h = opts[O_H]
    inv_h = 1.0 / h
    sigma = sigma_2d(h)
    r2_max = 4.0 * h * h
    pf = int(opts[O_PREFETCH])
    n_all = state.shape[1]
    for i in range(lo, hi):
        for q in range(HALF_SIDE_ROWS):
            pk[i, pkd.SUM0 + q] = 0.0
    for i in range(lo, hi):
        if pf > 0:  # hints only (prefetch.py): i's row, the j front's row, i's list rows
            ip = i + pf
            if ip < n_all:
                prefetch(pk, (ip, 0))
                prefetch(pk, (ip, pkd.SUM0))
            if vnn[i] > 0:
                jl = vl[i, vnn[i] - 1] + pf
                if jl < n_all:
                    prefetch(pk, (jl, 0))
                    prefetch(pk, (jl, pkd.SUM0))
            if ip < hi:
                prefetch(vl, (ip, 0))
                prefetch(vl, (ip, 16))
                prefetch(nbr, (ip, 0))
                prefetch(nb_dwr, (ip, 0))
                prefetch(nb_dwr, (ip, 8))
                prefetch(nb_w, (ip, 0))
                prefetch(nb_w, (ip, 8))
        xi = pk[i, pkd.G_X]
        yi = pk[i, pkd.G_Y]
        vxi = pk[i, pkd.G_VX]
        vyi = pk[i, pkd.G_VY]
        vol_i = pk[i, pkd.G_MASS] / pk[i, pkd.G_RHO]
        m00 = pk[i, G_LXX]  # what the pairs j < i of this block have already added
        m01 = pk[i, G_LXY]
        m11 = pk[i, G_LYY]
        g00 = pk[i, G_GXX]
        g01 = pk[i, G_GXY]
        g10 = pk[i, G_GYX]
        g11 = pk[i, G_GYY]
        k = 0
        for a in range(vnn[i]):
            j = vl[i, a]
            if j < i:
                continue  # (a full Verlet list: that pair belongs to j)
            dx = xi - pk[j, pkd.G_X]
            dy = yi - pk[j, pkd.G_Y]
            r2 = dx * dx + dy * dy
            if r2 >= r2_max:
                continue
            wij, dwr = kernel_pair(math.sqrt(r2), inv_h, sigma)
            nbr[i, k] = j
            nb_dwr[i, k] = dwr
            nb_w[i, k] = wij
            k += 1
            vol = pk[j, pkd.G_MASS] / pk[j, pkd.G_RHO]
            gx = vol * dx * dwr
            gy = vol * dy * dwr
            m00 -= dx * gx
            m01 -= dx * gy
            m11 -= dy * gy
            dvx = pk[j, pkd.G_VX] - vxi
            dvy = pk[j, pkd.G_VY] - vyi
            g00 += dvx * gx
            g01 += dvx * gy
            g10 += dvy * gx
            g11 += dvy * gy
            if j >= n:
                continue
            # j's sums: V_i (x_j − x_i) ⊗ ∇_j W_ji = V_i (x_i − x_j) ⊗ ∇_i W_ij, likewise G
            hx = vol_i * dx * dwr
            hy = vol_i * dy * dwr
            if j < hi:
                pk[j, G_LXX] -= dx * hx
                pk[j, G_LXY] -= dx * hy
                pk[j, G_LYY] -= dy * hy
                pk[j, G_GXX] += dvx * hx
                pk[j, G_GXY] += dvx * hy
                pk[j, G_GYX] += dvy * hx
                pk[j, G_GYY] += dvy * hy
            else:
                side_b[0, j] -= dx * hx
                side_b[1, j] -= dx * hy
                side_b[2, j] -= dy * hy
                side_b[3, j] += dvx * hx
                side_b[4, j] += dvx * hy
                side_b[5, j] += dvy * hx
                side_b[6, j] += dvy * hy
        nnb[i] = k
        pk[i, G_LXX] = m00
        pk[i, G_LXY] = m01
        pk[i, G_LYY] = m11
        pk[i, G_GXX] = g00
        pk[i, G_GXY] = g01
        pk[i, G_GYX] = g10
        pk[i, G_GYY] = g11
    pkd.unpack_sums(pk, work, GRADIENT_SUMS, lo, hi)


@njit(cache=True, fastmath=PAIR_FASTMATH, parallel=True)
def gradient_pass_half(
    state, work, side, pk, vl, vnn, nbr, nnb, nb_dwr, nb_w, opts, n_active=-1
):  # fmt: skip
    """gradient_pass on the half list, one block of particles per row of `side`, from the
    packed rows pk (packed.pair_buffer); the sums are finished by `finish_gradient`."""
    n = state.shape[1] if n_active < 0 else n_active
    correct = opts[O_KERNEL_CORRECTION] != 0.0
    keep_l = opts[O_MOMENTUM_CORRECTION] != 0.0
    blocks = side.shape[0]
    pkd.pack(state, pk, pkd.GRADIENT_INPUTS)
    # one block too goes through the prange, as in the smoothing pass (force_pass_half calls
    # it inline): so compiled, the packed passes give the field-row passes' numbers to the
    # last bit (packed.py); inline, LLVM's fast-math evaluation put M_i one rounding apart
    for b in prange(blocks):
        gradient_half_block(
            state, work, side[b], pk, vl, vnn, nbr, nnb, nb_dwr, nb_w, opts, n,
            b * n // blocks, (b + 1) * n // blocks,
        )  # fmt: skip
    for i in prange(n):
        for b in range(blocks - 1):  # the last block writes nothing beyond itself
            for q in range(HALF_SIDE_ROWS):
                work[GRADIENT_SUMS[q], i] += side[b, q, i]
                side[b, q, i] = 0.0
        finish_gradient(
            state, work, i, work[f.LXX, i], work[f.LXY, i], work[f.LYY, i], work[f.GXX, i],
            work[f.GXY, i], work[f.GYX, i], work[f.GYY, i], correct, keep_l,
        )  # fmt: skip


@njit(cache=True, fastmath=PAIR_FASTMATH)
def force_half_block(state, work, side_b, temp, nbr, nnb, nb_dwr, nb_w, mat, opts, n, lo, hi):
    """The pair terms of the particles lo ≤ i < hi for both particles of each pair, into
    work[FORCE_SUMS] (j < hi) or side_b (j ≥ hi); conduction still as ρ c_p dT/dt."""
    h = opts[O_H]
    c = opts[O_WAVE_SPEED]
    alpha = opts[O_AV_ALPHA]
    beta = opts[O_AV_BETA]
    as_on = opts[O_ART_STRESS] > 0.0
    inv_w_dx = 1.0 / opts[O_W_DX]
    eps_xsph = opts[O_XSPH]
    conduct = opts[O_THERMAL] == THERMAL_CONDUCTION
    k_th = mat[mp.CONDUCTIVITY]
    momentum_correct = opts[O_MOMENTUM_CORRECTION] != 0.0
    pf = int(opts[O_PREFETCH])
    n_all = state.shape[1]
    for i in range(lo, hi):
        for r in FORCE_SUMS:
            work[r, i] = 0.0
    for i in range(lo, hi):
        if pf > 0:  # as in gradient_half_block
            ip = i + pf
            if (i & 7) == 0:
                if ip < n_all:
                    prefetch_columns(state, FORCE_PF_STATE, work, FORCE_PF_WORK, ip)
                if nnb[i] > 0:
                    jl = nbr[i, nnb[i] - 1] + pf
                    if jl < n_all:
                        prefetch_columns(state, FORCE_PF_STATE, work, FORCE_PF_WORK, jl)
            if ip < hi:
                prefetch(nbr, (ip, 0))
                prefetch(nbr, (ip, 12))
                prefetch(nb_dwr, (ip, 0))
                prefetch(nb_dwr, (ip, 6))
                prefetch(nb_dwr, (ip, 12))
                prefetch(nb_w, (ip, 0))
                prefetch(nb_w, (ip, 6))
                prefetch(nb_w, (ip, 12))
        xi = state[f.X, i]
        yi = state[f.Y, i]
        vxi = state[f.VX, i]
        vyi = state[f.VY, i]
        rhoi = state[f.RHO, i]
        mi = state[f.MASS, i]
        sxx_i = work[f.SIG_XX, i]
        syy_i = work[f.SIG_YY, i]
        sxy_i = work[f.SIG_XY, i]
        lxx_i = work[f.LXX, i]
        lxy_i = work[f.LXY, i]
        lyy_i = work[f.LYY, i]
        ti = temp[i] if conduct else 0.0
        skip_held = state[f.FIXED, i] != 0.0 and not conduct
        ax = work[f.AX, i]  # what the pairs j < i of this block have already added
        ay = work[f.AY, i]
        de = work[f.DE, i]
        de_visc = work[f.VISC_DE, i]
        xs_x = work[f.XSPH_X, i]
        xs_y = work[f.XSPH_Y, i]
        heat = work[f.DT_COND, i]
        for k in range(nnb[i]):
            j = nbr[i, k]
            if skip_held and held_pair(state, j, vxi, vyi):
                continue
            dx = xi - state[f.X, j]
            dy = yi - state[f.Y, j]
            r2 = dx * dx + dy * dy
            dwr = nb_dwr[i, k]
            gx = dx * dwr
            gy = dy * dwr
            rhoj = state[f.RHO, j]
            vdx = vxi - state[f.VX, j]
            vdy = vyi - state[f.VY, j]
            rho_mean = 0.5 * (rhoi + rhoj)
            visc = monaghan_pi(vdx * dx + vdy * dy, r2, h, c, rho_mean, alpha, beta)
            rxx = 0.0
            ryy = 0.0
            rxy = 0.0
            wij = nb_w[i, k]
            if as_on:
                fr = wij * inv_w_dx
                fr = fr * fr
                fr = fr * fr  # f_ij^n, n = 4
                rxx = fr * (work[f.RXX, i] + work[f.RXX, j])
                ryy = fr * (work[f.RYY, i] + work[f.RYY, j])
                rxy = fr * (work[f.RXY, i] + work[f.RXY, j])
            mj = state[f.MASS, j]
            tx, ty, w_i, w_j = pair_stress(
                gx, gy, vdx, vdy, visc, rxx, ryy, rxy, sxx_i, syy_i, sxy_i, lxx_i, lxy_i, lyy_i,
                work[f.SIG_XX, j], work[f.SIG_YY, j], work[f.SIG_XY, j], work[f.LXX, j],
                work[f.LXY, j], work[f.LYY, j], momentum_correct,
            )  # fmt: skip
            p_visc = 0.5 * visc * (vdx * gx + vdy * gy)  # the same for both sides
            ax += mj * tx
            ay += mj * ty
            de -= mj * w_i
            de_visc += mj * p_visc
            xs_jx = 0.0
            xs_jy = 0.0
            if eps_xsph > 0.0:
                q = xsph_weight(eps_xsph, rho_mean, wij)
                xs_x -= mj * q * vdx
                xs_y -= mj * q * vdy
                xs_jx = mi * q * vdx
                xs_jy = mi * q * vdy
            heat_j = 0.0
            if conduct:
                heat += brookshaw_pair(ti, temp[j], mj / rhoj, r2 * dwr, r2, h, k_th)
                heat_j = brookshaw_pair(temp[j], ti, mi / rhoi, r2 * dwr, r2, h, k_th)
            if j >= n:
                continue
            if j < hi:
                work[f.AX, j] -= mi * tx
                work[f.AY, j] -= mi * ty
                work[f.DE, j] -= mi * w_j
                work[f.VISC_DE, j] += mi * p_visc
                work[f.XSPH_X, j] += xs_jx
                work[f.XSPH_Y, j] += xs_jy
                work[f.DT_COND, j] += heat_j
            else:
                side_b[0, j] -= mi * tx
                side_b[1, j] -= mi * ty
                side_b[2, j] -= mi * w_j
                side_b[3, j] += mi * p_visc
                side_b[4, j] += xs_jx
                side_b[5, j] += xs_jy
                side_b[6, j] += heat_j
        work[f.AX, i] = ax
        work[f.AY, i] = ay
        work[f.DE, i] = de
        work[f.VISC_DE, i] = de_visc
        work[f.XSPH_X, i] = xs_x
        work[f.XSPH_Y, i] = xs_y
        work[f.DT_COND, i] = heat


@njit(cache=True, fastmath=PAIR_FASTMATH, parallel=True)
def force_pass_half(state, work, side, temp, nbr, nnb, nb_dwr, nb_w, mat, opts, n_active=-1):
    """force_pass on the half list of gradient_pass_half (same equations, see force_pass), one
    block of particles per row of `side`."""
    n = state.shape[1] if n_active < 0 else n_active
    conduct = opts[O_THERMAL] == THERMAL_CONDUCTION
    cp = mat[mp.CP]
    blocks = side.shape[0]
    if blocks == 1:
        force_half_block(state, work, side[0], temp, nbr, nnb, nb_dwr, nb_w, mat, opts, n, 0, n)
    else:
        for b in prange(blocks):
            force_half_block(
                state, work, side[b], temp, nbr, nnb, nb_dwr, nb_w, mat, opts, n,
                b * n // blocks, (b + 1) * n // blocks,
            )  # fmt: skip
    if blocks > 1 or conduct:
        for i in prange(n):
            for b in range(blocks - 1):
                for q in range(HALF_SIDE_ROWS):
                    work[FORCE_SUMS[q], i] += side[b, q, i]
                    side[b, q, i] = 0.0
            if conduct:
                work[f.DT_COND, i] = work[f.DT_COND, i] / (state[f.RHO, i] * cp)


@njit(cache=True, fastmath=False, parallel=True)
def motion_pass(state, work, temp, opts, tool, penetration, mat, dt, n_active=-1):
    """Tool contact (contact.py), then v ← v + Δt a, x ← x + Δt (v + XSPH), e ← e + Δt de/dt and
    the conduction / friction part of T.

    Returns (|v|max, |v + XSPH|max (the speed particles are moved at), viscous work, ΣF_x, ΣF_y on the particles, tool work, friction work,
    normal-contact work on the relative motion), energies in J per metre of this step.
    `penetration[i]` keeps the deepest penetration −d of each particle (m). Frozen particles
    (i ≥ n_active ≥ 0) do not move."""
    n = state.shape[1] if n_active < 0 else n_active
    cp = mat[mp.CP]
    thermal = opts[O_THERMAL]
    contact_on = opts[O_CONTACT] != 0.0
    d0 = opts[O_CONTACT_D0]
    stiffness = opts[O_CONTACT_STIFFNESS]
    mu = opts[O_FRICTION]
    predicted = opts[O_FRICTION_PREDICTED] != 0.0
    v_max = 0.0
    u_max = 0.0
    viscous_work = 0.0
    fx_sum = 0.0
    fy_sum = 0.0
    tool_work = 0.0
    friction_work = 0.0
    normal_work = 0.0
    for i in prange(n):
        m = state[f.MASS, i]
        q_friction = 0.0
        if state[f.FIXED, i] == 0.0:
            ax = work[f.AX, i]
            ay = work[f.AY, i]
            if contact_on:
                fx, fy, q_friction, p_normal, d = contact_force(
                    state[f.X, i],
                    state[f.Y, i],
                    state[f.VX, i],
                    state[f.VY, i],
                    m,
                    tool,
                    dt,
                    d0,
                    stiffness,
                    mu,
                    predicted,
                    ax,
                    ay,
                )
                if d < d0:
                    if -d > penetration[i]:
                        penetration[i] = -d
                    ax += fx / m
                    ay += fy / m
                    fx_sum += fx
                    fy_sum += fy
                    tool_work += (fx * tool[T_VX] + fy * tool[T_VY]) * dt
                    friction_work += q_friction * dt
                    normal_work += p_normal * dt
            state[f.VX, i] += dt * ax
            state[f.VY, i] += dt * ay
            ux = state[f.VX, i] + work[f.XSPH_X, i]
            uy = state[f.VY, i] + work[f.XSPH_Y, i]
        else:
            ux = state[f.VX, i]
            uy = state[f.VY, i]
        state[f.X, i] += dt * ux
        state[f.Y, i] += dt * uy
        u_max = max(u_max, math.sqrt(ux * ux + uy * uy))
        vx = state[f.VX, i]
        vy = state[f.VY, i]
        v_max = max(v_max, math.sqrt(vx * vx + vy * vy))
        state[f.E_INT, i] += dt * work[f.DE, i]
        viscous_work += m * work[f.VISC_DE, i] * dt
        if thermal != THERMAL_OFF:
            temp[i] += dt * (
                work[f.DT_COND, i] + FRICTION_HEAT_TO_WORKPIECE * q_friction / (m * cp)
            )
            if q_friction > 0.0:
                state[f.Y_STATIC, i] = 0.0  # T changed: the elastic check recomputes σ_y
    return v_max, u_max, viscous_work, fx_sum, fy_sum, tool_work, friction_work, normal_work
