"""Eq. 3.1's exact Jacobian for the tyre laws of :mod:`skidsteer.model.tyres` and for load
transfer; :func:`skidsteer.solve.equations.steady_jacobian` hands such chassis here.

The slips move with the twist as for the paper's law (``ds = -dV_F + y dr``,
``dv^S = dV_S + x dr``, eqs. 2.2, 2.3); with load transfer the loads move too,
``W_i = W0_i + T^x_i (-r V_S) + T^y_i (r V_F)``, so
``dW/dV_F = T^y r``, ``dW/dV_S = -T^x r``, ``dW/dr = -T^x V_S + T^y V_F`` (zero where a
load is floored), and each force gains ``(dF/dW) dW``.
"""

from __future__ import annotations

import numpy as np

from ..model.chassis import Chassis
from ..model.dynamics import ContactState, contact_state
from ..model.tyres import force_partials

__all__ = ["steady_jacobian_tyres", "contact_partials_tyres", "dynamic_jacobian_tyres"]


def contact_partials_tyres(chassis: Chassis, c: ContactState):
    """``(dF/ds, dF/dv^S, dS/ds, dS/dv^S)`` of the chassis's law, shape (..., n), N s/m."""
    return force_partials(c.slip, c.lateral, c.gain, c.extra)[:4]


def steady_jacobian_tyres(chassis: Chassis, V_F, V_S, yaw_rate, v1, v2):
    """Residuals of eq. 3.1 and their exact Jacobian, as
    :func:`skidsteer.solve.equations.steady_jacobian`: ``(R, J)``, (..., 3), (..., 3, 3)."""
    c = contact_state(chassis, V_F, V_S, yaw_rate, v1, v2)
    x, y = chassis.x, chassis.y
    fs, fl, ss_, sl, fw, sw = force_partials(c.slip, c.lateral, c.gain, c.extra)
    vf, vs, r = (np.asarray(a, dtype=float) for a in (V_F, V_S, yaw_rate))
    act = c.active
    tx = np.where(act, chassis.transfer_x, 0.0)
    ty = np.where(act, chassis.transfer_y, 0.0)
    dW = (ty * r[..., None], -tx * r[..., None], -tx * vs[..., None] + ty * vf[..., None])
    ds = (-1.0, 0.0, y)
    dl = (0.0, 1.0, x)
    dF = [fs * ds[j] + fl * dl[j] + fw * dW[j] for j in range(3)]
    dS = [ss_ * ds[j] + sl * dl[j] + sw * dW[j] for j in range(3)]
    m = np.asarray(chassis.mass)
    rows = ((c.F.sum(-1) + m * r * vs, c.S.sum(-1) - m * r * vf, (x * c.S - y * c.F).sum(-1)),
            (dF[0].sum(-1), dF[1].sum(-1) + m * r, dF[2].sum(-1) + m * vs),
            (dS[0].sum(-1) - m * r, dS[1].sum(-1), dS[2].sum(-1) - m * vf),
            tuple((x * dS[j] - y * dF[j]).sum(-1) for j in range(3)))
    return _assemble(rows)


def _assemble(rows):
    """``(R, J)`` from ``rows``: the three residuals, then the Jacobian's three rows, each
    a triple of arrays that broadcast to one shape (filled in place: no stacking)."""
    shape = np.broadcast_shapes(*(np.shape(e) for row in rows for e in row))
    R = np.empty(shape + (3,))
    J = np.empty(shape + (3, 3))
    for j, e in enumerate(rows[0]):
        R[..., j] = e
    for i, row in enumerate(rows[1:]):
        for j, e in enumerate(row):
            J[..., i, j] = e
    return R, J


def dynamic_jacobian_tyres(chassis: Chassis, V_F, V_S, yaw_rate, v1, v2):
    """The right-hand side of eq. 2.7 with load transfer following the actual
    accelerations, times ``D = diag(M, M, J)``, and its exact Jacobian: ``(R, J, ok)``,
    shapes (..., 3), (..., 3, 3) and (...) bool (the accelerations converged).

    ``R = (sum F + M r V_S, sum S - M r V_F, moment)`` with every force at the loads
    ``W(a) = W0 + T^x a_x + T^y a_y`` of the actual accelerations ``a = (sum F, sum S) / M``
    (:func:`skidsteer.model.dynamics.transient_accelerations`), so ``D^-1 R`` is the
    ``(V_F', V_S', phi'')`` of :func:`skidsteer.model.dynamics.body_accelerations`.
    Differentiating the fixed point ``f = f_W(q, W(f / M))`` of ``f = (sum F, sum S)``:
    with ``P_q`` (3x3) the partials of ``(sum F, sum S, moment)`` by ``q = (V_F, V_S, r)``
    at fixed loads and ``P_a`` (3x2) those by ``a`` through the loads
    (``sum (dF/dW, dS/dW, x dS/dW - y dF/dW) T^j`` over the points not lifted off),
    ``(I - P_a[:2] / M) df/dq = P_q[:2]`` and ``d moment/dq = P_q[2] + P_a[2] df/dq / M``.
    In a steady state ``R`` is eq. 3.1's residual (zero at the same roots), but ``J``
    differs from :func:`steady_jacobian_tyres`, whose loads move with the steady-motion
    accelerations ``(-r V_S, r V_F)``. Points whose accelerations did not converge are NaN
    and ``ok`` False.
    """
    from ..model.dynamics import transient_accelerations

    vf, vs, r = (np.asarray(a, dtype=float) for a in (V_F, V_S, yaw_rate))
    ax, ay, ok = transient_accelerations(chassis, vf, vs, r, v1, v2)
    c = contact_state(chassis, vf, vs, r, v1, v2, accel=(ax, ay))
    x, y = chassis.x, chassis.y
    fs, fl, ss_, sl, fw, sw = force_partials(c.slip, c.lateral, c.gain, c.extra)
    m = np.asarray(chassis.mass, dtype=float)
    act = c.active
    tx = np.where(act, chassis.transfer_x, 0.0)
    ty = np.where(act, chassis.transfer_y, 0.0)
    ds = (-1.0, 0.0, y)                                      # eqs. 2.2, 2.3
    dl = (0.0, 1.0, x)
    # partials at fixed loads, P_q (rows sum F, sum S, moment; columns V_F, V_S, r)
    pF = [(fs * ds[j] + fl * dl[j]).sum(-1) for j in range(3)]
    pS = [(ss_ * ds[j] + sl * dl[j]).sum(-1) for j in range(3)]
    pM = [(x * (ss_ * ds[j] + sl * dl[j]) - y * (fs * ds[j] + fl * dl[j])).sum(-1)
          for j in range(3)]
    # partials by the accelerations through the loads, P_a (columns a_x, a_y)
    aF = [(fw * t).sum(-1) for t in (tx, ty)]
    aS = [(sw * t).sum(-1) for t in (tx, ty)]
    aM = [((x * sw - y * fw) * t).sum(-1) for t in (tx, ty)]
    # (I - P_a[:2] / M) df/dq = P_q[:2], by Cramer's rule
    b00, b01 = 1.0 - aF[0] / m, -aF[1] / m
    b10, b11 = -aS[0] / m, 1.0 - aS[1] / m
    det = b00 * b11 - b01 * b10
    dF = [(b11 * pF[j] - b01 * pS[j]) / det for j in range(3)]
    dS = [(-b10 * pF[j] + b00 * pS[j]) / det for j in range(3)]
    dM = [pM[j] + (aM[0] * dF[j] + aM[1] * dS[j]) / m for j in range(3)]
    R, J = _assemble(((c.F.sum(-1) + m * r * vs, c.S.sum(-1) - m * r * vf,
                       (x * c.S - y * c.F).sum(-1)),
                      (dF[0], dF[1] + m * r, dF[2] + m * vs),
                      (dS[0] - m * r, dS[1], dS[2] - m * vf), tuple(dM)))
    okb = np.broadcast_to(ok, R.shape[:-1])
    R = np.where(okb[..., None], R, np.nan)
    J = np.where(okb[..., None, None], J, np.nan)
    return R, J, okb
