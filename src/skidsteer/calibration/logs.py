"""Recorded robot data: steady windows of measured side speeds and body twist.

A :class:`SteadyWindows` table holds one row per window in which a constant command was held
and the robot had settled: mean measured side speeds and mean body twist. The DRIVE data
sets shipped in ``skidsteer/data`` (see its README for source and license) are in this
form and load with :func:`load_steady_csv` as they are.

CSV columns (SI units; extra columns are ignored):

| column | unit | meaning |
|---|---|---|
| ``v_left``, ``v_right`` | m/s | side circumferential speeds |
| ``wheel_left_rad_s``, ``wheel_right_rad_s`` | rad/s | used with a wheel radius when ``v_left``/``v_right`` are absent |
| ``v_x``, ``v_y`` | m/s | body-frame velocity (x forward, y left) |
| ``yaw_rate`` | rad/s | counter-clockwise positive |

Optional columns ``v_left_std``, ``v_right_std``, ``v_x_std``, ``v_y_std``, ``yaw_rate_std``
(standard deviation inside each window, same units), ``n_samples``, ``t_start``, ``t_end`` (s)
are read when present; :meth:`SteadyWindows.to_csv` writes them.

Time series (recorded logs) are loaded as a :class:`TimeSeries` and reduced to steady
windows by :func:`detect_steady_windows`. A time-series CSV has a ``t`` column (s) and the
wheel columns above, plus either the body twist ``v_x``, ``v_y``, ``yaw_rate`` or a world
pose ``x``, ``y`` (m), ``yaw`` (rad) from which the twist is derived
(:func:`body_twist_from_poses`). ROS 1 and ROS 2 bags are read by :mod:`skidsteer.calibration.bags`.
:func:`load_log` reads any of these. See doc/data-formats.md.
"""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path

import numpy as np

from ..base.errors import InputError, check_finite
from .gyroinfo import GainSource
from .windows import (OPTIONAL_COLUMNS, STEADY_DEFAULTS, SteadyWindows, TimeSeries,
                      WindowOptions, body_twist_from_poses)

__all__ = ["load_steady_csv", "dataset_path", "DATASETS", "DATASET_CONTEXT",
           "load_timeseries_csv", "load_timeseries", "load_log", "load_gyro_csv", "LOG_FORMATS",
           "YAW_SOURCES"]

#: Shipped data sets: name -> (file, wheel radius m, nominal track m, vendor track m,
#: vendor wheelbase m, robot mass kg). From the DRIVE data sets (data/README.md). Since
#: issue 19 the files' ``v_x, v_y, yaw_rate`` are the lidar-pose slopes (DRIVE's own window
#: means, biased high by 2-21 %, are kept as ``*_icp``); the names of the first two sets are
#: unchanged and now load the corrected columns. ``*_all`` hold every window of a run (the
#: first, transitory window of each 6-s command step too) with ``steady``/``transitory``.
DATASETS = {
    "warthog_asphalt": ("warthog_asphalt_steady.csv", 0.30, 1.08, 1.136, 0.915, 260.0),
    "husky_deflated_tile": ("husky_deflated_tile_steady.csv", 0.1651, 0.55, 0.571, 0.512,
                            50.0),
    "warthog_sand": ("warthog_sand_steady.csv", 0.30, 1.08, 1.136, 0.915, 260.0),
    "husky_wetgrass": ("husky_wetgrass_steady.csv", 0.1651, 0.55, 0.571, 0.512, 50.0),
    "warthog_asphalt_all": ("warthog_asphalt_all.csv", 0.30, 1.08, 1.136, 0.915, 260.0),
    "husky_deflated_tile_all": ("husky_deflated_tile_all.csv", 0.1651, 0.55, 0.571, 0.512,
                                50.0),
    "warthog_sand_all": ("warthog_sand_all.csv", 0.30, 1.08, 1.136, 0.915, 260.0),
    "husky_wetgrass_all": ("husky_wetgrass_all.csv", 0.1651, 0.55, 0.571, 0.512, 50.0),
}

#: The robot preset and the terrain (:mod:`skidsteer.model.terrain`) of each shipped set.
DATASET_CONTEXT = {
    "warthog_asphalt": ("warthog", "asphalt"),
    "husky_deflated_tile": ("husky", "tile"),
    "warthog_sand": ("warthog", "sand"),
    "husky_wetgrass": ("husky", "grass"),
}
for _k in list(DATASET_CONTEXT):
    DATASET_CONTEXT[_k + "_all"] = DATASET_CONTEXT[_k]


def dataset_path(name: str) -> Path:
    """Path of a shipped data set (see :data:`DATASETS`)."""
    if name not in DATASETS:
        from ..base.errors import suggest

        raise InputError("dataset", "is not a shipped data set", name,
                         hint=suggest(name, DATASETS) or "data sets: " + ", ".join(DATASETS))
    return Path(__file__).resolve().parents[1] / "data" / DATASETS[name][0]


def _shipped(path) -> bool:
    """True if ``path`` names a shipped data set and no local file of that name exists (a
    local path always wins: :func:`skidsteer.base.io.shipped_name`)."""
    from ..base.io import shipped_name

    return shipped_name(path, DATASETS) is not None


class LogTable:
    """A CSV file read as named columns of numbers (lines starting with ``#`` skipped)."""

    def __init__(self, path) -> None:
        p = dataset_path(str(path)) if _shipped(path) else Path(path)
        from ..base.io import read_text

        text = read_text(p, "CSV file")
        lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
        reader = csv.DictReader(lines)
        self.path = p
        self.cols = [c.strip() for c in (reader.fieldnames or [])]
        reader.fieldnames = self.cols
        self.rows = list(reader)

    def has(self, *names: str) -> bool:
        return all(n in self.cols for n in names)

    def need(self, names, what: str = "") -> None:
        missing = [c for c in names if c not in self.cols]
        if missing:
            raise InputError(f"{self.path}", "needs the columns " + ", ".join(missing)
                             + (f" ({what})" if what else ""),
                             hint=f"it has {len(self.cols)}: " + ", ".join(self.cols))
        if not self.rows:
            raise InputError(str(self.path), "has no data rows")

    def column(self, name: str) -> np.ndarray:
        try:
            return np.array([float(r[name]) for r in self.rows])
        except (TypeError, ValueError) as exc:
            raise InputError(f"{self.path}: {name}", f"has a value that is not a number ({exc})") \
                from None

    def wheels(self, wheel_radius) -> tuple[np.ndarray, np.ndarray]:
        if self.has("v_left", "v_right"):
            return self.column("v_left"), self.column("v_right")
        if self.has("wheel_left_rad_s", "wheel_right_rad_s"):
            if wheel_radius is None:
                raise InputError("wheel_radius", "is needed: the file has wheel angular speeds "
                                 "(rad/s) but no v_left, v_right (m/s)")
            r = check_finite("wheel_radius", wheel_radius, positive=True)
            return r * self.column("wheel_left_rad_s"), r * self.column("wheel_right_rad_s")
        raise InputError(str(self.path), "needs the columns v_left, v_right (m/s) or "
                         "wheel_left_rad_s, wheel_right_rad_s (rad/s)", self.cols)


#: Values of ``yaw_source``: ``"auto"`` (the pose or twist when the log has one, else the
#: gyro), ``"pose"`` (lidar, mocap, GNSS: the twist or the differentiated pose) or ``"imu"``
#: (the gyro's z rate; see :mod:`skidsteer.calibration.gyro`).
YAW_SOURCES = ("auto", "pose", "imu")
#: Gyro columns of a CSV, in order of preference (rad/s).
GYRO_COLUMNS = ("gyro_z", "yaw_rate_imu")


def _yaw_source(yaw_source: str, has_pose: bool, has_gyro: bool, where: str,
                cols=None) -> str:
    """The yaw source to use; an error names what is missing and, given ``cols`` (a CSV's
    column names), every column the file has."""
    hint = f"it has {len(cols)}: " + ", ".join(cols) if cols is not None else ""
    if yaw_source not in YAW_SOURCES:
        raise InputError("yaw_source", "must be one of " + ", ".join(YAW_SOURCES), yaw_source)
    if yaw_source == "auto":
        if has_pose:
            return "pose"
        if has_gyro:
            return "imu"
        raise InputError(where, "needs the columns of a body twist (v_x, v_y, yaw_rate), a "
                         "pose (x, y, yaw) or a gyro (gyro_z or yaw_rate_imu, rad/s): no yaw "
                         "ground truth", hint=hint)
    if yaw_source == "imu" and not has_gyro:
        raise InputError(where, "has no gyro (columns gyro_z or yaw_rate_imu, a sensor_msgs/Imu "
                         "topic, or --imu FILE) for yaw_source 'imu'", hint=hint)
    if yaw_source == "pose" and not has_pose:
        raise InputError(where, "has no pose or body twist (v_x, v_y, yaw_rate, or their "
                         "*_pose columns) for yaw_source 'pose'", hint=hint)
    return yaw_source


def load_steady_csv(path, *, wheel_radius: float | None = None,
                    yaw_source: str = "auto") -> SteadyWindows:
    """Read a CSV of steady windows (columns in the module docstring).

    Parameters
    ----------
    path : file path, or the name of a shipped data set (``warthog_asphalt``,
        ``husky_deflated_tile``)
    wheel_radius : float, m, optional
        Needed only if the file has wheel angular speeds but no ``v_left``/``v_right``.
    yaw_source : ``"auto"``, ``"pose"`` or ``"imu"`` (:data:`YAW_SOURCES`). With ``"imu"``
        (and with ``"auto"`` when the file has a gyro column but no twist) the yaw rate is
        the window-mean gyro rate ``yaw_rate_imu`` (or ``gyro_z``), rad/s: its sign is
        detected (it must turn with ``v_right - v_left``) and reversed if need be, and the
        mean gyro rate of the windows at rest is removed as its bias.

    Columns ``v_x_pose``, ``v_y_pose``, ``yaw_rate_pose`` (the DRIVE tables' unbiased
    pose-slope velocities) are preferred to ``v_x``, ``v_y``, ``yaw_rate`` when present.
    """
    tab = LogTable(path)
    pose = ("v_x_pose", "v_y_pose", "yaw_rate_pose")
    twist = pose if tab.has(*pose) else ("v_x", "v_y", "yaw_rate")
    gcol = next((c for c in GYRO_COLUMNS if tab.has(c)), None)
    src = _yaw_source(yaw_source, tab.has(*twist), gcol is not None, str(tab.path),
                      tab.cols)
    if src == "pose":
        tab.need(twist)
    elif not tab.rows:
        raise InputError(str(tab.path), "has no data rows")
    vl, vr = tab.wheels(wheel_radius)
    opt = {k: tab.column(k) for k in OPTIONAL_COLUMNS if tab.has(k)}
    info = {"format": "steady-csv", "wheel_radius": wheel_radius,
            "columns": list(twist) if src == "pose" else [gcol], "yaw_source": src}
    ginfo = None
    if src == "pose":
        vx, vy, yaw = (tab.column(c) for c in twist)
    else:
        from .gyro import window_gyro

        yaw, ginfo = window_gyro(vl, vr, tab.column(gcol))
        if tab.has(*twist):
            vx, vy = tab.column(twist[0]), tab.column(twist[1])
            ginfo = dataclasses.replace(ginfo, forward_gain=GainSource.POSE)
        else:
            vx, vy = 0.5 * (vl + vr), 0 * vl
    try:
        return SteadyWindows(vl, vr, vx, vy, yaw, source=str(tab.path), **opt, info=info,
                             gyro=ginfo)
    except InputError as exc:
        raise InputError(f"{tab.path}: {exc.field}", exc.rule, exc.value) from None


def load_timeseries_csv(path, *, wheel_radius: float | None = None) -> TimeSeries:
    """Read a time-series CSV (one row per sample; columns in doc/data-formats.md).

    Columns: ``t`` (s); ``v_left``, ``v_right`` (m/s) or ``wheel_left_rad_s``,
    ``wheel_right_rad_s`` (rad/s, times ``wheel_radius`` m); and either ``v_x``, ``v_y``
    (m/s), ``yaw_rate`` (rad/s) or world poses ``x``, ``y`` (m), ``yaw`` (rad). When both
    are present the twist is used. Rows must be in time order.
    """
    tab = LogTable(path)
    tab.need(("t",), "time in seconds")
    t = tab.column("t")
    vl, vr = tab.wheels(wheel_radius)
    if tab.has("v_x", "v_y", "yaw_rate"):
        vx, vy, r = tab.column("v_x"), tab.column("v_y"), tab.column("yaw_rate")
        how = "twist"
    elif tab.has("x", "y", "yaw"):
        try:
            vx, vy, r = body_twist_from_poses(t, tab.column("x"), tab.column("y"),
                                              tab.column("yaw"))
        except InputError as exc:
            raise InputError(f"{tab.path}: {exc.field}", exc.rule, exc.value) from None
        how = "pose"
    else:
        raise InputError(str(tab.path), "needs the body twist columns v_x, v_y, yaw_rate or "
                         "the pose columns x, y, yaw", tab.cols)
    try:
        return TimeSeries(t, vl, vr, vx, vy, r, source=str(tab.path),
                          info={"format": "timeseries-csv", "ground_truth": how,
                                "wheel_radius": wheel_radius})
    except InputError as exc:
        raise InputError(f"{tab.path}: {exc.field}", exc.rule, exc.value) from None


def _imu_sibling(path: Path) -> Path | None:
    """``x_imu.csv`` beside a ``x_wheels.csv`` (the BorealTC layout), if it exists."""
    name = path.name
    if name.endswith("_wheels.csv"):
        p = path.with_name(name[:-len("_wheels.csv")] + "_imu.csv")
        if p.is_file():
            return p
    return None


def _gyro_of(tab: "LogTable") -> str | None:
    return next((c for c in GYRO_COLUMNS if tab.has(c)), None)


def load_gyro_csv(path, *, imu=None, wheel_radius: float | None = None):
    """Read encoder and gyro streams from time-series CSVs as a
    :class:`~skidsteer.calibration.gyro.GyroLog`.

    Parameters
    ----------
    path : a time-series CSV with ``t`` (s) and the wheel columns; the gyro is its column
        ``gyro_z`` (or ``yaw_rate_imu``), rad/s, or comes from ``imu``
    imu : path of a second CSV with ``t`` (s, the same clock) and ``gyro_z`` (rad/s) at its
        own rate; default: ``x_imu.csv`` beside a ``x_wheels.csv`` (BorealTC's layout)
    wheel_radius : float, m, for wheel angular speeds

    A pose (``x``, ``y``, ``yaw``) or twist (``v_x``, ``v_y``, ``yaw_rate``) in ``path`` is
    kept for the forward gain.
    """
    from .gyro import GyroLog

    tab = LogTable(path)
    tab.need(("t",), "time in seconds")
    t = tab.column("t")
    vl, vr = tab.wheels(wheel_radius)
    imu_path = Path(imu) if imu is not None else (None if _gyro_of(tab) else
                                                  _imu_sibling(tab.path))
    if imu_path is not None:
        itab = LogTable(imu_path)
        itab.need(("t",), "time in seconds")
        gcol = _gyro_of(itab)
        if gcol is None:
            raise InputError(str(itab.path), "needs a gyro column gyro_z (rad/s)", itab.cols)
        tg, g = itab.column("t"), itab.column(gcol)
        where = f"{tab.path} + {itab.path}"
    else:
        gcol = _gyro_of(tab)
        if gcol is None:
            raise InputError(str(tab.path), "has no gyro (column gyro_z, rad/s) and no --imu "
                             "file")
        tg, g = t, tab.column(gcol)
        where = str(tab.path)
    pose = {}
    if tab.has("x", "y", "yaw"):
        from .windows import body_twist_from_poses

        vx, vy, yr = body_twist_from_poses(t, tab.column("x"), tab.column("y"),
                                           tab.column("yaw"))
        pose = dict(t_pose=t, v_x_pose=vx, v_y_pose=vy, yaw_rate_pose=yr)
    elif tab.has("v_x", "v_y", "yaw_rate"):
        pose = dict(t_pose=t, v_x_pose=tab.column("v_x"), v_y_pose=tab.column("v_y"),
                    yaw_rate_pose=tab.column("yaw_rate"))
    try:
        return GyroLog(t, vl, vr, tg, g, source=where,
                       info={"format": "timeseries-csv", "wheel_radius": wheel_radius,
                             "imu_file": None if imu_path is None else str(imu_path),
                             "gyro_column": gcol}, **pose)
    except InputError as exc:
        raise InputError(f"{where}: {exc.field}", exc.rule, exc.value) from None


def _gyro_log(path, fmt, yaw_source, *, imu, imu_topic, wheel_radius, **bag):
    """The log's :class:`~skidsteer.calibration.gyro.GyroLog` when the yaw rate is to come
    from its gyro (``yaw_source`` resolved as in :func:`_yaw_source`), else None."""
    if yaw_source not in YAW_SOURCES:
        raise InputError("yaw_source", "must be one of " + ", ".join(YAW_SOURCES), yaw_source)
    if fmt == "timeseries-csv":
        tab = LogTable(path)
        has_pose = tab.has("v_x", "v_y", "yaw_rate") or tab.has("x", "y", "yaw")
        has_gyro = (imu is not None or _gyro_of(tab) is not None
                    or _imu_sibling(tab.path) is not None)
        if _yaw_source(yaw_source, has_pose, has_gyro, str(tab.path), tab.cols) != "imu":
            return None
        return load_gyro_csv(path, imu=imu, wheel_radius=wheel_radius)
    from .bags import bag_has, read_bag_gyro

    has_pose, has_gyro = bag_has(path, bag.get("odom_topic"), imu_topic)
    if not has_pose and not has_gyro and yaw_source == "auto":
        raise InputError("odom_topic", "no ground-truth (nav_msgs/Odometry or geometry_msgs/"
                         "PoseStamped) topic in the bag, and no sensor_msgs/Imu gyro: no yaw "
                         "ground truth", str(path))
    if _yaw_source(yaw_source, has_pose, has_gyro, str(path)) != "imu":
        return None
    return read_bag_gyro(path, wheel_radius=wheel_radius, imu_topic=imu_topic, **bag)


# ----- one entry point ------------------------------------------------------------------
#: Formats :func:`load_log` reads (``"auto"`` picks one from the path).
LOG_FORMATS = ("auto", "steady-csv", "timeseries-csv", "rosbag1", "rosbag2")


def detect_format(path) -> str:
    """The format of ``path``: a shipped data set name or a CSV without a ``t`` column is
    ``steady-csv``; a CSV with one ``timeseries-csv``; ``*.bag`` ``rosbag1``; a folder
    with ``metadata.yaml``, ``*.mcap`` or ``*.db3`` ``rosbag2``."""
    text = str(path)
    if _shipped(path):
        return "steady-csv"
    p = Path(path)
    if p.is_dir():
        if (p / "metadata.yaml").is_file():
            return "rosbag2"
        raise InputError(text, "is a folder but not a ROS 2 bag (it has no metadata.yaml)")
    suffix = p.suffix.lower()
    if suffix == ".bag":
        return "rosbag1"
    if suffix in (".mcap", ".db3"):
        return "rosbag2"
    tab = LogTable(p)
    if not tab.cols:
        raise InputError(text, "is empty (no CSV header)")
    return "timeseries-csv" if "t" in tab.cols else "steady-csv"


def _format(path, format: str) -> str:
    if format not in LOG_FORMATS:
        from ..base.errors import suggest

        raise InputError("format", "is not a log format", format,
                         hint=suggest(str(format), LOG_FORMATS) or
                         "formats: " + ", ".join(LOG_FORMATS))
    return detect_format(path) if format == "auto" else format


def load_timeseries(path, *, format: str = "auto", wheel_radius: float | None = None,
                    left_joints=None, right_joints=None, wheel_topic: str | None = None,
                    odom_topic: str | None = None, odom_source: str = "auto",
                    stamps: str = "header",
                    max_gap: float = STEADY_DEFAULTS["max_gap"]) -> TimeSeries:
    """Read a time-series CSV or a ROS bag as a :class:`TimeSeries` (options as in
    :func:`load_log`)."""
    fmt = _format(path, format)
    if fmt == "steady-csv":
        raise InputError(str(path), "is a table of steady windows, not a time series "
                         "(it has no t column)")
    if fmt == "timeseries-csv":
        return load_timeseries_csv(path, wheel_radius=wheel_radius)
    from .bags import read_bag

    return read_bag(path, wheel_radius=wheel_radius, left_joints=left_joints,
                    right_joints=right_joints, wheel_topic=wheel_topic, odom_topic=odom_topic,
                    odom_source=odom_source, stamps=stamps, max_gap=max_gap, format=fmt)


def load_log(path, *, format: str = "auto", wheel_radius: float | None = None,
             left_joints=None, right_joints=None, wheel_topic: str | None = None,
             odom_topic: str | None = None, odom_source: str = "auto", stamps: str = "header",
             options: WindowOptions | None = None,
             window: float | None = None, max_std: float | None = None,
             max_std_wheel: float | None = None, max_std_yaw: float | None = None,
             min_samples: int | None = None, max_gap: float | None = None,
             settle: float | None = None, smooth: float | None = None,
             yaw_source: str = "auto",
             imu=None, imu_topic: str | None = None, distance: float | None = None,
             track: float | None = None) -> SteadyWindows:
    """Steady windows from any recorded log: the one loader behind ``skidsteer calibrate``.

    Parameters
    ----------
    path : str or Path
        A steady-window CSV (or a shipped data set name: ``warthog_asphalt``,
        ``husky_deflated_tile``), a time-series CSV, a ROS 1 bag (``*.bag``) or a ROS 2 bag
        (its folder with ``metadata.yaml``, or its ``*.mcap`` / ``*.db3`` file).
    format : ``"auto"`` (default: from the path, see :func:`detect_format`),
        ``"steady-csv"``, ``"timeseries-csv"``, ``"rosbag1"`` or ``"rosbag2"``
    wheel_radius : float, m
        Converts wheel angular speeds (rad/s: CSV ``wheel_*_rad_s`` columns, JointState
        velocities) to side speeds. Required for bags; for CSVs only without ``v_left``,
        ``v_right``.

    Bag options (ignored for CSV files; see :func:`skidsteer.calibration.bags.read_bag`)

    left_joints, right_joints : comma-separated str or list of str, optional
        JointState names of each side's wheels (their speeds are averaged). A name prefixed
        with ``-`` is negated (a wheel whose axis points the other way). Default: guessed
        from names containing ``left``/``right`` (and ``wheel``).
    wheel_topic : str, optional
        The ``sensor_msgs/JointState`` topic (default: the only one, or the one named
        ``*joint_states``).
    odom_topic : str, optional
        Ground truth: a ``nav_msgs/Odometry``, ``geometry_msgs/PoseStamped`` or
        ``geometry_msgs/PoseWithCovarianceStamped`` topic (default: the only one). Not the
        wheel odometry of the robot's own controller, which is no ground truth.
    odom_source : ``"auto"`` (Odometry twist if it is not all zero, else the pose),
        ``"twist"`` or ``"pose"``
    stamps : ``"header"`` (message header stamps; a topic whose stamps are zero falls back
        to bag time) or ``"bag"`` (recording time)

    Steady-window options (ignored for steady-window CSVs; see
    :func:`detect_steady_windows`)

    options : WindowOptions, optional: the thresholds, in one object (default
        ``WindowOptions()``: window 1.0 s, max_std 0.05 m/s, max_std_yaw 0.05 rad/s,
        min_samples 10, max_gap 0.5 s, settle 0 s, smooth 0 s)
    window : float, s;  max_std : float, m/s, for ``v_x``, ``v_y``;
    max_std_wheel : float, m/s, for the side speeds (default ``max_std``);
    max_std_yaw : float, rad/s;  min_samples : int;
    max_gap : float, s, also the largest gap of a stream that is interpolated over;
    settle : float, s;  smooth : float, s: each, when given, replaces that field of
        ``options`` (:class:`~skidsteer.calibration.windows.WindowOptions`)

    Gyro options (see :mod:`skidsteer.calibration.gyro`)

    yaw_source : ``"auto"`` (the pose/twist when the log has one, else the gyro),
        ``"pose"`` or ``"imu"`` (the gyro's z rate, sign, bias and time offset found)
    imu : path, optional: a CSV of ``t`` (s), ``gyro_z`` (rad/s) beside a time-series CSV
        (default ``x_imu.csv`` beside ``x_wheels.csv``)
    imu_topic : str, optional: the bag's ``sensor_msgs/Imu`` topic (default the only one,
        or ``/imu/data``)
    distance : float, m, optional: the log is one straight run of this measured length
        (the forward gain without a pose)
    track : float, m, optional: the robot's track, for the check that the gyro is in rad/s

    Returns
    -------
    SteadyWindows (m/s, rad/s); for logs with the per-window std, count and time span.
    With the gyro, ``gyro`` (a :class:`~skidsteer.calibration.gyroinfo.GyroInfo`) holds the
    sign, offset, bias and how the forward gain was found
    (:func:`skidsteer.calibration.gyro.gyro_windows`).

    Raises
    ------
    InputError for an unreadable file, missing columns or topics, wheel joints that are not
    found (listing the names seen), too few samples, or no steady window (naming the
    threshold to relax).
    """
    opts = WindowOptions.of(options, window=window, max_std=max_std,
                            max_std_wheel=max_std_wheel, max_std_yaw=max_std_yaw,
                            min_samples=min_samples, max_gap=max_gap, settle=settle,
                            smooth=smooth)
    fmt = _format(path, format)
    if fmt == "steady-csv":
        return load_steady_csv(path, wheel_radius=wheel_radius, yaw_source=yaw_source)
    glog = _gyro_log(path, fmt, yaw_source, imu=imu, imu_topic=imu_topic,
                     wheel_radius=wheel_radius, left_joints=left_joints,
                     right_joints=right_joints, wheel_topic=wheel_topic, odom_topic=odom_topic,
                     odom_source=odom_source, stamps=stamps, max_gap=opts.max_gap)
    if glog is not None:
        from .gyro import gyro_windows

        if opts.smooth:
            raise InputError("smooth", "is not used with the gyro (leave it at 0)", opts.smooth)
        return gyro_windows(glog, track=track, distance=distance, window=opts.window,
                            max_std=opts.max_std, max_std_yaw=opts.max_std_yaw,
                            settle=opts.settle)
    if distance is not None:
        raise InputError("distance", "is used only with the gyro (yaw_source 'imu'): this log "
                         "has a pose, which gives the forward gain")
    series = load_timeseries(path, format=fmt, wheel_radius=wheel_radius,
                             left_joints=left_joints, right_joints=right_joints,
                             wheel_topic=wheel_topic, odom_topic=odom_topic,
                             odom_source=odom_source, stamps=stamps, max_gap=opts.max_gap)
    return series.steady_windows(options=opts)
