"""Figures of the command line (matplotlib, Agg backend), written atomically as PNG.

Every figure is drawn in :func:`figure_style` and saved by :func:`save_figure`: at most
about 1100 pixels wide at 100 dpi, so that it is shown at 100 % on a laptop screen and in
the report's page, with text of at least 10 pt; it names the robot, labels every axis with
its unit and keeps legends off the data. Lengths m, speeds m/s, yaw rates rad/s, angles
rad, times s.
"""

from __future__ import annotations

import contextlib
from pathlib import Path

import numpy as np

from ..base.kinds import OdometryKind

__all__ = ["DPI", "figure_style", "save_figure", "plot_trajectories", "plot_tracking",
           "plot_dead_reckoning", "draw_footprints"]

#: Resolution of every PNG, dots per inch: a figure of 11 in is 1100 pixels wide.
DPI = 100

_STYLE = {"font.size": 11, "axes.titlesize": 12, "axes.labelsize": 11,
          "legend.fontsize": 10, "xtick.labelsize": 10, "ytick.labelsize": 10,
          "figure.titlesize": 13, "legend.framealpha": 0.92, "axes.grid": True,
          "grid.alpha": 0.3}


def _pyplot():
    from ..base.deps import require

    matplotlib = require("matplotlib", "to draw figures")

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


@contextlib.contextmanager
def figure_style():
    """The figures' matplotlib settings (font sizes, grid), for the ``with`` block."""
    plt = _pyplot()
    with plt.rc_context(_STYLE):
        yield plt


def save_figure(fig, path) -> Path:
    """Write ``fig`` as PNG to ``path`` atomically (at :data:`DPI`), close it, return the
    path."""
    from ..base.io import atomic_open

    p = Path(path)
    with atomic_open(p, "wb") as fh:
        fig.savefig(fh, format="png", dpi=DPI)
    _pyplot().close(fig)
    return p


def draw_footprints(ax, robot, x, y, yaw, *, count: int = 6) -> None:
    """Outline the chassis (wheelbase x track, around the wheels' contact points) with an
    arrow from the COG along its heading at ``count`` poses spread over the path ``x, y,
    yaw`` (m, m, rad), the first and the last included; later poses are drawn darker."""
    from matplotlib.patches import FancyArrow, Polygon

    a, b, p = robot.wheelbase, robot.track, robot.cog_position
    body = np.array([[p * a, b / 2], [p * a, -b / 2], [-(1 - p) * a, -b / 2],
                     [-(1 - p) * a, b / 2]])
    idx = np.unique(np.linspace(0, len(x) - 1, max(2, count)).round().astype(int))
    for n, k in enumerate(idx):
        shade = str(round(0.75 - 0.55 * n / max(1, idx.size - 1), 3))   # light to dark
        c, s = np.cos(yaw[k]), np.sin(yaw[k])
        rot = body @ np.array([[c, s], [-s, c]]) + [x[k], y[k]]
        ax.add_patch(Polygon(rot, closed=True, fill=False, ec=shade, lw=1.2,
                             label="chassis and heading (light: early, dark: late)"
                             if n == 0 else None))
        L = 0.4 * a
        ax.add_patch(FancyArrow(x[k], y[k], L * c, L * s, width=0.008 * b,
                                head_width=0.06 * b, head_length=0.07 * a,
                                length_includes_head=True, color=shade))


def _heading_arrows(ax, tr, length, *, count=8, color="C0"):
    """Arrows along the heading, ``length`` m long, at ``count`` samples of a trajectory."""
    from matplotlib.lines import Line2D

    idx = np.unique(np.linspace(0, tr.t.size - 1, count).round().astype(int))
    ax.quiver(tr.x[idx], tr.y[idx], length * np.cos(tr.yaw[idx]),
              length * np.sin(tr.yaw[idx]), angles="xy", scale_units="xy", scale=1,
              color=color, width=0.004, alpha=0.75, zorder=3)
    # a plain arrow in the legend (a quiver's own legend entry is a filled box)
    ax.add_line(Line2D([], [], color=color, alpha=0.75, marker=r"$\rightarrow$", ms=16,
                       ls="none", label=f"heading ({idx.size} times)"))


def _velocity_unit(values, unit="m/s"):
    """(scale, unit) to plot a speed in: mm/s when it stays below 0.01 m/s, so that its
    ticks need no offset factor."""
    peak = float(np.nanmax(np.abs(values))) if np.size(values) else 0.0
    if unit == "m/s" and 0 < peak < 0.01:
        return 1e3, "mm/s"
    return 1.0, unit


def _start_end(ax, x, y, t_end):
    """Start as a large open circle, end as a small filled square above it: both stay
    visible when the path ends where it began."""
    ax.plot(x[0], y[0], "o", ms=13, mfc="none", mec="C2", mew=2.2, label="start", zorder=4)
    ax.plot(x[-1], y[-1], "s", ms=6, color="C3", label=f"end (t = {t_end:.3g} s)",
            zorder=5)


def plot_trajectories(trajectories: dict, path, *, title: str = "", robot=None,
                      markers: dict | None = None, zoom: float | None = None,
                      footprint: bool = True) -> Path:
    """Plot COG paths (left) and ``V_F``, ``V_S``, yaw rate against time (right, one panel
    each, with its own unit).

    Parameters
    ----------
    trajectories : dict label -> Trajectory (one robot each)
    path : output PNG file
    title : figure title (the robot's name is put in front when ``robot`` is given)
    robot : Robot, optional; draws its chassis at a few poses along the first path
        (``footprint``), else arrows along the heading
    markers : dict label -> time (s), drawn as vertical lines on the time plots
    zoom : float, s, optional upper limit of the time axes (to show a transient)
    footprint : draw the chassis outlines when ``robot`` is given
    """
    from matplotlib.gridspec import GridSpec

    with figure_style() as plt:
        fig = plt.figure(figsize=(11, 6.0), layout="constrained")
        gs = GridSpec(3, 2, figure=fig, width_ratios=[1.05, 1])
        a0 = fig.add_subplot(gs[:, 0])
        axes = [fig.add_subplot(gs[0, 1])]
        axes += [fig.add_subplot(gs[k, 1], sharex=axes[0]) for k in (1, 2)]
        several = len(trajectories) > 1
        first = next(iter(trajectories.values()))
        quantities = (("V_F", "V_F", "m/s"), ("V_S", "V_S", "m/s"),
                      ("yaw_rate", "yaw rate", "rad/s"))
        scales = [_velocity_unit(np.concatenate([getattr(tr, q) for tr in
                                                 trajectories.values()]), unit)
                  for q, _, unit in quantities]
        span = max(float(np.ptp(first.x)), float(np.ptp(first.y)))
        for k, (label, tr) in enumerate(trajectories.items()):
            still = max(float(np.ptp(tr.x)), float(np.ptp(tr.y))) < 1e-4
            a0.plot(tr.x, tr.y, color=f"C{k}", lw=2.0, zorder=4,
                    label=(label if several else "COG path")
                    + (" (stays where it started)" if still else ""))
            style = dict(color=f"C{k}", ls=["-", "--", ":"][k % 3], lw=1.6,
                         label=label if several else None)
            for ax, (q, _, _), (scale, _) in zip(axes, quantities, scales):
                ax.plot(tr.t, scale * getattr(tr, q), **style)
        if robot is not None and footprint:
            draw_footprints(a0, robot, first.x, first.y, first.yaw)
        else:
            length = 0.12 * span if span > 1e-3 else 0.01
            _heading_arrows(a0, first, length)
            if span <= 1e-3:         # the COG stays put: frame the arrows around it
                cx, cy = float(np.mean(first.x)), float(np.mean(first.y))
                a0.set_xlim(cx - 1.5 * length, cx + 1.5 * length)
                a0.set_ylim(cy - 1.5 * length, cy + 1.5 * length)
        _start_end(a0, first.x, first.y, float(first.t[-1]))
        a0.set_aspect("equal", adjustable="box" if span <= 1e-3 and not (
            robot is not None and footprint) else "datalim")
        a0.set_xlabel("x [m] (world)")
        a0.set_ylabel("y [m] (world)")
        a0.set_title("Centre-of-gravity path (world frame)")
        a0.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, fontsize=10)
        for (_, lab, _), (_, unit), ax in zip(quantities, scales, axes):
            ax.set_ylabel(f"{lab} [{unit}]")
            for mlabel, t in (markers or {}).items():
                ax.axvline(t, color="grey", ls=":", lw=1.4,
                           label=mlabel if ax is axes[0] else None)
            ax.margins(y=0.15)
        for ax in axes[:2]:
            ax.tick_params(labelbottom=False)
        axes[0].set_title("COG velocity, body frame: V_F forward, V_S lateral")
        axes[2].set_xlabel("time [s]" + (" (zoomed on the start)" if zoom else ""))
        if several or markers:
            axes[0].legend(loc="lower right", fontsize=10)
        if zoom:
            axes[0].set_xlim(0, min(float(first.t[-1]), zoom))
        if title or robot is not None:
            name = getattr(robot, "name", None)
            fig.suptitle(f"{name}: {title}" if name and title else (name or title))
        return save_figure(fig, path)


def plot_tracking(report, path, *, show_estimates: bool = True) -> Path:
    """Plot a :class:`~skidsteer.control.tracking.TrackingReport`: the reference path and each
    way's true COG path (solid) and odometry estimate (dashed), in metres, and the
    cross-track error against time. Written atomically as PNG."""
    with figure_style() as plt:
        fig, (a0, a1) = plt.subplots(1, 2, figsize=(11, 5.6), layout="constrained",
                                     gridspec_kw={"width_ratios": [1.1, 1]})
        ref = report.path
        a0.plot(ref.points[:, 0], ref.points[:, 1], color="0.55", lw=4, alpha=0.5,
                label="reference path")
        for k, (way, r) in enumerate(report.results.items()):
            run = r.run
            a0.plot(run.x, run.y, color=f"C{k}", lw=1.4, label=f"{way}: true path")
            if show_estimates and run.est_x is not None:
                a0.plot(run.est_x, run.est_y, color=f"C{k}", lw=1.0, ls="--",
                        label=f"{way}: odometry estimate")
            a1.plot(run.t, np.maximum(r.cross_track, 1e-4), color=f"C{k}",
                    label=f"{way} ({r.label}):\nRMS {r.rms_cross_track:.3f} m")
        x0, y0, _ = ref.start_pose
        a0.plot(x0, y0, "o", ms=12, mfc="none", mec="black", mew=2, label="start")
        a0.set_aspect("equal", adjustable="datalim")
        a0.set_xlabel("x [m] (world)")
        a0.set_ylabel("y [m] (world)")
        a0.set_title("COG paths")
        a0.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=9.5)
        a1.set_xlabel("time [s]")
        a1.set_ylabel("cross-track error [m] (log; floor 0.1 mm)")
        a1.set_yscale("log")
        a1.set_title("Distance of the true COG to the reference path")
        a1.grid(True, which="both", alpha=0.3)
        a1.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=1, fontsize=9.5)
        fig.suptitle(f"{report.robot}: pure pursuit on the dynamic model, {ref.name}, "
                     f"{report.speed:g} m/s, feedback from {report.feedback}")
        return save_figure(fig, path)


#: Names of the odometry models of :func:`~skidsteer.kinematic.odometry.odometry_models`.
ODOMETRY_LABELS = {OdometryKind.DIFF: "ideal differential drive",
                   OdometryKind.MULTIPLIER: "constant multiplier chi",
                   OdometryKind.QUASI: "quasi-kinematic map"}


def plot_dead_reckoning(dr, path, *, robot_name: str = "") -> Path:
    """Plot a :class:`~skidsteer.kinematic.odometry.DeadReckoningResult`: the true COG path
    of the dynamic model and each odometry model's estimate (left, m), and their position
    error (m) and heading error (rad, unwrapped) against time (right), on linear axes: the
    ideal differential drive in its own column, its errors being ten to a hundred times
    the others'."""
    from matplotlib.gridspec import GridSpec

    names = list(dr.estimates)
    columns = [[n for n in names if n == OdometryKind.DIFF],
               [n for n in names if n != OdometryKind.DIFF]]
    columns = [c for c in columns if c]
    label = {n: f"{n}: {ODOMETRY_LABELS.get(n, n)}" for n in names}
    colour = {n: f"C{k}" for k, n in enumerate(names)}
    with figure_style() as plt:
        fig = plt.figure(figsize=(11, 6.4), layout="constrained")
        gs = GridSpec(2, 1 + len(columns), figure=fig,
                      width_ratios=[1.3] + [1] * len(columns))
        a0 = fig.add_subplot(gs[:, 0])
        tr = dr.truth
        a0.plot(tr.x, tr.y, color="black", lw=2.2, label="true path (dynamic model)")
        for n in names:
            e = dr.estimates[n]
            a0.plot(e.x, e.y, color=colour[n], lw=1.3, ls="--", label=label[n])
        _start_end(a0, tr.x, tr.y, float(tr.t[-1]))
        a0.set_aspect("equal", adjustable="datalim")
        a0.set_xlabel("x [m] (world)")
        a0.set_ylabel("y [m] (world)")
        a0.set_title("COG: truth, and odometry (dashed)")
        a0.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, fontsize=9.5)
        for c, group in enumerate(columns):
            ap = fig.add_subplot(gs[0, c + 1])
            ah = fig.add_subplot(gs[1, c + 1], sharex=ap)
            for n in group:
                ap.plot(dr.t, dr.position_error[n], color=colour[n], lw=1.5, label=n)
                ah.plot(dr.t, np.unwrap(dr.heading_error[n]), color=colour[n], lw=1.5,
                        label=n)
            what = ", ".join(group)
            ap.set_title(what)          # the column's models; the y labels say what is drawn
            ap.set_ylabel("position error [m]")
            ah.set_ylabel("heading error [rad] (unwrapped)")
            ap.set_ylim(bottom=0.0)
            ap.tick_params(labelbottom=False)
            ah.set_xlabel("time [s]")
            if len(group) > 1:
                ap.legend(loc="upper left", fontsize=10)
        fig.suptitle(f"{robot_name + ': ' if robot_name else ''}dead reckoning against the "
                     f"dynamic model, {dr.t[-1]:g} s of random commands (seed {dr.seed}), "
                     f"{dr.distance[-1]:.2f} m travelled")
        return save_figure(fig, path)
