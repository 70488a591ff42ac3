"""Cubic-spline kernel (physics.md §2): normalisation and lattice moments."""

import math

import numpy as np
import pytest

from solver.kernel import dw_dr_over_r, w


@pytest.mark.parametrize("h", [1e-5, 1.0])
def test_kernel_integrates_to_one(h):
    # ∫ W 2πr dr over the support, midpoint rule on 20 000 rings
    r = (np.arange(20000) + 0.5) * (2.0 * h / 20000)
    total = sum(w(ri, h) * 2.0 * math.pi * ri for ri in r) * (2.0 * h / 20000)
    assert total == pytest.approx(1.0, abs=1e-6)


def test_kernel_gradient_is_derivative_of_kernel():
    h = 1.3
    for r in (0.1, 0.7, 1.0, 1.5, 1.99):
        numeric = (w(r + 1e-6, h) - w(r - 1e-6, h)) / 2e-6
        assert dw_dr_over_r(r, h) * r == pytest.approx(numeric, rel=1e-6)
    assert w(2.0 * h, h) == 0.0 and dw_dr_over_r(2.0 * h, h) == 0.0


@pytest.mark.parametrize("ratio", [1.2, 1.5, 2.0])
def test_lattice_moments(ratio):
    """On a square lattice (V = dx²): Σ V W = 1, Σ V (x_j − x_i) W = 0, Σ V ∇W = 0 and
    Σ V (x_j − x_i) ⊗ ∇_i W = I to the lattice-quadrature accuracy of the M4 spline."""
    dx = 1.0
    h = ratio * dx
    k = np.arange(-5, 6)
    gx, gy = np.meshgrid(k * dx, k * dx)
    rx, ry = gx.ravel(), gy.ravel()  # x_j − x_i
    r = np.hypot(rx, ry)
    wv = np.array([w(ri, h) for ri in r])
    dwr = np.array([dw_dr_over_r(ri, h) if ri > 0 else 0.0 for ri in r])
    vol = dx * dx
    zeroth = vol * wv.sum()
    assert zeroth == pytest.approx(1.0, abs=0.02 if ratio < 1.5 else 0.005)
    assert abs(vol * (rx * wv).sum()) < 1e-12 and abs(vol * (ry * wv).sum()) < 1e-12
    grad_x = vol * (-rx * dwr)  # ∇_i W_ij = (x_i − x_j)(1/r)W'
    assert abs(grad_x.sum()) < 1e-12
    mxx = vol * (rx * -rx * dwr).sum()
    mxy = vol * (rx * -ry * dwr).sum()
    assert mxx == pytest.approx(1.0, abs=0.03 if ratio < 1.5 else 0.01)
    assert abs(mxy) < 1e-12
