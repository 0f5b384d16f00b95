"""The ``predict`` subcommand: evaluate a fit on other data."""

from __future__ import annotations

import json

import click

from ..base.kinds import FIT_KINDS
from .calibrate import check_data_name, log_options, read_log
from .core import terrain_option


@click.command("predict")
@click.argument("data", metavar="DATA")
@click.option("--fit", "fit_path", default=None, type=click.Path(dir_okay=False),
              metavar="FIT.json", help="A fit written by `skidsteer calibrate -o`.")
@click.option("--robot", "robot", default=None, metavar="ROBOT",
              help="Score the physics of this robot (preset or TOML) instead of a fit: the "
                   "map and its equivalent drive from the dimensions (and --terrain), "
                   "beside the ideal drive and the vendor's multiplier.")
@terrain_option
@click.option("--model", "model", default=None,
              type=click.Choice([str(k) for k in FIT_KINDS]),
              help="Which fit of a --model all file (default: equivalent).")
@click.option("--wheel-radius", type=float, default=None, metavar="R",
              help="Wheel radius, m. Default: the one recorded in the fit.")
@click.option("--boot", "n_boot", type=int, default=2000, show_default=True, metavar="N",
              help="Bootstrap replicates of the intervals.")
@click.option("--seed", type=int, default=0, show_default=True, help="Bootstrap seed.")
@click.option("--no-check", "no_check", is_flag=True, default=False,
              help="Evaluate even data that fail the sanity checks.")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True, help="Report on standard output.")
@click.option("--other-robot", "other_robot", is_flag=True, default=False,
              help="Score a fit on a shipped data set of another robot (refused otherwise).")
@log_options
def predict(data, fit_path, robot, model, wheel_radius, n_boot, seed, no_check, fmt, other_robot,
            **log):
    """Evaluate the fit FIT.json, or the physics of --robot (with --terrain), on the
    recorded DATA (any format `calibrate` reads).

    With --robot and no --fit nothing is fitted on DATA: the map from the robot's
    dimensions and terrain, and its equivalent drive (b_eq at spin in place), are scored
    beside the ideal drive and the vendor's odometry multiplier.

    Prints the RMSE of the fit, of the ideal differential drive (the robot's track) and of
    the vendor's configured odometry (wheel_separation x wheel_separation_multiplier, for
    a preset robot), and the fit's RMSE minus each with a 90 % block-bootstrap interval.
    A warning line says when the fit loses to (or is no better than) either: a calibration
    holds only for the conditions it was taken in. DATA that is the fit's own data (same
    SHA-256) is flagged in-sample; a fit of another robot than a shipped data set's is
    refused (--other-robot scores it anyway). Exit status 2 for bad input or data that
    fail the sanity checks.
    """
    from ..base.errors import InputError, check_finite, check_int, check_seed
    from ..calibration.calibrate import read_fit
    from ..calibration.checks import check_windows_sane
    from ..calibration.evaluate import evaluate_fit, fit_document
    from ..calibration.logs import DATASETS
    from .calibrate import progress_bar
    from .core import warn

    if wheel_radius is not None:
        check_finite("--wheel-radius", wheel_radius, positive=True)
    if fit_path is None and robot is None:
        raise InputError("--fit", "is missing: give --fit FIT.json, or --robot ROBOT to score "
                         "the physics with nothing fitted")
    if fit_path is not None and robot is not None:
        raise InputError("--robot", "and --fit exclude each other")
    if fit_path is None:
        return _physics(data, robot, wheel_radius, fmt, log)
    check_int("--boot", n_boot, minimum=100)
    check_seed("--seed", seed)
    doc = read_fit(fit_path)
    _, head = fit_document(doc, model)
    if wheel_radius is None:
        wheel_radius = head.get("wheel_radius")
    if wheel_radius is None and data in DATASETS:
        wheel_radius = DATASETS[data][1]
    check_data_name(data)
    windows = read_log(data, wheel_radius, log)
    if not no_check:
        check_windows_sane(windows.moving(), head.get("track"))
    if head.get("wheel_radius") and wheel_radius != head.get("wheel_radius"):
        warn(f"wheel radius {wheel_radius:g} m differs from the fit's "
             f"{head['wheel_radius']:g} m")
    if not doc.get("robot") and not doc.get("track"):
        raise InputError(str(fit_path), "has neither a robot nor a track: nothing to compare "
                         "the fit with")
    from ..calibration.fitmatch import check_fit_matches_data

    match = check_fit_matches_data(doc, data, windows, other_robot=other_robot,
                                   where=str(fit_path))
    with progress_bar() as progress:
        ev = evaluate_fit(doc, windows, model=model, n_boot=n_boot, seed=seed,
                          progress=progress)
    # v_x, v_y and yaw judged against the fit's uncertainty, and its covariance's coverage
    from ..calibration.departure import judge_departure

    dep = judge_departure(*fit_document(doc, model), windows)
    if fmt == "json":
        click.echo(json.dumps({**ev.to_dict(), "departure": dep.to_dict(),
                               "fit_match": match.to_dict()}, indent=2))
    else:
        click.echo("\n".join([*(f"[{n}]" for n in match.notes), ev.text(), dep.text()]))
    for line in match.notes:
        warn(line)
    for line in ev.warnings + dep.warnings:
        warn(line)
    return 0


def _physics(data, robot, wheel_radius, fmt, log):
    """``predict --robot``: the physics scored on DATA (calibration.prediction)."""
    from ..calibration.logs import DATASETS
    from ..calibration.prediction import score_physics
    from ..model.presets import preset_wheel_radius
    from ..model.robot import Robot
    from .core import with_terrain

    rob = with_terrain(Robot.load(robot))
    if wheel_radius is None:
        wheel_radius = rob.wheel_radius or preset_wheel_radius(robot)
    if wheel_radius is None and data in DATASETS:
        wheel_radius = DATASETS[data][1]
    check_data_name(data)
    windows = read_log(data, wheel_radius, log)
    score = score_physics(rob, windows, vendor=str(robot).lower())
    click.echo(json.dumps(score.to_dict(), indent=2) if fmt == "json" else score.text(),
               nl=fmt == "json")
    return 0
