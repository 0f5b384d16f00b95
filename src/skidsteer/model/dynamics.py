"""Dynamic model of a skid-steered robot (MODEL.md section 2), as pure numpy functions.

All functions take a :class:`~skidsteer.model.robot.Chassis` and body-frame velocities of the
centre of gravity, and broadcast over any batch shape: ``V_F``, ``V_S``, ``yaw_rate``,
``v_left`` and ``v_right`` may be scalars or arrays of one common shape ``(...)``; per contact
point results have shape ``(..., n)``.

Equation references ("eq. 2.x") are to MODEL.md section 2, in the order they appear there:

- eq. 2.1  body-frame velocity ``V_F = x' cos(phi) + y' sin(phi)``, ``V_S = -x' sin + y' cos``
- eq. 2.2  contact point velocity ``v^F_i = V_F - y_i phi'``, ``v^S_i = V_S + x_i phi'``
- eq. 2.3  slips ``s_i = v_i - v^F_i``, lateral ``v^S_i``, total ``u_i = sqrt(s_i^2 + v^S_i^2)``
- eq. 2.4  friction law ``P_i = min(C u_i, mu0 W_i)``
- eq. 2.5  forces ``F_i = P_i s_i / u_i``, ``S_i = -P_i v^S_i / u_i``
- eq. 2.6  world-frame equations of motion
- a chassis with another tyre law or with load transfer (``not chassis.is_coulomb``) gets
  its forces from :mod:`skidsteer.model.tyres` in place of eqs. 2.4-2.5 (same slips)
- eq. 2.7  body-frame equations ``M (V_F' - phi' V_S) = sum F``, ``M (V_S' + phi' V_F) = sum S``,
  ``J phi'' = sum (x_i S_i - y_i F_i)`` (which is MODEL.md's yaw moment written per point)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .chassis import Chassis

__all__ = ["ContactState", "contact_state", "friction_gain", "generalized_forces",
           "transient_accelerations",
           "body_accelerations", "friction_power", "derivative", "body_velocity",
           "world_velocity"]


@dataclass(frozen=True)
class ContactState:
    """Slips and forces at every contact point, arrays of shape (..., n).

    Attributes
    ----------
    slip : m/s, longitudinal slip ``s_i`` (eq. 2.3)
    lateral : m/s, lateral slip ``v^S_i`` (eq. 2.3)
    speed : m/s, total slip speed ``u_i`` (eq. 2.3)
    gain : N s/m, ``P_i / u_i`` (eq. 2.4, finite at ``u_i = 0``); for the other laws the
        longitudinal gain ``F_i / s_i`` (:mod:`skidsteer.model.tyres`)
    F, S : N, longitudinal and lateral contact forces on the body (eq. 2.5)
    load : N, the normal loads used (None for the paper's static loads ``chassis.load``)
    extra : per-law derivatives for the Jacobian (None for the paper's law)
    """

    slip: np.ndarray
    lateral: np.ndarray
    speed: np.ndarray
    gain: np.ndarray
    F: np.ndarray
    S: np.ndarray
    load: np.ndarray | None = None
    extra: tuple | None = None
    active: np.ndarray | None = None


def friction_gain(chassis: Chassis, speed) -> np.ndarray:
    """``P/u`` of the regularised Coulomb law (eq. 2.4), N s/m, shape (..., n).

    ``P/u = min(C, mu0 W / u) = mu0 W / max(u, mu0 W / C)``: equal to ``C`` up to the
    saturation slip ``mu0 W / C`` and ``mu0 W / u`` beyond it. The second form has no
    0/0 at ``u = 0``.
    """
    muw = chassis.friction * chassis.load
    return muw / np.maximum(speed, muw / chassis.slip_stiffness)


def contact_state(chassis: Chassis, V_F, V_S, yaw_rate, v_left, v_right,
                  accel=None) -> ContactState:
    """Slips and forces at each contact point (eqs. 2.2-2.5).

    Parameters
    ----------
    chassis : Chassis
    V_F, V_S : array_like, m/s
        Forward and lateral velocity of the centre of gravity in the body frame.
    yaw_rate : array_like, rad/s
    v_left, v_right : array_like, m/s
        Circumferential speeds of the left (``v1``) and right (``v2``) side.
    accel : pair of array_like (a_x, a_y), m/s^2, optional
        Body accelerations for the load transfer (default: the steady-motion ones,
        :func:`skidsteer.model.tyres.effective_loads`); ignored without load transfer.
    """
    vf = np.asarray(V_F, dtype=float)[..., None]
    vs = np.asarray(V_S, dtype=float)[..., None]
    r = np.asarray(yaw_rate, dtype=float)[..., None]
    slip = chassis.drive_speed(v_left, v_right) - (vf - chassis.y * r)   # eqs. 2.2, 2.3
    lateral = vs + chassis.x * r                                        # eq. 2.2
    if not chassis.is_coulomb:
        from .tyres import contact_forces, effective_loads

        load, active = effective_loads(chassis, V_F, V_S, yaw_rate, accel)
        speed, gain, F, S, extra = contact_forces(chassis, slip, lateral, load,
                                                  vf - chassis.y * r)
        return ContactState(slip, lateral, speed, gain, F, S, load, extra, active)
    speed = np.hypot(slip, lateral)                                     # eq. 2.3
    gain = friction_gain(chassis, speed)                                # eq. 2.4
    return ContactState(slip, lateral, speed, gain, gain * slip, -gain * lateral)  # eq. 2.5


def transient_accelerations(chassis: Chassis, V_F, V_S, yaw_rate, v_left, v_right,
                            *, tol: float = 1e-12, max_iter: int = 30):
    """The body's actual accelerations ``(a_x, a_y) = (sum F / M, sum S / M)`` (m/s^2)
    with load transfer, where the loads depend on the accelerations they produce.

    In a transient the load transfer follows the actual acceleration of the body, not the
    steady-motion one (``-phi' V_S``, ``phi' V_F``): ``a = G(a)`` with
    ``G(a) = (sum F(W(a)), sum S(W(a))) / M`` and ``W(a) = W0 + T^x a_x + T^y a_y``
    (:mod:`skidsteer.model.loads`). Solved by Newton's method on the 2x2 system from the
    steady-motion accelerations (the solution in a steady state), with
    ``dG/da = (1/M) sum (dF/dW, dS/dW) (T^x, T^y)`` over the points not lifted off.
    Returns ``(a_x, a_y, converged)``, each shape (...); without load transfer the
    steady-motion values and True.
    """
    from .tyres import force_partials

    r = np.asarray(yaw_rate, dtype=float)
    vf, vs = np.asarray(V_F, dtype=float), np.asarray(V_S, dtype=float)
    ax, ay = np.broadcast_arrays(-r * vs, r * vf)
    ax, ay = ax.copy(), ay.copy()
    if not chassis.has_load_transfer:
        return ax, ay, np.ones(ax.shape, dtype=bool)
    m = np.asarray(chassis.mass, dtype=float)
    scale = np.maximum(np.abs(np.asarray(chassis.load).sum(-1)) / m, 1e-300)    # ~ g
    ok = np.zeros(ax.shape, dtype=bool)
    for _ in range(max_iter):
        c = contact_state(chassis, vf, vs, r, v_left, v_right, accel=(ax, ay))
        gx, gy = c.F.sum(-1) / m - ax, c.S.sum(-1) / m - ay
        ok = np.maximum(np.abs(gx), np.abs(gy)) <= tol * scale
        if ok.all():
            break
        _, _, _, _, fw, sw = force_partials(c.slip, c.lateral, c.gain, c.extra)
        tx = np.where(c.active, chassis.transfer_x, 0.0)
        ty = np.where(c.active, chassis.transfer_y, 0.0)
        j00 = (fw * tx).sum(-1) / m - 1.0
        j01 = (fw * ty).sum(-1) / m
        j10 = (sw * tx).sum(-1) / m
        j11 = (sw * ty).sum(-1) / m - 1.0
        det = j00 * j11 - j01 * j10
        det = np.where(np.abs(det) > 1e-300, det, 1e-300)
        ax = ax - (j11 * gx - j01 * gy) / det
        ay = ay - (-j10 * gx + j00 * gy) / det
    return ax, ay, ok


def generalized_forces(chassis: Chassis, V_F, V_S, yaw_rate, v_left, v_right):
    """Sum of forces and yaw moment on the body (right-hand sides of eq. 2.7).

    With load transfer the loads follow the body's actual accelerations
    (:func:`transient_accelerations`; issue 19), so the time simulation's transients do
    not use the steady-motion ones; in a steady state both agree.

    Returns
    -------
    sum_F, sum_S : ndarray, shape (...), N
    moment : ndarray, shape (...), N m  -- ``sum(x_i S_i - y_i F_i)``
    """
    accel = None
    if chassis.has_load_transfer:
        ax, ay, ok = transient_accelerations(chassis, V_F, V_S, yaw_rate, v_left, v_right)
        if not np.all(ok):
            from ..base.errors import SolverError

            raise SolverError("load transfer: the body accelerations did not converge at "
                              f"{int(np.count_nonzero(~ok))} points (loads depend on the "
                              "accelerations they produce)")
        accel = (ax, ay)
    c = contact_state(chassis, V_F, V_S, yaw_rate, v_left, v_right, accel=accel)
    return (c.F.sum(axis=-1), c.S.sum(axis=-1),
            (chassis.x * c.S - chassis.y * c.F).sum(axis=-1))


def body_accelerations(chassis: Chassis, V_F, V_S, yaw_rate, v_left, v_right):
    """Time derivatives ``(V_F', V_S', phi'')`` of the body-frame velocities (eq. 2.7).

    Units m/s^2, m/s^2, rad/s^2; shape (...).
    """
    fx, fy, mz = generalized_forces(chassis, V_F, V_S, yaw_rate, v_left, v_right)
    r = np.asarray(yaw_rate, dtype=float)
    return (fx / chassis.mass + r * V_S,       # M (V_F' - phi' V_S) = sum F
            fy / chassis.mass - r * V_F,       # M (V_S' + phi' V_F) = sum S
            mz / chassis.yaw_inertia)          # J phi'' = yaw moment


def friction_power(chassis: Chassis, V_F, V_S, yaw_rate, v_left, v_right) -> np.ndarray:
    """Power of the contact forces on the slipping wheels, W, shape (...); never positive.

    The wheel surface slides over the ground at ``(-s_i, v^S_i)``; the ground pushes back
    with ``(F_i, S_i)``, so the power is ``sum(-F_i s_i + S_i v^S_i) = -sum(P_i u_i) <= 0``
    (for the other tyre laws ``-sum k_i (s_i^2 + rho_i (v^S_i)^2) <= 0``).
    """
    c = contact_state(chassis, V_F, V_S, yaw_rate, v_left, v_right)
    return (-c.F * c.slip + c.S * c.lateral).sum(axis=-1)


def body_velocity(yaw, x_dot, y_dot):
    """World-frame velocity to body frame (eq. 2.1): returns ``(V_F, V_S)``, m/s."""
    c, s = np.cos(yaw), np.sin(yaw)
    return x_dot * c + y_dot * s, -x_dot * s + y_dot * c


def world_velocity(yaw, V_F, V_S):
    """Body-frame velocity to world frame (MODEL.md section 1): returns ``(x', y')``, m/s."""
    c, s = np.cos(yaw), np.sin(yaw)
    return V_F * c - V_S * s, V_F * s + V_S * c


def derivative(t, state, chassis: Chassis, inputs):
    """Right-hand side of the world-frame equations of motion (eq. 2.6), for ``solve_ivp``.

    Parameters
    ----------
    t : float, s
    state : array_like, shape (6,) or (6, k)
        ``[x, y, phi, x', y', phi']``: world pose of the centre of gravity (m, m, rad) and
        its rates (m/s, m/s, rad/s). A (6, k) array is accepted, so this works with
        ``solve_ivp(..., vectorized=True)``.
    chassis : Chassis
    inputs : callable
        ``inputs(t) -> (v1, v2)``, side speeds in m/s (see :func:`skidsteer.as_inputs`).

    Returns
    -------
    ndarray, same shape as ``state``: ``[x', y', phi', x'', y'', phi'']``.

    Examples
    --------
    >>> from scipy.integrate import solve_ivp
    >>> import skidsteer as ss
    >>> ch = ss.Robot.preset("utar").chassis()
    >>> sol = solve_ivp(ss.derivative, (0, 2), [0, 0, 0, 0, 0, 0], method="LSODA",
    ...                 args=(ch, ss.as_inputs((0.12, 0.0))), rtol=1e-8, atol=1e-10)
    >>> round(float(sol.y[5, -1]), 3)     # yaw rate of the paper's experiment 2, rad/s
    -0.149
    """
    x_dot, y_dot, r = state[3], state[4], state[5]
    phi = state[2]
    v1, v2 = inputs(t)
    vf, vs = body_velocity(phi, x_dot, y_dot)                                 # eq. 2.1
    fx, fy, mz = generalized_forces(chassis, vf, vs, r, v1, v2)               # eqs. 2.2-2.5
    ax, ay = world_velocity(phi, fx / chassis.mass, fy / chassis.mass)        # eq. 2.6
    return np.stack([x_dot, y_dot, r, ax, ay, mz / chassis.yaw_inertia])
