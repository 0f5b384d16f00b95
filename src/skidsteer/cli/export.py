"""``skidsteer export``: hand a model to ROS 2 (diff_drive_controller YAML, ICR JSON)."""

from __future__ import annotations

import json

import click

from .core import PRESET_LIST, check_output, emit, terrain_option, terrain_robot

def _source_options(f):
    f = click.option("--spin-speed", type=float, default=0.25, show_default=True,
                     help="Side speed of the spin-in-place evaluation, m/s.")(f)
    f = click.option("--model", "fit_model", default=None, metavar="NAME",
                     help="Which fit of a multi-fit JSON (default: equivalent, icr, linear, "
                          "dynamic for ros2-control; icr first for icr).")(f)
    f = click.option("--fit", "fit_path", type=click.Path(dir_okay=False), default=None,
                     metavar="FIT.json", help="A fit JSON from `skidsteer calibrate -o`.")(f)
    f = terrain_option(f)
    f = click.option("--robot", default=None, metavar="ROBOT",
                     help=f"Preset name ({PRESET_LIST}) or robot TOML file.")(f)
    return f


def _one_source(robot, fit_path):
    if robot is not None and fit_path is not None:
        raise click.UsageError("--robot and --fit are mutually exclusive")
    if robot is None and fit_path is None:
        raise click.UsageError("give --robot ROBOT or --fit FIT.json")


@click.group("export")
def export():
    """Export a model: ROS 2 diff_drive_controller parameters, the ICR model, a C99
    runtime with the robot's map for firmware (export c)."""


@export.command("ros2-control")
@_source_options
@click.option("--wheel-radius", type=float, default=None, metavar="R",
              help="Wheel radius, m (default: the preset's; required otherwise).")
@click.option("--left-wheels", default=None, metavar="NAMES",
              help="Comma-separated left wheel joints (default: the preset's, else "
                   "front_left_wheel_joint,rear_left_wheel_joint).")
@click.option("--right-wheels", default=None, metavar="NAMES",
              help="Comma-separated right wheel joints (default likewise).")
@click.option("--controller-name", default="diff_drive_controller", show_default=True,
              help="Controller node name (top-level key).")
@click.option("--publish-rate", type=float, default=50.0, show_default=True, help="Hz.")
@click.option("--base-frame", default="base_link", show_default=True)
@click.option("--odom-frame", default="odom", show_default=True)
@click.option("--with-manager", is_flag=True,
              help="Also declare the controller (type diff_drive_controller/"
                   "DiffDriveController) under controller_manager.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.yaml", help="Write here (atomically); default standard output.")
def ros2_control_cmd(robot, fit_path, fit_model, spin_speed, wheel_radius, left_wheels,
                     right_wheels, controller_name, publish_rate, base_frame, odom_frame,
                     with_manager, output):
    """Write a diff_drive_controller parameter file (ros__parameters).

    wheel_separation is the robot's track; wheel_separation_multiplier (chi) and the wheel
    radius multipliers carry the skid. Give exactly one of --robot (the prediction from the
    robot's dimensions) and --fit (a fit JSON written by `skidsteer calibrate -o`).
    """
    _one_source(robot, fit_path)
    robot = terrain_robot(robot)
    check_output(output)
    from ..export.ros2 import ros2_control_yaml

    emit(ros2_control_yaml(robot, fit_path, wheel_radius=wheel_radius, left_wheels=left_wheels,
                           right_wheels=right_wheels, controller_name=controller_name,
                           model=fit_model, spin_speed=spin_speed, publish_rate=publish_rate,
                           base_frame_id=base_frame, odom_frame_id=odom_frame,
                           with_manager=with_manager), output)


@export.command("icr")
@_source_options
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.json", help="Write here (atomically); default standard output.")
def icr_cmd(robot, fit_path, fit_model, spin_speed, output):
    """Write the ICR model (left, right and body ICR, Mandow et al. 2007) as JSON.

    Give exactly one of --robot (the ICRs of the physics at spin in place) and --fit (a
    fit JSON written by `skidsteer calibrate -o`).
    """
    _one_source(robot, fit_path)
    robot = terrain_robot(robot)
    check_output(output)
    from ..export.icr import icr_model

    emit(json.dumps(icr_model(robot, fit_path, model=fit_model, spin_speed=spin_speed),
                    indent=2), output)


from .export_c import export_c  # noqa: E402  (the C runtime: `skidsteer export c`)

export.add_command(export_c)
