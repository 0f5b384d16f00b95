"""Local stability of steady states, and the stable state the robot reaches from rest.

A steady state ``q = (V_F, V_S, phi')`` of MODEL.md's body-frame equations of motion
(eq. 2.7)::

    M (V_F' - phi' V_S) = sum F_i,   M (V_S' + phi' V_F) = sum S_i,   J phi'' = yaw moment

is a zero of ``q' = D^-1 R(q)`` with ``D = diag(M, M, J)`` and ``R`` the residual of eq. 3.1
(:func:`skidsteer.solve.equations.steady_jacobian`). Linearised about it, ``dq' = A dq`` with
the 3x3 velocity Jacobian ``A = D^-1 dR/dq``. The steady state is locally stable when every
eigenvalue of ``A`` has a negative real part (a small disturbance decays), unstable when one
has a positive real part (it grows: the robot leaves this state, a solution of eq. 3.1
that it never holds). The pose does not enter eq. 2.7, so its three zero eigenvalues are
left out.

With load transfer (``chassis.has_load_transfer``) the loads of eq. 2.7 follow the body's
actual accelerations ``a = (sum F, sum S) / M`` (an algebraic loop,
:func:`skidsteer.model.dynamics.transient_accelerations`), not the steady-motion ones
``(-phi' V_S, phi' V_F)`` that eq. 3.1 uses. Both have the same roots, but not the same
Jacobian: the stability of a root is decided on the dynamics the time simulation
integrates, ``A = D^-1 dR_dyn/dq`` (:func:`skidsteer.solve.equations.dynamic_jacobian`,
the loop differentiated at its fixed point; MODEL.md notes, "Load transfer in
transients"). Without load transfer ``A`` is eq. 3.1's Jacobian, as before.

:func:`stability` gives the largest real part per point; :func:`settle_from_rest` finds
the state the robot reaches from rest, by integrating eq. 2.7 from ``q = 0`` with
implicit (backward) Euler steps whose step grows as the state settles (pseudo-transient
continuation, vectorised over points, ending in Newton steps on eq. 3.1). It is the
repair of :func:`skidsteer.solve.steady.solve_steady_state` for unstable points.
"""

from __future__ import annotations

import numpy as np

from ..model.chassis import Chassis
from ._arith import STABILITY_MARGIN, hurwitz_stable
from .equations import dynamic_jacobian
from .internal import broadcast_flat as _broadcast_flat, scaled as _scaled, scales as _scales
from .internal import solve3 as _solve3, take_robots as _flat

__all__ = ["velocity_jacobian", "stability", "is_stable", "settle_from_rest",
           "attach_stability", "STABILITY_MARGIN"]


def velocity_jacobian(chassis: Chassis, V_F, V_S, yaw_rate, v1, v2) -> np.ndarray:
    """``A = D^-1 dR/dq`` (1/s; rows and columns V_F, V_S, phi'), shape (..., 3, 3): the
    linearisation of eq. 2.7 about a state (the exact Jacobian of eq. 3.1, divided row by
    row by ``M``, ``M`` and ``J``; with load transfer that of the actual-acceleration
    dynamics, :func:`skidsteer.solve.equations.dynamic_jacobian`)."""
    _, J = dynamic_jacobian(chassis, V_F, V_S, yaw_rate, v1, v2)
    m = np.asarray(chassis.mass, dtype=float)[..., None, None]
    jz = np.asarray(chassis.yaw_inertia, dtype=float)[..., None, None]
    scale = np.concatenate(np.broadcast_arrays(m, m, jz), axis=-2)
    return J / scale


def is_stable(chassis: Chassis, V_F, V_S, yaw_rate, v1, v2) -> np.ndarray:
    """Local stability of states (eq. 2.7 linearised), all points at once, without
    eigenvalues: the Routh-Hurwitz test of :func:`skidsteer.solve._arith.hurwitz_stable` on
    the Jacobian of eq. 3.1 (the compiled engine runs the same function at each root; with
    load transfer the Jacobian of the actual-acceleration dynamics,
    :func:`skidsteer.solve.equations.dynamic_jacobian`, which only this path computes).
    Arguments as :func:`stability`; returns bool of the batch shape (False where the state
    is not finite)."""
    vf, vs, r, a1, a2 = np.broadcast_arrays(*(np.asarray(x, dtype=float)
                                              for x in (V_F, V_S, yaw_rate, v1, v2)))
    shape = np.broadcast_shapes(vf.shape, chassis.batch_shape)
    vf, vs, r, a1, a2 = (np.broadcast_to(x, shape) for x in (vf, vs, r, a1, a2))
    finite = np.isfinite(vf) & np.isfinite(vs) & np.isfinite(r)
    if not finite.any():
        return np.zeros(shape, dtype=bool)
    _, J = dynamic_jacobian(chassis, np.where(finite, vf, 0.0), np.where(finite, vs, 0.0),
                            np.where(finite, r, 0.0), a1, a2)
    J = np.broadcast_to(J, shape + (3, 3))
    m = np.broadcast_to(chassis.mass, shape)
    jz = np.broadcast_to(chassis.yaw_inertia, shape)
    with np.errstate(all="ignore"):
        ok = hurwitz_stable(*(J[..., i, j] for i in range(3) for j in range(3)), m, jz)
    return np.asarray(ok & finite)


def stability(chassis: Chassis, V_F, V_S, yaw_rate, v1, v2):
    """Local stability of states (eq. 2.7 linearised), all points at once.

    Parameters
    ----------
    chassis : Chassis (one robot, or a fleet broadcasting against the points)
    V_F, V_S : array_like, m/s;  yaw_rate : array_like, rad/s;  v1, v2 : array_like, m/s

    Returns
    -------
    (stable, growth) : bool array and float array (1/s), the batch shape.
        ``growth`` is the largest real part of the eigenvalues of
        :func:`velocity_jacobian` (numpy's ``eigvals``: use :func:`is_stable` when only
        ``stable`` is wanted, it is many times faster); ``stable`` is :func:`is_stable`.
        Points with a non-finite state have ``stable`` False and ``growth`` NaN.
    """
    vf, vs, r, a1, a2 = np.broadcast_arrays(*(np.asarray(x, dtype=float)
                                              for x in (V_F, V_S, yaw_rate, v1, v2)))
    shape = np.broadcast_shapes(vf.shape, chassis.batch_shape)
    vf, vs, r, a1, a2 = (np.broadcast_to(x, shape) for x in (vf, vs, r, a1, a2))
    growth = np.full(shape, np.nan)
    stable = np.zeros(shape, dtype=bool)
    finite = np.isfinite(vf) & np.isfinite(vs) & np.isfinite(r)
    if not finite.any():
        return stable, growth
    A = velocity_jacobian(chassis, np.where(finite, vf, 0.0), np.where(finite, vs, 0.0),
                          np.where(finite, r, 0.0), a1, a2)
    A = np.broadcast_to(A, shape + (3, 3))
    ok = finite & np.all(np.isfinite(A), axis=(-2, -1))
    if ok.any():
        lam = np.linalg.eigvals(A[ok])
        growth[ok] = lam.real.max(axis=-1)
        stable = is_stable(chassis, vf, vs, r, a1, a2)
    return stable, growth


def settle_from_rest(chassis: Chassis, v1, v2, *, tol, max_steps: int = 3000):
    """The steady state each point reaches from rest, by implicit Euler steps of eq. 2.7.

    Flat arrays ``v1, v2`` (k,) in m/s (``chassis`` one robot or a flat fleet (k,)), ``tol``
    the scaled residual to reach (k,). Each step solves ``(D/h - dR/dq) dq = R`` (backward
    Euler, linearised: it follows the damped dynamics from rest for a small step ``h``).
    The step starts at a hundredth of ``max(|v|) / (mu0 g)`` (the time friction takes to
    stop the robot), grows 1.5x per accepted step and shrinks 4x when the residual more
    than doubles, so the path stays on the trajectory from rest until the residual is
    small, then the steps become Newton steps. A step that crosses to another branch is
    not taken: the growth is capped while the residual is above ``1e-3``.

    With load transfer the steps follow the actual-acceleration dynamics (``R`` and
    ``dR/dq`` of :func:`skidsteer.solve.equations.dynamic_jacobian`; the same roots as eq.
    3.1, whose residual ``res`` measures).

    Returns ``(q, res, steps, ok)``: the states (k, 3), scaled residuals (k,), steps used
    (k,) and whether each reached ``tol``.
    """
    k = np.shape(v1)[0]
    q = np.zeros((k, 3))
    fscale, mscale = (np.broadcast_to(s, (k,)) for s in _scales(chassis))
    R, J = dynamic_jacobian(chassis, q[:, 0], q[:, 1], q[:, 2], v1, v2)
    res = _scaled(R, fscale, mscale)
    m = np.broadcast_to(chassis.mass, (k,))
    jz = np.broadcast_to(chassis.yaw_inertia, (k,))
    mu_g = np.broadcast_to((chassis.friction * chassis.load).sum(-1), (k,)) / m
    u = np.maximum(np.maximum(np.abs(v1), np.abs(v2)), 1e-3)
    h = 0.01 * u / mu_g
    steps = np.zeros(k, dtype=int)
    ok = res <= tol
    zero = np.zeros(k)
    for _ in range(max_steps):
        work = ~ok
        if not work.any():
            break
        w = np.flatnonzero(work)
        hw = h[w]
        D = np.stack([np.stack([m[w] / hw, zero[w], zero[w]], -1),
                      np.stack([zero[w], m[w] / hw, zero[w]], -1),
                      np.stack([zero[w], zero[w], jz[w] / hw], -1)], axis=-2)
        step, good = _solve3(D - J[w], R[w])
        q_try = q[w] + np.where(good[:, None], step, 0.0)
        cw = _flat(chassis, w)
        R_try, J_try = dynamic_jacobian(cw, q_try[:, 0], q_try[:, 1], q_try[:, 2], v1[w],
                                        v2[w])
        r_try = _scaled(R_try, fscale[w], mscale[w])
        acc = good & np.isfinite(r_try) & (r_try <= 2 * res[w])
        a = w[acc]
        q[a], R[a], J[a], res[a] = q_try[acc], R_try[acc], J_try[acc], r_try[acc]
        grow = np.where(res[w] > 1e-3, 1.25, 2.0)
        h[w] = np.where(acc, h[w] * grow, 0.25 * h[w])
        steps[w] += 1
        ok[w] = res[w] <= tol[w]
    return q, res, steps, ok


def attach_stability(chassis: Chassis, st, *, repair: bool = True, stable=None,
                     growth: bool = False):
    """``st`` (a :class:`~skidsteer.solve.steady.SteadyState`) with ``stable`` set per
    point, and, with ``repair``, every converged but unstable point replaced by the state
    the robot reaches from rest (:func:`settle_from_rest`) where that converges and is
    stable. A point that cannot be repaired keeps its root and ``stable=False``; the
    counts are in ``unstable_repaired``, ``unstable`` and the message.

    ``stable`` (bool, the points' shape): the test already done (by the compiled engine);
    else :func:`is_stable` runs here. With ``growth``, ``growth_rate`` holds the
    largest real part of the eigenvalues (1/s; :func:`stability`)."""
    import dataclasses

    conv = np.asarray(st.converged, dtype=bool)
    shape = conv.shape
    if stable is None:
        stable = is_stable(chassis, st.V_F, st.V_S, st.yaw_rate, st.v1, st.v2)
    stable = np.array(np.broadcast_to(stable, shape), dtype=bool)
    vf, vs, r, res, its = st.V_F, st.V_S, st.yaw_rate, st.residual, st.iterations
    bad = conv & ~stable
    repaired = 0
    if repair and bad.any():
        # copies only here: the states that change (a copy of 10^6 points costs 10 ms)
        vf, vs, r, res = (np.array(x, dtype=float, copy=True) for x in (vf, vs, r, res))
        its = np.array(its, copy=True)
        idx = np.flatnonzero(bad.ravel())
        flat = _broadcast_flat(chassis, shape)
        sub = _flat(flat, idx)
        a1 = np.broadcast_to(st.v1, shape).ravel()[idx]
        a2 = np.broadcast_to(st.v2, shape).ravel()[idx]
        floor = np.broadcast_to(0.0 if st.residual_floor is None else st.residual_floor,
                                shape).ravel()[idx]
        tol = np.maximum(1e-12 if st.tol is None else float(st.tol), floor)
        q, rn, steps, ok = settle_from_rest(sub, a1, a2, tol=tol)
        s2 = is_stable(sub, q[:, 0], q[:, 1], q[:, 2], a1, a2)
        good = ok & s2
        take = idx[good]
        for arr, val in ((vf, q[good, 0]), (vs, q[good, 1]), (r, q[good, 2]),
                         (res, rn[good])):
            arr.reshape(-1)[take] = val
        its.reshape(-1)[take] += steps[good]
        stable.reshape(-1)[take] = True
        repaired = int(good.sum())
    n_unstable = int(np.count_nonzero(conv & ~stable))
    msg = st.message
    if repaired:
        msg += (f"; {repaired} unstable root(s) replaced by the stable state the robot "
                "reaches from rest")
    if n_unstable:
        msg += f"; {n_unstable} point(s) unstable (stable=False: the robot does not hold them)"
    grow = stability(chassis, vf, vs, r, st.v1, st.v2)[1] if growth else st.growth_rate
    return dataclasses.replace(st, V_F=vf, V_S=vs, yaw_rate=r, residual=res, iterations=its,
                               stable=stable, message=msg, unstable_repaired=repaired,
                               unstable=n_unstable, growth_rate=grow)
