"""``skidsteer export c``: a dependency-free C99 runtime with a robot's map, for firmware.

Wired into the ``export`` group with ``export.add_command(export_c)``.
"""

from __future__ import annotations

import math

import click

from ..base.kinds import ModelKind
from .core import PRESET_LIST, warn

#: Grid steps (m/s) tried, finest first, for a map sized to a fit's data.
_STEPS = (0.05, 0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 5.0)
#: Most points per axis of a map sized to a fit's data.
_MAX_AXIS = 41


def data_axis(lo: float, hi: float):
    """A grid axis (m/s) covering ``[lo, hi]`` and the default -0.5..0.5: the finest step
    of ``_STEPS`` with at most ``_MAX_AXIS`` points, the ends rounded outward to it."""
    import numpy as np

    lo, hi = min(lo, -0.5), max(hi, 0.5)
    for step in _STEPS:
        a, b = math.floor(lo / step - 1e-9), math.ceil(hi / step + 1e-9)
        if b - a + 1 <= _MAX_AXIS:
            break
    return np.round(np.arange(a, b + 1) * step, 12)


def _speed_range(doc: dict):
    """(v_left (lo, hi), v_right (lo, hi)) in m/s of a fit's data, or None if not recorded."""
    rng = (doc.get("data") or {}).get("speed_range")
    try:
        vl, vr = ([float(x) for x in rng[k]] for k in ("v_left", "v_right"))
    except (TypeError, KeyError, ValueError):
        return None
    if len(vl) != 2 or len(vr) != 2 or not all(math.isfinite(x) for x in vl + vr):
        return None
    return tuple(vl), tuple(vr)


def _outside(axis, lo_hi) -> bool:
    return axis is not None and (lo_hi[0] < axis[0] - 1e-12 or lo_hi[1] > axis[-1] + 1e-12)


@click.command("c")
@click.option("--robot", default=None, metavar="ROBOT",
              help=f"Preset name ({PRESET_LIST}) or robot TOML file: its steady-state "
                   "map is built.")
@click.option("--map", "map_path", type=click.Path(dir_okay=False), default=None,
              metavar="MAP.json", help="A map written by `skidsteer map --format json -o`.")
@click.option("--fit", "fit_path", type=click.Path(dir_okay=False), default=None,
              metavar="FIT.json", help="A fit from `skidsteer calibrate -o`: an equivalent "
              "fit gives b_eq and forward_gain, a dynamic fit the fitted robot's map.")
@click.option("--model", "fit_model", type=click.Choice([ModelKind.EQUIVALENT.value, ModelKind.DYNAMIC.value]),
              default=None, help="Which fit of a multi-fit --fit [default: equivalent, as "
              "`export ros2-control` and `calibrate --cv` recommend; else dynamic].")
@click.option("--v1", "v1_spec", default=None, metavar="START:STOP:STEP",
              help="Left side speeds of a map built here, m/s [default: -0.5:0.5:0.1; for a "
                   "dynamic --fit, sized to the speeds of its data].")
@click.option("--v2", "v2_spec", default=None, metavar="START:STOP:STEP",
              help="Right side speeds of a map built here, m/s [default as --v1].")
@click.option("--real", type=click.Choice(["double", "float"]), default="double",
              show_default=True, help="ss_real of the tables (float: compile the runtime "
              "with -DSS_REAL_FLOAT).")
@click.option("--name", default="robot", show_default=True, metavar="NAME",
              help="C identifier: the header is NAME_map.h, the map NAME_map.")
@click.option("-o", "--output", "out_dir", required=True, type=click.Path(file_okay=False),
              metavar="DIR", help="Folder to write into (made if missing; its parent must "
              "exist, as for every output).")
def export_c(robot, map_path, fit_path, fit_model, v1_spec, v2_spec, real, name, out_dir):
    """Write DIR/NAME_map.h and the C runtime (skidsteer.h, skidsteer.c, skidsteer.hpp).

    Give exactly one of --robot, --map and --fit. The folder drops into a firmware
    project: C99, no allocation, no I/O; see doc/runtime.md. A --fit is checked as
    `export ros2-control` checks it (schema and plausibility limits). Exit status 1 if the
    map has points whose steady state did not converge (they are marked in the header, and
    the runtime reports SS_UNCONVERGED_CELL there).
    """
    given = [o for o, v in (("--robot", robot), ("--map", map_path), ("--fit", fit_path))
             if v is not None]
    if len(given) != 1:
        raise click.UsageError("give exactly one of --robot ROBOT, --map MAP.json and "
                               "--fit FIT.json" + (f" (got {', '.join(given)})" if given
                                                   else ""))
    from ..base.errors import InputError
    from ..export.c import check_c_name, check_out_dir, load_source, \
        write_c_runtime

    if fit_model is not None and fit_path is None:
        raise InputError("--model", "applies only to --fit")
    check_c_name(name)
    out = check_out_dir(out_dir)
    v1 = v2 = None
    if v1_spec is not None or v2_spec is not None:
        from ..base.grid import check_grid_size, parse_range

        v1 = None if v1_spec is None else parse_range(v1_spec, name="--v1")
        v2 = None if v2_spec is None else parse_range(v2_spec, name="--v2")
        check_grid_size(11 if v1 is None else v1.size, 11 if v2 is None else v2.size)
    where = None
    if map_path is not None:
        import skidsteer as ss

        if v1 is not None or v2 is not None:
            raise ss.InputError("--v1/--v2", "apply only where a map is built (--robot or a "
                                "dynamic --fit), not to --map")
        source, where = ss.SteadyStateMap.load(map_path), map_path
    elif fit_path is not None:
        from ..base.io import read_json
        from ..export.fitdoc import read_fit_document, select_fit

        source, where = read_json(fit_path, "fit JSON file"), fit_path
        checked = read_fit_document(fit_path)       # errors name the file
        chosen = select_fit(checked, fit_model, "ros2-control")
        if chosen.get("model", ModelKind.EQUIVALENT) == ModelKind.DYNAMIC:
            fit_model = fit_model or (None if checked.get("model") != ModelKind.ALL
                                      else ModelKind.DYNAMIC)
            rng = _speed_range(chosen)
            if rng is None:
                if v1 is None or v2 is None:
                    warn(f"{fit_path} does not record its data's side speeds: the map "
                         "covers only the default -0.5..0.5 m/s on the axes not given "
                         "(--v1/--v2), and commands beyond it return SS_OUTSIDE")
            else:
                (l0, l1), (r0, r1) = rng
                if v1 is None and v2 is None:
                    v1 = v2 = data_axis(min(l0, r0), max(l1, r1))
                    click.echo(f"map grid sized to the fit's data (side speeds "
                               f"{min(l0, r0):.3g} to {max(l1, r1):.3g} m/s): "
                               f"{v1[0]:g}:{v1[-1]:g}:{v1[1] - v1[0]:g} m/s on both sides",
                               err=True)
                else:
                    import numpy as np

                    a1 = np.asarray(v1) if v1 is not None else np.linspace(-0.5, 0.5, 11)
                    a2 = np.asarray(v2) if v2 is not None else np.linspace(-0.5, 0.5, 11)
                    if _outside(a1, (l0, l1)) or _outside(a2, (r0, r1)):
                        warn(f"the fit's data reach v1 {l0:.3g}..{l1:.3g}, v2 {r0:.3g}.."
                             f"{r1:.3g} m/s, beyond the map's grid (v1 {a1[0]:g}..{a1[-1]:g}"
                             f", v2 {a2[0]:g}..{a2[-1]:g}): commands there return "
                             "SS_OUTSIDE")
    else:
        source = robot
    model = load_source(source, v1=v1, v2=v2, where=where, model=fit_model)
    paths = write_c_runtime(model, out, name=name, real=real)
    for p in paths:
        click.echo(f"wrote {p}", err=True)
    if model.map is None and model.b_eq is not None:
        click.echo(f"equivalent drive: b_eq {model.b_eq:.4f} m (the equivalent fit's, eq. "
                   f"3.2 fitted to the measured yaw rates), forward_gain {model.gain:.4f}",
                   err=True)
    if model.map is not None and not model.map.success:
        warn(model.map.message)
        return 1
    return 0
