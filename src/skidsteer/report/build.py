"""The verification report: one offline HTML page with its figures (``skidsteer report``).

:func:`build_report` computes each section (:mod:`skidsteer.report.sections`), draws its
figures (:mod:`skidsteer.report.figures`) and renders the page from the Jinja2 templates in
``templates/`` (:mod:`skidsteer.report.render`, autoescaped). The page opens in any browser
without a network: inline CSS, no scripts, no external URLs, images linked by relative file
name. Its sections:

1. the robot: parameters, contact points, loads and a top-view sketch;
2. the paper's verification, experiments 1 and 2, paper against model (Fig. 8 and 9);
3. the quasi-kinematic map: f1, f2, f3 in the paper's Table 1 layout, heat maps on a fine
   grid, and the equivalent track b_eq and chi (eq. 3.2);
4. model against model: a 64 s manoeuvre simulated with the dynamic model (section 2),
   the quasi-kinematic model (section 3) and the ideal differential drive (section 1),
   with the position and heading error of each kinematic model over time.

Equation numbers are those of ``doc/develop.md``. Units SI; frames ROS REP 103.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..base.errors import InputError
from ..base.io import make_out_dir
from ..model.robot import Robot
from .sections import comparison, maps, robot as robot_section, verification
from .sections.comparison import (MANOEUVRE, MANOEUVRE_DURATION, ModelComparison,
                                  compare_models, manoeuvre_schedule)
from .sections.maps import b_eq_grid

__all__ = ["REPORT_STEPS", "MANOEUVRE", "MANOEUVRE_DURATION", "manoeuvre_schedule",
           "ModelComparison", "compare_models", "b_eq_grid", "ReportResult", "build_report"]

#: Steps of :func:`build_report`, in order; ``progress`` is called with each after it is done.
REPORT_STEPS = ("robot sketch", "experiment 1", "experiment 2", "verification figures",
                "paper-grid map", "fine map", "equivalent track", "manoeuvre simulations",
                "manoeuvre figures", "report.html")


@dataclass(frozen=True)
class ReportResult:
    """What :func:`build_report` wrote and found.

    Attributes
    ----------
    path : Path of report.html
    figures : tuple of Paths of the PNG figures (beside report.html)
    numbers : dict of the key numbers (SI units; see :meth:`to_dict`)
    success : bool, False if a steady state or a simulation failed (the report says where)
    message : str
    """

    path: Path
    figures: tuple
    numbers: dict = field(default_factory=dict)
    success: bool = True
    message: str = "ok"

    def to_dict(self) -> dict:
        return {"path": str(self.path), "figures": [str(f) for f in self.figures],
                "numbers": self.numbers, "success": self.success, "message": self.message}


def _check_grid(grid) -> int:
    from ..base.grid import check_grid_size

    if isinstance(grid, bool) or not isinstance(grid, (int, np.integer)) or grid < 3:
        raise InputError("grid", "must be a whole number >= 3", grid)
    check_grid_size(int(grid), int(grid))
    return int(grid)


def build_report(robot="utar", out_dir="report", *, grid: int = 101,
                 speed_range: float | None = None, progress=None) -> ReportResult:
    """Write ``out_dir/report.html`` and its figures; return what was written.

    Parameters
    ----------
    robot : Robot, preset name or TOML path
    out_dir : folder, created if missing; figures are written beside report.html
    grid : int, points per axis of the fine map (default 101)
    speed_range : float, m/s, optional; the maps run over [-speed_range, speed_range]^2.
        Default :func:`~skidsteer.report.sections.maps.default_speed_range`: the robot's
        ``max_wheel_speed`` if it has one, else a range that suits its size (0.5 m/s for
        the paper's robot). The manoeuvre of section 4 keeps the paper's speeds.
    progress : callable, optional, called with each name of :data:`REPORT_STEPS` once that
        step is done
    """
    from .. import __version__
    from ..base.grid import paper_axis
    from ..base.io import atomic_write, check_writable
    from ..kinematic.equivalent import SPIN_SPEED, equivalent_drive
    from ..kinematic.qkmap import SteadyStateMap
    from . import figures as rf
    from .render import render
    from .verify import run_verification

    n = _check_grid(grid)
    rob = Robot.load(robot)
    V = (maps.default_speed_range(rob) if speed_range is None
         else maps.check_speed_range(speed_range))
    out = Path(out_dir)
    make_out_dir(out, "report")
    html_path = check_writable(out / "report.html")

    def step(name):
        if progress is not None:
            progress(name)

    problems = []
    figs = {"robot": rf.plot_chassis(rob, out / "robot.png")}
    step("robot sketch")

    ver = run_verification(rob, out_dir=out, progress=lambda t: step(
        "verification figures" if t == "figures" else t))
    figs["fig8"], figs["fig9"] = (Path(p) for p in ver.figures)

    paper_map = SteadyStateMap.build(rob, paper_axis(), paper_axis())
    if not paper_map.success:
        problems.append(f"paper-grid map: {paper_map.message}")
    axis = maps.table_axis(V)
    table_map = paper_map if axis.size == paper_map.v1.size and np.array_equal(
        axis, paper_map.v1) else SteadyStateMap.build(rob, axis, axis)
    if table_map is not paper_map and not table_map.success:
        problems.append(f"table map: {table_map.message}")
    step("paper-grid map")

    fine_axis = np.round(np.linspace(-V, V, n), 12)
    fine = SteadyStateMap.build(rob, fine_axis, fine_axis)
    if not fine.success:
        problems.append(f"fine map: {fine.message}")
    marks = [(f"experiment {e.id} (v1 = {e.v1:+.2f}, v2 = {e.v2:+.2f})", (e.v1, e.v2), st)
             for e, st in zip(ver.experiments, ("o", "s"))]
    figs["map"] = rf.plot_map(fine, out / "map_f1_f2_f3.png", marks=marks)
    step("fine map")

    eq = equivalent_drive(rob, spin_speed=SPIN_SPEED)
    beq, undefined = b_eq_grid(fine)
    cuts = maps.b_eq_cuts(rob, V)
    figs["beq"] = rf.plot_equivalent_map(fine, beq, rob, out / "map_equivalent_track.png",
                                         cuts=cuts, spin=(eq.spin_speed, eq.b_eq))
    step("equivalent track")

    cmp = compare_models(rob, paper_map, multiplier=ver.chi)
    if not cmp.success:
        problems.append(f"manoeuvre: {cmp.message}")
    step("manoeuvre simulations")
    figs["paths"] = rf.plot_manoeuvre_paths(cmp, out / "manoeuvre_paths.png")
    figs["errors"] = rf.plot_manoeuvre_errors(cmp, out / "manoeuvre_errors.png")
    step("manoeuvre figures")

    numbers = _numbers(rob, ver, eq, fine, beq, undefined, cmp)
    numbers["speed_range"] = V
    spin_s, spin_b = cuts["spin in place: v1 = -s, v2 = +s"]
    numbers["b_eq_spin_smallest"] = {"spin_speed": float(spin_s[0]), "b_eq": float(spin_b[0])}
    from ..kinematic.equivalent import linear_friction_b_eq

    numbers["b_eq_linear_friction"] = linear_friction_b_eq(rob)    # from the contact points
    numbers["b_eq_linear_formula"] = (
        "for any p, b_eq = b + a²/b" if not rob.has_layout else
        f"from the linear force and moment balances of its {rob.chassis().n_points} contact "
        "points (for equal wheels at y = ±b/2 this is b + 4⟨(x − x̄)²⟩/b, x̄ their mean x: "
        "b + 8d²/(3b) for six wheels at x = d, 0, −d; b + a²/b only for four wheels), b_eq")
    page = render(
        "report.html", robot_name=rob.name, version=__version__, problems=problems,
        robot=robot_section.context(rob, figs["robot"]),
        paper=verification.context(rob, ver, figs),
        maps=maps.context(rob, ver, eq, table_map, fine, undefined, numbers, figs),
        models=comparison.context(ver, cmp, figs))
    atomic_write(html_path, page)
    step("report.html")
    ok = not problems
    return ReportResult(path=html_path, figures=tuple(figs.values()), numbers=numbers,
                        success=ok, message="ok" if ok else "; ".join(problems))


def _numbers(rob, ver, eq, fine, beq, undefined, cmp) -> dict:
    ok = ~undefined
    exps = []
    for e in ver.experiments:
        exps.append({"id": e.id, "v1": e.v1, "v2": e.v2, "speed": e.speed,
                     "yaw_rate": e.yaw_rate, "radius": e.radius,
                     "settling_time": e.settling_time, "paper": e.paper})
    return {
        "robot": rob.name,
        "experiments": exps,
        "b_eq_spin_in_place": {"b_eq": eq.b_eq, "chi": eq.chi, "spin_speed": eq.spin_speed,
                               "text": eq.text()},
        "yaw_rate_per_speed_difference": ver.yaw_per_side_speed,
        "fine_grid": int(fine.v1.size),
        "fine_map_converged": int(np.count_nonzero(fine.converged)),
        "b_eq_min": float(np.nanmin(beq)) if ok.any() else float("nan"),
        "b_eq_max": float(np.nanmax(beq)) if ok.any() else float("nan"),
        "b_eq_median": float(np.nanmedian(beq)) if ok.any() else float("nan"),
        "b_eq_undefined_points": int(np.count_nonzero(undefined)),
        "manoeuvre_duration": cmp.duration,
        "manoeuvre_distance": cmp.distance,
        "manoeuvre": cmp.summary(),
    }
