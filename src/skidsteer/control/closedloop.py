"""Closed-loop simulation: a controller drives the dynamic model at a fixed control rate.

Every ``1 / control_rate`` seconds the controller callback ``controller(t, measurement)``
receives a :class:`Measurement` (the true state of the dynamic model, or, if an odometry
model is given, the odometry estimate from the measured side speeds) and returns the
commanded side speeds ``(v1, v2)`` in m/s. Between two control instants the command is
held and the plant, the dynamic model of MODEL.md section 2, is integrated with
fixed-step RK4 in the body frame (:func:`~skidsteer.solve.simulate.rk4_step`).

Actuators, both optional:

- wheel-speed limit: commands beyond ``+-wheel_speed_limit`` are clipped to it, and every
  clipped control step is recorded in ``saturated`` (never hidden);
- motor lag: each side's actual speed follows ``tau dv/dt = v_cmd - v``, integrated exactly
  (``v(t) = v_cmd + (v0 - v_cmd) exp(-t/tau)``); the plant sees, over each RK4 step, the
  exact mean of the actual speed over that step.

Measured side speeds are encoder averages: the exact mean of the actual side speed over the
last control period (distance turned / period). The odometry estimate integrates these with
the chosen kinematic model (:class:`~skidsteer.kinematic.odometry.Odometer`, exact arcs).

The simulation is deterministic: the same arguments give bit-identical results.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.errors import InputError, check_finite

__all__ = ["Measurement", "ClosedLoopResult", "simulate_closed_loop", "simulate_closed_loops"]

#: Largest number of control steps of one run (the result arrays are allocated up front).
_MAX_CONTROL_STEPS = 2_000_000


@dataclass(frozen=True)
class Measurement:
    """What the controller sees at time ``t`` (s).

    Attributes
    ----------
    t : s
    x, y : m, COG position (world frame);  yaw : rad (not wrapped)
    V_F, V_S : m/s, body-frame velocity of the COG;  yaw_rate : rad/s
        With odometry feedback: the model's twist at the measured side speeds.
    v1, v2 : m/s, measured side speeds (encoder averages over the last control period;
        the initial actual speeds at ``t = 0``)
    source : ``"true"`` (state of the dynamic model) or ``"odometry"``
    """

    t: float
    x: float
    y: float
    yaw: float
    V_F: float
    V_S: float
    yaw_rate: float
    v1: float
    v2: float
    source: str


@dataclass(frozen=True)
class ClosedLoopResult:
    """A closed-loop run sampled at the ``K + 1`` control instants (and the end).

    Attributes
    ----------
    t : ndarray (K+1,), s
    x, y, yaw : ndarray (K+1,), m, m, rad, true pose of the COG (dynamic model)
    V_F, V_S, yaw_rate : ndarray (K+1,), m/s, m/s, rad/s, true body twist
    est_x, est_y, est_yaw : ndarray (K+1,) or None, odometry estimate (None without an
        odometry model)
    v1_cmd, v2_cmd : ndarray (K,), m/s, speeds the controller asked for at ``t[k]``
    v1_applied, v2_applied : ndarray (K,), m/s, after the wheel-speed limit
    v1, v2 : ndarray (K+1,), m/s, actual side speeds (motor output) at ``t``
    v1_measured, v2_measured : ndarray (K,), m/s, encoder averages over each period
    saturated : ndarray (K,) of bool, the limit clipped the command of that period
    feedback : ``"true"`` or ``"odometry"``
    success : bool; message : str (the state became non-finite, or "ok")
    control_rate : Hz, the controller's rate;  dt_max : s, the largest RK4 step
    motor_time_constant : s, the motors' lag (0: none);  wheel_speed_limit : m/s or None
    odometry_model : the odometry model's class name (None without one)
    odometry_outside_map : the odometry updates whose measured speeds lay outside a
        SteadyStateMap's grid (the map held its edge value there)
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    V_F: np.ndarray
    V_S: np.ndarray
    yaw_rate: np.ndarray
    est_x: np.ndarray | None
    est_y: np.ndarray | None
    est_yaw: np.ndarray | None
    v1_cmd: np.ndarray
    v2_cmd: np.ndarray
    v1_applied: np.ndarray
    v2_applied: np.ndarray
    v1: np.ndarray
    v2: np.ndarray
    v1_measured: np.ndarray
    v2_measured: np.ndarray
    saturated: np.ndarray
    feedback: str
    success: bool = True
    message: str = "ok"
    control_rate: float = math.nan
    dt_max: float = math.nan
    motor_time_constant: float = 0.0
    wheel_speed_limit: float | None = None
    odometry_model: str | None = None
    odometry_outside_map: int = 0

    @property
    def n_saturated(self) -> int:
        """Number of control periods whose command the wheel-speed limit clipped."""
        return int(np.count_nonzero(self.saturated))

    @property
    def distance(self) -> float:
        """Length of the true COG path, m."""
        return float(np.sum(np.hypot(np.diff(self.x), np.diff(self.y))))

    @property
    def odometry_error(self) -> np.ndarray | None:
        """``|estimate - truth|`` of the COG position at ``t``, m (None without odometry)."""
        if self.est_x is None:
            return None
        return np.hypot(self.est_x - self.x, self.est_y - self.y)


def _pair(name, value):
    try:
        a, b = value
        a, b = float(a), float(b)
    except (TypeError, ValueError):
        raise InputError(name, "must be a pair of numbers (v1, v2) in m/s", value) from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise InputError(name, "must be finite", (a, b))
    return a, b


def simulate_closed_loop(robot, controller, duration: float, *, control_rate: float = 50.0,
                         state0=None, wheel_speed_limit: float | None = None,
                         motor_time_constant: float | None = None, odometry_model=None,
                         pose0_estimate=None, wheel_speeds0=(0.0, 0.0),
                         dt: float | None = None) -> ClosedLoopResult:
    """Run a controller in closed loop with the dynamic model as the plant.

    Parameters
    ----------
    robot : Robot, preset name, TOML path or Chassis (one robot)
    controller : callable ``controller(t, measurement) -> (v1_cmd, v2_cmd)``
        Called at ``t = 0, 1/control_rate, ...`` (s) with a :class:`Measurement`; returns
        side speeds in m/s. A non-finite command raises :class:`InputError`.
    duration : float, s
    control_rate : float, Hz
    state0 : array_like (6,), optional
        Initial body-frame state ``[x, y, yaw, V_F, V_S, yaw_rate]`` (m, m, rad, m/s, m/s,
        rad/s); default at rest at the origin.
    wheel_speed_limit : float, m/s, optional
        Commands are clipped to ``[-limit, limit]``; clipped periods are in ``saturated``.
    motor_time_constant : float, s, optional
        First-order lag ``tau`` of each side's motor; default none (actual = command).
    odometry_model : DiffDrive or SteadyStateMap, optional
        If given, the controller receives the odometry estimate (source ``"odometry"``)
        instead of the true state; the estimate is recorded in ``est_*``.
    pose0_estimate : (x, y, yaw), optional
        Initial odometry pose; default the true initial pose.
    wheel_speeds0 : (v1, v2), m/s
        Actual side speeds at ``t = 0`` (matters with a motor lag).
    dt : float, s, optional
        Largest RK4 step; default :func:`~skidsteer.solve.simulate.default_step`. Each control
        period is split into equal steps no longer than ``dt``.

    Returns
    -------
    ClosedLoopResult
    """
    return simulate_closed_loops(robot, [controller], duration, control_rate=control_rate,
                                 state0=state0, wheel_speed_limit=wheel_speed_limit,
                                 motor_time_constant=motor_time_constant,
                                 odometry_models=[odometry_model],
                                 pose0_estimate=pose0_estimate, wheel_speeds0=wheel_speeds0,
                                 dt=dt)[0]


def simulate_closed_loops(robot, controllers, duration: float, *, control_rate: float = 50.0,
                          state0=None, wheel_speed_limit: float | None = None,
                          motor_time_constant: float | None = None, odometry_models=None,
                          pose0_estimate=None, wheel_speeds0=(0.0, 0.0),
                          dt: float | None = None, progress=None) -> list[ClosedLoopResult]:
    """Several independent closed loops on the same robot, integrated side by side.

    The same as calling :func:`simulate_closed_loop` once per controller (same arguments,
    ``odometry_models[i]`` for ``controllers[i]``; None for true-state feedback), but the
    plants are integrated as one vectorised batch, which is several times faster than
    one after the other. Returns one :class:`ClosedLoopResult` per controller.
    ``progress``, optional, is called as ``progress(k, K)`` after control step ``k`` of
    ``K`` (about a hundred times over the run, and at the end).
    """
    from ..kinematic.odometry import Odometer
    from ..solve.internal import initial_state
    from ..solve.simulate import default_step
    from ..model.robot import as_chassis

    chassis = as_chassis(robot)
    if chassis.batch_shape != ():
        raise InputError("robot", "closed loops take one robot", chassis.batch_shape)
    controllers, models = _check_loops(controllers, odometry_models)
    B = len(controllers)
    duration = check_finite("duration", duration, positive=True)
    control_rate = check_finite("control_rate", control_rate, positive=True)
    limit = (None if wheel_speed_limit is None else
             check_finite("wheel_speed_limit", wheel_speed_limit, positive=True))
    tau = (0.0 if motor_time_constant is None else
           check_finite("motor_time_constant", motor_time_constant, nonnegative=True))
    h_max = default_step(chassis) if dt is None else check_finite("dt", dt, positive=True)
    s1 = initial_state(state0, ())
    s = np.repeat(s1[:, None], B, axis=1)                       # (6, B)
    v_act = np.repeat(np.array(_pair("wheel_speeds0", wheel_speeds0))[:, None], B, axis=1)
    period = 1.0 / control_rate
    if duration / period > _MAX_CONTROL_STEPS:
        raise InputError("duration", f"gives more than {_MAX_CONTROL_STEPS} control steps at "
                         f"{control_rate:g} Hz", duration)
    K = max(1, int(math.ceil(duration / period - 1e-9)))
    t = np.minimum(np.arange(K + 1) * period, duration)
    p0 = tuple(s1[:3]) if pose0_estimate is None else pose0_estimate
    odos = [None if m is None else Odometer(m, p0) for m in models]
    states = np.full((K + 1, 6, B), np.nan)
    est = np.full((K + 1, 3, B), np.nan)
    cmd = np.full((K, 2, B), np.nan)
    app = np.full((K, 2, B), np.nan)
    act = np.full((K + 1, 2, B), np.nan)
    meas = np.full((K, 2, B), np.nan)
    sat = np.zeros((K, B), dtype=bool)
    states[0] = s
    act[0] = v_act
    for b, odo in enumerate(odos):
        if odo is not None:
            est[0, :, b] = odo.pose
    measured = v_act.copy()
    alive = np.ones(B, dtype=bool)
    k_done = np.full(B, K)
    u = np.zeros((2, B))
    from ..solve.backend import choose_backend

    # the plant in the compiled RK4 kernel when numba is there (same steps, to 1e-12)
    compiled = (choose_backend("auto", B * duration / h_max, "rk4_steps") == "numba"
                and chassis.compiled_dynamics)
    every = max(1, K // 100)
    for k in range(K):
        tk = float(t[k])
        for b in range(B):
            if not alive[b]:
                continue
            m = _measurement(tk, s[:, b], measured[:, b], odos[b], models[b])
            c1, c2 = _pair("controller", controllers[b](tk, m))
            cmd[k, :, b] = c1, c2
            a1, a2 = _limited(c1, c2, limit)
            sat[k, b] = (a1 != c1) or (a2 != c2)
            app[k, :, b] = a1, a2
            u[:, b] = a1, a2
        T = float(t[k + 1] - t[k])
        s, v_act, enc = _plant_period(chassis, s, u, v_act, T, h_max, tau, compiled)
        measured = enc / T
        meas[k] = measured
        states[k + 1] = s
        act[k + 1] = v_act
        for b, odo in enumerate(odos):
            if odo is not None and alive[b]:
                est[k + 1, :, b] = odo.update(float(measured[0, b]), float(measured[1, b]), T)
        bad = alive & ~np.all(np.isfinite(s), axis=0)
        k_done[bad] = k + 1
        alive &= ~bad
        if progress is not None and ((k + 1) % every == 0 or k + 1 == K):
            progress(k + 1, K)
        if not alive.any():
            break
    info = {"control_rate": control_rate, "dt_max": h_max, "motor_time_constant": tau,
            "wheel_speed_limit": limit}       # the fields every loop's result shares
    return [_result(b, int(k_done[b]), K, t, states, est, cmd, app, act, meas, sat, odos[b],
                    models[b], info) for b in range(B)]


def _check_loops(controllers, odometry_models) -> tuple[list, list]:
    """The controllers (at least one, each callable) and one odometry model (or None) each."""
    controllers = list(controllers)
    B = len(controllers)
    if B == 0:
        raise InputError("controllers", "must hold at least one controller", controllers)
    for c in controllers:
        if not callable(c):
            raise InputError("controller", "must be callable as controller(t, measurement)",
                             type(c).__name__)
    models = [None] * B if odometry_models is None else list(odometry_models)
    if len(models) != B:
        raise InputError("odometry_models", f"must have one entry per controller ({B})",
                         len(models))
    return controllers, models


def _measurement(tk: float, state, measured, odo, model) -> "Measurement":
    """What a controller sees at ``tk`` (s): the true state (6,), or the odometer's pose and
    ``model``'s twist at the measured side speeds ``measured`` (2,), m/s."""
    from ..kinematic.internal import twist_of

    m1, m2 = float(measured[0]), float(measured[1])
    if odo is None:
        return Measurement(tk, *(float(v) for v in state), m1, m2, "true")
    tw = twist_of(model, m1, m2, "clip")
    return Measurement(tk, *odo.pose, *(float(v) for v in tw), m1, m2, "odometry")


def _limited(c1: float, c2: float, limit: float | None) -> tuple[float, float]:
    """Commanded side speeds (m/s) clipped to ``+-limit`` (m/s; None: not clipped)."""
    if limit is None:
        return c1, c2
    return min(max(c1, -limit), limit), min(max(c2, -limit), limit)


def _plant_period(chassis, s, u, v_act, T: float, h_max: float, tau: float, compiled: bool):
    """One control period of ``T`` s: RK4 steps of at most ``h_max`` s of the states ``s``
    (6, B), the motors (time constant ``tau`` s, 0: none) driving the side speeds ``v_act``
    (2, B) towards the applied ``u`` (2, B), m/s. Returns ``(s, v_act, enc)``: the new states
    and side speeds and the encoder distances ``enc`` (2, B), m, over the period."""
    from ..model.inputs import Schedule
    from ..solve.backend import rk4_numba
    from ..solve.simulate import rk4_step

    n = max(1, int(math.ceil(T / h_max - 1e-9)))
    h = T / n
    if tau > 0:
        e = math.exp(-h / tau)
        g = (tau / h) * (1.0 - e)
    if compiled:
        # the same RK4 steps in the compiled kernel, one call per control period: the
        # motor's exact first-order response (below) gives the mean side speeds over
        # each step, held constant over it as in the loop of the numpy path
        decay = e ** np.arange(n) if tau > 0 else np.zeros(n)
        vbar = u[:, None, :] + (v_act - u)[:, None, :] * (decay * (g if tau > 0 else
                                                                   0.0))[None, :, None]
        v_act = u + (v_act - u) * (e ** n) if tau > 0 else u.copy()
        enc = vbar.sum(axis=1) * h
        steps = h * np.arange(n + 1)
        out, _, _ = rk4_numba(chassis, Schedule(steps[:-1], vbar[0], vbar[1]), s, steps,
                              h * (1.0 + 1e-9), (s.shape[1],))
        return out[-1], v_act, enc
    enc = np.zeros((2, s.shape[1]))
    for _ in range(n):
        if tau > 0:     # exact first-order response and its mean over the step
            vbar = u + (v_act - u) * g
            v_act = u + (v_act - u) * e
        else:
            vbar = v_act = u.copy()
        enc += vbar * h
        s = rk4_step(chassis, s, vbar[0], vbar[1], h)
    return s, v_act, enc


def _result(b, kd, K, t, states, est, cmd, app, act, meas, sat, odo, model,
            info) -> "ClosedLoopResult":
    """Loop ``b``'s result from the batch's arrays, up to its last finite step ``kd``."""
    ok = kd == K and bool(np.all(np.isfinite(states[K, :, b])))
    msg = "ok" if ok else (f"state became non-finite at t={t[kd]:.6g} s "
                           "(step dt too large?)")
    S = states[:kd + 1, :, b]
    E = est[:kd + 1, :, b] if odo is not None else None
    return ClosedLoopResult(
        t=t[:kd + 1].copy(), x=S[:, 0], y=S[:, 1], yaw=S[:, 2], V_F=S[:, 3], V_S=S[:, 4],
        yaw_rate=S[:, 5],
        est_x=None if E is None else E[:, 0], est_y=None if E is None else E[:, 1],
        est_yaw=None if E is None else E[:, 2],
        v1_cmd=cmd[:kd, 0, b], v2_cmd=cmd[:kd, 1, b], v1_applied=app[:kd, 0, b],
        v2_applied=app[:kd, 1, b], v1=act[:kd + 1, 0, b], v2=act[:kd + 1, 1, b],
        v1_measured=meas[:kd, 0, b], v2_measured=meas[:kd, 1, b], saturated=sat[:kd, b],
        feedback="true" if odo is None else "odometry", success=ok, message=msg,
        **info, odometry_model=None if model is None else type(model).__name__,
        odometry_outside_map=0 if odo is None else odo.n_outside)
