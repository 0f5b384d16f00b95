"""The ``calibrate`` subcommand: fit skid-steer models to recorded steady windows."""

from __future__ import annotations

import json

import click

MODEL_CHOICES = ["equivalent", "icr", "linear", "dynamic", "all"]


def _load(data: str, wheel_radius):
    """Steady windows from DATA (a file path or a shipped data set name).

    Uses ``skidsteer.logs.load_log`` (CSV steady/time-series, ROS bags) where that loader
    exists, and the steady-window CSV reader otherwise: until the log loader is merged this
    fallback keeps the command working on steady CSV files and the shipped data sets.
    """
    from .. import logs

    loader = getattr(logs, "load_log", None)
    if loader is not None:
        return loader(data, wheel_radius=wheel_radius)
    return logs.load_steady_csv(data, wheel_radius=wheel_radius)


@click.command("calibrate")
@click.argument("data", metavar="DATA")
@click.option("--robot", "robot", default=None, metavar="ROBOT",
              help="Preset name or robot TOML file: its dimensions give the prediction and "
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
                   "cog_position, friction, slip_stiffness). Default: all but track.")
@click.option("--least-squares", "plain", is_flag=True, default=False,
              help="Plain least squares instead of the robust fit.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              metavar="FIT.json", help="Write the fit (JSON, see doc/calibration.md).")
@click.option("--plot", type=click.Path(dir_okay=False), default=None, metavar="FILE.png",
              help="Write predicted-against-measured scatter plots.")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True, help="Report on standard output.")
def calibrate(data, robot, wheel_radius, track, model, free, plain, output, plot, fmt):
    """Fit the equivalent differential drive, ICR, linear and dynamic models to DATA.

    DATA is a log file or a shipped data set (warthog_asphalt, husky_deflated_tile).
    Prints the RMSE of v_x, v_y (m/s) and yaw rate (rad/s) for the ideal differential
    drive, the prediction from the robot's dimensions and each fit, and each fit's
    parameters with one-sigma uncertainties. Exit status 1 if a fit or the steady-state
    solver failed somewhere (reported, not hidden).
    """
    from ..calibrate import MODELS, calibrate as run, dataset_robot, plot_calibration
    from ..errors import check_finite
    from ..logs import DATASETS
    from ..robot import Robot
    from .core import check_output, warn

    if wheel_radius is not None:
        check_finite("--wheel-radius", wheel_radius, positive=True)
    if track is not None:
        check_finite("--track", track, positive=True)
    check_output(output)
    check_output(plot)
    if wheel_radius is None and data in DATASETS:
        wheel_radius = DATASETS[data][1]
    windows = _load(data, wheel_radius)
    if robot is not None:
        rob = Robot.load(robot)
    elif data in DATASETS:
        rob = dataset_robot(data)
    else:
        rob = None
    if model == "all":
        models = MODELS if rob is not None else tuple(m for m in MODELS if m != "dynamic")
        if rob is None:
            warn("no --robot: no prediction from dimensions and no dynamic fit")
    else:
        models = (model,)
    names = None if free is None else [k.strip() for k in free.split(",") if k.strip()]
    report = run(windows, rob, models=models, track=track, robust=not plain, free=names)
    one = None if model == "all" else model
    if fmt == "json":
        click.echo(json.dumps(report.to_dict(one), indent=2))
    else:
        click.echo(report.text())
    if output is not None:
        report.save(output, one)
        click.echo(f"wrote {output}", err=True)
    if plot is not None:
        plot_calibration(report, plot)
        click.echo(f"wrote {plot}", err=True)
    if not report.success:
        warn(report.message)
        return 1
    return 0
