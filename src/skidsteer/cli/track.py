"""Control subcommands: track (path tracking, three ways) and deadreckon (odometry drift)."""

from __future__ import annotations

import json

import click

from .core import check_output, load_robot, robot_option, warn
from .progress import progress


@click.command("track")
@robot_option
@click.option("--path", "path_spec", default="circle", show_default=True,
              metavar="figure8|square|circle|FILE.csv",
              help="Reference path: a built-in one, or a CSV file with columns x,y (m).")
@click.option("--speed", type=float, default=0.3, show_default=True,
              help="Target forward speed, m/s.")
@click.option("--radius", type=float, default=1.5, show_default=True,
              help="Size of the built-in paths (circle radius, half the square's side), m.")
@click.option("--lookahead", type=float, default=0.5, show_default=True,
              help="Pure pursuit lookahead distance, m.")
@click.option("--feedback", type=click.Choice(["odometry", "true"]), default="odometry",
              show_default=True, help="The controller sees each way's odometry estimate, "
              "or the true pose.")
@click.option("--wheel-speed-limit", type=float, default=0.8, show_default=True,
              help="Side-speed limit of the motors, m/s (an assumption; 0 for none).")
@click.option("--motor-lag", type=float, default=0.05, show_default=True,
              help="First-order motor time constant, s (0 for none).")
@click.option("--control-rate", type=float, default=50.0, show_default=True,
              help="Controller rate, Hz.")
@click.option("--duration", type=float, default=None,
              help="Simulated time, s; default path length / speed + 10 s.")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Write a PNG of the paths and the cross-track errors.")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True)
def track(robot, path_spec, speed, radius, lookahead, feedback, wheel_speed_limit, motor_lag,
          control_rate, duration, plot, fmt):
    """Track a path with pure pursuit on the dynamic model, three ways: the ideal
    differential drive, a constant multiplier chi, and the quasi-kinematic model, each
    used for the inverse (cmd_vel -> side speeds) and for the odometry.

    Prints RMS and maximum cross-track error, final pose error and odometry drift per
    metre travelled for each way. Exit status 1 if a run failed numerically.
    """
    from ..base.errors import check_finite, check_time_samples

    check_finite("--speed", speed, positive=True)
    check_finite("--radius", radius, positive=True)
    check_finite("--lookahead", lookahead, positive=True)
    check_finite("--wheel-speed-limit", wheel_speed_limit, nonnegative=True)
    check_finite("--motor-lag", motor_lag, nonnegative=True)
    check_finite("--control-rate", control_rate, positive=True)
    if duration is not None:       # one controller step a sample (at --control-rate)
        check_time_samples("--duration", duration, 1.0 / control_rate,
                           dt_field="--control-rate")
    check_output(plot)
    _check_png("--plot", plot)
    from ..control.tracking import track_path

    rob = load_robot(robot)
    with progress("track", total=100, counts=False,
                  description=f"{path_spec}, 3 ways at once") as update:
        rep = track_path(rob, path_spec, speed=speed, lookahead=lookahead,
                         radius=radius, feedback=feedback, control_rate=control_rate,
                         wheel_speed_limit=wheel_speed_limit or None,
                         motor_time_constant=motor_lag, duration=duration,
                         progress=lambda k, K: update(completed=100.0 * k / K))
    click.echo(json.dumps(rep.to_dict(), indent=2) if fmt == "json" else rep.text())
    if plot is not None:
        from ..report.plots import plot_tracking

        plot_tracking(rep, plot)
        click.echo(f"wrote {plot}", err=True)
    if not rep.success:
        warn(rep.message)
        return 1
    return 0


@click.command("deadreckon")
@robot_option
@click.option("--duration", type=float, default=60.0, show_default=True, help="Seconds.")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Seed of the random command sequence.")
@click.option("--v-max", type=float, default=0.5, show_default=True,
              help="Largest commanded side speed, m/s.")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True)
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Also write the time series as CSV: t, distance and, per model, "
              "position and heading error (SI units).")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Also write a PNG of the paths and the errors against time.")
def deadreckon(robot, duration, seed, v_max, fmt, output, plot):
    """Dead reckoning: pose error growth of each odometry model (ideal differential drive,
    constant multiplier, quasi-kinematic) against the dynamic model, under a seeded random
    sequence of side-speed commands held 1-4 s each. Reports the error at 10, 30, 60 s."""
    from ..base.errors import check_finite, check_seed, check_time_samples
    from ..kinematic.odometry import DEADRECKON_MAX_SAMPLES

    check_time_samples("--duration", duration, 0.02, max_samples=DEADRECKON_MAX_SAMPLES)
    check_seed("--seed", seed)
    check_finite("--v-max", v_max, positive=True)
    check_output(output)
    check_output(plot)
    _check_png("--plot", plot)
    from ..kinematic.odometry import dead_reckoning

    rob = load_robot(robot)
    with progress("deadreckon", description=f"{duration:g} s, seed {seed}"):
        dr = dead_reckoning(rob, duration=duration, seed=seed, v_max=v_max)
    if not dr.success:
        warn(f"the dynamic simulation failed: {dr.message}")
        return 1
    marks = [m for m in (10.0, 30.0, 60.0) if m < duration] + [duration]
    rows = dr.at(sorted(set(marks)))
    drift = dr.drift_per_metre()
    if fmt == "json":
        click.echo(json.dumps({"robot": rob.name, "seed": seed, "duration": duration,
                               "v_max": v_max, "distance": float(dr.distance[-1]),
                               "units": {"t": "s", "position_error": "m",
                                         "heading_error": "rad", "distance": "m",
                                         "drift_per_metre": "m/m", "duration": "s",
                                         "v_max": "m/s"},
                               "errors": rows, "drift_per_metre": drift}, indent=2))
    else:
        lines = [f"dead reckoning, {rob.name}, seed {seed}: {len(dr.commands.times)} random "
                 f"commands over {duration:g} s, |v| <= {v_max:g} m/s; true distance "
                 f"{dr.distance[-1]:.2f} m", "",
                 f"{'model':<12} {'t [s]':>6} {'dist [m]':>9} {'pos err [m]':>12} "
                 f"{'yaw err [rad]':>14}"]
        for r in rows:
            lines.append(f"{r['model']:<12} {r['t']:>6.1f} {r['distance']:>9.3f} "
                         f"{r['position_error']:>12.4f} {r['heading_error']:>+14.4f}")
        lines.append("")
        lines.append("drift per metre travelled at the end: " + ", ".join(
            f"{k} {v:.4f}" for k, v in drift.items()))
        click.echo("\n".join(lines))
    if output is not None:
        from ..base.io import atomic_write

        atomic_write(output, _dead_reckoning_csv(dr))
        click.echo(f"wrote {output}", err=True)
    if plot is not None:
        from ..report.plots import plot_dead_reckoning

        plot_dead_reckoning(dr, plot, robot_name=rob.name)
        click.echo(f"wrote {plot}", err=True)
    return 0


def _check_png(option, path):
    if path is not None and not str(path).lower().endswith(".png"):
        from ..base.errors import InputError

        raise InputError(option, "must be a .png file name", path)


def _dead_reckoning_csv(dr) -> str:
    """CSV of a dead-reckoning run: ``t`` (s), ``distance`` (m), then per odometry model
    ``position_error_<model>`` (m) and ``heading_error_<model>`` (rad, wrapped)."""
    import csv
    import io

    names = list(dr.estimates)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["t", "distance"] + [f"{q}_error_{n}" for n in names
                                    for q in ("position", "heading")])
    for k in range(dr.t.size):
        w.writerow([f"{dr.t[k]:.6g}", f"{dr.distance[k]:.9g}"]
                   + [f"{v:.9g}" for n in names
                      for v in (dr.position_error[n][k], dr.heading_error[n][k])])
    return buf.getvalue()
