"""The ``protocol`` subcommand: a calibration command sweep to play on the robot."""

from __future__ import annotations

import click


@click.command("protocol")
@click.option("--robot", "robot", required=True, metavar="ROBOT",
              help="Preset name or robot TOML file: its track converts the commands, its "
                   "max_wheel_speed limits them.")
@click.option("--duration", type=float, default=180.0, show_default=True, metavar="S",
              help="About this long, s (whole steps; 30 to 1800).")
@click.option("--step", type=float, default=6.0, show_default=True, metavar="S",
              help="Length of each constant command, s (DRIVE: 6).")
@click.option("--v-max", type=float, default=None, metavar="V",
              help="Largest side speed asked for, m/s. Default: the robot's "
                   "max_wheel_speed, else 1 m/s; beyond the robot's limit it is refused.")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Order of the steps after the first sweep.")
@click.option("--csv", "csv_path", type=click.Path(dir_okay=False), default=None,
              metavar="FILE.csv", help="Write the steps as CSV (t_start, duration, v_x, "
                                       "omega, v_left, v_right).")
@click.option("--bag", "bag_path", type=click.Path(), default=None, metavar="DIR",
              help="Write a ROS 2 bag of geometry_msgs/Twist on /cmd_vel (ros2 bag play).")
@click.option("--topic", default="/cmd_vel", show_default=True, help="Twist topic of the bag.")
@click.option("--rate", type=float, default=20.0, show_default=True, metavar="HZ",
              help="Twist messages per second in the bag.")
def protocol(robot, duration, step, v_max, seed, csv_path, bag_path, topic, rate):
    """Write a calibration protocol for ROBOT: constant-command steps over curvature and
    speed (straight, arcs, pivots, spins, both ways) with standstills for the gyro bias.

    Prints the steps (CSV) when neither --csv nor --bag is given, and what to record while
    the bag plays. `skidsteer calibrate` reads the recording (JointState + Imu) back.
    """
    from pathlib import Path

    from ..base.errors import InputError, check_finite
    from ..calibration.protocol import RECORD_HINT, make_protocol
    from .core import check_output

    check_output(csv_path)
    check_finite("--rate", rate, positive=True)
    if bag_path is not None and Path(bag_path).exists():
        raise InputError("--bag", "exists: a bag is a folder and is not overwritten", bag_path)
    p = make_protocol(robot, duration=duration, step=step, v_max=v_max, seed=seed)
    if csv_path is None and bag_path is None:
        click.echo(p.to_csv_text(), nl=False)
    if csv_path is not None:
        p.save_csv(csv_path)
        click.echo(f"wrote {csv_path}", err=True)
    if bag_path is not None:
        p.save_bag(bag_path, topic=topic, rate=rate)
        click.echo(f"wrote {bag_path} ({p.total:g} s of {topic} at {rate:g} Hz; play it with "
                   f"ros2 bag play {bag_path})", err=True)
    click.echo(f"{len(p.v)} steps, {p.total:g} s, side speeds up to {p.v_max:g} m/s; "
               + RECORD_HINT, err=True)
    return 0
