"""Path tracking on the dynamic model with three kinematic models for control.

A pure pursuit controller (Coulter, "Implementation of the Pure Pursuit Path Tracking
Algorithm", CMU-RI-TR-92-01, 1992) steers the dynamic model (MODEL.md section 2) along a
reference path. Each control step it

1. finds the point of the path nearest to the (estimated) robot position, searching only a
   window ahead of the previous one, so a figure eight's crossing does not make it jump;
2. takes the *lookahead point* ``lookahead`` metres further along the path (beyond the
   end: on the straight continuation of the last segment);
3. steers on the circle through the robot and that point: curvature
   ``kappa = 2 y_L / (x_L^2 + y_L^2)`` with ``(x_L, y_L)`` the lookahead point in the body
   frame; forward speed ``V = speed``, slowing before the end to
   ``max(min_speed, sqrt(2 decel remaining))`` (``remaining``: path length left beyond the
   nearest point), yaw rate ``V kappa`` (limited to ``yaw_rate_max``, slowing ``V`` to keep
   the curvature);
4. converts the twist ``(V, V kappa)`` to side speeds with an inverse model, and, if one
   side would exceed ``wheel_speed_limit``, scales both down by the same factor (the
   curvature is kept, the speed drops; counted in ``n_scaled``);
5. stops (``v1 = v2 = 0``, for good) once the nearest point is within ``stop_tolerance``
   of the end of the path (the robot is at the end or has passed it), or the robot is
   within ``stop_tolerance`` of the end point during the last ``lookahead`` metres.

The three ways differ only in the kinematic model used for the inverse in step 4 and for
the odometry that gives the robot its position estimate:

- ``diff``: the ideal differential drive (eq. 1.1) of the geometric track ``b``;
- ``multiplier``: a differential drive of track ``chi b``, ``chi`` the equivalent
  multiplier at spin in place (eq. 3.2; ROS ``wheel_separation_multiplier``);
- ``quasi``: the quasi-kinematic model: inverse of the steady-state map
  (:func:`~skidsteer.kinematic.inverse.map_inverse`) and map odometry.

By default the controller sees the odometry estimate (``feedback="odometry"``), the
realistic case: an odometry model that is wrong makes the robot believe it is on the path
while it is not. ``feedback="true"`` gives it the true pose instead (a perfect localiser),
which isolates the feed-forward part.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.errors import InputError, check_finite
from ..base.kinds import OdometryKind
from .paths import PATH_NAMES, ReferencePath, cross_track_error, load_path_csv, make_path

__all__ = ["ReferencePath", "make_path", "load_path_csv", "PATH_NAMES", "PurePursuit",
           "TrackingResult", "TrackingReport", "track_path", "WAYS", "cross_track_error"]

#: The three ways of using a kinematic model for control: name -> label.
WAYS = {OdometryKind.DIFF: "ideal differential drive",
        OdometryKind.MULTIPLIER: "constant multiplier chi",
        OdometryKind.QUASI: "quasi-kinematic model"}


class PurePursuit:
    """Pure pursuit path tracker (see the module docstring), a closed-loop controller.

    Parameters
    ----------
    path : ReferencePath
    inverse : callable ``(V_F, yaw_rate, guess) -> (v1, v2, ok)``
        Inverse kinematic model (m/s, rad/s -> m/s); ``guess`` is the previous solution.
    speed : float, m/s, target forward speed
    lookahead : float, m
    wheel_speed_limit : float, m/s, or None
    yaw_rate_max : float, rad/s
    decel : float, m/s^2, deceleration before the end
    stop_tolerance : float, m
    min_speed : float, m/s, the slowest speed while approaching the end

    Calling it as ``controller(t, measurement)`` returns ``(v1, v2)``. Counters:
    ``n_scaled`` (commands scaled down to the wheel-speed limit), ``n_fallback`` (requests
    the inverse could not solve; then the ideal differential-drive inverse of track
    ``fallback_track`` is used), ``stopped_at`` (s, or None).
    """

    def __init__(self, path: ReferencePath, inverse, *, speed: float = 0.3,
                 lookahead: float = 0.5, wheel_speed_limit: float | None = None,
                 yaw_rate_max: float = 1.5, decel: float = 0.2, stop_tolerance: float = 0.03,
                 min_speed: float = 0.05, fallback_track: float = 1.0):
        self.path = path
        self.inverse = inverse
        self.speed = check_finite("speed", speed, positive=True)
        self.lookahead = check_finite("lookahead", lookahead, positive=True)
        self.limit = (None if wheel_speed_limit is None else
                      check_finite("wheel_speed_limit", wheel_speed_limit, positive=True))
        self.yaw_rate_max = check_finite("yaw_rate_max", yaw_rate_max, positive=True)
        self.decel = check_finite("decel", decel, positive=True)
        self.stop_tolerance = check_finite("stop_tolerance", stop_tolerance, positive=True)
        self.min_speed = min(check_finite("min_speed", min_speed, positive=True), self.speed)
        self.fallback_track = check_finite("fallback_track", fallback_track, positive=True)
        self.s_progress = 0.0
        self.n_scaled = 0
        self.n_fallback = 0
        self.stopped_at = None
        self._guess = None

    def twist(self, x: float, y: float, yaw: float):
        """Desired ``(V_F, yaw_rate)`` (m/s, rad/s) at the pose (m, m, rad); advances the
        progress along the path."""
        path = self.path
        L = self.lookahead
        s = path.nearest((x, y), max(0.0, self.s_progress - 0.1),
                         min(path.length, self.s_progress + 2 * L + 0.5))
        self.s_progress = max(self.s_progress, s)
        remaining = path.length - self.s_progress
        ex, ey, _ = path.end_pose
        if remaining <= self.stop_tolerance or (
                remaining <= L and math.hypot(x - ex, y - ey) <= self.stop_tolerance):
            return None
        target = path.point_at(self.s_progress + L)
        dx, dy = target[0] - x, target[1] - y
        c, sn = math.cos(yaw), math.sin(yaw)
        xl, yl = c * dx + sn * dy, -sn * dx + c * dy
        kappa = 2.0 * yl / max(xl * xl + yl * yl, 1e-12)
        V = min(self.speed, max(self.min_speed, math.sqrt(2.0 * self.decel * remaining)))
        r = V * kappa
        if abs(r) > self.yaw_rate_max:
            r = math.copysign(self.yaw_rate_max, r)
            V = self.yaw_rate_max / abs(kappa)
        return V, r

    def __call__(self, t, m):
        if self.stopped_at is not None:
            return 0.0, 0.0
        tw = self.twist(m.x, m.y, m.yaw)
        if tw is None:
            self.stopped_at = float(t)
            return 0.0, 0.0
        V, r = tw
        v1, v2, ok = self.inverse(V, r, self._guess)
        if not ok:
            self.n_fallback += 1
            half = 0.5 * self.fallback_track * r
            v1, v2 = V - half, V + half
        else:
            self._guess = (v1, v2)
        peak = max(abs(v1), abs(v2))
        if self.limit is not None and peak > self.limit:
            v1, v2 = v1 * self.limit / peak, v2 * self.limit / peak
            self.n_scaled += 1
        return v1, v2


@dataclass(frozen=True)
class TrackingResult:
    """One way of tracking a path, with its figures.

    Attributes
    ----------
    way : ``"diff"``, ``"multiplier"`` or ``"quasi"``;  label : str
    run : ClosedLoopResult
    cross_track : ndarray (K+1,), m, distance of the true COG to the reference path
    rms_cross_track, max_cross_track : m
    final_position_error : m, true final COG position to the end of the path
    final_heading_error : rad, true final heading minus the last segment's heading, wrapped
    distance : m, length of the true COG path
    odometry_drift : m, ``|estimate - truth|`` of the COG position at the end, for this
        way's odometry model (it runs with either feedback)
    drift_per_metre : dimensionless, ``odometry_drift / distance``
    n_scaled, n_fallback, n_saturated : int, controller scalings, inverse fallbacks, plant
        saturations
    n_outside_map : int, odometry updates outside the map's grid (map held at its edge)
    reached_end : bool, the controller stopped at the end of the path (within the run)
    """

    way: str
    label: str
    run: object
    cross_track: np.ndarray
    rms_cross_track: float
    max_cross_track: float
    final_position_error: float
    final_heading_error: float
    distance: float
    odometry_drift: float
    drift_per_metre: float
    n_scaled: int
    n_fallback: int
    n_saturated: int
    n_outside_map: int
    reached_end: bool

    def to_dict(self) -> dict:
        keys = ("way", "label", "rms_cross_track", "max_cross_track", "final_position_error",
                "final_heading_error", "distance", "odometry_drift", "drift_per_metre",
                "n_scaled", "n_fallback", "n_saturated", "n_outside_map", "reached_end")
        return {k: getattr(self, k) for k in keys}


@dataclass(frozen=True)
class TrackingReport:
    """Tracking results of all ways on one path.

    Attributes
    ----------
    robot : str;  path : ReferencePath;  speed : m/s;  lookahead : m
    feedback : ``"odometry"`` or ``"true"``;  chi : the multiplier used by ``multiplier``
    results : dict way -> TrackingResult;  settings : dict
    """

    robot: str
    path: ReferencePath
    speed: float
    lookahead: float
    feedback: str
    chi: float
    results: dict
    settings: dict

    @property
    def success(self) -> bool:
        """True if every run stayed finite."""
        return all(r.run.success for r in self.results.values())

    @property
    def message(self) -> str:
        bad = [f"{k}: {r.run.message}" for k, r in self.results.items() if not r.run.success]
        return "ok" if not bad else "; ".join(bad)

    def to_dict(self) -> dict:
        return {"robot": self.robot, "path": self.path.name, "path_length": self.path.length,
                "speed": self.speed, "lookahead": self.lookahead, "feedback": self.feedback,
                "chi": self.chi, "settings": self.settings,
                "units": {"rms_cross_track": "m", "max_cross_track": "m",
                          "final_position_error": "m", "final_heading_error": "rad",
                          "distance": "m", "odometry_drift": "m", "drift_per_metre": "m/m"},
                "results": {k: r.to_dict() for k, r in self.results.items()}}

    def text(self) -> str:
        s = self.settings
        lines = [f"pure pursuit on the dynamic model: robot {self.robot}, path {self.path.name}"
                 f" ({self.path.length:.2f} m), speed {self.speed:g} m/s, lookahead "
                 f"{self.lookahead:g} m, {s['control_rate']:g} Hz, feedback: {self.feedback}",
                 f"wheel-speed limit {s['wheel_speed_limit']} m/s, motor lag "
                 f"{s['motor_time_constant']:g} s, chi = {self.chi:.4f}",
                 "",
                 f"{'way':<12} {'RMS xte':>8} {'max xte':>8} {'end pos':>8} {'end yaw':>8} "
                 f"{'drift':>8} {'drift/m':>8} {'scaled':>6} {'end':>4}",
                 f"{'':<12} {'[m]':>8} {'[m]':>8} {'[m]':>8} {'[rad]':>8} {'[m]':>8} "
                 f"{'[m/m]':>8} {'[n]':>6} {'':>4}"]
        for k, r in self.results.items():
            lines.append(f"{k:<12} {r.rms_cross_track:>8.4f} "
                         f"{r.max_cross_track:>8.4f} {r.final_position_error:>8.4f} "
                         f"{r.final_heading_error:>+8.4f} {r.odometry_drift:>8.4f} "
                         f"{r.drift_per_metre:>8.5f} {r.n_scaled:>6d} "
                         f"{'yes' if r.reached_end else 'no':>4}")
        for k, r in self.results.items():
            if r.n_fallback or r.n_outside_map or r.n_saturated:
                lines.append(f"note: {k}: {r.n_fallback} inverse fallbacks, {r.n_outside_map} "
                             f"odometry updates outside the map, {r.n_saturated} saturated "
                             "periods")
        lines.append("")
        lines += [f"{k}: {r.label}" for k, r in self.results.items()]
        lines += ["xte: cross-track error of the true path; end pos/yaw: true final pose",
                  "against the end of the path; drift: |odometry estimate - truth| at the end,",
                  "and per metre travelled; scaled: commands scaled down to the wheel-speed",
                  "limit; end: the controller stopped at the end of the path."]
        return "\n".join(lines)


def _inverse_for(way, model):
    from ..kinematic.inverse import map_inverse

    if way in (OdometryKind.DIFF, OdometryKind.MULTIPLIER):
        def inv(V, r, guess):
            v1, v2 = model.inverse(V, r)
            return float(v1), float(v2), True
        return inv

    def inv_map(V, r, guess):
        res = map_inverse(model, V, r, guess=guess)
        ok = bool(res.converged)
        return (float(res.v1), float(res.v2), True) if ok else (0.0, 0.0, False)
    return inv_map


def track_path(robot="utar", path="circle", *, speed: float = 0.3, lookahead: float = 0.5,
               radius: float = 1.5, ways=("diff", "multiplier", "quasi"),
               feedback: str = "odometry", control_rate: float = 50.0,
               wheel_speed_limit: float | None = 0.8, motor_time_constant: float = 0.05,
               duration: float | None = None, dt: float | None = None,
               models=None, progress=None) -> TrackingReport:
    """Track a path with pure pursuit on the dynamic model, once per way.

    Parameters
    ----------
    robot : Robot, preset name or TOML path
    path : ReferencePath, a built-in name (``circle``, ``figure8``, ``square``) or a
        ``.csv`` file with columns ``x,y`` (m); the robot starts at rest on the first point,
        heading along the first segment
    speed : float, m/s;  lookahead : float, m;  radius : float, m (built-in paths' size)
    ways : iterable of ``"diff"``, ``"multiplier"``, ``"quasi"``
    feedback : ``"odometry"`` (the controller sees the way's odometry estimate) or
        ``"true"`` (the true pose; the odometry still runs, for the drift figure)
    control_rate : float, Hz
    wheel_speed_limit : float, m/s, or None (an assumed motor limit; the robot parameters
        of MODEL.md declare none)
    motor_time_constant : float, s (0 for none)
    duration : float, s, optional; default ``length / speed + 10 s``
    dt : float, s, optional RK4 step (default :func:`~skidsteer.solve.simulate.default_step`)
    models : dict way -> model, optional; default
        :func:`~skidsteer.kinematic.odometry.odometry_models` with a map covering
        ``1.5 * wheel_speed_limit`` (or 1 m/s)
    progress : callable, optional, called as ``progress(k, K)`` while the runs advance
        (control step ``k`` of ``K``; all ways at once)

    Returns
    -------
    TrackingReport
    """
    from .closedloop import simulate_closed_loops
    from ..kinematic.odometry import Odometer, odometry_models, wrap_angle
    from ..model.robot import Robot

    rob = Robot.load(robot)
    if isinstance(path, ReferencePath):
        ref = path
    elif str(path).lower().endswith(".csv"):
        ref = load_path_csv(path)
    else:
        ref = make_path(str(path), radius=radius)
    speed = check_finite("speed", speed, positive=True)
    lookahead = check_finite("lookahead", lookahead, positive=True)
    if feedback not in ("odometry", "true"):
        raise InputError("feedback", "must be 'odometry' or 'true'", feedback)
    ways = tuple(ways)
    for w in ways:
        if w not in WAYS:
            raise InputError("ways", "must be among " + ", ".join(WAYS), w)
    if duration is None:
        duration = ref.length / speed + 10.0
    duration = check_finite("duration", duration, positive=True)
    if models is None:
        vmap = 1.5 * wheel_speed_limit if wheel_speed_limit is not None else 1.0
        models = odometry_models(rob, v_max=max(vmap, 2 * speed))
    chi = float(models[OdometryKind.MULTIPLIER].multiplier) if OdometryKind.MULTIPLIER in models \
        else float("nan")
    x0, y0, yaw0 = ref.start_pose
    state0 = [x0, y0, yaw0, 0.0, 0.0, 0.0]
    ex, ey, eyaw = ref.end_pose
    ctrls = [PurePursuit(ref, _inverse_for(w, models[w]), speed=speed, lookahead=lookahead,
                         wheel_speed_limit=wheel_speed_limit, fallback_track=rob.track)
             for w in ways]
    runs = simulate_closed_loops(
        rob, ctrls, duration, control_rate=control_rate, state0=state0,
        wheel_speed_limit=wheel_speed_limit, motor_time_constant=motor_time_constant,
        odometry_models=[models[w] for w in ways] if feedback == "odometry" else None, dt=dt,
        progress=progress)
    results = {}
    for w, ctrl, run in zip(ways, ctrls, runs):
        model = models[w]
        n_out = run.odometry_outside_map
        if feedback == "odometry":
            ox, oy = run.est_x, run.est_y
        else:
            # the way's odometry from the same measured speeds, for the drift figure
            odo = Odometer(model, (x0, y0, yaw0))
            est = [odo.pose] + [odo.update(a, b, T) for a, b, T in
                                zip(run.v1_measured, run.v2_measured, np.diff(run.t))]
            ox, oy = np.array([e[0] for e in est]), np.array([e[1] for e in est])
            n_out = odo.n_outside
        xte = cross_track_error(ref, run.x, run.y)
        dist = run.distance
        drift = float(math.hypot(ox[-1] - run.x[-1], oy[-1] - run.y[-1]))
        results[w] = TrackingResult(
            way=w, label=WAYS[w], run=run, cross_track=xte,
            rms_cross_track=float(np.sqrt(np.mean(xte ** 2))),
            max_cross_track=float(xte.max()),
            final_position_error=float(math.hypot(run.x[-1] - ex, run.y[-1] - ey)),
            final_heading_error=float(wrap_angle(run.yaw[-1] - eyaw)),
            distance=dist, odometry_drift=drift,
            drift_per_metre=drift / dist if dist > 0 else float("nan"),
            n_scaled=ctrl.n_scaled, n_fallback=ctrl.n_fallback, n_saturated=run.n_saturated,
            n_outside_map=n_out,
            reached_end=ctrl.stopped_at is not None)
    settings = {"control_rate": control_rate, "wheel_speed_limit": wheel_speed_limit,
                "motor_time_constant": motor_time_constant, "duration": duration,
                "radius": radius}
    return TrackingReport(robot=rob.name, path=ref, speed=speed, lookahead=lookahead,
                          feedback=feedback, chi=chi, results=results, settings=settings)
