"""Wheel odometry: the pose from measured side speeds, with any kinematic model.

A kinematic model maps side speeds to a body twist (``twist(v1, v2) -> (V_F, V_S, phi')``):

- ``DiffDrive(b)``: the ideal differential drive (eq. 1.1), what a plain
  ``diff_drive_controller`` integrates;
- ``DiffDrive(b, multiplier=chi)``: the same with a constant
  ``wheel_separation_multiplier`` (eq. 3.2);
- a :class:`~skidsteer.kinematic.qkmap.SteadyStateMap`: the quasi-kinematic model (section 3), which
  also has a lateral speed ``V_S`` and a forward speed lower than ``(v1 + v2)/2``.

Measured side speeds are held constant from one sample to the next (zero-order hold), and
the pose is integrated exactly over each interval (an arc, eq. 1.2 with a constant twist;
:func:`~skidsteer.kinematic.diffdrive.integrate_twist`), so the result does not depend on the
sample spacing when the speeds are constant.

:func:`dead_reckoning` measures how fast each model's pose error grows against the dynamic
model under a seeded random command sequence.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..base.errors import InputError, check_finite, check_seed, check_time_samples
from ..base.kinds import OdometryKind
from .diffdrive import DiffDrive, integrate_twist
from .internal import twist_of

__all__ = ["OdometryResult", "odometry", "Odometer", "DeadReckoningResult",
           "dead_reckoning", "odometry_models", "random_commands", "wrap_angle"]


def wrap_angle(a):
    """Angle(s) wrapped to [-pi, pi), rad."""
    return (np.asarray(a, dtype=float) + np.pi) % (2 * np.pi) - np.pi


def _pose0(pose0):
    try:
        x0, y0, yaw0 = (float(check_finite(f"pose0[{i}]", p)) for i, p in
                        enumerate(pose0))
    except (TypeError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError("pose0", "must be three numbers (x m, y m, yaw rad)", pose0) from None
    return x0, y0, yaw0


@dataclass(frozen=True)
class OdometryResult:
    """Pose estimate at the sample times.

    Attributes
    ----------
    t : ndarray, shape (T,), s
    x, y : ndarray, shape (T,), m, estimated COG position (world frame)
    yaw : ndarray, shape (T,), rad, estimated heading (not wrapped)
    V_F, V_S : ndarray, shape (T,), m/s, the model's twist over the interval starting at
        each sample (the last repeats the one before)
    yaw_rate : ndarray, shape (T,), rad/s
    model : str, name of the kinematic model
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    V_F: np.ndarray
    V_S: np.ndarray
    yaw_rate: np.ndarray
    model: str
    info: dict = field(default_factory=dict, compare=False)

    @property
    def distance(self) -> float:
        """Length of the estimated path, m."""
        return float(np.sum(np.hypot(np.diff(self.x), np.diff(self.y))))


def odometry(model, t, v_left, v_right, pose0=(0.0, 0.0, 0.0), *,
             bounds: str = "error") -> OdometryResult:
    """Integrate measured side speeds to a pose with a kinematic model.

    Parameters
    ----------
    model : DiffDrive or SteadyStateMap (anything with ``twist(v1, v2)``)
    t : array_like, shape (T,), s, strictly increasing sample times (any spacing, T >= 1)
    v_left, v_right : array_like, shape (T,), m/s
        Measured side speeds ``v1``, ``v2``; sample ``k`` holds over ``[t_k, t_{k+1})``
        (zero-order hold; the last sample is not used).
    pose0 : (x, y, yaw), m, m, rad, pose at ``t[0]``
    bounds : ``"error"`` or ``"clip"``
        For a SteadyStateMap: speeds outside its grid raise (default) or are held at the
        edge (see :mod:`skidsteer.kinematic.qkmap`).

    Returns
    -------
    OdometryResult

    Examples
    --------
    >>> from skidsteer.kinematic.diffdrive import DiffDrive
    >>> od = odometry(DiffDrive(0.5), [0, 1, 2], [0.2, 0.2, 0.2], [0.4, 0.4, 0.4])
    >>> round(float(od.yaw[-1]), 3)     # (v2 - v1)/b * 2 s, eq. 1.1
    0.8
    """
    tt = np.asarray(t, dtype=float)
    if tt.ndim != 1 or tt.size == 0:
        raise InputError("t", "must be a non-empty 1-D array", tt.shape)
    if not np.all(np.isfinite(tt)) or np.any(np.diff(tt) <= 0):
        raise InputError("t", "must be finite and strictly increasing")
    vl, vr = (np.asarray(v, dtype=float) for v in (v_left, v_right))
    for name, v in (("v_left", vl), ("v_right", vr)):
        if v.shape != tt.shape:
            raise InputError(name, f"must have one value per sample time {tt.shape}", v.shape)
        if not np.all(np.isfinite(v)):
            raise InputError(name, "must be finite (no NaN or inf)")
    x0, y0, yaw0 = _pose0(pose0)
    if tt.size == 1:
        vf, vs, r = (np.asarray(a, float).reshape(1) for a in twist_of(model, vl, vr, bounds))
        return OdometryResult(tt, np.array([x0]), np.array([y0]), np.array([yaw0]), vf, vs, r,
                              type(model).__name__)
    dt = np.diff(tt)
    vf, vs, r = (np.asarray(a, dtype=float) for a in
                 twist_of(model, vl[:-1], vr[:-1], bounds))
    # displacement of each interval in the body frame at its start: exact arc (eq. 1.2)
    dx_b, dy_b, dyaw = integrate_twist((0.0, 0.0, 0.0), (vf, vs, r), dt)
    yaw = yaw0 + np.concatenate([[0.0], np.cumsum(dyaw)])
    c, s = np.cos(yaw[:-1]), np.sin(yaw[:-1])
    x = x0 + np.concatenate([[0.0], np.cumsum(c * dx_b - s * dy_b)])
    y = y0 + np.concatenate([[0.0], np.cumsum(s * dx_b + c * dy_b)])

    def pad(a):
        return np.concatenate([a, a[-1:]])

    return OdometryResult(t=tt, x=x, y=y, yaw=yaw, V_F=pad(vf), V_S=pad(vs),
                          yaw_rate=pad(r), model=type(model).__name__)


class Odometer:
    """Incremental odometry for a control loop: one ``update`` per measurement.

    Parameters
    ----------
    model : DiffDrive or SteadyStateMap
    pose0 : (x, y, yaw), m, m, rad
    bounds : as in :func:`odometry` (default ``"clip"``: a running estimator must not stop)

    ``update(v1, v2, dt)`` moves the pose along the exact arc of the model's twist at the
    measured side speeds (m/s) held for ``dt`` (s), the same step :func:`odometry` takes.
    ``n_outside`` counts the updates whose speeds were outside a map's grid (held at the
    edge with ``bounds="clip"``), so that clipping is never silent.
    """

    def __init__(self, model, pose0=(0.0, 0.0, 0.0), *, bounds: str = "clip"):
        from .qkmap import SteadyStateMap

        self.model = model
        self.bounds = bounds
        self.pose = _pose0(pose0)
        self.n_outside = 0
        self._box = ((model.v1[0], model.v1[-1], model.v2[0], model.v2[-1])
                     if isinstance(model, SteadyStateMap) else None)

    def update(self, v1, v2, dt):
        """Advance the estimate; return the new pose ``(x, y, yaw)`` (m, m, rad)."""
        if self._box is not None:
            lo1, hi1, lo2, hi2 = self._box
            if not (lo1 <= v1 <= hi1 and lo2 <= v2 <= hi2):
                self.n_outside += 1
        tw = twist_of(self.model, v1, v2, self.bounds)
        self.pose = tuple(float(p) for p in integrate_twist(self.pose, tw, dt))
        return self.pose


def odometry_models(robot, *, v_max: float = 1.0, step: float = 0.05, steady_map=None):
    """The three odometry models compared in this package, for one robot.

    Returns a dict ``{"diff": DiffDrive(b), "multiplier": DiffDrive(b, chi),
    "quasi": SteadyStateMap}`` (keys :class:`~skidsteer.base.kinds.OdometryKind`, equal
    to their text): ``chi`` is the equivalent multiplier at spin in place
    (eq. 3.2, :func:`~skidsteer.kinematic.equivalent.equivalent_drive`), the map covers
    ``[-v_max, v_max]^2`` m/s with ``step`` m/s (unless ``steady_map`` is given).
    """
    from .equivalent import equivalent_drive
    from .qkmap import SteadyStateMap
    from ..model.robot import Robot

    rob = Robot.load(robot)
    v_max = check_finite("v_max", v_max, positive=True)
    step = check_finite("step", step, positive=True)
    if steady_map is None:
        n = int(np.ceil(v_max / step - 1e-9))
        axis = np.round(np.linspace(-n * step, n * step, 2 * n + 1), 12)
        steady_map = SteadyStateMap.build(rob, axis, axis)
        if not steady_map.success:
            from ..solve.steady import SolverError

            raise SolverError(steady_map.message)
    chi = equivalent_drive(rob).chi
    return {OdometryKind.DIFF: DiffDrive(rob.track),
            OdometryKind.MULTIPLIER: DiffDrive(rob.track, multiplier=chi),
            OdometryKind.QUASI: steady_map}


# ----- dead reckoning -------------------------------------------------------------------
@dataclass(frozen=True)
class DeadReckoningResult:
    """Pose error growth of odometry models against the dynamic model.

    Attributes
    ----------
    t : ndarray, shape (T,), s
    truth : Trajectory of the dynamic model (section 2) under the commands
    estimates : dict model name -> OdometryResult from the true side speeds
    position_error : dict name -> ndarray (T,), m, ``|estimate - truth|`` of the COG
    heading_error : dict name -> ndarray (T,), rad, wrapped ``estimate - truth``
    distance : ndarray (T,), m, distance travelled by the true COG
    commands : Schedule of the side speeds applied
    seed : int

    ``success`` and ``message`` are those of the dynamic simulation; if it failed, the
    dicts are empty.
    """

    t: np.ndarray
    truth: object
    estimates: dict
    position_error: dict
    heading_error: dict
    distance: np.ndarray
    commands: object
    seed: int

    @property
    def success(self) -> bool:
        """True if the dynamic simulation stayed finite."""
        return bool(self.truth.success)

    @property
    def message(self) -> str:
        return self.truth.message

    def at(self, times=(10.0, 30.0, 60.0)) -> list[dict]:
        """Errors at given times (s): rows ``{"model", "t", "position_error",
        "heading_error", "distance"}`` (m, rad, m); times beyond the run are left out."""
        rows = []
        for name in self.estimates:
            for tq in times:
                if tq > self.t[-1] + 1e-9:
                    continue
                k = int(np.argmin(np.abs(self.t - tq)))
                rows.append({"model": name, "t": float(self.t[k]),
                             "position_error": float(self.position_error[name][k]),
                             "heading_error": float(self.heading_error[name][k]),
                             "distance": float(self.distance[k])})
        return rows

    def drift_per_metre(self) -> dict:
        """Final position error divided by the distance travelled, per model (m/m)."""
        d = float(self.distance[-1])
        return {k: float(v[-1] / d) if d > 0 else float("nan")
                for k, v in self.position_error.items()}


def random_commands(duration: float, *, seed: int = 0, hold=(1.0, 4.0), v_max: float = 0.5,
                    min_speed: float = 0.05):
    """A seeded random piecewise-constant command sequence (a Schedule).

    Each command is held for a uniform random time in ``hold`` (s); the side speeds are
    drawn uniformly from ``[-v_max, v_max]`` m/s, redrawn while both are below
    ``min_speed`` in magnitude (the robot should keep moving).
    """
    from ..model.inputs import Schedule

    duration = check_finite("duration", duration, positive=True)
    v_max = check_finite("v_max", v_max, positive=True)
    rng = np.random.default_rng(seed)
    times, v1, v2 = [], [], []
    t = 0.0
    while t < duration:
        a, b = rng.uniform(-v_max, v_max, 2)
        while max(abs(a), abs(b)) < min_speed:
            a, b = rng.uniform(-v_max, v_max, 2)
        times.append(t)
        v1.append(a)
        v2.append(b)
        t += rng.uniform(*hold)
    return Schedule(times, v1, v2)


#: Most encoder samples of one dead-reckoning run (``duration / sample_dt``): four
#: odometry models and the dynamic truth keep about 40 numbers a sample, 200 MB here
#: (10,000 s at the default 0.02 s).
DEADRECKON_MAX_SAMPLES = 500_000


def dead_reckoning(robot="utar", *, duration: float = 60.0, seed: int = 0,
                   v_max: float = 0.5, sample_dt: float = 0.02, models=None,
                   dt: float | None = None) -> DeadReckoningResult:
    """Dead-reckoning error of each odometry model under random open-loop commands.

    A seeded random piecewise-constant sequence of side speeds (:func:`random_commands`,
    held 1-4 s each, within ``[-v_max, v_max]`` m/s) drives the dynamic model (section 2,
    fixed-step RK4, :func:`~skidsteer.solve.simulate.simulate_batch`) from rest. The true side
    speeds, sampled every ``sample_dt`` s, are integrated by each odometry model
    (:func:`odometry`) and compared with the true pose.

    Parameters
    ----------
    robot : Robot, preset name or TOML path
    duration : float, s (at least 60 s is what the documentation reports)
    seed : int, seed of the command sequence
    v_max : float, m/s, largest commanded side speed
    sample_dt : float, s, encoder sampling interval
    models : dict name -> model, optional; default :func:`odometry_models`
    dt : float, s, optional RK4 step of the dynamic model

    Returns
    -------
    DeadReckoningResult
    """
    from ..model.robot import Robot
    from ..solve.simulate import simulate_batch

    rob = Robot.load(robot)
    sample_dt = check_finite("sample_dt", sample_dt, positive=True)
    duration = check_time_samples("duration", duration, sample_dt,
                                  max_samples=DEADRECKON_MAX_SAMPLES)
    seed = check_seed("seed", seed)
    cmds = random_commands(duration, seed=seed, v_max=v_max)
    truth = simulate_batch(rob, cmds, duration, sample_dt=sample_dt, dt=dt, method="rk4")
    if models is None:
        models = odometry_models(rob, v_max=max(0.5, v_max))
    # a breakpoint that falls between samples adds a sample: keep the odometry on the same
    # grid as the truth, with the speed that holds after each sample
    t = truth.t
    est, perr, herr = {}, {}, {}
    for name, model in models.items():
        if not truth.success:       # nothing to compare with: report, do not integrate NaN
            break
        od = odometry(model, t, truth.v1, truth.v2)
        est[name] = od
        perr[name] = np.hypot(od.x - truth.x, od.y - truth.y)
        herr[name] = wrap_angle(od.yaw - truth.yaw)
    dist = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(truth.x), np.diff(truth.y)))])
    return DeadReckoningResult(t=t, truth=truth, estimates=est, position_error=perr,
                               heading_error=herr, distance=dist, commands=cmds, seed=int(seed))
