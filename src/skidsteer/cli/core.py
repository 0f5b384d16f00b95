"""Core subcommands: robot, map, simulate, verify, equivalent."""

from __future__ import annotations

import json

import click

from ..base.kinds import SimModel
from .progress import progress

#: Every preset (tests/test_cli_help.py checks the list against preset_names()).
PRESET_LIST = "utar, husky, jackal, warthog, pioneer3at, osr, bunker"
ROBOT_HELP = f"Preset name ({PRESET_LIST}) or path to a robot TOML file."


TERRAIN_HELP = ("Terrain name (asphalt, concrete, tile, grass, gravel, sand, snow, ice, "
                "paper) or a terrain TOML file: its friction, lateral friction, rolling "
                "resistance and slip stiffness replace the robot's (doc/robots.md).")


def _store_terrain(ctx, _param, value):
    if value is not None:
        ctx.meta["skidsteer.terrain"] = value
    return value


def terrain_option(f):
    """``--terrain NAME``: stored for :func:`load_robot` / :func:`with_terrain` (so a
    command gains the option with one decorator line and no new argument)."""
    return click.option("--terrain", default=None, metavar="TERRAIN", help=TERRAIN_HELP,
                        expose_value=False, callback=_store_terrain, is_eager=True)(f)


def robot_option(f):
    f = terrain_option(f)
    return click.option("--robot", "robot", default="utar", show_default=True,
                        metavar="ROBOT", help=ROBOT_HELP)(f)


def with_terrain(rob):
    """``rob`` with the command line's ``--terrain`` applied (unchanged without one)."""
    ctx = click.get_current_context(silent=True)
    name = None if ctx is None else ctx.meta.get("skidsteer.terrain")
    if name is None or rob is None:
        return rob
    from ..model.terrain import apply_terrain

    return apply_terrain(rob, name)


def terrain_robot(spec):
    """A robot spec with ``--terrain`` applied: the spec itself without one, else a Robot."""
    ctx = click.get_current_context(silent=True)
    if spec is None or ctx is None or ctx.meta.get("skidsteer.terrain") is None:
        return spec
    return load_robot(spec)


def load_robot(spec):
    from ..model.robot import Robot

    return with_terrain(Robot.load(spec))


def emit(text: str, output) -> None:
    """Write ``text`` to the file ``output`` atomically, or to stdout if None."""
    if output is None:
        click.echo(text, nl=not text.endswith("\n"))
    else:
        from ..base.io import atomic_write

        atomic_write(output, text if text.endswith("\n") else text + "\n")
        if output != "-":
            click.echo(f"wrote {output}", err=True)


def check_output(output) -> None:
    """Fail at once, before any computation, if ``output`` cannot be written."""
    if output is not None:
        from ..base.io import check_writable

        check_writable(output)


def as_flags(exc, names: dict):
    """``exc`` (an InputError of the library) with its parameter names written as the
    command's flags (``names``: parameter -> flag, e.g. ``{"sample_dt": "--dt"}``), so the
    message names what the user typed."""
    import re

    from ..base.errors import InputError

    def sub(text):
        for k, v in names.items():
            text = re.sub(rf"(?<![\w-]){re.escape(k)}(?![\w-])", v, text)
        return text

    return InputError(sub(exc.field), sub(exc.rule), exc.value, hint=sub(exc.hint))


def warn(message: str) -> None:
    """A one-line warning (shown when the command ends without an error)."""
    from .main import warning

    warning(message)


# ----- robot ----------------------------------------------------------------------------
@click.group()
def robot():
    """Robot files: print a template, show a robot's parameters, import a URDF/xacro."""


@robot.command("template")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Write to this file instead of standard output.")
def robot_template(output):
    """Print a commented robot TOML file (the paper's U.T.A.R.)."""
    from ..model.robot import ROBOT_TEMPLATE

    check_output(output)
    emit(ROBOT_TEMPLATE, output)


@robot.command("show")
@terrain_option
@click.argument("robot_spec", metavar="ROBOT", default="utar")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True)
def robot_show(robot_spec, fmt):
    """Show a robot's parameters and derived quantities (contact points, axle loads)."""
    rob = load_robot(robot_spec)
    d = rob.describe()
    if fmt == "json":
        click.echo(json.dumps(d, indent=2))
        return
    p = d["parameters"]
    units = {"mass": "kg", "yaw_inertia": "kg m^2", "track": "m", "wheelbase": "m",
             "cog_position": "", "friction": "", "slip_stiffness": "N s/m", "gravity": "m/s^2"}
    from ..base.errors import printable

    lines = [f"robot: {printable(p['name'])}"]
    lines += [f"  {k:<15} {p[k]:>10g} {units[k]}" for k in units]
    extra = {"tyre_law": "", "friction_lateral": "", "slip_stiffness_lateral": "N s/m",
             "rolling_resistance": "", "actuator_lag": "s", "terrain": ""}
    lines += [f"  {k:<15} {printable(str(p[k])) if isinstance(p[k], str) else f'{p[k]:g}':>10} "
              f"{u}".rstrip() for k, u in extra.items() if p.get(k) is not None]
    lines.append("contact points (body frame, relative to the COG):")
    lines.append(f"  {'wheel':<14} {'x [m]':>8} {'y [m]':>8} {'side':>6} {'load [N]':>9} "
                 f"{'sat. slip [m/s]':>15}")
    for w in d["wheels"]:
        lines.append(f"  {w['wheel']:<14} {w['x']:>8.4f} {w['y']:>8.4f} {w['side']:>6} "
                     f"{w['load']:>9.2f} {w['saturation_slip']:>15.5f}")
    axles = d["axles"]
    if len(axles) == 2 and not rob.has_layout:
        lines.append(f"front axle load {d['front_axle_load']:.2f} N, rear axle load "
                     f"{d['rear_axle_load']:.2f} N, weight {d['weight']:.2f} N")
    else:
        if axles:
            lines.append(f"axle loads, front to rear ({len(axles)} axles; x from the COG):")
            lines += [f"  x {ax['x']:+.4f} m: {ax['load']:.2f} N (wheels "
                      f"{', '.join(n.split()[0] for n in ax['wheels'])})" for ax in axles]
        if len(axles) < len(d["wheels"]) / 2:      # tracks: no axles
            lines.append(f"load ahead of the COG {d['front_axle_load']:.2f} N, at or behind "
                         f"it {d['rear_axle_load']:.2f} N")
        lines.append(f"weight {d['weight']:.2f} N")
    lines.append(f"linear time constant M/sum(C_i) {d['linear_time_constant'] * 1e3:.2f} ms, "
                 f"fastest linear rate {d['max_rate']:.0f} 1/s")
    if rob.source:
        import textwrap

        lines.append("source:")
        lines += textwrap.wrap(printable(rob.source), width=88, initial_indent="  ",
                               subsequent_indent="  ", break_on_hyphens=False)
    click.echo("\n".join(lines))


# ----- map ------------------------------------------------------------------------------
@click.command("map")
@robot_option
@click.option("--v1", "v1_spec", default="-0.5:0.5:0.1", show_default=True,
              metavar="START:STOP:STEP", help="Left side speeds, m/s (or one value).")
@click.option("--v2", "v2_spec", default="-0.5:0.5:0.1", show_default=True,
              metavar="START:STOP:STEP", help="Right side speeds, m/s (or one value).")
@click.option("--method", type=click.Choice(["solve", "simulate"]), default="solve",
              show_default=True, help="Direct steady-state solve, or the paper's method "
              "(simulate each point from rest until settled).")
@click.option("--quantity", type=click.Choice(["yaw_rate", "V_F", "V_S"]), default="yaw_rate",
              show_default=True, help="Quantity laid out by --format table.")
@click.option("--format", "fmt", type=click.Choice(["table", "csv", "json"]), default="table",
              show_default=True)
@click.option("--fit", "fit_path", type=click.Path(dir_okay=False), default=None,
              metavar="FIT.json", help="Map the robot of a dynamic fit (`calibrate -o`), "
              "with its fitted parameters, instead of --robot.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="Write to this file (atomically) instead of standard output.")
def map_cmd(robot, v1_spec, v2_spec, method, quantity, fmt, fit_path, output):
    """Steady-state map (v1, v2) -> (V_F, V_S, yaw_rate), the quasi-kinematic model.

    The table layout is the paper's Table 1: rows v1 from high to low, columns v2 from
    low to high; two decimals for yaw_rate (as the paper), three for V_F and V_S. CSV
    columns: v1,v2,V_F,V_S,yaw_rate,converged,residual,stable (SI units; stable=0 marks a
    state the robot does not hold). Exit status 1 if any point did not converge (it is
    marked, not hidden).
    """
    from ..base.grid import check_grid_size, parse_range
    from ..kinematic.qkmap import SteadyStateMap

    a1 = parse_range(v1_spec, name="--v1")
    a2 = parse_range(v2_spec, name="--v2")
    check_grid_size(a1.size, a2.size)
    check_output(output)
    if fit_path is not None:
        from ..export.fitdoc import fitted_robot

        if click.get_current_context().get_parameter_source("robot").name != "DEFAULT":
            raise click.UsageError("--robot and --fit are mutually exclusive")
        rob = fitted_robot(fit_path)
    else:
        rob = load_robot(robot)
    with progress("map", description=f"simulating {a1.size * a2.size} points",
                  enabled=method == "simulate"):
        result = SteadyStateMap.build(rob, a1, a2, method=method)
    if fmt == "table":
        from ..base.errors import printable
        from ..kinematic.qkmap import QUANTITIES

        fitted = "" if fit_path is None else f" (dynamic fit {printable(fit_path)})"
        text = (f"{quantity} [{QUANTITIES[quantity][0]}] of {printable(rob.name)}{fitted}, "
                "rows v1 [m/s], columns v2 [m/s]\n"
                + result.table(quantity, decimals=2 if quantity == "yaw_rate" else 3))
    else:
        text = result.render(fmt, quantity)
    emit(text, output)
    if not result.success:
        warn(result.message)
        return 1
    if result.n_unstable:
        warn(result.message)
    return 0


# ----- simulate -------------------------------------------------------------------------
@click.command("simulate")
@robot_option
@click.option("--v1", type=float, required=True, help="Left side speed, m/s.")
@click.option("--v2", type=float, required=True, help="Right side speed, m/s.")
@click.option("--duration", type=float, default=5.0, show_default=True, help="Seconds.")
@click.option("--model", type=click.Choice([str(k) for k in SimModel]), default="dynamic",
              show_default=True, help="Dynamic model, quasi-kinematic model, or ideal "
              "differential drive.")
@click.option("--dt", type=float, default=0.01, show_default=True,
              help="Output sampling interval, s.")
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="CSV file (t,x,y,yaw,V_F,V_S,yaw_rate); default standard output, or a "
              "short summary there with --plot.")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Also write a PNG of the path (with the chassis and its heading) and "
              "the velocities.")
def simulate_cmd(robot, v1, v2, duration, model, dt, output, plot):
    """Simulate from rest with constant side speeds V1 (left) and V2 (right).

    Writes the samples as CSV to -o FILE or standard output. With --plot and no -o, it
    prints a short summary instead of the samples."""
    from ..base.errors import InputError, check_finite, check_time_samples
    from ..kinematic.models import simulate_model

    check_finite("--v1", v1)
    check_finite("--v2", v2)
    check_finite("--dt", dt, positive=True)
    check_time_samples("--duration", duration, dt, dt_field="--dt")
    check_output(output)
    check_output(plot)
    if plot is not None and not str(plot).lower().endswith(".png"):
        raise InputError("--plot", "must be a .png file name", plot)
    rob = load_robot(robot)
    with progress("simulate", description=f"{model} model, {duration:g} s",
                  enabled=model == SimModel.DYNAMIC):
        try:
            tr = simulate_model(rob, (v1, v2), duration, model=model, sample_dt=dt)
        except InputError as exc:
            raise as_flags(exc, {"sample_dt": "--dt", "duration": "--duration"}) from None
    if output is not None or plot is None:
        emit(tr.to_csv_text(), output)
    else:
        click.echo(_simulation_summary(rob, model, v1, v2, tr))
    if plot is not None:
        from ..report.plots import plot_trajectories

        plot_trajectories({model: tr}, plot, robot=rob,
                          title=f"{_MODEL_NAMES[model]} from rest, v1 = {v1:+.3g} m/s, "
                          f"v2 = {v2:+.3g} m/s, {duration:g} s")
        click.echo(f"wrote {plot}", err=True)
    if not tr.success:
        warn(tr.message)
        return 1
    return 0


_MODEL_NAMES = {SimModel.DYNAMIC: "dynamic model (sec. 2)",
                SimModel.QUASI: "quasi-kinematic model (sec. 3)",
                SimModel.DIFF: "ideal differential drive (sec. 1)"}


def _simulation_summary(rob, model, v1, v2, tr) -> str:
    """A few lines about a run: where it ends, its final twist, distance and turn."""
    import numpy as np

    dist = float(np.sum(np.hypot(np.diff(tr.x), np.diff(tr.y))))
    turn = float(tr.yaw[-1] - tr.yaw[0])
    return "\n".join([
        f"{rob.name}, {_MODEL_NAMES[model]}: v1 = {v1:+g}, v2 = {v2:+g} m/s from rest, "
        f"{tr.t[-1]:g} s ({tr.t.size} samples; -o FILE.csv for them)",
        f"  final pose   x = {tr.x[-1]:+.4f} m, y = {tr.y[-1]:+.4f} m, "
        f"yaw = {tr.yaw[-1]:+.4f} rad",
        f"  final twist  V_F = {tr.V_F[-1]:+.4f} m/s, V_S = {tr.V_S[-1]:+.4f} m/s, "
        f"yaw rate = {tr.yaw_rate[-1]:+.4f} rad/s",
        f"  COG path {dist:.4f} m, turned {turn:+.4f} rad ({np.degrees(turn):+.1f} deg)",
    ])


# ----- verify ---------------------------------------------------------------------------
@click.command("verify")
@robot_option
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True)
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default="verify-output",
              show_default=True, help="Folder for the figures (like the paper's Fig. 8, 9).")
def verify_cmd(robot, fmt, out_dir):
    """Reproduce the paper's experiments 1 and 2 and its equivalent-track conclusion.

    For a robot other than the paper's U.T.A.R., the experiments run on that robot and
    the paper's columns are labelled as U.T.A.R.'s, for comparison only."""
    from ..base.io import check_writable, make_out_dir

    rob = load_robot(robot)           # bad input first: nothing is created before it
    out = make_out_dir(out_dir, "figures")
    check_writable(out / "fig8_experiment1.png")
    from ..report.verify import run_verification

    steps = ("experiment 1", "experiment 2", "figures")
    with progress("verify", total=len(steps), description=steps[0]) as update:
        def advance(done):
            k = steps.index(done) + 1
            update(completed=k, description=steps[k] if k < len(steps) else "done")

        v = run_verification(rob, out_dir=out_dir, progress=advance)
    click.echo(json.dumps(v.to_dict(), indent=2) if fmt == "json" else v.text())


# ----- equivalent -----------------------------------------------------------------------
@click.command("equivalent")
@robot_option
@click.option("--spin-speed", type=float, default=0.25, show_default=True,
              help="Side speed of the spin-in-place evaluation, m/s (0.25 is the definition "
              "of b_eq at spin in place used everywhere).")
@click.option("--format", "fmt", type=click.Choice(["text", "json"]), default="text",
              show_default=True)
@click.option("--vary", "vary", multiple=True, metavar="NAME=LO:HI",
              help="Uncertain parameter (repeatable), e.g. friction=0.4:0.9: gives the median "
                   "and a 90 % band of b_eq and chi over robots drawn with it varied.")
@click.option("--distribution", type=click.Choice(["uniform", "normal"]), default="uniform",
              show_default=True, help="With --vary: uniform on LO:HI, or a normal with LO:HI "
              "its +-2 sigma range (truncated there).")
@click.option("--samples", type=int, default=2000, show_default=True,
              help="With --vary: robots drawn (solved at once).")
@click.option("--seed", type=int, default=0, show_default=True, help="With --vary: seed.")
def equivalent_cmd(robot, spin_speed, fmt, vary, distribution, samples, seed):
    """Equivalent differential drive: effective track b_eq and chi (ROS
    wheel_separation_multiplier) at spin in place, and their spread over the map; with
    --vary, their median and 90 % band when parameters are uncertain.

    JSON: every number in SI units, named in its "units" object ("1" for dimensionless)."""
    from ..base.errors import MAX_DRAWS, check_int, check_seed
    from ..kinematic.equivalent import equivalent_drive

    check_int("--samples", samples, minimum=10, maximum=MAX_DRAWS)
    check_seed("--seed", seed)
    rob = load_robot(robot)
    if vary:
        from ..kinematic.bands import equivalent_band, parse_vary

        band = equivalent_band(rob, parse_vary(vary), n=samples, distribution=distribution,
                               seed=seed, spin_speed=spin_speed)
        click.echo(json.dumps(band.to_dict(), indent=2) if fmt == "json" else band.text())
        return 1 if band.n_failed else 0
    e = equivalent_drive(rob, spin_speed=spin_speed)
    if fmt == "json":
        click.echo(json.dumps({"robot": rob.name, **e.to_dict(), "text": e.text(),
                               "units": e.UNITS}, indent=2))
        return
    from ..base.errors import printable

    click.echo("\n".join([
        f"robot {printable(rob.name)}: track b = {e.track:g} m",
        e.text(),
        "  chi = b_eq / b is ROS diff_drive_controller's wheel_separation_multiplier",
        f"  side ICRs at y = {e.icr_left:+.3f} m (left), {e.icr_right:+.3f} m (right)",
        f"over the map [-{e.v_max:g}, {e.v_max:g}]^2 m/s ({e.n_points} points with "
        f"|v2 - v1| >= {e.min_diff:g} m/s):",
        f"  b_eq from {e.b_eq_min:.3f} to {e.b_eq_max:.3f} m (median {e.b_eq_median:.3f} m),"
        f" chi from {e.chi_min:.3f} to {e.chi_max:.3f}",
    ]))
