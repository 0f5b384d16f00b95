"""The ``calibrate`` subcommand: fit skid-steer models to recorded steady windows."""

from __future__ import annotations

import json

import click

from ..base.kinds import ModelKind
from .core import PRESET_LIST, terrain_option, with_terrain

MODEL_CHOICES = [str(k) for k in ModelKind]     # the fits, then "all"


def log_options(f):
    """The options of :func:`skidsteer.calibration.logs.load_log` (bags and time series)."""
    opts = [
        click.option("--log-format", default="auto", show_default=True,
                     type=click.Choice(["auto", "steady-csv", "timeseries-csv", "rosbag1",
                                        "rosbag2"]), help="How to read DATA."),
        click.option("--left-joints", default=None, metavar="NAMES",
                     help="Bags: comma-separated JointState names of the left wheels "
                          "(a leading '-' negates one). Default: guessed."),
        click.option("--right-joints", default=None, metavar="NAMES",
                     help="Bags: the same for the right wheels."),
        click.option("--wheel-topic", default=None, metavar="TOPIC",
                     help="Bags: the sensor_msgs/JointState topic. Default: guessed."),
        click.option("--odom-topic", default=None, metavar="TOPIC",
                     help="Bags: ground truth, nav_msgs/Odometry or geometry_msgs/"
                          "PoseStamped. Default: the only one."),
        click.option("--odom-source", default="auto", show_default=True,
                     type=click.Choice(["auto", "twist", "pose"]),
                     help="Bags: use the Odometry twist, or differentiate the pose."),
        click.option("--window", type=float, default=None, metavar="S",
                     help="Steady-window length, s (default 1.0)."),
        click.option("--max-std", type=float, default=None, metavar="V",
                     help="Largest std of v_x, v_y in a steady window, m/s (default 0.05)."),
        click.option("--max-std-yaw", type=float, default=None, metavar="W",
                     help="Largest std of the yaw rate in a steady window, rad/s "
                          "(default 0.05)."),
        click.option("--settle", type=float, default=None, metavar="S",
                     help="Time skipped after each change of command, s (default 0)."),
        click.option("--yaw-source", default="auto", show_default=True,
                     type=click.Choice(["auto", "pose", "imu"]),
                     help="Yaw rate from the pose/twist (lidar, mocap) or from the gyro "
                          "(imu). auto: the pose if the log has one, else the gyro."),
        click.option("--imu", "imu", default=None, metavar="FILE",
                     help="Time-series CSV: a second CSV of t, gyro_z (rad/s) on the same "
                          "clock. Default: x_imu.csv beside x_wheels.csv."),
        click.option("--imu-topic", default=None, metavar="TOPIC",
                     help="Bags: the sensor_msgs/Imu topic. Default: the only one, or "
                          "/imu/data."),
        click.option("--distance", type=float, default=None, metavar="M",
                     help="Gyro logs without a pose: the log is one straight run of this "
                          "measured length, m (gives the forward gain; else it is held at 1)."),
    ]
    for opt in reversed(opts):
        f = opt(f)
    return f


def check_data_name(data: str) -> None:
    """DATA that is neither a file or folder nor a shipped data set, but near a data set's
    name: refused with "did you mean" (as robot names are)."""
    import os

    from ..base.errors import InputError, suggest
    from ..calibration.logs import DATASETS

    if data in DATASETS or os.path.lexists(data):
        return
    hint = suggest(data, DATASETS)
    if hint:
        raise InputError(data, "is neither a file nor a shipped data set", hint=hint)


def read_log(data, wheel_radius, log: dict, track=None):
    """``load_log`` with the CLI's options (``track``, m: the nominal track a gyro log's units
    are checked against); its errors name the flags (``--wheel-radius``)."""
    from ..base.errors import InputError
    from ..calibration.logs import load_log
    from .core import as_flags

    try:
        return load_log(data, wheel_radius=wheel_radius, track=track, **_log_kwargs(**log))
    except InputError as exc:
        raise as_flags(exc, {"wheel_radius": "--wheel-radius", "left_joints": "--left-joints",
                             "right_joints": "--right-joints", "wheel_topic": "--wheel-topic",
                             "odom_topic": "--odom-topic", **_WINDOW_FLAGS}) from None


#: WindowOptions field -> the flag that sets it
_WINDOW_FLAGS = {"max_std_yaw": "--max-std-yaw", "max_std": "--max-std", "window": "--window",
                 "settle": "--settle"}


def window_options(window=None, max_std=None, max_std_yaw=None, settle=None):
    """The :class:`~skidsteer.calibration.windows.WindowOptions` of ``--window`` (s),
    ``--max-std`` (m/s), ``--max-std-yaw`` (rad/s) and ``--settle`` (s); unset flags keep
    the defaults. Its errors name the flags."""
    from ..base.errors import InputError
    from ..calibration.windows import WindowOptions
    from .core import as_flags

    try:
        return WindowOptions.of(None, window=window, max_std=max_std, max_std_yaw=max_std_yaw,
                                settle=settle)
    except InputError as exc:
        raise as_flags(exc, _WINDOW_FLAGS) from None


def _log_kwargs(log_format, left_joints, right_joints, wheel_topic, odom_topic, odom_source,
                window, max_std, max_std_yaw, settle, yaw_source="auto", imu=None,
                imu_topic=None, distance=None) -> dict:
    """Keyword arguments of ``load_log`` from the CLI options (the thresholds as one
    WindowOptions)."""
    return dict(format=log_format, left_joints=left_joints, right_joints=right_joints,
                wheel_topic=wheel_topic, odom_topic=odom_topic, odom_source=odom_source,
                yaw_source=yaw_source, imu=imu, imu_topic=imu_topic, distance=distance,
                options=window_options(window, max_std, max_std_yaw, settle))


@click.command("calibrate")
@click.argument("data", metavar="DATA")
@terrain_option
@click.option("--robot", "robot", default=None, metavar="ROBOT",
              help=f"Preset name ({PRESET_LIST}) or robot TOML file: its dimensions give "
                   "the prediction and "
                   "the start of the dynamic fit. Default: the data set's robot for a "
                   "shipped data set, else none (no prediction, no dynamic fit).")
@click.option("--wheel-radius", type=float, default=None, metavar="R",
              help="Wheel radius, m, for logs that hold wheel angular speeds (rad/s).")
@click.option("--track", type=float, default=None, metavar="B",
              help="Track of the ideal differential drive and of chi, m. Default: the "
                   "robot's track.")
@click.option("--model", "model", type=click.Choice(MODEL_CHOICES), default="all",
              show_default=True, help="Model to fit.")
@click.option("--free", "free", default=None, metavar="NAMES",
              help="Comma-separated parameters the dynamic fit may free (track, wheelbase, "
                   "cog_position, friction, slip_stiffness; with tyre_law = 'anisotropic' in "
                   "the robot file also friction_lateral, slip_stiffness_lateral). Default: "
                   "wheelbase, cog_position, friction.")
@click.option("--least-squares", "plain", is_flag=True, default=False,
              help="Plain least squares instead of the robust fit.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              metavar="FIT.json", help="Write the fit (JSON, see doc/calibration.md).")
@click.option("--robot-localization", "rl_path", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.yaml", help="Write a robot_localization EKF snippet that fuses "
                                        "the odometry twist and the gyro (covariance from "
                                        "the equivalent fit's residuals).")
@click.option("--plot", type=click.Path(dir_okay=False), default=None, metavar="FILE.png",
              help="Write predicted-against-measured scatter plots.")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True, help="Report on standard output.")
@click.option("--cv", "cv", type=int, default=None, metavar="K",
              help="Also cross-validate: K blocked folds of consecutive windows (never "
                   "shuffled); out-of-sample RMSE per model and a recommendation.")
@click.option("--no-check", "no_check", is_flag=True, default=False,
              help="Fit even data that fail the sanity checks (reversed joints, swapped "
                   "sides, a wrong wheel radius).")
@log_options
def calibrate(data, robot, wheel_radius, track, model, free, plain, output, rl_path, plot, fmt,
              cv, no_check, **log):
    """Fit the equivalent differential drive, ICR, linear and dynamic models to DATA.

    DATA is a log file (steady-window or time-series CSV, ROS 1 .bag, ROS 2 bag folder or
    .mcap/.db3; see doc/data-formats.md) or a shipped data set (warthog_asphalt,
    husky_deflated_tile, warthog_sand, husky_wetgrass; lidar-pose velocities since
    issue 19). Steady windows are detected automatically in time series and
    bags (thresholds --window, --max-std, --max-std-yaw, --settle).
    Prints the RMSE of v_x, v_y (m/s) and yaw rate (rad/s) for the ideal differential
    drive, the prediction from the robot's dimensions and each fit, and each fit's
    parameters with one-sigma uncertainties, and whether the equivalent model is adequate
    (chi per manoeuvre bin; one warning line when it is not). Exit status 2 if the data
    cannot be right (a reversed joint, swapped sides, a wrong wheel radius: the likely
    cause is named), 1 if a fit or the steady-state solver failed somewhere (reported, not
    hidden).
    """
    from ..calibration.calibrate import calibrate as run
    from ..calibration.figure import plot_calibration
    from .core import warn

    _check_flags(wheel_radius, cv, track, (output, plot, rl_path), log)
    check_data_name(data)
    wheel_radius, rob_file, rob, _ = _robot_and_radius(data, robot, wheel_radius, log)
    b_check = track if track is not None else (rob_file.track if rob_file is not None else
                                               None)
    windows = read_log(data, wheel_radius, log, track=b_check)
    models = _models_to_fit(model, windows, rob, warn)
    names = None if free is None else [k.strip() for k in free.split(",") if k.strip()]
    with progress_bar() as progress:
        report = run(windows, rob, models=models, track=track, robust=not plain, free=names,
                     check=not no_check, cv=cv, wheel_radius=wheel_radius, progress=progress)
    one = None if model == ModelKind.ALL else model
    if fmt == "json":
        click.echo(json.dumps(report.to_dict(one), indent=2))
    else:
        click.echo(report.text())
    if output is not None:
        report.save(output, one)
        click.echo(f"wrote {output}", err=True)
    if rl_path is not None:
        from ..base.io import atomic_write
        from ..calibration.covariance import robot_localization_yaml

        atomic_write(rl_path, robot_localization_yaml(report.covariance()))
        click.echo(f"wrote {rl_path}", err=True)
    if plot is not None:
        plot_calibration(report, plot)
        click.echo(f"wrote {plot}", err=True)
    for line in report.warnings:
        warn(line)
    if not report.success:
        warn(report.message)
        return 1
    return 0


def _check_flags(wheel_radius, cv, track, outputs, log: dict) -> None:
    """Refuse bad flags before any work: ``--wheel-radius``, ``--track`` (m, > 0), ``--cv``
    (folds >= 2), the output paths, the window thresholds, ``--distance`` (m, > 0)."""
    from ..base.errors import InputError, check_finite
    from .core import check_output

    if wheel_radius is not None:
        check_finite("--wheel-radius", wheel_radius, positive=True)
    if cv is not None and cv < 2:
        raise InputError("--cv", "must be an integer >= 2 (number of folds)", cv)
    if track is not None:
        check_finite("--track", track, positive=True)
    for path in outputs:
        check_output(path)
    window_options(log["window"], log["max_std"], log["max_std_yaw"], log["settle"])
    if log.get("distance") is not None:
        check_finite("--distance", log["distance"], positive=True)


def _robot_and_radius(data, robot, wheel_radius, log: dict):
    """``(wheel_radius m, robot file or None, robot of the prediction or None, shipped data
    set name or None)``: the radius from the flag, else the data set's, the robot file's or
    the preset's; the robot file's wheel joints fill unset ``--left/right-joints`` (in
    ``log``)."""
    from ..base.io import shipped_name
    from ..calibration.logs import DATASETS
    from ..calibration.prediction import dataset_robot
    from ..model.presets import preset_wheel_radius
    from ..model.robot import Robot

    shipped = shipped_name(data, DATASETS)       # a local file of that name wins
    if wheel_radius is None and shipped:
        wheel_radius = DATASETS[shipped][1]
    rob_file = with_terrain(Robot.load(robot)) if robot is not None else None
    if wheel_radius is None and rob_file is not None:     # the robot file's, else a preset's
        wheel_radius = rob_file.wheel_radius or preset_wheel_radius(robot)
    if rob_file is not None:                               # its joints, unless given here
        if log.get("left_joints") is None and rob_file.left_joints:
            log["left_joints"] = ",".join(rob_file.left_joints)
        if log.get("right_joints") is None and rob_file.right_joints:
            log["right_joints"] = ",".join(rob_file.right_joints)
    if robot is not None:
        rob = rob_file
    elif shipped:
        rob = dataset_robot(shipped)
    else:
        rob = None
    return wheel_radius, rob_file, rob, shipped


def _models_to_fit(model, windows, rob, warn) -> tuple:
    """The models ``--model`` asks for that the log allows: a gyro log without a pose fits
    only the equivalent drive; no robot, no dynamic fit (each said by ``warn``)."""
    from ..calibration.calibrate import MODELS

    gyro = windows.gyro
    if model != ModelKind.ALL:
        return (model,)
    if gyro is not None and not gyro.twist_measured:
        warn("gyro log without a pose: only the equivalent drive is fitted (b_eq, chi); "
             "the other models need v_x and v_y")
        return (ModelKind.EQUIVALENT,)
    if rob is None:
        warn("no --robot: no prediction from dimensions and no dynamic fit")
        return tuple(m for m in MODELS if m != ModelKind.DYNAMIC)
    return MODELS


class progress_bar:
    """A rich progress bar on standard error for a long step: shown only when standard error
    is a terminal, and only once the step has run for ``delay`` seconds (short runs print
    nothing). Used as ``with progress_bar() as progress: work(progress=progress)``, where the
    work calls ``progress(done, total, label)``; ``progress`` is None when not a terminal."""

    def __init__(self, delay: float = 2.0) -> None:
        self.delay = delay
        self.bar = None
        self.task = None

    def __enter__(self):
        import sys

        if not sys.stderr.isatty():
            return None
        import time

        self.t0 = time.monotonic()
        return self.update

    def update(self, done: int, total: int, label: str = "") -> None:
        import time

        if self.bar is None:
            if time.monotonic() - self.t0 < self.delay:
                return
            from rich.console import Console
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                       TimeElapsedColumn)

            self.bar = Progress(TextColumn("{task.description}"), BarColumn(),
                                MofNCompleteColumn(), TimeElapsedColumn(),
                                console=Console(stderr=True), transient=True)
            self.bar.start()
            self.task = self.bar.add_task(label, total=total)
        self.bar.update(self.task, completed=done, total=total, description=label)

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.stop()
        return False
