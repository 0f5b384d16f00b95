"""``skidsteer robot``: the group of cli/core.py (``show`` stays there, unchanged), with
``template --kind`` and ``from-urdf`` added here (doc/robots.md)."""

from __future__ import annotations

import click

from .core import check_output, emit, robot

__all__ = ["robot"]


@click.command("template")
@click.option("--kind", type=click.Choice(["four-wheel", "six-wheel", "tracked"]),
              default="four-wheel", show_default=True,
              help="four-wheel: the paper's eight keys (U.T.A.R.); six-wheel: a [[wheel]] "
              "list; tracked: [[track]] tables.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Write to this file instead of standard output.")
def robot_template(kind, output):
    """Print a commented robot TOML file of the given kind."""
    from ..model.robot import robot_template as template

    check_output(output)
    emit(template(kind), output)


@click.command("from-urdf")
@click.argument("urdf", metavar="FILE.urdf|FILE.urdf.xacro",
                type=click.Path(dir_okay=False))
@click.option("--base-link", default=None, metavar="LINK",
              help="The body frame (default base_link, else the root link).")
@click.option("--left-joints", default=None, metavar="J1,J2,...",
              help="Wheel joints of the left side, comma separated (default: guessed).")
@click.option("--right-joints", default=None, metavar="J1,J2,...",
              help="Wheel joints of the right side, comma separated (default: guessed).")
@click.option("--wheel-radius", type=float, default=None, metavar="R",
              help="Wheel radius, m (needed when the wheels are meshes).")
@click.option("--name", default=None, help="Robot name (default: the URDF's).")
@click.option("--package", "packages", multiple=True, metavar="NAME=DIR",
              help="xacro: resolve $(find NAME) to DIR (repeatable). Includes are read "
              "only inside the description's folder and these folders.")
@click.option("--arg", "xacro_args", multiple=True, metavar="NAME=VALUE",
              help="xacro: set argument NAME, as xacro's NAME:=VALUE (repeatable).")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Write the robot TOML file here instead of standard output.")
def robot_from_urdf(urdf, base_link, left_joints, right_joints, wheel_radius, name,
                    packages, xacro_args, output):
    """Write a robot file from a URDF or xacro description: wheel contact points, wheel
    radius, mass, centre of gravity and yaw inertia (parallel-axis theorem). A xacro file
    is expanded without running any of its code (doc/urdf.md)."""
    from ..model.robotfile import toml_comment
    from ..model.urdf import robot_from_urdf as importer

    check_output(output)

    def split(text):
        return tuple(t.strip() for t in text.split(",") if t.strip()) if text else ()

    rob = importer(urdf, base_link=base_link, left_joints=split(left_joints),
                   right_joints=split(right_joints), wheel_radius=wheel_radius, name=name,
                   packages=_pairs("--package", packages),
                   args=_pairs("--arg", xacro_args))
    head = "\n".join([
        toml_comment(rob.source),
        toml_comment(f"mass {rob.mass:.4g} kg, yaw inertia {rob.yaw_inertia:.4g} kg m^2, "
                     f"{len(rob.wheels)} wheels; friction and slip_stiffness are "
                     "assumptions: calibrate them (doc/calibration.md)."), ""])
    emit(head + rob.to_toml(), output)


def _pairs(flag, items):
    """``NAME=VALUE`` options as a dict (the last one of a name wins, as in xacro)."""
    from ..base.errors import InputError

    out = {}
    for item in items:
        name, eq, value = item.partition("=")
        if not eq or not name.strip():
            raise InputError(flag, "must be NAME=VALUE", item)
        out[name.strip()] = value
    return out


robot.add_command(robot_template)      # replaces core.py's template (no --kind)
robot.add_command(robot_from_urdf)
