"""The named steps of the compiled Rosenbrock integrator (solve/_kernels_implicit.py), each
against an independent reference: their Python functions (``py_func``, no compilation)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skidsteer.solve import backend as fast

pytestmark = pytest.mark.skipif(not fast.numba_available(), reason="numba not installed")


@pytest.mark.parametrize("th", [0.0, 1e-6, -4e-4, 0.999e-3, 1.001e-3, 0.3, -2.0, 3.1])
def test_se2_arc_is_the_integral_of_the_rotated_twist(th):
    # reference: a constant body twist (oa, ob, th) over a unit step moves the body by
    # int_0^1 R(th s) (oa, ob) ds (section 1's exact arcs), integrated by Gauss-Legendre
    # quadrature with 20 nodes (exact to rounding for these smooth integrands)
    from skidsteer.solve._kernels_implicit import _se2_arc

    oa, ob = 0.37, -0.12
    x, wts = np.polynomial.legendre.leggauss(20)
    s, wq = 0.5 * (x + 1), 0.5 * wts
    c, sn = np.cos(th * s), np.sin(th * s)
    ref = (float(wq @ (c * oa - sn * ob)), float(wq @ (sn * oa + c * ob)))
    dx, dy = _se2_arc.py_func(oa, ob, th)
    # rounding: several eps, and above the series' 1e-3 rad 1 - cos(th) cancels to an
    # absolute error of about eps, so (1 - cos th) / th errs by eps / |th| (2e-13 there)
    tol = 8 * np.finfo(float).eps * (1 + 1 / max(abs(th), 1e-3)) * (abs(oa) + abs(ob))
    assert dx == pytest.approx(ref[0], rel=0, abs=tol)
    assert dy == pytest.approx(ref[1], rel=0, abs=tol)


def test_w_inverse_inverts_the_rosenbrock_matrix():
    # W = I / (h gamma) - J (Shampine and Reichelt 1997, the W-method's matrix): the
    # cofactor inverse equals numpy's LU inverse (seeded random Jacobians, stiff and mild)
    from skidsteer.solve._kernels_implicit import _w_inverse

    rng = np.random.default_rng(11)
    gamma = 1.0 / (2.0 + math.sqrt(2.0))          # ode23s' gamma
    for scale, hh in ((1.0, 0.01), (1400.0, 0.05), (3.0, 1e-4)):
        J = rng.normal(0.0, scale, (3, 3))
        e0 = np.concatenate([rng.normal(size=3), J.ravel()])
        inv = np.array(_w_inverse.py_func(e0, hh, gamma)).reshape(3, 3)
        W = np.eye(3) / (hh * gamma) - J
        np.testing.assert_allclose(inv, np.linalg.inv(W), rtol=1e-12,
                                   atol=1e-14 * np.abs(np.linalg.inv(W)).max())
