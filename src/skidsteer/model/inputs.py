"""Wheel-speed inputs: constants, piecewise-constant schedules, or functions of time.

:func:`as_inputs` turns any of these into an object that is called as ``inputs(t)`` and
returns ``(v1, v2)`` in m/s, and that lists its discontinuities in ``breakpoints`` so the
adaptive integrator can stop at them instead of stepping over them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..base.errors import InputError, check_speed_pair, check_speeds

__all__ = ["Constant", "Schedule", "FunctionInput", "as_inputs", "lagged_window_mean",
           "lagged_inputs", "robot_lag"]


@dataclass(frozen=True)
class Constant:
    """Constant side speeds ``v1`` (left), ``v2`` (right), m/s; scalars or arrays."""

    v1: np.ndarray
    v2: np.ndarray
    breakpoints: tuple[float, ...] = ()

    def __call__(self, t):
        return self.v1, self.v2


@dataclass(frozen=True)
class Schedule:
    """Piecewise-constant side speeds.

    ``v1[k], v2[k]`` (m/s) hold from ``times[k]`` (s) until ``times[k+1]``; the last pair
    holds for ever; before ``times[0]`` the speeds are zero.

    Parameters
    ----------
    times : array_like, shape (K,), s, strictly increasing
    v1, v2 : array_like, shape (K,) or (K, B) for a batch of B schedules, m/s

    Examples
    --------
    >>> s = Schedule([0, 2, 4], [0.3, 0.3, -0.2], [0.3, 0.1, 0.2])
    >>> s(2.5)
    (0.3, 0.1)
    """

    times: np.ndarray
    v1: np.ndarray
    v2: np.ndarray

    def __post_init__(self) -> None:
        try:
            t = np.asarray(self.times, dtype=float)
        except (TypeError, ValueError):
            raise InputError("times", "must be numbers (s)", self.times) from None
        v1 = check_speeds("v1", self.v1)
        v2 = check_speeds("v2", self.v2)
        if t.ndim != 1 or t.size == 0:
            raise InputError("times", "must be a non-empty 1-D array", t.shape)
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise InputError("times", "must be finite and strictly increasing", t.tolist()[:6])
        for name, v in (("v1", v1), ("v2", v2)):
            if v.shape[:1] != t.shape:
                raise InputError(name, f"must have one row per time ({t.size})", v.shape)
        if v1.shape != v2.shape:
            raise InputError("v2", f"must have the shape of v1 {v1.shape}", v2.shape)
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "v1", v1)
        object.__setattr__(self, "v2", v2)

    @property
    def breakpoints(self) -> tuple[float, ...]:
        return tuple(float(x) for x in self.times)

    def __call__(self, t):
        k = np.searchsorted(self.times, t, side="right") - 1
        if np.ndim(t) == 0:
            if k < 0:
                return 0.0 * self.v1[0], 0.0 * self.v2[0]
            v1, v2 = self.v1[k], self.v2[k]
            return (float(v1), float(v2)) if v1.ndim == 0 else (v1, v2)
        kk = np.clip(k, 0, None)
        on = (k >= 0).reshape(k.shape + (1,) * (self.v1.ndim - 1))
        return np.where(on, self.v1[kk], 0.0), np.where(on, self.v2[kk], 0.0)


@dataclass(frozen=True)
class FunctionInput:
    """Side speeds from a function ``f(t) -> (v1, v2)``, m/s; assumed smooth."""

    func: Callable
    breakpoints: tuple[float, ...] = ()

    def __call__(self, t):
        out = self.func(t)
        try:
            v1, v2 = out
        except (TypeError, ValueError):
            raise InputError("inputs", "function must return a pair (v1, v2)", out) from None
        try:
            v1, v2 = check_speeds("v1", v1), check_speeds("v2", v2)
        except InputError as exc:
            raise InputError("inputs", f"function returned a bad {exc.field} at t={t!r}: "
                             f"{exc.rule}", exc.value) from None
        return (float(v1), float(v2)) if v1.ndim == 0 and v2.ndim == 0 else (v1, v2)


def as_inputs(inputs) -> "Constant | Schedule | FunctionInput":
    """Normalise side-speed inputs.

    Parameters
    ----------
    inputs : pair (v1, v2) of numbers or arrays, :class:`Schedule`, or callable
        A pair is held constant; a callable ``f(t) -> (v1, v2)`` is called at each
        evaluation time. Speeds in m/s.
    """
    if isinstance(inputs, (Constant, Schedule, FunctionInput)):
        return inputs
    if callable(inputs):
        return FunctionInput(inputs)
    try:
        v1, v2 = inputs
    except (TypeError, ValueError):
        raise InputError("inputs", "must be a pair (v1, v2), a Schedule or a function of t",
                         inputs) from None
    a1, a2 = check_speed_pair(v1, v2)
    if a1.ndim == 0:
        return Constant(float(a1), float(a2))
    return Constant(a1, a2)


def lagged_window_mean(v_prev, v_cmd, window: float, tau: float, delay: float = 0.0):
    """Mean over a window of a first-order lagged signal after a step (issue 19).

    A side speed (or any output) that follows its command with a first-order lag of time
    constant ``tau`` (s), ``tau v' = v_cmd - v``, sits at ``v_prev`` when the command steps
    to ``v_cmd`` at ``t = 0``: ``v(t) = v_cmd - (v_cmd - v_prev) exp(-t / tau)``. A sensor
    that reports ``v`` ``delay`` seconds late (a localisation lag) sees, over the window
    ``[0, window]``, the mean

        v_cmd - (v_cmd - v_prev) [delay + tau (1 - exp(-(window - delay) / tau))] / window

    (for ``0 <= delay <= window``; ``tau = 0`` is no lag). Arrays broadcast; units those of
    ``v_prev``/``v_cmd``; ``window``, ``tau``, ``delay`` in s.
    """
    vp, vc = np.asarray(v_prev, dtype=float), np.asarray(v_cmd, dtype=float)
    d = min(max(float(delay), 0.0), float(window))
    rest = float(window) - d
    part = tau * -np.expm1(-rest / tau) if tau > 0 else 0.0
    return vc - (vc - vp) * (d + part) / float(window)


def lagged_inputs(inputs, tau: float):
    """The side speeds a first-order actuator lag makes of the commanded ``inputs``
    (issue 19): ``tau v' = v_cmd - v`` from rest (``v = 0`` at ``t = 0`` and before a
    Schedule's first time), solved exactly for constant and piecewise-constant commands:
    on each step ``v(t) = c_k + (v(t_k) - c_k) exp(-(t - t_k) / tau)``.

    ``inputs`` as :func:`as_inputs` takes them (constant or Schedule; a function of time
    has no exact response here: InputError); ``tau`` in s (0: the commands themselves).
    Returns a :class:`FunctionInput` with the commands' breakpoints.
    """
    from ..base.errors import check_finite

    tau = check_finite("actuator_lag", tau, nonnegative=True)
    inp = as_inputs(inputs)
    if tau == 0:
        return inp
    if isinstance(inp, FunctionInput):
        raise InputError("inputs", "an actuator lag needs constant or Schedule inputs, not a "
                         "function of time (filter the function yourself)")
    if isinstance(inp, Constant):
        times = np.array([0.0])
        c1, c2 = np.asarray(inp.v1, float)[None], np.asarray(inp.v2, float)[None]
    else:
        times, c1, c2 = inp.times, inp.v1, inp.v2

    def at_breaks(c):
        vb = np.zeros_like(c)                   # v at each time t_k (from rest)
        for k in range(1, c.shape[0]):
            e = np.exp(-(times[k] - times[k - 1]) / tau)
            vb[k] = c[k - 1] + (vb[k - 1] - c[k - 1]) * e
        return vb

    b1, b2 = at_breaks(c1), at_breaks(c2)

    def func(t):
        k = int(np.searchsorted(times, t, side="right")) - 1
        if k < 0:
            return 0.0 * c1[0], 0.0 * c2[0]
        e = np.exp(-(t - times[k]) / tau)
        v1 = c1[k] + (b1[k] - c1[k]) * e
        v2 = c2[k] + (b2[k] - c2[k]) * e
        return (float(v1), float(v2)) if np.ndim(v1) == 0 else (v1, v2)

    return FunctionInput(func, tuple(float(x) for x in times))


def robot_lag(robot) -> float:
    """The ``actuator_lag`` (s) of a robot spec (Robot, preset name or TOML path; 0 for a
    Chassis, which carries no actuators)."""
    from .chassis import Chassis
    from .robot import Robot

    if isinstance(robot, Chassis):
        return 0.0
    return float(Robot.load(robot).actuator_lag)
