"""Kinematic models and exact pose integration (MODEL.md sections 1 and 3).

A kinematic model maps side speeds ``(v1, v2)`` to a body twist ``(V_F, V_S, phi')``.
:class:`DiffDrive` is the ideal differential drive (eq. 1.1); the quasi-kinematic model
(:class:`~skidsteer.kinematic.qkmap.SteadyStateMap`) has the same ``twist`` method. Both integrate
the pose with :func:`integrate_twist`, which is exact for a twist held constant over a
step: the robot moves on an arc, not along an Euler chord.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base.errors import InputError, check_finite, check_speeds
from ..model.inputs import FunctionInput, as_inputs

__all__ = ["DiffDrive", "integrate_twist", "kinematic_simulate"]


@dataclass(frozen=True)
class DiffDrive:
    """Ideal differential drive (eq. 1.1) of track ``track`` (m), times ``multiplier``.

    ``V_F = (v1 + v2)/2``, ``V_S = 0``, ``phi' = (v2 - v1)/(multiplier * track)``; the
    multiplier is ROS ``diff_drive_controller``'s ``wheel_separation_multiplier`` (1 for
    the ideal model).
    """

    track: float
    multiplier: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "track", check_finite("track", self.track, positive=True))
        object.__setattr__(self, "multiplier",
                           check_finite("multiplier", self.multiplier, positive=True))

    def twist(self, v1, v2):
        """``(V_F, V_S, yaw_rate)`` in m/s, m/s, rad/s for side speeds ``v1, v2`` (m/s)."""
        v1 = check_speeds("v1", v1)
        v2 = check_speeds("v2", v2)
        return (v1 + v2) / 2, np.zeros(np.broadcast_shapes(v1.shape, v2.shape)), \
            (v2 - v1) / (self.multiplier * self.track)

    def inverse(self, V_F, yaw_rate):
        """Side speeds ``(v1, v2)``, m/s, that give forward speed ``V_F`` (m/s) and yaw rate
        ``yaw_rate`` (rad/s)."""
        half = 0.5 * self.multiplier * self.track * _finite("yaw_rate", yaw_rate)
        V_F = check_speeds("V_F", V_F)
        return V_F - half, V_F + half


def integrate_twist(pose, twist, dt):
    """Pose after holding a body twist for ``dt`` seconds, exactly (an arc).

    Parameters
    ----------
    pose : tuple (x, y, yaw) of arrays, m, m, rad
    twist : tuple (V_F, V_S, yaw_rate) of arrays, m/s, m/s, rad/s
    dt : float or array, s

    With ``theta = yaw_rate dt`` the body-frame displacement is
    ``dt * (V_F sinc(theta) - V_S theta/2 sinc^2(theta/2),
    V_F theta/2 sinc^2(theta/2) + V_S sinc(theta))``, with ``sinc(z) = sin(z)/z``; finite
    and exact at ``theta = 0`` (a straight line).
    """
    x, y, yaw = _triple("pose", pose)
    vf, vs, r = _triple("twist", twist)
    dt = _finite("dt", dt)
    return _arc(x, y, yaw, vf, vs, r, dt)


def _finite(name, value):
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(name, "must be numbers", value) from None
    if not np.all(np.isfinite(a)):
        raise InputError(name, "must be finite (no NaN or inf)")
    return a


def _triple(name, value):
    try:
        a, b, c = value
    except (TypeError, ValueError):
        raise InputError(name, "must be a triple of arrays", type(value).__name__) from None
    return tuple(_finite(f"{name}[{i}]", v) for i, v in enumerate((a, b, c)))


def _arc(x, y, yaw, vf, vs, r, dt):
    """Exact arc of :func:`integrate_twist`, unchecked (its inputs are already checked)."""
    theta = r * dt
    a = np.sinc(theta / np.pi)                            # sin(theta)/theta
    b = 0.5 * theta * np.sinc(theta / (2 * np.pi)) ** 2    # (1 - cos(theta))/theta
    dx_b = dt * (vf * a - vs * b)
    dy_b = dt * (vf * b + vs * a)
    c, s = np.cos(yaw), np.sin(yaw)
    return x + c * dx_b - s * dy_b, y + s * dx_b + c * dy_b, yaw + theta


def kinematic_simulate(model, inputs, duration: float, *, dt: float = 0.01, pose0=(0, 0, 0)):
    """Integrate the pose of a kinematic model under side-speed inputs.

    Parameters
    ----------
    model : object with ``twist(v1, v2) -> (V_F, V_S, yaw_rate)``
        :class:`DiffDrive` or :class:`~skidsteer.kinematic.qkmap.SteadyStateMap`.
    inputs : pair (v1, v2), Schedule or callable; m/s
        Held constant over each step (value at the step's midpoint); a Schedule's
        breakpoints are added to the steps, so a schedule is followed exactly.
    duration, dt : float, s
    pose0 : (x, y, yaw), m, m, rad

    Returns
    -------
    :class:`~skidsteer.solve.simulate.Trajectory` (sampled at every step).
    """
    from ..solve.trajectory import Trajectory, time_grid

    inp = as_inputs(inputs)
    duration = check_finite("duration", duration, positive=True)
    dt = check_finite("dt", dt, positive=True)
    if not callable(getattr(model, "twist", None)):
        raise InputError("model", "must have a method twist(v1, v2)", type(model).__name__)
    pose0 = _triple("pose0", pose0)
    t = time_grid(duration, min(dt, duration), inp.breakpoints)
    mid = 0.5 * (t[:-1] + t[1:])
    if isinstance(inp, FunctionInput):
        pairs = [inp(m) for m in mid]
        v1 = np.array([p[0] for p in pairs], dtype=float)
        v2 = np.array([p[1] for p in pairs], dtype=float)
    else:   # Constant or Schedule: evaluated at all midpoints at once
        batch = np.broadcast_shapes(*map(np.shape, inp(t[-1])))
        v1, v2 = (np.broadcast_to(v, mid.shape + batch) for v in inp(mid))
    vf, vs, r = model.twist(v1, v2)
    n = t.size
    xs = np.empty((n,) + np.shape(vf)[1:])
    ys, yaws = np.empty_like(xs), np.empty_like(xs)
    pose = tuple(np.broadcast_to(np.asarray(p, dtype=float), xs.shape[1:]) for p in pose0)
    xs[0], ys[0], yaws[0] = pose
    steps = np.diff(t)
    for k in range(n - 1):
        h = steps[k].reshape((1,) * (xs.ndim - 1)) if xs.ndim > 1 else steps[k]
        pose = _arc(*pose, vf[k], vs[k], r[k], h)
        xs[k + 1], ys[k + 1], yaws[k + 1] = pose

    def pad(a):
        return np.concatenate([a, a[-1:]], axis=0)

    return Trajectory(t=t, x=xs, y=ys, yaw=yaws, V_F=pad(vf), V_S=pad(vs), yaw_rate=pad(r),
                      v1=pad(np.asarray(v1, float)), v2=pad(np.asarray(v2, float)),
                      integrator="exact-arc", model=type(model).__name__)
