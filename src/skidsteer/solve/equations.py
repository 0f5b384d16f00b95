"""The steady-state equations (eq. 3.1): residuals, their exact Jacobian, and scales.

With all derivatives of the body-frame equations of motion (eq. 2.7) zero:
    sum F_i = -M phi' V_S,   sum S_i = M phi' V_F,   sum (x_i S_i - y_i F_i) = 0.
Pure, vectorised functions over a :class:`~skidsteer.model.chassis.Chassis` and batches of
side speeds; used by the steady solver, its compiled kernel and the inverse model.
"""

from __future__ import annotations

import numpy as np

from ..model.chassis import Chassis
from ..model.dynamics import contact_state

__all__ = ["steady_residual", "steady_jacobian", "dynamic_jacobian", "contact_partials"]


def steady_residual(chassis: Chassis, V_F, V_S, yaw_rate, v1, v2):
    """Residuals of eq. 3.1, in N, N, N m: ``(sum F + M r V_S, sum S - M r V_F, moment)``."""
    c = contact_state(chassis, V_F, V_S, yaw_rate, v1, v2)
    m, r = chassis.mass, np.asarray(yaw_rate)
    return (c.F.sum(-1) + m * r * V_S,
            c.S.sum(-1) - m * r * V_F,
            (chassis.x * c.S - chassis.y * c.F).sum(-1))


def contact_partials(chassis: Chassis, c):
    """Per-point partial derivatives of the contact forces with respect to the slips.

    Parameters
    ----------
    chassis : Chassis
    c : ContactState from :func:`~skidsteer.model.dynamics.contact_state`

    Returns
    -------
    (dF/ds, dF/dv^S, dS/ds, dS/dv^S) : arrays of shape (..., n), N s/m
        With ``k = P/u`` and ``g = (dk/du)/u`` (0 unsaturated, ``-k/u^2`` saturated,
        eq. 2.4): ``dF/ds = k + g s^2``, ``dF/dv^S = g s v^S``, ``dS/ds = -g s v^S``,
        ``dS/dv^S = -(k + g (v^S)^2)`` (eq. 2.5). The slip ``s_i = v_i - (V_F - y_i r)``
        (eqs. 2.2, 2.3) has ``ds_i/dv_i = 1``, which is what the inverse model uses.
        Other tyre laws: :mod:`skidsteer.solve.tyre_equations`.
    """
    if not chassis.is_coulomb:
        from .tyre_equations import contact_partials_tyres

        return contact_partials_tyres(chassis, c)
    muw = chassis.friction * chassis.load
    sat = c.speed * chassis.slip_stiffness > muw
    u = np.where(sat, c.speed, 1.0)
    g = np.where(sat, -c.gain / (u * u), 0.0)
    s, l, k = c.slip, c.lateral, c.gain
    return k + g * s * s, g * s * l, -g * s * l, -(k + g * l * l)


def steady_jacobian(chassis: Chassis, V_F, V_S, yaw_rate, v1, v2):
    """Residuals and their exact Jacobian with respect to ``(V_F, V_S, yaw_rate)``.

    Returns ``(R, J)`` with shapes (..., 3) and (..., 3, 3). Per contact point, with
    ``k = P/u`` and ``g = (dk/du)/u`` (0 unsaturated, ``-k/u^2`` saturated, eq. 2.4):
    ``dF/ds = k + g s^2``, ``dF/dv^S = g s v^S``, ``dS/ds = -g s v^S``,
    ``dS/dv^S = -(k + g (v^S)^2)``, and ``ds = -dV_F + y dr``, ``dv^S = dV_S + x dr``
    (eqs. 2.2, 2.3). Other tyre laws and load transfer: :mod:`skidsteer.solve.tyre_equations`.
    """
    if not chassis.is_coulomb:
        from .tyre_equations import steady_jacobian_tyres

        return steady_jacobian_tyres(chassis, V_F, V_S, yaw_rate, v1, v2)
    c = contact_state(chassis, V_F, V_S, yaw_rate, v1, v2)
    x, y = chassis.x, chassis.y
    fs, fl, ss_, sl = contact_partials(chassis, c)
    # derivatives of F and S with respect to (V_F, V_S, r), and of the moment
    dF = (-fs, fl, fs * y + fl * x)
    dS = (-ss_, sl, ss_ * y + sl * x)
    m = np.asarray(chassis.mass)
    vf, vs, r = (np.asarray(a, dtype=float) for a in (V_F, V_S, yaw_rate))
    # every sum over the contact points in one reduction (each the same sequential sum
    # as summing the terms one by one)
    terms = (c.F, c.S, x * c.S - y * c.F, *dF, *dS, *(x * dS[j] - y * dF[j]
                                                       for j in range(3)))
    sums = np.stack(terms, axis=-2).sum(-1)     # (..., 12); all terms have one shape
    shape = sums.shape[:-1]
    R = np.empty(shape + (3,))
    R[..., 0] = sums[..., 0] + m * r * vs
    R[..., 1] = sums[..., 1] - m * r * vf
    R[..., 2] = sums[..., 2]
    J = np.empty(shape + (3, 3))
    J[...] = sums[..., 3:].reshape(sums.shape[:-1] + (3, 3))
    J[..., 0, 1] += m * r
    J[..., 0, 2] += m * vs
    J[..., 1, 0] -= m * r
    J[..., 1, 2] -= m * vf
    return R, J


def dynamic_jacobian(chassis: Chassis, V_F, V_S, yaw_rate, v1, v2):
    """``D q'`` of the equations of motion (eq. 2.7, ``D = diag(M, M, J)``) and its exact
    Jacobian with respect to ``(V_F, V_S, yaw_rate)``: ``(R, J)``, (..., 3), (..., 3, 3);
    the linearisation ``A = D^-1 J`` of the dynamics that the time simulation integrates.

    Without load transfer this is :func:`steady_jacobian` itself (eq. 2.7's right-hand
    side is eq. 3.1's residual at every state). With load transfer the loads follow the
    body's actual accelerations, an algebraic loop solved and differentiated by
    :func:`skidsteer.solve.tyre_equations.dynamic_jacobian_tyres` (MODEL.md notes, "Load
    transfer in transients"); ``R`` is then eq. 3.1's residual only in a steady state.
    Points where the loop did not converge are NaN.
    """
    if not chassis.has_load_transfer:
        return steady_jacobian(chassis, V_F, V_S, yaw_rate, v1, v2)
    from .tyre_equations import dynamic_jacobian_tyres

    R, J, _ok = dynamic_jacobian_tyres(chassis, V_F, V_S, yaw_rate, v1, v2)
    return R, J
