"""Rosenbrock methods for batches of robots (numpy reference of the compiled kernel).

The body velocities follow ``D v' = R(v)`` (eq. 2.7, ``D = diag(M, M, J)``, ``R`` the
left-hand sides of the steady-state equations, eq. 3.1), whose exact Jacobian
:func:`skidsteer.solve.equations.steady_jacobian` gives. :func:`rosenbrock_numpy` runs the
algorithm of :func:`skidsteer.solve._kernels_implicit.rosenbrock_flat` (which states it)
on numpy arrays: every robot takes its own adaptive steps, the robots still working on a
sample interval advancing together.

With load transfer the loads follow the body's actual accelerations, not eq. 3.1's
steady-motion ones: the rates and their exact Jacobian are then those of
:func:`skidsteer.solve.equations.dynamic_jacobian` (the algebraic loop solved and
differentiated at its fixed point), the right-hand side the RK4 path integrates
(:func:`skidsteer.model.dynamics.body_accelerations`). Only this numpy path integrates
such robots; the compiled kernel takes those without load transfer
(``Chassis.compiled_dynamics``).
"""

from __future__ import annotations

import numpy as np

from ..model.chassis import POINT_FIELDS, Chassis
from .equations import dynamic_jacobian

__all__ = ["TABLEAUS", "tableau", "rosenbrock_numpy"]

#: Rosenbrock methods in Hairer's form (Solving ODEs II, sec. IV.7): with
#: ``W = I/(h gamma) - J``, stage ``i`` solves ``W k_i = f(y + sum_j a_ij k_j) + sum_j c_ij
#: k_j / h``; ``y_new = y + sum b_i k_i``, error estimate ``sum e_i k_i``; ``order`` of that
#: estimate + 1 sets the step control's exponent. name -> (gamma, a, c, b, e, order).
TABLEAUS = {
    # Sandu et al., Atmos. Environ. 31 (1997) 3459: L-stable, stiffly accurate, order 3(2)
    "rodas3": (0.5,
               ((0, 0, 0, 0), (0, 0, 0, 0), (2, 0, 0, 0), (2, 0, 1, 0)),
               ((0, 0, 0, 0), (4, 0, 0, 0), (1, -1, 0, 0), (1, -1, -8 / 3, 0)),
               (2, 0, 1, 1), (0, 0, 0, 1), 3),
    # Hairer and Wanner's RODAS4 (rodas.f): L-stable, stiffly accurate, order 4(3)
    "rodas4": (0.25,
               ((0, 0, 0, 0, 0, 0), (1.544, 0, 0, 0, 0, 0),
                (0.9466785280815826, 0.2557011698983284, 0, 0, 0, 0),
                (3.314825187068521, 2.896124015972201, 0.9986419139977817, 0, 0, 0),
                (1.221224509226641, 6.019134481288629, 12.53708332932087,
                 -0.6878860361058950, 0, 0),
                (1.221224509226641, 6.019134481288629, 12.53708332932087,
                 -0.6878860361058950, 1, 0)),
               ((0, 0, 0, 0, 0, 0), (-5.6688, 0, 0, 0, 0, 0),
                (-2.430093356833875, -0.2063599157091915, 0, 0, 0, 0),
                (-0.1073529058151375, -9.594562251023355, -20.47028614809616, 0, 0, 0),
                (7.496443313967647, -10.24680431464352, -33.99990352819905,
                 11.70890893206160, 0, 0),
                (8.083246795921522, -7.981132988064893, -31.52159432874371,
                 16.31930543123136, -6.058818238834054, 0)),
               (1.221224509226641, 6.019134481288629, 12.53708332932087, -0.6878860361058950,
                1, 1),
               (0, 0, 0, 0, 0, 1), 4),
}


def tableau(name):
    """Arrays of :data:`TABLEAUS` for :func:`rosenbrock_flat`: ``gamma, A (s, s), C (s, s),
    b (s,), e (s,), reuse (s,) bool (stage i has stage i-1's argument), order``."""
    g, a, c, b, e, order = TABLEAUS[name]
    A, C = np.array(a, float), np.array(c, float)
    reuse = np.zeros(len(b), dtype=np.bool_)
    for i in range(1, len(b)):
        reuse[i] = np.array_equal(A[i], A[i - 1])
    return g, A, C, np.array(b, float), np.array(e, float), reuse, order


def _rates(chassis, vf, vs, r, v1, v2, m, jz):
    """``v' = D^-1 R(v)`` (eq. 2.7), shape (k, 3), and its Jacobian (k, 3, 3); with load
    transfer the actual-acceleration dynamics (:func:`dynamic_jacobian`)."""
    R, J = dynamic_jacobian(chassis, vf, vs, r, v1, v2)
    d = np.stack([m, m, jz], axis=-1)
    return R / d, J / d[..., None]


def _take(chassis: Chassis, idx):
    if chassis.mass.ndim == 0:
        return chassis
    return chassis.with_arrays(mass=chassis.mass[idx], yaw_inertia=chassis.yaw_inertia[idx],
                               **{k: getattr(chassis, k)[idx] for k in POINT_FIELDS})


def rosenbrock_numpy(chassis: Chassis, s0, v1, v2, t_out, method, rtol, atol, h0):
    """Integrate N robots over the sample times ``t_out`` (s) with ``method``.

    Parameters
    ----------
    chassis : one robot, or a flat fleet of N robots (batch shape (N,))
    s0 : float (6, N), initial body-frame state [x, y, yaw, V_F, V_S, yaw_rate]
    v1, v2 : float (T-1, N), m/s, side speeds held over sample interval k
    t_out : float (T,), s;  rtol, atol : velocity error tolerances;  h0 : first step, s

    Returns
    -------
    out : float (T, 6, N), the state at each sample;  (accepted, rejected) steps, summed
    """
    g, A, C, bw, ew, _reuse, order = tableau(method)
    n = s0.shape[1]
    T = t_out.size
    m = np.broadcast_to(chassis.mass, (n,))
    jz = np.broadcast_to(chassis.yaw_inertia, (n,))
    pose = np.array(s0[:3], dtype=float).T.copy()             # (N, 3): x, y, yaw
    v = np.array(s0[3:], dtype=float).T.copy()                # (N, 3): V_F, V_S, r
    out = np.empty((T, 6, n))
    out[0] = s0
    h = np.full(n, float(h0))
    prev = (np.full(n, np.nan), np.full(n, np.nan))
    n_acc = n_rej = 0
    eye = np.eye(3)
    for k in range(T - 1):
        a1, a2 = v1[k], v2[k]
        h = np.where((a1 != prev[0]) | (a2 != prev[1]), h0, h)
        prev = (a1, a2)
        f0, J0 = _rates(chassis, v[:, 0], v[:, 1], v[:, 2], a1, a2, m, jz)
        t = np.full(n, t_out[k])
        t_end = t_out[k + 1]
        work = np.arange(n)
        while work.size:
            ch = _take(chassis, work)
            b1, b2, mw, jw = a1[work], a2[work], m[work], jz[work]
            y = v[work]
            hh = np.minimum(h[work], t_end - t[work])
            hh = np.where(t_end - t[work] - hh < 1e-3 * hh, t_end - t[work], hh)
            W = eye / (hh * g)[:, None, None] - J0[work]
            Wi = np.linalg.inv(W)
            ks = np.empty((len(bw),) + y.shape)
            f = f0[work]
            for i in range(len(bw)):
                if i > 0:
                    u = y + np.tensordot(A[i, :i], ks[:i], axes=1)
                    f = _rates(ch, u[:, 0], u[:, 1], u[:, 2], b1, b2, mw, jw)[0]
                rhs = f + np.tensordot(C[i, :i], ks[:i], axes=1) / hh[:, None]
                ks[i] = np.einsum("kij,kj->ki", Wi, rhs)
            yn = y + np.tensordot(bw, ks, axes=1)
            d = np.tensordot(ew, ks, axes=1)
            en = np.max(np.abs(d) / (atol + rtol * np.maximum(np.abs(y), np.abs(yn))),
                        axis=1)
            acc = en <= 1.0
            ai = work[acc]
            if ai.size:
                f1, J1 = _rates(_take(chassis, ai), yn[acc, 0], yn[acc, 1], yn[acc, 2],
                                a1[ai], a2[ai], m[ai], jz[ai])
                pose[ai] = _arc(pose[ai], y[acc], yn[acc], f0[ai], f1, hh[acc])
                t[ai] = np.where(hh[acc] < t_end - t[ai], t[ai] + hh[acc], t_end)
                v[ai], f0[ai], J0[ai] = yn[acc], f1, J1
            n_acc += int(ai.size)
            n_rej += int(work.size - ai.size)
            with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
                grow = np.minimum(5.0, np.maximum(0.2, 0.9 * en ** (-1.0 / order)))
            hn = np.where(en > 0.0, hh * grow, 5.0 * hh)
            bad = ~np.isfinite(en)
            hn = np.where(bad, 0.25 * hh, hn)
            dead = work[bad & ~(hn > 1e-12)]
            if dead.size:                                    # the state is non-finite
                t[dead] = t_end
                v[dead] = np.nan
                pose[dead] = np.nan
            h[work] = hn
            work = work[t[work] < t_end]
        out[k + 1, :3] = pose.T
        out[k + 1, 3:] = v.T
    return out, (n_acc, n_rej)


def _arc(pose, y, yn, f0, f1, hh):
    """The pose after a step: the twist integrated over it (cubic Hermite) with its second
    Magnus term, moved along by the SE(2) exponential (exact arcs, section 1)."""
    q = (hh * hh / 12.0)[:, None]
    om = 0.5 * hh[:, None] * (y + yn) + q * (f0 - f1)
    wm, dw = 0.5 * (y[:, 2] + yn[:, 2]), yn[:, 2] - y[:, 2]
    q = q[:, 0]
    oa = om[:, 0] + q * (-wm * (yn[:, 1] - y[:, 1]) + dw * 0.5 * (y[:, 1] + yn[:, 1]))
    ob = om[:, 1] + q * (wm * (yn[:, 0] - y[:, 0]) - dw * 0.5 * (y[:, 0] + yn[:, 0]))
    th = om[:, 2]
    t2 = th * th
    small = np.abs(th) < 1e-3
    safe = np.where(small, 1.0, th)
    sa = np.where(small, 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0), np.sin(safe) / safe)
    ca = np.where(small, th * (0.5 - t2 / 24.0 * (1.0 - t2 / 30.0)),
                  (1.0 - np.cos(safe)) / safe)
    dx, dy = sa * oa - ca * ob, ca * oa + sa * ob
    cy, sy = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    return np.stack([pose[:, 0] + cy * dx - sy * dy, pose[:, 1] + sy * dx + cy * dy,
                     pose[:, 2] + th], axis=1)
