"""Compiled (numba) kernels of the paper's method: each point simulated from rest with
fixed-step RK4 until it settles (:func:`skidsteer.solve.by_simulation._settle_batch`, the
numpy reference with the same steps and tests).

Imported only through :mod:`skidsteer.solve.backend` (it imports numba at its top). The
body velocities ``(V_F, V_S, yaw_rate)`` do not depend on the pose, so only they are
integrated, with the velocity rows of the numpy ``run()``'s RK4 stages (state order
``[x, y, yaw, V_F, V_S, yaw_rate]``, the same stage arithmetic). The accelerations are
those of eq. 2.7 with the engine's contact forces (:func:`._engine.body_accel`); with load
transfer the loads follow the body's actual accelerations, solved by the Newton loop of
:func:`skidsteer.model.dynamics.transient_accelerations` (:func:`_accel_transient`; the
engine's ``_accel`` would take the steady-motion ones, which only agree in a steady state).

Packed data as :mod:`._engine` (``law, P, RB`` of :func:`skidsteer.solve.backend.pack`),
and ``G`` float64 (K, 3): per robot ``g = sum W0 / M`` (m/s^2), the radius
``sqrt(mean(x^2 + y^2))`` (m) of the settle test, and the load-transfer loop's scale
``max(|sum W0| / M, 1e-300)`` (m/s^2).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit, prange

from . import _cache  # noqa: F401  (the cache keyed on all kernel files)
from ._engine import body_accel, serial_twin
from ._laws import P_ROLLING, forces, rolling

__all__ = ["settle", "settle_serial", "settle_finish", "settle_finish_serial"]

_fast: dict[str, Any] = {"cache": True, "error_model": "numpy"}


@njit(**_fast)
def _accel_transient(law, P, k, m, jz, scale, vf, vs, r, a1, a2):
    """Accelerations of eq. 2.7 (m/s^2, m/s^2, rad/s^2) with the loads at the body's actual
    accelerations ``a = G(a)``, and whether that loop converged: Newton on the 2x2 system
    from the steady-motion accelerations, at most 30 iterations, converged at
    ``max|G(a) - a| <= 1e-12 scale``, as
    :func:`skidsteer.model.dynamics.transient_accelerations`."""
    ax = -r * vs
    ay = r * vf
    sF = sS = sM = 0.0
    ok = False
    for _it in range(30):
        sF = sS = sM = 0.0
        j00 = j01 = j10 = j11 = 0.0
        for i in range(P.shape[1]):
            xi, yi = P[k, i, 0], P[k, i, 1]
            va = a1 if P[k, i, 2] == 0.0 else a2
            s = va - (vf - yi * r)                  # eqs. 2.2, 2.3
            lat = vs + xi * r                       # eq. 2.2
            w0, tx, ty = P[k, i, 3], P[k, i, 4], P[k, i, 5]
            w = w0 + tx * ax + ty * ay              # load transfer at the actual a
            floor = 1e-9 * w0
            act = w > floor
            w = w if act else floor
            prm = (P[k, i, 6], P[k, i, 7], P[k, i, 8], P[k, i, 9], P[k, i, 10],
                   P[k, i, 11], P[k, i, 12], P[k, i, 13])
            F, S, _fs, _fl, _ss, _sl, fw, sw = forces(law, s, lat, w, prm)
            crr = P[k, i, P_ROLLING]
            if crr != 0.0:
                frr, _drr_s, drr_w = rolling(crr, w, vf - yi * r)
                F = F + frr
                fw = fw + drr_w
            sF += F
            sS += S
            sM += xi * S - yi * F
            if act:
                j00 += fw * tx
                j01 += fw * ty
                j10 += sw * tx
                j11 += sw * ty
        gx = sF / m - ax
        gy = sS / m - ay
        if max(abs(gx), abs(gy)) <= 1e-12 * scale:
            ok = True
            break
        j00 = j00 / m - 1.0
        j01 = j01 / m
        j10 = j10 / m
        j11 = j11 / m - 1.0
        det = j00 * j11 - j01 * j10
        det = det if abs(det) > 1e-300 else 1e-300
        ax = ax - (j11 * gx - j01 * gy) / det
        ay = ay - (-j10 * gx + j00 * gy) / det
    return sF / m + r * vs, sS / m - r * vf, sM / jz, ok    # eq. 2.7


@njit(**_fast)
def _rates(law, lt, P, k, m, jz, scale, vf, vs, r, a1, a2):
    """Accelerations (eq. 2.7) and True, or with load transfer (``lt``) those of
    :func:`_accel_transient` and its convergence."""
    if lt:
        return _accel_transient(law, P, k, m, jz, scale, vf, vs, r, a1, a2)
    f, s, rr = body_accel(law, P, k, m, jz, vf, vs, r, a1, a2)
    return f, s, rr, True


@njit(**_fast)
def _step(law, lt, P, k, m, jz, scale, h, vf, vs, r, a1, a2):
    """One classical RK4 step of the body velocities (the velocity rows of the numpy
    ``run()``'s stages); the last item False where a load-transfer loop did not converge."""
    f1, s1, r1, o1 = _rates(law, lt, P, k, m, jz, scale, vf, vs, r, a1, a2)
    f2, s2, r2, o2 = _rates(law, lt, P, k, m, jz, scale, vf + 0.5 * h * f1, vs + 0.5 * h * s1,
                            r + 0.5 * h * r1, a1, a2)
    f3, s3, r3, o3 = _rates(law, lt, P, k, m, jz, scale, vf + 0.5 * h * f2, vs + 0.5 * h * s2,
                            r + 0.5 * h * r2, a1, a2)
    f4, s4, r4, o4 = _rates(law, lt, P, k, m, jz, scale, vf + h * f3, vs + h * s3,
                            r + h * r3, a1, a2)
    g = h / 6.0
    return (vf + g * (f1 + 2.0 * f2 + 2.0 * f3 + f4), vs + g * (s1 + 2.0 * s2 + 2.0 * s3 + s4),
            r + g * (r1 + 2.0 * r2 + 2.0 * r3 + r4), o1 and o2 and o3 and o4)


@njit(parallel=True, **_fast)
def settle(law, lt, P, RB, G, v1, v2, h, n_max, tol, state, steps, bad):
    """First pass: each of N points (side speeds ``v1, v2`` m/s, (N,)) from rest, RK4
    steps of ``h`` s until the settle test of
    :func:`skidsteer.solve.by_simulation._accel_norm` holds (``max(|V_F'|, |V_S'|) / g``
    and ``|phi''| radius / g`` at most ``tol``) or ``n_max`` steps. Fills ``state``
    (3, N) the velocities there (m/s, m/s, rad/s), ``steps`` int64 (N,) the settle step
    (0: not settled), ``bad`` bool (N,) a load-transfer loop did not converge."""
    N = v1.shape[0]
    K = P.shape[0]
    for p in prange(N):
        k = np.int64(p) if K > 1 else np.int64(0)
        m, jz = RB[k, 0], RB[k, 1]
        g, rad, scale = G[k, 0], G[k, 1], G[k, 2]
        a1, a2 = v1[p], v2[p]
        vf = vs = r = 0.0
        fine = True
        steps[p] = 0
        for kk in range(1, n_max + 1):
            vf, vs, r, o = _step(law, lt, P, k, m, jz, scale, h, vf, vs, r, a1, a2)
            f, s, rr, o2 = _rates(law, lt, P, k, m, jz, scale, vf, vs, r, a1, a2)
            fine = fine and o and o2
            if max(max(abs(f), abs(s)) / g, abs(rr) * rad / g) <= tol:
                steps[p] = kk
                break
        state[0, p], state[1, p], state[2, p] = vf, vs, r
        bad[p] = not fine


@njit(parallel=True, **_fast)
def settle_finish(law, lt, P, RB, G, v1, v2, h, n_max, state, k_from, k_final, t_stop, band,
                  final, last_out, bad):
    """Second pass: each point continues from ``state`` (3, N) at step ``k_from[p]`` to
    step ``k_final`` (the final values, into ``final`` (3, N)), then runs again from rest
    until ``k h >= t_stop`` (s; at most ``n_max`` steps), ``last_out`` (N,) the last time
    (s) some velocity was farther from its final value than ``band`` times the magnitude
    of :func:`skidsteer.solve.by_simulation._band` (0 if never). ``bad`` as in
    :func:`settle` (or-ed)."""
    N = v1.shape[0]
    K = P.shape[0]
    for p in prange(N):
        k = np.int64(p) if K > 1 else np.int64(0)
        m, jz = RB[k, 0], RB[k, 1]
        scale = G[k, 2]
        a1, a2 = v1[p], v2[p]
        vf, vs, r = state[0, p], state[1, p], state[2, p]
        fine = True
        for _kk in range(k_from[p], k_final):
            vf, vs, r, o = _step(law, lt, P, k, m, jz, scale, h, vf, vs, r, a1, a2)
            fine = fine and o
        final[0, p], final[1, p], final[2, p] = vf, vs, r
        speed = max(math.hypot(vf, vs), 5e-3)
        b0 = band * speed
        b2 = band * max(abs(r), 5e-3)
        e0, e1, e2 = vf, vs, r
        vf = vs = r = 0.0
        last = 0.0
        for kk in range(1, n_max + 1):
            vf, vs, r, o = _step(law, lt, P, k, m, jz, scale, h, vf, vs, r, a1, a2)
            fine = fine and o
            if abs(vf - e0) > b0 or abs(vs - e1) > b0 or abs(r - e2) > b2:
                last = kk * h
            if kk * h >= t_stop:
                break
        last_out[p] = last
        bad[p] = bad[p] or not fine


#: Single-threaded twins (own cache entries), below ``backend.PARALLEL_MIN`` points.
settle_serial = serial_twin(settle)
settle_finish_serial = serial_twin(settle_finish)
