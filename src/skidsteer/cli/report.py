"""The ``report`` subcommand: the verification report as one offline HTML page."""

from __future__ import annotations

import click

from .core import ROBOT_HELP, terrain_option, terrain_robot
from .progress import progress


@click.command("report")
@terrain_option
@click.option("--robot", "robot", default="utar", show_default=True, metavar="ROBOT",
              help=ROBOT_HELP)
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="report",
              show_default=True, help="Folder for report.html and its PNG figures.")
@click.option("--grid", type=int, default=101, show_default=True,
              help="Points per axis of the fine heat maps.")
@click.option("--range", "speed_range", type=float, default=None, metavar="V",
              help="The maps run over [-V, V] m/s on both sides; default the robot's "
              "max_wheel_speed if it has one, else its track per second (at least 0.5).")
@click.option("-q", "--quiet", is_flag=True, help="No progress bar and no messages.")
def report_cmd(robot, out_dir, grid, speed_range, quiet):
    """Write DIR/report.html: the robot, the paper's verification, the quasi-kinematic map
    and a 64 s manoeuvre with three models, with figures beside it (opens offline).
    Takes about 5 s; a progress bar runs on a terminal."""
    from ..report.build import REPORT_STEPS, build_report

    if speed_range is not None:
        from ..report.sections.maps import check_speed_range

        check_speed_range(speed_range, "--range")

    with progress("report", total=len(REPORT_STEPS), description=REPORT_STEPS[0],
                  enabled=not quiet) as update:
        def advance(done):     # show the step now running, not the one just done
            k = REPORT_STEPS.index(done) + 1
            update(completed=k, description=REPORT_STEPS[k] if k < len(REPORT_STEPS)
                   else "done")

        result = build_report(terrain_robot(robot), out_dir, grid=grid, speed_range=speed_range,
                              progress=advance)
    if not quiet:
        click.echo(str(result.path))
    if not result.success:
        click.echo(f"skidsteer: warning: {result.message}", err=True)
        return 1
    return 0
