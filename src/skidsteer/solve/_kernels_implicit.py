"""Compiled (numba) stiff integrator of a batch of robots: a Rosenbrock method for the body
velocities and exact rigid-body motion for the pose.

Imported only through :mod:`skidsteer.solve.backend` (it imports numba at its top). The
body-frame equations of motion (eq. 2.7) are ``D v' = R(v)`` with ``D = diag(M, M, J)``
and ``R`` the left-hand sides of the steady-state equations (eq. 3.1), whose exact
Jacobian the steady solver's engine already evaluates (:func:`._engine.contact_eval`,
any number of contact points and any tyre law of :mod:`._laws`). In the
unsaturated friction range this system is stiff (rates up to ``max_rate``, about 1400/s
for U.T.A.R.), which bounds an explicit method's step; this one is L-stable, so its step
is set by accuracy alone:

- velocities: the L-stable Rosenbrock (W-) method of order 2 with an embedded order-3
  error estimate of Shampine and Reichelt (MATLAB's ``ode23s``; SIAM J. Sci. Comput. 18,
  1997), with the exact Jacobian, one 3x3 inverse a step and the last evaluation reused
  as the next step's first (three evaluations a step); step control on the velocity
  error, ``|err_i| <= atol + rtol |v_i|``;
- pose: the exact motion of the body under the twist integrated over the step (cubic
  Hermite quadrature of the velocities and their derivatives) with its second Magnus
  term, applied by the SE(2) exponential (exact arcs, section 1): exact when the robot
  moves at a steady twist, however long the step.

Steps end on every sample time; the step size carries over between samples and restarts
small where the inputs jump. The numpy reference of the same algorithm, and the methods'
coefficients, are in :mod:`skidsteer.solve.rosenbrock`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from . import _cache  # noqa: F401  (the cache keyed on all kernel files)
from ._engine import serial_twin, contact_eval

__all__ = ["rosenbrock_flat", "rosenbrock_flat_serial"]


@njit(inline="always", error_model="numpy")
def _rates(law, P, k, a1, a2, vf, vs, r, m, jz):
    """``v' = D^-1 R(v)`` (eq. 2.7) and its Jacobian ``D^-1 dR/dv``, row by row."""
    R0, R1, R2, j00, j01, j02, j10, j11, j12, j20, j21, j22 = contact_eval(law, P, k, a1, a2,
                                                                           vf, vs, r, m)
    im, ij = 1.0 / m, 1.0 / jz
    return (R0 * im, R1 * im, R2 * ij, j00 * im, j01 * im, j02 * im, j10 * im, j11 * im,
            j12 * im, j20 * ij, j21 * ij, j22 * ij)


@njit(inline="always", error_model="numpy")
def _w_inverse(e0, hh, gamma):
    """The inverse of ``W = I / (h gamma) - J`` (``J`` the Jacobian in ``e0[3:12]``, row by
    row; ``hh`` s the step), by cofactors and one reciprocal: its nine entries, row by
    row (1/s)."""
    g = 1.0 / (hh * gamma)
    w00, w01, w02 = g - e0[3], -e0[4], -e0[5]
    w10, w11, w12 = -e0[6], g - e0[7], -e0[8]
    w20, w21, w22 = -e0[9], -e0[10], g - e0[11]
    c00 = w11 * w22 - w12 * w21
    c01 = w12 * w20 - w10 * w22
    c02 = w10 * w21 - w11 * w20
    idt = 1.0 / (w00 * c00 + w01 * c01 + w02 * c02)
    return (c00 * idt, (w02 * w21 - w01 * w22) * idt, (w01 * w12 - w02 * w11) * idt,
            c01 * idt, (w00 * w22 - w02 * w20) * idt, (w02 * w10 - w00 * w12) * idt,
            c02 * idt, (w01 * w20 - w00 * w21) * idt, (w00 * w11 - w01 * w10) * idt)


@njit(inline="always", error_model="numpy")
def _stages(law, P, kk, a1, a2, vf, vs, r, m, jz, e0, hh, gamma, A, C, reuse, kst):
    """The stages ``k_i`` (rows of ``kst``, (ns, 3), m/s and rad/s) of one Rosenbrock step
    of ``hh`` s from ``(vf, vs, r)``, whose rates and Jacobian are ``e0`` (:func:`_rates`):
    ``W k_i = f(v + sum_j A_ij k_j) + sum_j C_ij k_j / h``, the evaluation reused where
    ``reuse[i]``."""
    i00, i01, i02, i10, i11, i12, i20, i21, i22 = _w_inverse(e0, hh, gamma)
    ih = 1.0 / hh
    f0, f1, f2 = e0[0], e0[1], e0[2]
    for i in range(kst.shape[0]):
        if i > 0 and not reuse[i]:
            u0, u1, u2 = vf, vs, r
            for j in range(i):
                u0 += A[i, j] * kst[j, 0]
                u1 += A[i, j] * kst[j, 1]
                u2 += A[i, j] * kst[j, 2]
            e = _rates(law, P, kk, a1, a2, u0, u1, u2, m, jz)
            f0, f1, f2 = e[0], e[1], e[2]
        b0, b1, b2 = f0, f1, f2
        for j in range(i):
            cij = C[i, j] * ih
            b0 += cij * kst[j, 0]
            b1 += cij * kst[j, 1]
            b2 += cij * kst[j, 2]
        kst[i, 0] = i00 * b0 + i01 * b1 + i02 * b2
        kst[i, 1] = i10 * b0 + i11 * b1 + i12 * b2
        kst[i, 2] = i20 * b0 + i21 * b1 + i22 * b2


@njit(inline="always", error_model="numpy")
def _se2_arc(oa, ob, th):
    """SE(2) exponential: the body-frame displacement ``(dx, dy)`` (m) of the constant
    twist ``(oa, ob, th)`` (m, m, rad) integrated over a step (exact arc, section 1;
    a series below ``|th| = 1e-3`` rad)."""
    t2 = th * th
    if abs(th) < 1e-3:
        sa = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0)
        ca = th * (0.5 - t2 / 24.0 * (1.0 - t2 / 30.0))
    else:
        sa = math.sin(th) / th
        ca = (1.0 - math.cos(th)) / th
    return sa * oa - ca * ob, ca * oa + sa * ob


@njit(cache=True, parallel=True, error_model="numpy")
def rosenbrock_flat(law, P, RB, s0, v1, v2, t_out, gamma, A, C, bw, ew, reuse,
                    order, rtol, atol, h0, out, stats):
    """Integrate N robots over the sample times ``t_out`` (s), one robot per thread, with
    the Rosenbrock method ``(gamma, A, C, bw, ew, reuse, order)`` of
    :func:`skidsteer.solve.rosenbrock.tableau`.

    Parameters
    ----------
    law : int, a code of :data:`._laws.LAWS`;  P : float64 (K, n, cols), RB : float64 (K, 4):
        the packed robots of :mod:`._engine`
    s0 : float64 (6, N), initial body-frame state [x, y, yaw, V_F, V_S, yaw_rate]
    v1, v2 : float64 (T-1, N), m/s, side speeds held over sample interval k
    t_out : float64 (T,), s;  rtol, atol : velocity error tolerances (-, m/s or rad/s)
    h0 : float, s, first step (and after a jump of the inputs)
    out : float64 (T, 6, N), filled with the state at each sample
    stats : int64 (2, N), filled with accepted and rejected steps
    """
    n_rob = s0.shape[1]
    K = P.shape[0]
    T = t_out.shape[0]
    ns = bw.shape[0]
    expo = -1.0 / order
    for p in prange(n_rob):
        kk = np.int64(p) if K > 1 else np.int64(0)
        m, jz = RB[kk, 0], RB[kk, 1]
        kst = np.empty((ns, 3))
        px, py, yaw = s0[0, p], s0[1, p], s0[2, p]
        vf, vs, r = s0[3, p], s0[4, p], s0[5, p]
        for a in range(6):
            out[0, a, p] = s0[a, p]
        h = h0
        n_acc = 0
        n_rej = 0
        a1 = a2 = np.nan
        for k in range(T - 1):
            if v1[k, p] != a1 or v2[k, p] != a2:
                h = h0
            a1, a2 = v1[k, p], v2[k, p]
            e0 = _rates(law, P, kk, a1, a2, vf, vs, r, m, jz)
            t = t_out[k]
            t_end = t_out[k + 1]
            while t < t_end:
                hh = min(h, t_end - t)
                if t_end - t - hh < 1e-3 * hh:
                    hh = t_end - t
                _stages(law, P, kk, a1, a2, vf, vs, r, m, jz, e0, hh, gamma, A, C, reuse,
                        kst)
                nf, nsd, nr = vf, vs, r
                d0 = d1 = d2 = 0.0
                for i in range(ns):
                    nf += bw[i] * kst[i, 0]
                    nsd += bw[i] * kst[i, 1]
                    nr += bw[i] * kst[i, 2]
                    d0 += ew[i] * kst[i, 0]
                    d1 += ew[i] * kst[i, 1]
                    d2 += ew[i] * kst[i, 2]
                en = max(max(abs(d0) / (atol + rtol * max(abs(vf), abs(nf))),
                             abs(d1) / (atol + rtol * max(abs(vs), abs(nsd)))),
                         abs(d2) / (atol + rtol * max(abs(r), abs(nr))))
                if en <= 1.0:
                    e1 = _rates(law, P, kk, a1, a2, nf, nsd, nr, m, jz)
                    # pose: twist integrated over the step (Hermite) and its Magnus term
                    q = hh * hh / 12.0
                    oa = 0.5 * hh * (vf + nf) + q * (e0[0] - e1[0])
                    ob = 0.5 * hh * (vs + nsd) + q * (e0[1] - e1[1])
                    th = 0.5 * hh * (r + nr) + q * (e0[2] - e1[2])
                    wm, dw = 0.5 * (r + nr), nr - r
                    oa += q * (-wm * (nsd - vs) + dw * 0.5 * (vs + nsd))
                    ob += q * (wm * (nf - vf) - dw * 0.5 * (vf + nf))
                    dx, dy = _se2_arc(oa, ob, th)
                    cy, sy = math.cos(yaw), math.sin(yaw)
                    px += cy * dx - sy * dy
                    py += sy * dx + cy * dy
                    yaw += th
                    t = t + hh if hh < t_end - t else t_end
                    vf, vs, r = nf, nsd, nr
                    e0 = e1
                    n_acc += 1
                else:
                    n_rej += 1
                if en > 0.0:
                    h = hh * min(5.0, max(0.2, 0.9 * en ** expo))
                else:
                    h = 5.0 * hh
                if not math.isfinite(en):
                    h = 0.25 * hh
                    if not (h > 1e-12):
                        t = t_end                       # give up: the state is non-finite
                        vf = vs = r = px = py = yaw = np.nan
            out[k + 1, 0, p] = px
            out[k + 1, 1, p] = py
            out[k + 1, 2, p] = yaw
            out[k + 1, 3, p] = vf
            out[k + 1, 4, p] = vs
            out[k + 1, 5, p] = r
        stats[0, p] = n_acc
        stats[1, p] = n_rej
    return out


rosenbrock_flat_serial = serial_twin(rosenbrock_flat)
