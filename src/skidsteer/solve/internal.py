"""Helpers shared by the solvers of this layer and the ones above (internal: not part of the
public API, no compatibility promise). They live here so that no module imports another
module's private names.

- :func:`scales`, :func:`scaled`: the residual scales of eq. 3.1 (``M g`` N, ``M g L`` N m)
  and a residual in them;  :func:`solve3`: batched 3 x 3 linear systems (Newton steps);
- :func:`take_robots`, :func:`broadcast_flat`: fleets of robots as flat fleets;
- :func:`initial_state`, :func:`body_rhs`: the state from which, and the derivative with
  which, the integrators of :mod:`skidsteer.solve.simulate` run;
- :func:`held_inputs`: side speeds held over sample intervals (the compiled integrators).
"""

from __future__ import annotations

import numpy as np

from ..base.errors import check_body_state
from ..model.chassis import POINT_FIELDS, Chassis
from ..model.dynamics import body_accelerations, world_velocity

__all__ = ["scales", "scaled", "solve3", "take_robots", "broadcast_flat", "initial_state",
           "body_rhs", "held_inputs"]


def scales(chassis: Chassis):
    """Force scale ``M g`` (N, from the loads) and moment scale ``M g L`` (N m), ``L`` the
    RMS contact-point radius (m)."""
    weight = chassis.load.sum(axis=-1)
    radius = np.sqrt(np.mean(chassis.x ** 2 + chassis.y ** 2, axis=-1))
    return weight, weight * radius


def scaled(R, fscale, mscale):
    """Max-norm of residuals ``R`` (..., 3) of eq. 3.1 (N, N, N m) in the scales
    :func:`scales` returns: dimensionless."""
    return np.maximum(np.maximum(np.abs(R[..., 0]), np.abs(R[..., 1])) / fscale,
                      np.abs(R[..., 2]) / mscale)


def solve3(A, b):
    """Solve batched 3x3 systems by Cramer's rule; returns (x, ok) with ok = nonsingular."""
    a = A
    c00 = a[..., 1, 1] * a[..., 2, 2] - a[..., 1, 2] * a[..., 2, 1]
    c01 = a[..., 1, 2] * a[..., 2, 0] - a[..., 1, 0] * a[..., 2, 2]
    c02 = a[..., 1, 0] * a[..., 2, 1] - a[..., 1, 1] * a[..., 2, 0]
    det = a[..., 0, 0] * c00 + a[..., 0, 1] * c01 + a[..., 0, 2] * c02
    scale = np.abs(A).max(axis=(-1, -2)) ** 3
    ok = np.abs(det) > 1e-14 * scale
    inv = np.empty_like(A)
    inv[..., 0, 0], inv[..., 1, 0], inv[..., 2, 0] = c00, c01, c02
    inv[..., 0, 1] = a[..., 0, 2] * a[..., 2, 1] - a[..., 0, 1] * a[..., 2, 2]
    inv[..., 1, 1] = a[..., 0, 0] * a[..., 2, 2] - a[..., 0, 2] * a[..., 2, 0]
    inv[..., 2, 1] = a[..., 0, 1] * a[..., 2, 0] - a[..., 0, 0] * a[..., 2, 1]
    inv[..., 0, 2] = a[..., 0, 1] * a[..., 1, 2] - a[..., 0, 2] * a[..., 1, 1]
    inv[..., 1, 2] = a[..., 0, 2] * a[..., 1, 0] - a[..., 0, 0] * a[..., 1, 2]
    inv[..., 2, 2] = a[..., 0, 0] * a[..., 1, 1] - a[..., 0, 1] * a[..., 1, 0]
    safe = np.where(ok, det, 1.0)
    xsol = np.einsum("...ij,...j->...i", inv, b) / safe[..., None]
    return np.where(ok[..., None], xsol, 0.0), ok


def take_robots(chassis: Chassis, idx):
    """Robots ``idx`` of a flat fleet (one robot is returned as it is)."""
    if chassis.batch_shape == ():
        return chassis
    return chassis.with_arrays(mass=chassis.mass[idx], yaw_inertia=chassis.yaw_inertia[idx],
                               **{k: getattr(chassis, k)[idx] for k in POINT_FIELDS})


def broadcast_flat(chassis: Chassis, shape) -> Chassis:
    """One robot as it is; a fleet broadcast to the points' shape, as a flat fleet."""
    if chassis.batch_shape == ():
        return chassis
    n = chassis.n_points
    kw: dict[str, np.ndarray] = {
        k: np.broadcast_to(getattr(chassis, k), tuple(shape) + (n,)).reshape(-1, n)
        for k in POINT_FIELDS}
    kw.update({k: np.broadcast_to(getattr(chassis, k), tuple(shape)).reshape(-1)
               for k in ("mass", "yaw_inertia")})
    return chassis.with_arrays(**kw)


def initial_state(state0, batch_shape):
    """The body-frame state (6, *batch_shape) to start from: rest, or ``state0`` checked
    (m, m, rad, m/s, m/s, rad/s) and broadcast."""
    if state0 is None:
        return np.zeros((6,) + tuple(batch_shape))
    s = check_body_state("state0", state0)     # the speed limits of the robot file
    return np.broadcast_to(s.reshape(s.shape + (1,) * (1 + len(batch_shape) - s.ndim)),
                           (6,) + tuple(batch_shape)).copy()


def body_rhs(chassis, s, v1, v2):
    """Body-frame state derivative: pose rates (section 1) and eq. 2.7."""
    xd, yd = world_velocity(s[2], s[3], s[4])
    a_f, a_s, a_r = body_accelerations(chassis, s[3], s[4], s[5], v1, v2)
    return np.stack([xd, yd, s[5], a_f, a_s, a_r])


def held_inputs(inp, t_out, hsub, batch):
    """Side speeds (m/s) held over each sample interval, arrays (T-1, *batch)."""
    from ..model.inputs import Schedule

    T = t_out.size
    a = t_out[:-1]
    if isinstance(inp, Schedule):
        # one value per interval: shape (T-1, *row); rows align with the batch's last axes
        v1, v2 = (np.asarray(v, dtype=float) for v in inp(a + 0.5 * hsub))
        pad = (1,) * (len(batch) - (v1.ndim - 1))
        v1 = v1.reshape((T - 1,) + pad + v1.shape[1:])
        v2 = v2.reshape((T - 1,) + pad + v2.shape[1:])
    else:
        v1, v2 = (np.asarray(v, dtype=float) for v in inp(0.0))
    return np.broadcast_to(v1, (T - 1,) + batch), np.broadcast_to(v2, (T - 1,) + batch)
