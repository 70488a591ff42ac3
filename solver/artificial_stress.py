"""Artificial stress against the tensile instability (Gray, Monaghan & Swift, CMAME 190
(2001) 6641, §4; Monaghan, JCP 159 (2000) 290; physics.md §2).

In the principal frame of σ (= −pI + S, tension positive), R'_aa = −ε σ'_aa/ρ² where
σ'_aa > 0, else 0; R = Q R' Qᵀ. The momentum equation gains f_ij^n (R_i + R_j) with
f_ij = W(r_ij)/W(Δp), n = 4, ε = 0.3, Δp the initial particle spacing.

Smoothed (`physics.artificial_stress_smoothing`): R_i from the Shepard kernel average of the
stress, σ̄_i = Σ_j V_j σ_j W_ij / Σ_j V_j W_ij (j = i included), instead of σ_i. R_i then does
not follow the particle-scale oscillation of σ_i: with the particle's own stress a separating
pair raises its tension and with it its repulsion, so the term does net work every
oscillation cycle in a tensile region (docs/validation.md, "the artificial stress does work").
A failed particle (damage D ≥ 1) gets the R of its neighbourhood's stress too, where its own
stress (no tension) would give none.
"""

import math

from numba import njit, prange

from solver import fields as f
from solver import packed as pkd
from solver.fastmath import PAIR_FASTMATH
from solver.kernel import w
from solver.prefetch import prefetch

EPSILON = 0.3
EXPONENT_N = 4


@njit(cache=True, fastmath=False)
def artificial_stress(sig_xx, sig_yy, sig_xy, rho, epsilon):
    """(R_xx, R_yy, R_xy) of Gray 2001 eq. 4.9–4.11 from the in-plane Cauchy stress.

    The principal frame without trigonometry: σ'_1,2 = σ̄ ± ρ_M, σ̄ = (σ_xx + σ_yy)/2,
    ρ_M = √(((σ_xx − σ_yy)/2)² + σ_xy²), cos 2θ = (σ_xx − σ_yy)/(2ρ_M), sin 2θ = σ_xy/ρ_M
    (θ the angle of the first principal direction, tan 2θ = 2σ_xy/(σ_xx − σ_yy)), so
    cos²θ = (1 + cos 2θ)/2, sin²θ = (1 − cos 2θ)/2, sinθ cosθ = sin 2θ / 2. Where both
    principal stresses are compressive (most of a cutting zone) R = 0 at once."""
    mean = 0.5 * (sig_xx + sig_yy)
    half_diff = 0.5 * (sig_xx - sig_yy)
    radius = math.sqrt(half_diff * half_diff + sig_xy * sig_xy)
    s1 = mean + radius
    if s1 <= 0.0:
        return 0.0, 0.0, 0.0
    s2 = mean - radius
    if radius > 0.0:
        cos2 = half_diff / radius
        sin2 = sig_xy / radius
    else:
        cos2 = 1.0
        sin2 = 0.0
    cc = 0.5 * (1.0 + cos2)
    ss = 0.5 * (1.0 - cos2)
    cs = 0.5 * sin2
    inv_rho2 = 1.0 / (rho * rho)
    r1 = -epsilon * s1 * inv_rho2
    r2 = -epsilon * s2 * inv_rho2 if s2 > 0.0 else 0.0
    rxx = cc * r1 + ss * r2
    ryy = ss * r1 + cc * r2
    rxy = cs * (r1 - r2)
    return rxx, ryy, rxy


# the rows smoothed_stress_block adds to, and their columns in the packed rows while summing
SMOOTHING_SUMS = (f.RXX, f.RYY, f.RXY, f.RHO_NEW)
S_RXX, S_RYY, S_RXY, S_V = range(pkd.SUM0, pkd.SUM0 + 4)


@njit(cache=True, fastmath=PAIR_FASTMATH)
def smoothed_stress_block(state, work, side_b, pk, nbr, nnb, nb_w, w0, n, lo, hi, half, pf=0):
    """Σ_j V_j σ_j W_ij (rows RXX, RYY, RXY) and Σ_j V_j W_ij (row RHO_NEW) of the particles
    lo ≤ i < hi, self term included; on the half list each pair adds to both particles, into
    pk's sums (j < hi; then into work[SMOOTHING_SUMS]) or side_b (j ≥ hi), as
    step.gradient_half_block does; the inputs from pk (packed.SMOOTHING_INPUTS). `pf`: the
    prefetch distance (prefetch.py; 0 = none)."""
    n_all = state.shape[1]
    for i in range(lo, hi):
        for q in range(4):
            pk[i, pkd.SUM0 + q] = 0.0
    for i in range(lo, hi):
        if pf > 0:  # as step.gradient_half_block
            ip = i + pf
            if ip < n_all:
                prefetch(pk, (ip, 0))
                prefetch(pk, (ip, pkd.SUM0))
            if nnb[i] > 0:
                jl = nbr[i, nnb[i] - 1] + pf
                if jl < n_all:
                    prefetch(pk, (jl, 0))
                    prefetch(pk, (jl, pkd.SUM0))
            if ip < hi:
                prefetch(nbr, (ip, 0))
                prefetch(nbr, (ip, 12))
                prefetch(nb_w, (ip, 0))
                prefetch(nb_w, (ip, 6))
                prefetch(nb_w, (ip, 12))
        vi = pk[i, pkd.S_MASS] / pk[i, pkd.S_RHO]
        pi = pk[i, pkd.S_P]
        sxi = pk[i, pkd.S_SXX] - pi
        syi = pk[i, pkd.S_SYY] - pi
        sxyi = pk[i, pkd.S_SXY]
        a = vi * w0
        # i's sums in registers (what the pairs j < i of this block added, then its own row),
        # stored once after the row, as gradient_half_block does
        sum_xx = pk[i, S_RXX] + a * sxi
        sum_yy = pk[i, S_RYY] + a * syi
        sum_xy = pk[i, S_RXY] + a * sxyi
        sum_v = pk[i, S_V] + a
        for k in range(nnb[i]):
            j = nbr[i, k]
            wij = nb_w[i, k]
            b = pk[j, pkd.S_MASS] / pk[j, pkd.S_RHO] * wij
            pj = pk[j, pkd.S_P]
            sum_xx += b * (pk[j, pkd.S_SXX] - pj)
            sum_yy += b * (pk[j, pkd.S_SYY] - pj)
            sum_xy += b * pk[j, pkd.S_SXY]
            sum_v += b
            if not half or j >= n:
                continue
            c = vi * wij
            if j < hi:
                pk[j, S_RXX] += c * sxi
                pk[j, S_RYY] += c * syi
                pk[j, S_RXY] += c * sxyi
                pk[j, S_V] += c
            else:
                side_b[0, j] += c * sxi
                side_b[1, j] += c * syi
                side_b[2, j] += c * sxyi
                side_b[3, j] += c
        pk[i, S_RXX] = sum_xx
        pk[i, S_RYY] = sum_yy
        pk[i, S_RXY] = sum_xy
        pk[i, S_V] = sum_v
    pkd.unpack_sums(pk, work, SMOOTHING_SUMS, lo, hi)


@njit(cache=True, fastmath=False, parallel=True)
def smoothed_artificial_stress(
    state, work, side, pk, nbr, nnb, nb_w, h, epsilon, half, n_active=-1, prefetch_distance=0
):
    """R_i = R(σ̄_i) (module docstring) into work[RXX..RXY] for the particles i < n_active (all
    when n_active < 0), after the constitutive pass; `nbr` the gradient pass's list of this
    step (half or full, as `half` says), `side` the half-pair passes' rows (zero between
    passes, left zero), `pk` their packed rows (packed.pair_buffer); `prefetch_distance` as
    step.O_PREFETCH (half lists only)."""
    n = state.shape[1] if n_active < 0 else n_active
    w0 = w(0.0, h)
    pkd.pack(state, pk, pkd.SMOOTHING_INPUTS)
    blocks = side.shape[0] if half else 1
    if not half:  # the full list: each particle sums its own neighbours, no scatter
        for i in prange(n):
            smoothed_stress_block(
                state, work, side[0], pk, nbr, nnb, nb_w, w0, n, i, i + 1, False
            )  # fmt: skip
    else:  # one block too through the prange (see step.gradient_pass_half)
        for b in prange(blocks):
            smoothed_stress_block(
                state, work, side[b], pk, nbr, nnb, nb_w, w0, n, b * n // blocks,
                (b + 1) * n // blocks, half, prefetch_distance,
            )  # fmt: skip
    for i in prange(n):
        if blocks > 1:
            for b in range(blocks - 1):  # the last block writes nothing beyond itself
                work[f.RXX, i] += side[b, 0, i]
                work[f.RYY, i] += side[b, 1, i]
                work[f.RXY, i] += side[b, 2, i]
                work[f.RHO_NEW, i] += side[b, 3, i]
                for q in range(4):
                    side[b, q, i] = 0.0
        d = work[f.RHO_NEW, i]
        rxx, ryy, rxy = artificial_stress(
            work[f.RXX, i] / d, work[f.RYY, i] / d, work[f.RXY, i] / d, state[f.RHO, i], epsilon
        )
        work[f.RXX, i] = rxx
        work[f.RYY, i] = ryy
        work[f.RXY, i] = rxy
