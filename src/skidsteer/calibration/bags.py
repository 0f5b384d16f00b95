"""ROS 1 and ROS 2 bags as time series of side speeds and body twist (no ROS needed).

Reads bags with the ``rosbags`` library: ROS 1 ``*.bag`` files, ROS 2 bag folders (with
``metadata.yaml``) and their ``*.mcap`` / ``*.db3`` files.

- Wheel speeds: a ``sensor_msgs/JointState`` topic. Each side's speed is the mean velocity
  (rad/s) of its wheel joints times the wheel radius (m). Joints are given by name or
  guessed (:func:`guess_wheel_joints`). Messages without those joints are skipped; if no
  message carries velocities, joint positions are differentiated instead.
- Ground truth: a ``nav_msgs/Odometry`` topic (its twist is in the child frame, which is the
  body frame; if the twist is all zero the pose is differentiated) or a
  ``geometry_msgs/PoseStamped`` / ``PoseWithCovarianceStamped`` topic (the pose is
  differentiated to body-frame velocities, yaw unwrapped: eq. 2.1).
- Both streams are put on the ground-truth time base: wheel speeds are linearly
  interpolated at the ground-truth stamps inside the overlap of the two streams; stamps
  whose neighbouring wheel samples are more than ``max_gap`` apart are dropped.

- Gyro: :func:`read_bag_gyro` reads the ``JointState`` topic and a ``sensor_msgs/Imu``
  topic (``/imu/data``) each at its own rate, for calibration without ground truth
  (:mod:`skidsteer.calibration.gyro`).

See doc/data-formats.md.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..base.errors import InputError, check_finite
from .internal import import_rosbags
from .windows import STEADY_DEFAULTS, TimeSeries, body_twist_from_poses

__all__ = ["read_bag", "read_bag_gyro", "bag_has", "guess_wheel_joints", "parse_joint_list",
           "bag_topics", "JOINT_STATE", "GROUND_TRUTH_TYPES", "IMU"]

JOINT_STATE = "sensor_msgs/msg/JointState"
ODOMETRY = "nav_msgs/msg/Odometry"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
POSE_COV_STAMPED = "geometry_msgs/msg/PoseWithCovarianceStamped"
#: Message types accepted as ground truth.
GROUND_TRUTH_TYPES = (ODOMETRY, POSE_STAMPED, POSE_COV_STAMPED)

_LEFT_TOKENS = {"l", "fl", "rl", "bl", "ml", "lf", "lr", "lb", "lm"}
_RIGHT_TOKENS = {"r", "fr", "rr", "br", "mr", "rf", "rb", "rm"}


def _side_of(name: str) -> str | None:
    low = name.lower()
    left, right = "left" in low, "right" in low
    if left != right:
        return "left" if left else "right"
    if left and right:
        return None
    tokens = set(re.split(r"[^a-z0-9]+", low))
    left, right = bool(tokens & _LEFT_TOKENS), bool(tokens & _RIGHT_TOKENS)
    if left != right:
        return "left" if left else "right"
    return None


def guess_wheel_joints(names: Sequence[str]) -> tuple[list[str], list[str]]:
    """Left and right wheel joints among JointState ``names``.

    Joints whose name contains ``wheel`` are considered (all joints if none does); a joint
    is on the left if its name contains ``left`` (``front_left_wheel``,
    ``rear_left_wheel_joint``, ``left_wheel``) or a token ``l``, ``fl``, ``rl``, ``bl``,
    ``ml`` (``fl_wheel_jnt``), on the right likewise with ``right``/``r``, ``fr``, ``rr``,
    ``br``, ``mr``. Returns ``(left, right)`` lists, possibly empty.
    """
    names = list(dict.fromkeys(str(n) for n in names))
    wheels = [n for n in names if "wheel" in n.lower()]
    pool = wheels or names
    left = [n for n in pool if _side_of(n) == "left"]
    right = [n for n in pool if _side_of(n) == "right"]
    return left, right


def parse_joint_list(spec, field: str) -> list[tuple[str, float]] | None:
    """``"a,-b"`` or ``["a", "-b"]`` -> ``[("a", 1.0), ("b", -1.0)]``; None stays None."""
    if spec is None:
        return None
    items = spec.split(",") if isinstance(spec, str) else list(spec)
    out = []
    for item in items:
        if not isinstance(item, str):
            raise InputError(field, "must be joint names (strings)", item)
        name = item.strip()
        sign = 1.0
        if name.startswith("-"):
            sign, name = -1.0, name[1:].strip()
        elif name.startswith("+"):
            name = name[1:].strip()
        if not name:
            raise InputError(field, "has an empty joint name", spec)
        out.append((name, sign))
    if not out:
        raise InputError(field, "must name at least one joint", spec)
    return out


def _open(path, fmt: str | None):
    AnyReader, typestore = import_rosbags()
    p = Path(path)
    if not p.exists():
        raise InputError(str(p), "file not found")
    if fmt == "rosbag1" and p.is_dir():
        raise InputError(str(p), "is a folder, not a ROS 1 bag file")
    try:
        reader = AnyReader([p], default_typestore=typestore)
        reader.open()
    except Exception as exc:  # rosbags raises its own error types for damaged files
        raise InputError(str(p), f"cannot be read as a ROS bag ({type(exc).__name__}: "
                         f"{exc})") from None
    return reader


def _open_with_wheels(path, fmt: str | None, left_joints, right_joints,
                      wheel_topic: str | None):
    """The first steps of every bag reader: the wheel joint lists checked, the bag opened,
    its connections and its ``sensor_msgs/JointState`` ones picked. Returns
    ``(left_spec, right_spec, reader, conns, wconns)``; the reader is closed again if
    picking fails (the caller closes it otherwise)."""
    left_spec = parse_joint_list(left_joints, "left_joints")
    right_spec = parse_joint_list(right_joints, "right_joints")
    reader = _open(path, fmt)
    try:
        conns = list(reader.connections)
        wconns = _pick(conns, (JOINT_STATE,), wheel_topic, "wheel_topic",
                       "sensor_msgs/JointState", "joint_states")
    except BaseException:
        reader.close()
        raise
    return left_spec, right_spec, reader, conns, wconns


def bag_topics(path) -> dict[str, str]:
    """Topic -> message type of a bag."""
    reader = _open(path, None)
    try:
        return {c.topic: c.msgtype for c in reader.connections}
    finally:
        reader.close()


def _pick(conns, types, given: str | None, field: str, what: str, prefer: str):
    listing = ", ".join(f"{c.topic} ({c.msgtype})" for c in conns) or "none"
    if given is not None:
        hits = [c for c in conns if c.topic == given]
        if not hits:
            from ..base.errors import suggest

            raise InputError(field, "is not a topic of the bag", given,
                             hint=suggest(given, [c.topic for c in conns]) or
                             f"topics: {listing}")
        if hits[0].msgtype not in types:
            raise InputError(field, f"must be a {what} topic", f"{given} ({hits[0].msgtype})")
        return hits
    cands = [c for c in conns if c.msgtype in types]
    topics = list(dict.fromkeys(c.topic for c in cands))
    if not topics:
        raise InputError(field, f"no {what} topic in the bag", hint=f"topics: {listing}")
    if len(topics) > 1:
        named = [t for t in topics if t.rstrip("/").endswith(prefer)] if prefer else []
        if len(named) != 1:
            raise InputError(field, f"is ambiguous: the bag has several {what} topics",
                             topics, hint=f"choose one with {field}")
        topics = named
    return [c for c in cands if c.topic == topics[0]]


def _yaw(q) -> float:
    return float(np.arctan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z)))


def _stamps(header_ns: np.ndarray, bag_ns: np.ndarray, stamps: str) -> np.ndarray:
    use_header = stamps == "header" and header_ns.size and np.all(header_ns > 0)
    return (header_ns if use_header else bag_ns).astype(np.int64)


def _unique_sorted(t_ns: np.ndarray, *cols: np.ndarray):
    order = np.argsort(t_ns, kind="stable")
    t_ns = t_ns[order]
    keep = np.r_[True, np.diff(t_ns) > 0]
    return (t_ns[keep],) + tuple(c[order][keep] for c in cols)


def _chunks(t: np.ndarray, max_gap: float):
    cuts = np.flatnonzero(np.diff(t) > max_gap) + 1
    b = np.r_[0, cuts, t.size]
    return list(zip(b[:-1], b[1:]))


def read_bag(path, *, wheel_radius: float | None, left_joints=None, right_joints=None,
             wheel_topic: str | None = None, odom_topic: str | None = None,
             odom_source: str = "auto", stamps: str = "header",
             max_gap: float = STEADY_DEFAULTS["max_gap"], format: str | None = None
             ) -> TimeSeries:
    """Side speeds and ground-truth body twist of a bag, on one time base.

    Parameters
    ----------
    path : a ROS 1 ``*.bag``, a ROS 2 bag folder, or its ``*.mcap`` / ``*.db3`` file
    wheel_radius : float, m (required: JointState velocities are rad/s)
    left_joints, right_joints : comma-separated str or list of str, optional; a ``-``
        prefix negates a joint. Default: :func:`guess_wheel_joints` on the names seen.
    wheel_topic : str, optional, the JointState topic (default: the only one, or the one
        named ``*joint_states``)
    odom_topic : str, optional, the ground-truth topic (Odometry, PoseStamped or
        PoseWithCovarianceStamped; default: the only one)
    odom_source : ``"auto"``, ``"twist"`` or ``"pose"`` (Odometry only: use its twist, or
        differentiate its pose; auto uses the twist unless it is all zero)
    stamps : ``"header"`` or ``"bag"``: message header stamps (falling back to bag time for
        a topic whose header stamps are zero) or recording times
    max_gap : float, s: ground-truth stamps whose neighbouring wheel samples are further
        apart are dropped; poses are differentiated only within stretches without such gaps
    format : ``"rosbag1"``, ``"rosbag2"`` or None (only checked against the path)

    Returns
    -------
    TimeSeries: ``t`` in s from the first common sample (``info["t0"]``, s, is its absolute
    stamp), side speeds in m/s, body twist in m/s and rad/s; ``info`` records the topics,
    joints and sources used.
    """
    if wheel_radius is None:
        raise InputError("wheel_radius", "is needed to read a bag: JointState velocities are "
                         "rad/s", hint="give --wheel-radius (m) or a robot preset with one")
    radius = check_finite("wheel_radius", wheel_radius, positive=True)
    max_gap = check_finite("max_gap", max_gap, positive=True)
    if odom_source not in ("auto", "twist", "pose"):
        raise InputError("odom_source", "must be 'auto', 'twist' or 'pose'", odom_source)
    if stamps not in ("header", "bag"):
        raise InputError("stamps", "must be 'header' or 'bag'", stamps)
    src = str(path)
    left_spec, right_spec, reader, conns, wconns = _open_with_wheels(
        path, format, left_joints, right_joints, wheel_topic)
    try:
        gconns = _pick(conns, GROUND_TRUTH_TYPES, odom_topic, "odom_topic",
                       "ground-truth (nav_msgs/Odometry or geometry_msgs/PoseStamped)", "")
        gtype = gconns[0].msgtype
        if odom_source == "twist" and gtype != ODOMETRY:
            raise InputError("odom_source", "'twist' needs a nav_msgs/Odometry topic",
                             f"{gconns[0].topic} ({gtype})")
        joints = _JointLog()
        gt = _PoseLog()
        wids = {id(c) for c in wconns}
        try:
            for con, bag_ns, raw in reader.messages(connections=wconns + gconns):
                msg = reader.deserialize(raw, con.msgtype)
                if id(con) in wids:
                    joints.add(msg, bag_ns)
                else:
                    gt.add(msg, bag_ns, con.msgtype)
        except InputError:
            raise
        except Exception as exc:
            raise InputError(src, f"cannot be read as a ROS bag ({type(exc).__name__}: "
                             f"{exc})") from None
    finally:
        is2 = bool(getattr(reader, "is2", False))
        reader.close()

    wheel_t, v_left, v_right, joint_info = joints.side_speeds(left_spec, right_spec, stamps,
                                                              radius, wconns[0].topic)
    g_t, vx, vy, yaw_rate, how = gt.body_twist(stamps, odom_source, max_gap, gconns[0].topic)

    # common time base: ground-truth stamps inside the wheel stream, without wheel gaps
    n_w = wheel_t.size
    inside = (g_t >= wheel_t[0]) & (g_t <= wheel_t[-1])
    k = np.searchsorted(wheel_t, g_t, side="right")
    gap = wheel_t[np.minimum(k, n_w - 1)] - wheel_t[np.clip(k - 1, 0, n_w - 1)]
    ok = inside & (gap <= max_gap)
    if np.count_nonzero(ok) < 2:
        raise InputError(src, f"has too few samples where wheel speeds "
                         f"({wconns[0].topic}: {n_w}) and ground truth "
                         f"({gconns[0].topic}: {g_t.size}) overlap",
                         int(np.count_nonzero(ok)))
    t = g_t[ok]
    vl = np.interp(t, wheel_t, v_left)
    vr = np.interp(t, wheel_t, v_right)
    t0 = float(t[0])
    info = {"format": "rosbag2" if is2 else "rosbag1",
            "wheel_topic": wconns[0].topic, "odom_topic": gconns[0].topic,
            "odom_type": gtype, "ground_truth": how, "t0": t0, **joint_info,
            "wheel_radius": radius, "stamps": stamps}
    return TimeSeries(t - t0, vl, vr, vx[ok], vy[ok], yaw_rate[ok], source=src, info=info)


class _JointLog:
    """JointState messages, kept as per-message name -> (velocity, position) maps."""

    def __init__(self) -> None:
        self.header: list[int] = []
        self.bag: list[int] = []
        self.msgs: list[dict[str, tuple[float, float]]] = []
        self.seen: dict[str, None] = {}

    def add(self, msg, bag_ns: int) -> None:
        names = list(msg.name)
        vel = np.asarray(msg.velocity, dtype=float)
        pos = np.asarray(msg.position, dtype=float)
        nan = float("nan")
        entry = {n: (float(vel[i]) if vel.size == len(names) else nan,
                     float(pos[i]) if pos.size == len(names) else nan)
                 for i, n in enumerate(names)}
        self.seen.update(dict.fromkeys(names))
        self.msgs.append(entry)
        st = msg.header.stamp
        self.header.append(int(st.sec) * 1_000_000_000 + int(st.nanosec))
        self.bag.append(int(bag_ns))

    def side_speeds(self, left_spec, right_spec, stamps, radius, topic):
        seen = list(self.seen)
        if not self.msgs:
            raise InputError("wheel_topic", "has no messages", topic)
        shown = ", ".join(seen[:20]) + (" ..." if len(seen) > 20 else "") or "none"
        specs = {}
        guess_l, guess_r = guess_wheel_joints(seen)
        for side, spec, guess in (("left", left_spec, guess_l), ("right", right_spec, guess_r)):
            if spec is None:
                if not guess:
                    raise InputError(f"{side}_joints", f"no {side} wheel joints found in "
                                     f"{topic}", hint=f"joint names seen: {shown}; give them "
                                     f"with --left-joints/--right-joints")
                spec = [(n, 1.0) for n in guess]
            missing = [n for n, _ in spec if n not in self.seen]
            if missing:
                raise InputError(f"{side}_joints", f"names joints that are not in {topic}",
                                 missing, hint=f"joint names seen: {shown}")
            specs[side] = spec
        both = specs["left"] + specs["right"]
        header = np.array(self.header, dtype=np.int64)
        bag = np.array(self.bag, dtype=np.int64)
        rows = [i for i, m in enumerate(self.msgs) if all(n in m for n, _ in both)]
        if not rows:
            raise InputError("wheel_topic", "has no message with all the wheel joints "
                             f"{[n for n, _ in both]}", topic)
        rows = np.array(rows)
        t_ns = _stamps(header[rows], bag[rows], stamps)

        def values(k):   # k = 0 velocity, 1 position; (len(rows), joints) per side
            return {side: np.array([[self.msgs[i][n][k] * s for n, s in specs[side]]
                                    for i in rows]) for side in specs}

        vel = values(0)
        source = "velocity"
        if not all(np.all(np.isfinite(v)) for v in vel.values()):
            has = np.all(np.isfinite(vel["left"]), axis=1) & np.all(np.isfinite(vel["right"]),
                                                                    axis=1)
            if np.count_nonzero(has) >= 2:
                t_ns = t_ns[has]
                vel = {k: v[has] for k, v in vel.items()}
            else:
                pos = values(1)
                good = np.all(np.isfinite(pos["left"]), axis=1) & \
                    np.all(np.isfinite(pos["right"]), axis=1)
                if np.count_nonzero(good) < 2:
                    raise InputError("wheel_topic", "has neither velocities nor positions "
                                     "for the wheel joints", topic)
                t_ns, pl, pr = _unique_sorted(t_ns[good], pos["left"][good], pos["right"][good])
                ts = t_ns * 1e-9
                vel = {"left": np.gradient(pl, ts, axis=0), "right": np.gradient(pr, ts, axis=0)}
                source = "position (differentiated)"
        t_ns, wl, wr = _unique_sorted(t_ns, vel["left"].mean(axis=1), vel["right"].mean(axis=1))
        info = {"left_joints": [("-" if s < 0 else "") + n for n, s in specs["left"]],
                "right_joints": [("-" if s < 0 else "") + n for n, s in specs["right"]],
                "wheel_speed_from": source}
        return t_ns * 1e-9, radius * wl, radius * wr, info


class _PoseLog:
    """Ground-truth messages: pose (x, y, yaw) and, for Odometry, the body twist."""

    def __init__(self) -> None:
        self.header: list[int] = []
        self.bag: list[int] = []
        self.pose: list[tuple[float, float, float]] = []
        self.twist: list[tuple[float, float, float]] = []
        self.msgtype = ""

    def add(self, msg, bag_ns: int, msgtype: str) -> None:
        self.msgtype = msgtype
        pose = msg.pose.pose if msgtype in (ODOMETRY, POSE_COV_STAMPED) else msg.pose
        p, q = pose.position, pose.orientation
        self.pose.append((float(p.x), float(p.y), _yaw(q)))
        if msgtype == ODOMETRY:
            tw = msg.twist.twist
            self.twist.append((float(tw.linear.x), float(tw.linear.y), float(tw.angular.z)))
        st = msg.header.stamp
        self.header.append(int(st.sec) * 1_000_000_000 + int(st.nanosec))
        self.bag.append(int(bag_ns))

    def body_twist(self, stamps, odom_source, max_gap, topic):
        if not self.pose:
            raise InputError("odom_topic", "has no messages", topic)
        t_ns = _stamps(np.array(self.header, dtype=np.int64), np.array(self.bag, dtype=np.int64),
                       stamps)
        pose = np.array(self.pose)
        tw = np.array(self.twist) if self.twist else np.zeros((0, 3))
        if tw.size:
            t_ns, pose, tw = _unique_sorted(t_ns, pose, tw)
        else:
            t_ns, pose = _unique_sorted(t_ns, pose)
        t = t_ns * 1e-9
        use_twist = odom_source == "twist" or (odom_source == "auto" and tw.size
                                               and np.any(tw != 0))
        if use_twist:
            return t, tw[:, 0], tw[:, 1], tw[:, 2], "twist"
        out = np.full((3, t.size), np.nan)
        for a, b in _chunks(t, max_gap):
            if b - a >= 2:
                out[:, a:b] = body_twist_from_poses(t[a:b], *pose[a:b].T)
        keep = np.all(np.isfinite(out), axis=0)
        if np.count_nonzero(keep) < 2:
            raise InputError("odom_topic", "has too few poses to differentiate (at least 2 "
                             f"within max_gap = {max_gap:g} s of each other)", topic)
        return t[keep], out[0, keep], out[1, keep], out[2, keep], "pose (differentiated)"


# ----- encoders + gyro (no ground truth needed) -------------------------------------------
IMU = "sensor_msgs/msg/Imu"


def bag_has(path, odom_topic: str | None = None, imu_topic: str | None = None
            ) -> tuple[bool, bool]:
    """Whether a bag has a ground-truth topic and a ``sensor_msgs/Imu`` topic (the given
    names, or any of those types)."""
    topics = bag_topics(path)
    pose = (topics.get(odom_topic) in GROUND_TRUTH_TYPES) if odom_topic else \
        any(t in GROUND_TRUTH_TYPES for t in topics.values())
    imu = (topics.get(imu_topic) == IMU) if imu_topic else IMU in topics.values()
    return bool(pose), bool(imu)


def read_bag_gyro(path, *, wheel_radius: float | None, imu_topic: str | None = None,
                  left_joints=None, right_joints=None, wheel_topic: str | None = None,
                  odom_topic: str | None = None, odom_source: str = "auto",
                  stamps: str = "header", max_gap: float = STEADY_DEFAULTS["max_gap"]):
    """Encoder side speeds and the gyro of a bag, each at its own rate, as a
    :class:`~skidsteer.calibration.gyro.GyroLog`.

    Parameters as for :func:`read_bag`, and ``imu_topic``: the ``sensor_msgs/Imu`` topic
    (default the only one, or the one named ``*imu/data``); its ``angular_velocity.z``
    (rad/s) is the gyro rate. A ground-truth topic, when the bag has one, gives the forward
    speed. Stamps that step back by more than 0.5 s in recording order are a clock jump
    (an InputError).
    """
    from .gyro import GyroLog

    if wheel_radius is None:
        raise InputError("wheel_radius", "is needed to read a bag: JointState velocities are "
                         "rad/s", hint="give --wheel-radius (m) or a robot preset with one")
    radius = check_finite("wheel_radius", wheel_radius, positive=True)
    src = str(path)
    left_spec, right_spec, reader, conns, wconns = _open_with_wheels(
        path, None, left_joints, right_joints, wheel_topic)
    try:
        iconns = _pick(conns, (IMU,), imu_topic, "imu_topic", "sensor_msgs/Imu", "imu/data")
        gts = [c for c in conns if c.msgtype in GROUND_TRUTH_TYPES]
        gconns = _pick(conns, GROUND_TRUTH_TYPES, odom_topic, "odom_topic", "ground-truth",
                       "") if (odom_topic or gts) else []
        joints, gt = _JointLog(), _PoseLog()
        g_head, g_bag, g_z = [], [], []
        wids, iids = {id(c) for c in wconns}, {id(c) for c in iconns}
        try:
            for con, bag_ns, raw in reader.messages(connections=wconns + iconns + gconns):
                msg = reader.deserialize(raw, con.msgtype)
                if id(con) in wids:
                    joints.add(msg, bag_ns)
                elif id(con) in iids:
                    st = msg.header.stamp
                    g_head.append(int(st.sec) * 1_000_000_000 + int(st.nanosec))
                    g_bag.append(int(bag_ns))
                    g_z.append(float(msg.angular_velocity.z))
                else:
                    gt.add(msg, bag_ns, con.msgtype)
        except InputError:
            raise
        except Exception as exc:
            raise InputError(src, f"cannot be read as a ROS bag ({type(exc).__name__}: "
                             f"{exc})") from None
    finally:
        reader.close()
    if not g_z:
        raise InputError("imu_topic", "has no messages", iconns[0].topic)
    for name, raw in (("imu stamps", g_head), ("joint_states stamps", joints.header)):
        ns = np.asarray(raw, dtype=np.int64)
        if ns.size > 1 and np.all(ns > 0) and stamps == "header":
            back = np.diff(ns) < -500_000_000
            if np.any(back):
                k = int(np.flatnonzero(back)[0])
                raise InputError(name, f"clock jumps back by {-np.diff(ns)[k] * 1e-9:.3g} s at "
                                 f"message {k + 1}", hint="cut the bag there")
    wheel_t, v_left, v_right, joint_info = joints.side_speeds(left_spec, right_spec, stamps,
                                                              radius, wconns[0].topic)
    t_ns, gz = _unique_sorted(_stamps(np.array(g_head, dtype=np.int64),
                                      np.array(g_bag, dtype=np.int64), stamps),
                              np.array(g_z))
    t0 = float(wheel_t[0])
    pose = {}
    if gconns:
        pt, vx, vy, yr, how = gt.body_twist(stamps, odom_source, max_gap, gconns[0].topic)
        pose = dict(t_pose=pt - t0, v_x_pose=vx, v_y_pose=vy, yaw_rate_pose=yr)
    info = {"format": "rosbag", "wheel_topic": wconns[0].topic, "imu_topic": iconns[0].topic,
            "odom_topic": gconns[0].topic if gconns else None, "t0": t0, **joint_info,
            "wheel_radius": radius, "stamps": stamps}
    return GyroLog(wheel_t - t0, v_left, v_right, t_ns * 1e-9 - t0, gz, source=src,
                   info=info, **pose)
