"""A calibration protocol: a command sweep over curvature and speed for encoder + gyro logs.

:func:`make_protocol` writes DRIVE-style constant-command steps (6 s each: about 2 s of
transient, then steady) that sweep the curvature (straight, gentle and tight arcs, spins on
the spot, both directions) at several speeds within the robot's limits, with standstills at
the start, the middle and the end (the gyro bias). About 3 minutes. The first 30 s already
hold a spread of curvatures, so an online calibrator converges early.

Each step is a body command ``v`` (m/s), ``omega`` (rad/s) as a teleop node sends it on
``/cmd_vel`` (``geometry_msgs/Twist``); the side speeds it asks of an ideal differential
drive with the robot's track ``b`` are ``v_l = v - omega b/2``, ``v_r = v + omega b/2``
(eq. 1.1), and every step keeps ``max(|v_l|, |v_r|) <= v_max``.

:meth:`Protocol.save_csv` writes the steps (CSV), :meth:`Protocol.save_bag` a ROS 2 bag of
``geometry_msgs/Twist`` at ``rate`` Hz that ``ros2 bag play`` replays to the robot, and
:data:`RECORD_HINT` says what to record meanwhile (``/joint_states``, ``/imu/data``; a pose
topic if there is one). ``skidsteer calibrate`` reads the recording back
(:mod:`skidsteer.calibration.gyro`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.errors import InputError, check_finite

__all__ = ["Protocol", "make_protocol", "motor_lag", "simulate_protocol", "write_recording_bag", "RECORD_HINT",
           "PROTOCOL_DEFAULTS", "PRESET_SPEED_LIMITS"]

#: Defaults: step length s, total duration s, Twist rate Hz, standstill s, default speed
#: limit m/s when the robot has no ``max_wheel_speed``.
PROTOCOL_DEFAULTS = {"step": 6.0, "duration": 180.0, "rate": 20.0, "rest": 6.0,
                     "v_max": 1.0}

RECORD_HINT = ("record while it plays: ros2 bag record /joint_states /imu/data /cmd_vel "
               "(and a pose topic, e.g. /odometry/filtered from GNSS or lidar, if there is "
               "one: it gives the forward gain); keep the robot on one terrain, in an open "
               "area of about 6 x 6 m times the speed limit; then: skidsteer calibrate "
               "<bag> --robot R")

#: Vendor top speeds of the presets, m/s, used as the limit when the robot file has no
#: ``max_wheel_speed``: Clearpath Husky A200 1.0 m/s, Jackal 2.0 m/s, Warthog 18 km/h
#: (about 5 m/s; Clearpath product pages), Pioneer 3-AT 0.7 m/s (Adept MobileRobots
#: datasheet). Other robots: 1 m/s unless the robot file says more.
PRESET_SPEED_LIMITS = {"husky": 1.0, "jackal": 2.0, "warthog": 5.0, "pioneer3at": 0.7}

# side-speed ratios (v_r - v_l)/(v_r + v_l)... as (v_l, v_r) directions on the unit square:
# straight, gentle/medium/tight arcs, pivot on one side, spin; both turning directions.
_SHAPES = ((1.0, 1.0), (1.0, 0.6), (0.6, 1.0), (1.0, 0.2), (0.2, 1.0), (1.0, -0.4),
           (-0.4, 1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 0.0), (0.0, 1.0), (0.8, 0.4),
           (0.4, 0.8), (-1.0, -1.0), (-1.0, -0.5), (-0.5, -1.0))


@dataclass(frozen=True)
class Protocol:
    """Constant-command steps.

    Attributes
    ----------
    t_start : array (K,), s, start of each step;  duration : array (K,), s
    v : array (K,), m/s, body forward command;  omega : array (K,), rad/s, yaw-rate command
    v_left, v_right : arrays (K,), m/s, the side speeds the commands ask of the ideal drive
    track : m, used for the conversion;  robot : str, its name;  v_max : m/s, the limit
    """

    t_start: np.ndarray
    duration: np.ndarray
    v: np.ndarray
    omega: np.ndarray
    v_left: np.ndarray
    v_right: np.ndarray
    track: float
    robot: str
    v_max: float

    @property
    def total(self) -> float:
        """Length of the protocol, s."""
        return float(self.t_start[-1] + self.duration[-1])

    def command_at(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Commanded side speeds (m/s) at times ``t`` (s); zero after the end."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        k = np.searchsorted(self.t_start, t, side="right") - 1
        ok = (k >= 0) & (t < self.total)
        kk = np.clip(k, 0, len(self.v) - 1)
        return np.where(ok, self.v_left[kk], 0.0), np.where(ok, self.v_right[kk], 0.0)

    def schedule(self):
        """The side speeds as a :class:`~skidsteer.model.inputs.Schedule` (for simulation;
        the last step is followed by a stop)."""
        from ..model.inputs import Schedule

        return Schedule(np.r_[self.t_start, self.total], np.r_[self.v_left, 0.0],
                        np.r_[self.v_right, 0.0])

    def to_csv_text(self) -> str:
        lines = [f"# skidsteer calibration protocol for {self.robot}: track {self.track:g} m, "
                 f"v_max {self.v_max:g} m/s, {self.total:g} s",
                 "# " + RECORD_HINT,
                 "t_start,duration,v_x,omega,v_left,v_right"]
        for row in zip(self.t_start, self.duration, self.v, self.omega, self.v_left,
                       self.v_right):
            lines.append(",".join(f"{x:.6g}" for x in row))
        return "\n".join(lines) + "\n"

    def save_csv(self, path) -> None:
        """Write the steps as CSV (columns ``t_start`` s, ``duration`` s, ``v_x`` m/s,
        ``omega`` rad/s, ``v_left``, ``v_right`` m/s), atomically."""
        from ..base.io import atomic_write

        atomic_write(path, self.to_csv_text())

    def save_bag(self, path, *, topic: str = "/cmd_vel",
                 rate: float = PROTOCOL_DEFAULTS["rate"]) -> None:
        """Write a ROS 2 bag (sqlite3 folder) of ``geometry_msgs/msg/Twist`` on ``topic`` at
        ``rate`` Hz, stamps from 0 s; ``ros2 bag play path`` replays it. The folder is
        written beside and renamed into place (nothing is left on failure)."""
        import shutil
        import tempfile
        from pathlib import Path

        from .internal import import_rosbags

        import_rosbags()
        from rosbags.rosbag2 import Writer
        from rosbags.typesys import Stores, get_typestore

        rate = check_finite("rate", rate, positive=True)
        dest = Path(path)
        if dest.exists():
            raise InputError(str(dest), "exists: a bag is a folder and is not overwritten",
                             hint="remove it or choose another path")
        store = get_typestore(Stores.ROS2_HUMBLE)
        Twist = store.types["geometry_msgs/msg/Twist"]
        Vector3 = store.types["geometry_msgs/msg/Vector3"]
        tmp = Path(tempfile.mkdtemp(prefix=".protocol-", dir=dest.parent or "."))
        inner = tmp / "bag"
        try:
            with Writer(inner, version=8) as w:
                con = w.add_connection(topic, Twist.__msgtype__, typestore=store)
                n = int(math.floor(self.total * rate)) + 1
                for i in range(n):
                    t = i / rate
                    k = int(np.searchsorted(self.t_start, t, side="right") - 1)
                    v, om = (float(self.v[k]), float(self.omega[k])) if t < self.total \
                        else (0.0, 0.0)
                    msg = Twist(linear=Vector3(x=v, y=0.0, z=0.0),
                                angular=Vector3(x=0.0, y=0.0, z=om))
                    w.write(con, int(round(t * 1e9)), store.serialize_cdr(msg, Twist.__msgtype__))
            inner.rename(dest)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


def make_protocol(robot, *, duration: float = PROTOCOL_DEFAULTS["duration"],
                  step: float = PROTOCOL_DEFAULTS["step"], v_max: float | None = None,
                  rest: float = PROTOCOL_DEFAULTS["rest"], seed: int = 0) -> Protocol:
    """The command sweep for ``robot`` (module docstring).

    Parameters
    ----------
    robot : Robot, preset name or TOML path (its track converts commands; its
        ``max_wheel_speed`` limits them)
    duration : float, s, about this long (whole steps; 30 s to 30 min)
    step : float, s, length of each constant command (>= 3; DRIVE: 6)
    v_max : float, m/s, largest side speed asked for; default the robot's
        ``max_wheel_speed``, else the preset's vendor top speed
        (:data:`PRESET_SPEED_LIMITS`), else 1 m/s; beyond that limit it is refused.
    rest : float, s, each standstill (start, middle, end)
    seed : int, order of the moving steps after the first sweep (reproducible)
    """
    from ..model.robot import Robot

    rob = Robot.load(robot)
    duration = check_finite("duration", duration, positive=True)
    step = check_finite("step", step, positive=True)
    rest = check_finite("rest", rest, nonnegative=True)
    if step < 3.0:
        raise InputError("step", "must be >= 3 s (a step needs time to settle)", step)
    if not 30.0 <= duration <= 1800.0:
        raise InputError("duration", "must be between 30 and 1800 s", duration)
    from .provenance import preset_of

    limit = rob.max_wheel_speed
    why = "max_wheel_speed"
    if limit is None:
        limit = PRESET_SPEED_LIMITS.get(preset_of(rob) or "", PROTOCOL_DEFAULTS["v_max"])
        why = "the vendor top speed" if preset_of(rob) in PRESET_SPEED_LIMITS else \
            "the default limit without max_wheel_speed in the robot file"
    if v_max is None:
        v_max = limit
    v_max = check_finite("v_max", v_max, positive=True)
    if v_max > limit * (1 + 1e-9):
        raise InputError("v_max", f"is beyond the robot's limit ({why}: {limit:g} m/s)", v_max,
                         hint="a protocol must stay within the robot's limits")
    b = rob.track
    n_rest = 3 if rest > 0 else 0
    n_move = int(round((duration - n_rest * rest) / step))
    if n_move < 4:
        raise InputError("duration", f"leaves fewer than 4 moving steps of {step:g} s", duration)
    speeds = (0.4, 0.7, 1.0, 0.55, 0.85)
    rng = np.random.default_rng(seed)
    cmds = []
    for i in range(n_move):
        j = i % len(_SHAPES)
        lap = i // len(_SHAPES)
        if lap == 0:
            shape = _SHAPES[j]
        else:
            shape = _SHAPES[int(rng.integers(len(_SHAPES)))]
        s = speeds[(i + lap) % len(speeds)] * v_max
        cmds.append((shape[0] * s, shape[1] * s))
    vl, vr = (np.array(c) for c in zip(*cmds))
    half = n_move // 2
    segs = []
    if n_rest:
        segs.append((rest, 0.0, 0.0))
    segs += [(step, a, c) for a, c in zip(vl[:half], vr[:half])]
    if n_rest:
        segs.append((rest, 0.0, 0.0))
    segs += [(step, a, c) for a, c in zip(vl[half:], vr[half:])]
    if n_rest:
        segs.append((rest, 0.0, 0.0))
    dur = np.array([s[0] for s in segs])
    vl = np.array([s[1] for s in segs])
    vr = np.array([s[2] for s in segs])
    t0 = np.r_[0.0, np.cumsum(dur)[:-1]]
    v = 0.5 * (vl + vr)
    om = (vr - vl) / b
    return Protocol(t0, dur, v, om, vl, vr, float(b), rob.name, float(v_max))


def motor_lag(cmd_left, cmd_right, dt: float, tau: float):
    """Side speeds (m/s) that follow the commanded ones ``cmd_left``, ``cmd_right`` (m/s,
    arrays (T,) sampled every ``dt`` s) through a first-order lag of time constant ``tau``
    (s; 0: no lag), from rest: ``x_i = x_{i-1} + a (c_i - x_{i-1})``,
    ``a = 1 - exp(-dt / tau)``. Returns ``(left, right)``, arrays (T,)."""
    a = 1.0 - math.exp(-dt / tau) if tau > 0 else 1.0
    sl, sr = np.empty_like(cmd_left), np.empty_like(cmd_right)
    xl = xr = 0.0
    for i in range(sl.size):
        xl += a * (cmd_left[i] - xl)
        xr += a * (cmd_right[i] - xr)
        sl[i], sr[i] = xl, xr
    return sl, sr


def simulate_protocol(robot, protocol: Protocol, *, seed: int = 0, wheel_rate: float = 50.0,
                      gyro_rate: float = 100.0, wheel_noise: float = 0.01,
                      gyro_noise: float = 0.02, gyro_bias: float = 0.0, gyro_sign: int = 1,
                      gyro_delay: float = 0.0, motor_tau: float = 0.15):
    """A recording of ``protocol`` played on the dynamic model of ``robot`` (MODEL.md
    section 2, :func:`skidsteer.solve.simulate.simulate_batch` with RK4), with seeded
    sensor errors.

    The wheels follow the commands through a first-order motor lag ``motor_tau`` (s); the
    encoders read those side speeds at ``wheel_rate`` Hz with Gaussian noise
    ``wheel_noise`` (m/s); the gyro reads ``gyro_sign * (yaw_rate + gyro_bias)`` at
    ``gyro_rate`` Hz, ``gyro_delay`` s late, with Gaussian noise ``gyro_noise`` (rad/s).

    Returns a :class:`~skidsteer.calibration.gyro.GyroLog` (no pose), with
    ``info["truth"]`` holding the simulated time series (t s, yaw_rate rad/s, V_F m/s).
    """
    from ..model.inputs import Schedule
    from ..model.robot import Robot
    from ..solve.simulate import simulate_batch
    from .gyro import GyroLog

    rob = Robot.load(robot)
    rng = np.random.default_rng(seed)
    dt_in = 0.02
    tt = np.arange(0.0, protocol.total + 2.0, dt_in)
    cl, cr = protocol.command_at(tt)
    sl, sr = motor_lag(cl, cr, dt_in, motor_tau)
    # RK4: inputs that change every 0.02 s (each change restarts an adaptive step), and
    # the recordings stay those the calibration tests and documents were measured on
    traj = simulate_batch(rob, Schedule(tt, sl, sr), float(tt[-1]), sample_dt=0.005,
                          method="rk4")
    if not traj.success:
        raise InputError("robot", "the simulation of the protocol failed: " + traj.message)
    tw = np.arange(0.0, tt[-1], 1.0 / wheel_rate)
    vl = np.interp(tw, tt, sl) + wheel_noise * rng.standard_normal(tw.size)
    vr = np.interp(tw, tt, sr) + wheel_noise * rng.standard_normal(tw.size)
    tg = np.arange(0.0, tt[-1], 1.0 / gyro_rate)
    r = np.interp(tg - gyro_delay, traj.t, traj.yaw_rate)
    g = gyro_sign * (r + gyro_bias) + gyro_noise * rng.standard_normal(tg.size)
    return GyroLog(tw, vl, vr, tg, g, source=f"simulated protocol ({rob.name}, seed {seed})",
                   info={"truth": {"t": traj.t, "yaw_rate": traj.yaw_rate, "V_F": traj.V_F},
                         "format": "simulated"})


def write_recording_bag(log, path, *, wheel_radius: float, left_joints=("left_wheel_joint",),
                        right_joints=("right_wheel_joint",), imu_topic: str = "/imu/data",
                        wheel_topic: str = "/joint_states") -> None:
    """Write a :class:`~skidsteer.calibration.gyro.GyroLog` as the ROS 2 bag a robot running
    the protocol records: ``sensor_msgs/JointState`` (wheel velocities, rad/s = side speed /
    ``wheel_radius``) and ``sensor_msgs/Imu`` (``angular_velocity.z``, rad/s), header
    stamps from 1 s. For tests and examples of :func:`skidsteer.calibration.bags.read_bag_gyro`.
    """
    from pathlib import Path

    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    T = store.types
    JS, Imu = T["sensor_msgs/msg/JointState"], T["sensor_msgs/msg/Imu"]
    Header, Time = T["std_msgs/msg/Header"], T["builtin_interfaces/msg/Time"]
    V3, Q = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]
    r = check_finite("wheel_radius", wheel_radius, positive=True)
    names = list(left_joints) + list(right_joints)
    nl = len(left_joints)
    events = [(float(t), 0, i) for i, t in enumerate(log.t_wheel)]
    events += [(float(t), 1, i) for i, t in enumerate(log.t_gyro)]
    events.sort()
    zero9 = np.zeros(9)
    with Writer(Path(path), version=8) as w:
        cj = w.add_connection(wheel_topic, JS.__msgtype__, typestore=store)
        ci = w.add_connection(imu_topic, Imu.__msgtype__, typestore=store)
        for t, kind, i in events:
            ns = int(round((t + 1.0) * 1e9))
            hdr = Header(stamp=Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000),
                         frame_id="base_link")
            if kind == 0:
                wl, wr = log.v_left[i] / r, log.v_right[i] / r
                vel = np.array([wl] * nl + [wr] * (len(names) - nl))
                msg = JS(header=hdr, name=names, position=np.zeros(len(names)), velocity=vel,
                         effort=np.zeros(0))
                w.write(cj, ns, store.serialize_cdr(msg, JS.__msgtype__))
            else:
                msg = Imu(header=hdr, orientation=Q(x=0.0, y=0.0, z=0.0, w=1.0),
                          orientation_covariance=zero9,
                          angular_velocity=V3(x=0.0, y=0.0, z=float(log.gyro_z[i])),
                          angular_velocity_covariance=zero9,
                          linear_acceleration=V3(x=0.0, y=0.0, z=9.81),
                          linear_acceleration_covariance=zero9)
                w.write(ci, ns, store.serialize_cdr(msg, Imu.__msgtype__))
