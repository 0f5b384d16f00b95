"""The paper's verification (MODEL.md, "What the paper reports"), reproduced.

Experiments 1 and 2 are simulated with the dynamic model from rest (adaptive integrator);
the steady state is solved directly and checked against the end of the simulation. The
equivalent track at spin in place (:data:`~skidsteer.kinematic.equivalent.SPIN_SPEED`) is
compared with the paper's stated 1.24 m.

The paper's numbers are for its robot, U.T.A.R. (:func:`is_paper_robot`). For another robot
the same experiments run on that robot, and the text says that the paper's columns are
another robot's results, shown for comparison, and draws no conclusion about the paper.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..kinematic.equivalent import SPIN_SPEED, equivalent_drive, format_b_eq
from ..model.robot import Robot
from ..solve.trajectory import Trajectory
from ..solve.simulate import simulate
from ..solve.steady import solve_steady_state

__all__ = ["PAPER_EXPERIMENTS", "PAPER_B_EQ", "PAPER_CORNER", "Experiment", "Verification",
           "run_verification", "is_paper_robot", "plot_experiment"]

#: The paper's experiments: inputs (m/s), its simulated values and its measurements.
#: speed m/s, yaw_rate rad/s (magnitude), radius m; None where the paper gives no number.
PAPER_EXPERIMENTS = (
    {"id": 1, "v1": -0.12, "v2": 0.12,
     "simulated": {"speed": 0.007, "yaw_rate": 0.30, "radius": 0.025},
     "measured": {"speed": 0.0, "yaw_rate": 0.31, "radius": None}},
    {"id": 2, "v1": 0.12, "v2": 0.0,
     "simulated": {"speed": 0.06, "yaw_rate": 0.14, "radius": 0.4},
     "measured": {"speed": 0.07, "yaw_rate": 0.15, "radius": 0.45}},
)
#: The paper's conclusion: "b_eq = 1.24 m".
PAPER_B_EQ = 1.24
#: The corner of the paper's Table 1, (v1, v2) in m/s, where it prints f3 = 1.24 rad/s.
PAPER_CORNER = (-0.5, 0.5)


def is_paper_robot(robot) -> bool:
    """True if ``robot`` (a Robot) has every parameter of the paper's U.T.A.R. (any name)."""
    a, b = robot.to_dict(), Robot.preset("utar").to_dict()
    return all(a[k] == b[k] for k in a if k != "name")


@dataclass(frozen=True)
class Experiment:
    """One reproduced experiment. Units: m/s, rad/s, m, s."""

    id: int
    v1: float
    v2: float
    speed: float
    yaw_rate: float
    radius: float
    V_F: float
    V_S: float
    settling_time: float
    steady_gap: float
    paper: dict
    trajectory: Trajectory = field(repr=False)

    def to_dict(self) -> dict:
        return {"id": self.id, "v1": self.v1, "v2": self.v2, "speed": self.speed,
                "yaw_rate": self.yaw_rate, "radius": self.radius, "V_F": self.V_F,
                "V_S": self.V_S, "settling_time": self.settling_time,
                "steady_gap": self.steady_gap, "paper": self.paper}


@dataclass(frozen=True)
class Verification:
    """Result of :func:`run_verification`.

    Attributes
    ----------
    robot : Robot;  experiments : the two :class:`Experiment`
    b_eq, chi : m and dimensionless, at spin in place (``v1 = -spin_speed, v2 = +spin_speed``)
    spin_speed : m/s (:data:`~skidsteer.kinematic.equivalent.SPIN_SPEED`)
    yaw_per_side_speed : 1/m, ``f3 / (v2 - v1)`` at the paper's Table 1 corner
        :data:`PAPER_CORNER`, the number the paper calls b_eq
    figures : paths of the PNG figures
    """

    robot: Robot
    experiments: tuple[Experiment, ...]
    b_eq: float
    chi: float
    yaw_per_side_speed: float
    figures: tuple[str, ...] = ()
    spin_speed: float = SPIN_SPEED

    @property
    def paper_robot(self) -> bool:
        """True if the robot is the paper's U.T.A.R., whose results the paper reports."""
        return is_paper_robot(self.robot)

    def to_dict(self) -> dict:
        eq = {"b_eq": self.b_eq, "chi": self.chi, "spin_speed": self.spin_speed,
              "text": format_b_eq(self.b_eq, self.chi, self.spin_speed),
              "finding": self.b_eq_finding(),
              "units": {"b_eq": "m", "chi": "1", "spin_speed": "m/s"}}
        if self.paper_robot:
            eq.update({"paper_b_eq": PAPER_B_EQ,
                       "yaw_rate_per_speed_difference": self.yaw_per_side_speed,
                       "paper_corner": list(PAPER_CORNER)})
            eq["units"].update({"paper_b_eq": "m", "yaw_rate_per_speed_difference": "1/m",
                                "paper_corner": "m/s"})
        return {"robot": self.robot.to_dict(), "paper_robot": self.paper_robot,
                "paper_results_are_for": "U.T.A.R.",
                "experiments": [e.to_dict() for e in self.experiments],
                "units": {"v1": "m/s", "v2": "m/s", "speed": "m/s", "yaw_rate": "rad/s",
                          "radius": "m", "V_F": "m/s", "V_S": "m/s", "settling_time": "s",
                          "steady_gap": "m/s or rad/s"},
                "equivalent_track": eq,
                "figures": list(self.figures)}

    def paper_remark(self) -> str:
        """What the model says about the paper's b_eq = 1.24 m; for another robot, that
        the paper's number is not compared."""
        if not self.paper_robot:
            return (f"The paper's b_eq = {PAPER_B_EQ} m is for U.T.A.R., a different robot; "
                    "it is not compared here.")
        v1, v2 = PAPER_CORNER
        return (f"This is not the paper's {PAPER_B_EQ} m. The paper's {PAPER_B_EQ} is the "
                "reciprocal, the yaw rate per unit side-speed difference: at its Table 1 "
                f"corner f3({v1:+g}, {v2:+g}) = {self.yaw_per_side_speed * (v2 - v1):.3f} "
                f"rad/s, so f3/(v2 - v1) = {self.yaw_per_side_speed:.3f} 1/m.")

    def b_eq_finding(self) -> str:
        """b_eq at spin in place and :meth:`paper_remark`, as one paragraph."""
        return (f"{self.robot.name}: " + format_b_eq(self.b_eq, self.chi, self.spin_speed)
                + ". " + self.paper_remark())

    def text(self) -> str:
        """The comparison as a plain-text table."""
        name = self.robot.name
        if self.paper_robot:
            lines = [f"Paper verification, robot {name}", ""]
        else:
            lines = [f"The paper's experiments 1 and 2, simulated for robot {name}"]
            lines += _wrap(f"{name} is not the paper's robot: the paper's columns are its "
                           "results for U.T.A.R. (60 kg, track 0.5 m), a different robot, "
                           "shown for comparison only.") + [""]
        head = f"{'exp':>3} {'quantity':<16} {'model':>9} {'paper sim':>10} {'paper meas':>10}"
        lines.append(head)
        lines.append("-" * len(head))
        for e in self.experiments:
            for key, unit in (("speed", "m/s"), ("yaw_rate", "rad/s"), ("radius", "m")):
                sim = e.paper["simulated"][key]
                meas = e.paper["measured"][key]
                lines.append(f"{e.id:>3} {key + ' [' + unit + ']':<16} {getattr(e, key):>9.4f} "
                             f"{_fmt(sim):>10} {_fmt(meas):>10}")
            lines.append(f"{e.id:>3} {'settling [s]':<16} {e.settling_time:>9.3f} "
                         f"{'< 1':>10} {'-':>10}")
        lines += ["", "yaw_rate is the magnitude; the paper's signs are inconsistent.",
                  "", f"Equivalent track (eq. 3.2; track b = {self.robot.track:g} m):",
                  "  " + format_b_eq(self.b_eq, self.chi, self.spin_speed)]
        lines += ["  " + line for line in _wrap(self.paper_remark(), 86)]
        if self.figures:
            lines += ["", "Figures: " + ", ".join(self.figures)]
        return "\n".join(lines)


def _fmt(v) -> str:
    return "-" if v is None else f"{v:g}"


def _wrap(text: str, width: int = 88) -> list[str]:
    import textwrap

    return textwrap.wrap(text, width=width, break_on_hyphens=False)


def _settling_time(tr: Trajectory, final, band=0.02) -> float:
    tw = np.stack([tr.V_F, tr.V_S, tr.yaw_rate])
    scale = np.array([np.hypot(final[0], final[1])] * 2 + [abs(final[2])])
    scale = np.maximum(scale, 5e-3)
    dev = (np.abs(tw - np.asarray(final)[:, None]) > band * scale[:, None]).any(axis=0)
    return float(tr.t[np.nonzero(dev)[0][-1] + 1]) if dev.any() else 0.0


def run_verification(robot="utar", *, duration: float | None = None, out_dir=None,
                     progress=None) -> Verification:
    """Reproduce the paper's experiments 1 and 2 and its equivalent-track conclusion.

    Parameters
    ----------
    robot : Robot, preset or TOML path (default the paper's U.T.A.R.)
    duration : float, s, optional
        Simulated time from rest; default one full circle of the COG (at least 5 s, at
        most 60 s), so the figures show the whole circle like the paper's.
    out_dir : path, optional
        If given, writes ``fig8_experiment1.png`` and ``fig9_experiment2.png`` there.
    progress : callable, optional, called with a short text after each step
    """
    rob = Robot.load(robot)
    exps = []
    for spec in PAPER_EXPERIMENTS:
        st = solve_steady_state(rob, spec["v1"], spec["v2"]).check()
        final = (float(st.V_F), float(st.V_S), float(st.yaw_rate))
        t_end = duration if duration is not None else \
            float(np.clip(1.05 * 2 * np.pi / max(abs(final[2]), 1e-9), 5.0, 60.0))
        tr = simulate(rob, (spec["v1"], spec["v2"]), t_end, sample_dt=0.002)
        gap = float(np.max(np.abs(np.array([tr.V_F[-1], tr.V_S[-1], tr.yaw_rate[-1]])
                                  - final)))
        speed = float(np.hypot(final[0], final[1]))
        exps.append(Experiment(id=spec["id"], v1=spec["v1"], v2=spec["v2"], speed=speed,
                               yaw_rate=abs(final[2]), radius=speed / abs(final[2]),
                               V_F=final[0], V_S=final[1],
                               settling_time=_settling_time(tr, final), steady_gap=gap,
                               paper={"simulated": spec["simulated"],
                                      "measured": spec["measured"]},
                               trajectory=tr))
        if progress:
            progress(f"experiment {spec['id']}")
    eq = equivalent_drive(rob, spin_speed=SPIN_SPEED)
    corner = solve_steady_state(rob, *PAPER_CORNER).check()
    per_side_speed = float(corner.yaw_rate) / (PAPER_CORNER[1] - PAPER_CORNER[0])
    figures = []
    if out_dir is not None:
        from ..base.io import make_out_dir

        out = make_out_dir(out_dir, "figures")
        for e, fig in zip(exps, (8, 9)):
            path = out / f"fig{fig}_experiment{e.id}.png"
            plot_experiment(e, path, figure_number=fig, robot=rob)
            figures.append(str(path))
        if progress:
            progress("figures")
    return Verification(robot=rob, experiments=tuple(exps), b_eq=eq.b_eq, chi=eq.chi,
                        yaw_per_side_speed=per_side_speed, figures=tuple(figures),
                        spin_speed=eq.spin_speed)


def plot_experiment(e: Experiment, path, *, figure_number: int | None = None,
                    robot=None) -> Path:
    """Plot one experiment like the paper's Fig. 8/9: the COG path with the heading, and
    V_F, V_S and the yaw rate against time, zoomed on the transient from rest (to 3.5
    settling times, at least 0.2 s). ``robot`` names the figure."""
    from .plots import plot_trajectories

    name = f"Fig. {figure_number}, " if figure_number else ""
    return plot_trajectories(
        {f"v1 = {e.v1:+.2f}, v2 = {e.v2:+.2f} m/s": e.trajectory}, path, robot=robot,
        footprint=False,
        title=f"{name}experiment {e.id} from rest, v1 = {e.v1:+.2f}, v2 = {e.v2:+.2f} m/s\n"
              f"at steady state: COG speed {e.speed:.4f} m/s, |yaw rate| {e.yaw_rate:.3f} "
              f"rad/s, COG circle radius {e.radius:.3f} m",
        markers={f"2 % settling, {e.settling_time:.2f} s": e.settling_time},
        zoom=max(0.2, 3.5 * e.settling_time))
