"""Figures of the verification report (``skidsteer report``): matplotlib, Agg, PNG.

Every function writes one PNG atomically (:func:`skidsteer.report.plots.save_figure`) and
returns its path. Every figure is drawn in :func:`~skidsteer.report.plots.figure_style`
(text of at least 10 pt), at most 1100 pixels wide so that the page shows it at 100 %,
names the robot in its title, labels every axis with its unit and keeps its legends off
the data. Speeds m/s, yaw rates rad/s, lengths m, angles rad, times s.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .plots import figure_style, save_figure

__all__ = ["plot_chassis", "plot_map", "plot_equivalent_map", "plot_manoeuvre_paths",
           "plot_manoeuvre_errors", "value_colour", "contour_levels"]


def value_colour(value: float, lo: float, hi: float, cmap: str = "RdBu_r") -> str:
    """Hex colour ``#rrggbb`` of ``value`` on ``cmap`` scaled to ``[lo, hi]`` (for HTML
    table cells); a light grey for a non-finite value or an empty range."""
    from ..base.deps import require

    matplotlib = require("matplotlib", "to draw figures")

    if not np.isfinite(value) or not hi > lo:
        return "#eeeeee"
    frac = float(np.clip((value - lo) / (hi - lo), 0.0, 1.0))
    r, g, b, _ = matplotlib.colormaps[cmap](0.15 + 0.7 * frac)   # avoid the darkest ends
    return "#{:02x}{:02x}{:02x}".format(int(r * 255), int(g * 255), int(b * 255))


def contour_levels(lo: float, hi: float, n: int = 8):
    """About ``n`` round contour levels strictly inside ``(lo, hi)``, and a label format
    with as many decimals as it takes for every level to read differently (``%.3f`` for
    a step of 0.005); a level within a part in 1e9 of zero is exactly 0."""
    from matplotlib.ticker import MaxNLocator

    levels = MaxNLocator(nbins=n, steps=[1, 2, 2.5, 5, 10]).tick_values(lo, hi)
    levels = levels[(levels > lo) & (levels < hi)]
    if levels.size == 0:
        return levels, "%g"
    step = float(np.min(np.diff(levels))) if levels.size > 1 else abs(float(levels[0])) or 1.0
    levels = np.where(np.abs(levels) < 1e-9 * step, 0.0, levels)
    decimals = max(0, -math.floor(math.log10(step) + 1e-9))
    while len({f"{v:.{decimals}f}" for v in levels}) < levels.size and decimals < 12:
        decimals += 1
    return levels, f"%.{decimals}f"


# ----- section 1: the robot -------------------------------------------------------------
def _sketch_size(width: float, height: float) -> tuple[float, float]:
    """Figure size (inches) of a top view whose data span ``width`` x ``height`` (m) at
    equal aspect, legend below: the axes fill the width (no empty half)."""
    h = 5.0                                              # axes height, in
    w = min(max(h * width / max(height, 1e-9), 4.0), 11.0)
    return (max(w + 1.2, 6.6), h + 1.6)


def plot_chassis(robot, path) -> Path:
    """Top view of the chassis in the body frame (x forward to the right, y left up):
    wheels 1..4 at their contact points (MODEL.md, "The robot"), the COG, the axes, the
    dimensions a, b and p*a, and each wheel's normal load."""
    from matplotlib.patches import FancyArrowPatch, Rectangle

    if getattr(robot, "wheels", ()) or getattr(robot, "tracks", ()):
        return _plot_layout(robot, path)
    pos = robot.contact_positions()
    loads = robot.wheel_loads()
    a, b, p = robot.wheelbase, robot.track, robot.cog_position
    wl, ww = min(0.3 * a, 0.4 * b), 0.12 * b        # drawn wheel length, width, m
    with figure_style() as plt:
        margin = 0.5 * b                                  # room around the wheels, m
        xmargin = max(0.3 * a, 0.4 * b)
        fig, ax = plt.subplots(figsize=_sketch_size(a + 2 * xmargin, b + 2 * margin),
                               layout="constrained")
        body = Rectangle((pos[2, 0] - 0.12 * a, -b / 2 + 0.75 * ww), a * 1.24, b - 1.5 * ww,
                         facecolor="#dde6f0", edgecolor="#4a6a8a", lw=1.5, label="chassis")
        ax.add_patch(body)
        side_col = {"left": "#2b6cb0", "right": "#c05621"}
        for i in range(4):
            x, y = pos[i]
            side = "left" if i in (0, 3) else "right"
            ax.add_patch(Rectangle((x - wl / 2, y - ww / 2), wl, ww, facecolor=side_col[side],
                                   edgecolor="black", lw=1.0, alpha=0.85,
                                   label=(f"{side} wheels (speed v{1 if side == 'left' else 2})"
                                          if i in (0, 1) else None)))
            ax.plot(x, y, "k+", ms=9, mew=1.5, label="contact points" if i == 0 else None)
            dy = (ww / 2 + 0.06 * b) * np.sign(y)
            ax.text(x, y + dy, f"wheel {i + 1}\n{loads[i]:.1f} N", ha="center",
                    va="bottom" if y > 0 else "top", fontsize=10)
        # chain between the wheels of one side
        for i, j in ((0, 3), (1, 2)):
            ax.plot([pos[i, 0], pos[j, 0]], [pos[i, 1], pos[j, 1]], color="grey", lw=1,
                    ls=":")
        ax.plot(0, 0, "o", ms=11, mfc="gold", mec="black", mew=1.5, label="centre of gravity")
        arrow = dict(arrowstyle="-|>", mutation_scale=14, lw=1.6, color="black")
        L = 0.25 * min(a, b)
        ax.add_patch(FancyArrowPatch((0, 0), (L, 0), **arrow))
        ax.add_patch(FancyArrowPatch((0, 0), (0, L), **arrow))
        ax.text(L, -0.03 * b, "x (forward)", va="top", ha="left", fontsize=10)
        ax.text(0.02 * a, L, "y (left)", va="bottom", ha="left", fontsize=10)
        # dimensions: a above the top labels, p*a inside the chassis, b beside the front
        dim = dict(arrowstyle="<->", mutation_scale=10, lw=1.0, color="#555555")
        for xa in (pos[0, 0], pos[3, 0]):
            ax.plot([xa, xa], [-b / 2, b / 2], color="#777777", lw=0.8, ls="--")
        yd = b / 2 + 0.78 * margin
        ax.add_patch(FancyArrowPatch((pos[3, 0], yd), (pos[0, 0], yd), **dim))
        ax.text(0.5 * (pos[3, 0] + pos[0, 0]), yd + 0.02 * b, f"wheelbase a = {a:g} m",
                ha="center", va="bottom", fontsize=10)
        yp = -0.3 * b
        ax.add_patch(FancyArrowPatch((0, yp), (pos[0, 0], yp), **dim))
        ax.text(0.5 * pos[0, 0], yp + 0.02 * b, f"p*a\n{p * a:.3g} m", ha="center",
                va="bottom", fontsize=10)
        ax.add_patch(FancyArrowPatch((pos[3, 0], yp), (0, yp), **dim))
        ax.text(0.5 * pos[3, 0], yp + 0.02 * b, f"(1-p)*a\n{(1 - p) * a:.3g} m",
                ha="center", va="bottom", fontsize=10)
        xd = pos[0, 0] + 0.5 * xmargin
        ax.add_patch(FancyArrowPatch((xd, -b / 2), (xd, b / 2), **dim))
        ax.text(xd + 0.02 * a, 0, f"track b = {b:g} m", ha="left", va="center",
                fontsize=10, rotation=90)
        ax.set_xlim(pos[2, 0] - xmargin, pos[0, 0] + xmargin)
        ax.set_ylim(-b / 2 - margin, b / 2 + margin)
        ax.set_aspect("equal")
        ax.set_xlabel("body x [m] (forward)")
        ax.set_ylabel("body y [m] (left)")
        ax.set_title(f"{robot.name}: top view, wheel numbering and normal loads")
        ax.grid(True, alpha=0.25)
        fig.legend(loc="outside lower center", ncol=3, fontsize=10)
        return save_figure(fig, path)


def _plot_layout(robot, path) -> Path:
    """Top view of a chassis given as a wheel list or as tracks (robot files v2,
    doc/robots.md): every wheel at its contact point, or every track as a bar over its
    ground run with its contact points, the COG, the axes, the track b and each wheel's
    (or each track's total) normal load, N."""
    from matplotlib.patches import FancyArrowPatch, Rectangle

    pos = robot.contact_positions()                   # (n, 2), m, from the COG
    sides = robot.contact_sides()                     # 0 left, 1 right
    loads = robot.wheel_loads()                       # (n,), N
    b = robot.track
    span_x = float(np.ptp(pos[:, 0])) or b
    side_col = {"left": "#2b6cb0", "right": "#c05621"}
    with figure_style() as plt:
        fig, ax = plt.subplots(figsize=_sketch_size(
            float(np.ptp(pos[:, 0])) + 2 * max(0.3 * span_x, 0.4 * b),
            float(np.ptp(pos[:, 1])) + b), layout="constrained")
        ww = 0.12 * b                                  # drawn wheel or track width, m
        seen = set()
        if robot.tracks:
            for t in robot.tracks:
                lab = (f"{t.side} track (speed v{1 if t.side == 'left' else 2})"
                       if t.side not in seen else None)
                seen.add(t.side)
                ax.add_patch(Rectangle((t.x_rear, t.y - ww / 2), t.x_front - t.x_rear, ww,
                                       facecolor=side_col[t.side], edgecolor="black",
                                       lw=1.0, alpha=0.6, label=lab))
                sel = (sides == (0 if t.side == "left" else 1)) & np.isclose(pos[:, 1], t.y)
                total = float(loads[sel].sum())
                ax.text(0.5 * (t.x_front + t.x_rear), t.y + np.sign(t.y) * (ww / 2 + 0.05 * b),
                        f"{t.contact_points} points, {total:.1f} N", ha="center",
                        va="bottom" if t.y > 0 else "top", fontsize=10)
        else:
            wl = min(0.3 * span_x / max(1, len(robot.wheels) // 2), 0.4 * b)
            for k, w in enumerate(robot.wheels):
                lab = (f"{w.side} wheels (speed v{1 if w.side == 'left' else 2})"
                       if w.side not in seen else None)
                seen.add(w.side)
                ax.add_patch(Rectangle((w.x - wl / 2, w.y - ww / 2), wl, ww,
                                       facecolor=side_col[w.side], edgecolor="black",
                                       lw=1.0, alpha=0.85, label=lab))
                ax.text(w.x, w.y + np.sign(w.y) * (ww / 2 + 0.05 * b),
                        f"wheel {k + 1}\n{loads[k]:.1f} N", ha="center",
                        va="bottom" if w.y > 0 else "top", fontsize=10)
        ax.plot(pos[:, 0], pos[:, 1], "k+", ms=8, mew=1.3, ls="none", label="contact points")
        ax.plot(0, 0, "o", ms=11, mfc="gold", mec="black", mew=1.5, label="centre of gravity")
        arrow = dict(arrowstyle="-|>", mutation_scale=14, lw=1.6, color="black")
        L = 0.25 * min(span_x, b)
        ax.add_patch(FancyArrowPatch((0, 0), (L, 0), **arrow))
        ax.add_patch(FancyArrowPatch((0, 0), (0, L), **arrow))
        ax.text(L, -0.03 * b, "x (forward)", va="top", ha="left", fontsize=10)
        ax.text(0.02 * span_x, L, "y (left)", va="bottom", ha="left", fontsize=10)
        xmargin = max(0.3 * span_x, 0.4 * b)
        xd = float(pos[:, 0].max()) + 0.5 * xmargin
        dim = dict(arrowstyle="<->", mutation_scale=10, lw=1.0, color="#555555")
        ax.add_patch(FancyArrowPatch((xd, -b / 2), (xd, b / 2), **dim))
        ax.text(xd + 0.02 * span_x, 0, f"track b = {b:.4g} m", ha="left", va="center",
                fontsize=10, rotation=90)
        margin = 0.5 * b
        ax.set_xlim(float(pos[:, 0].min()) - xmargin, float(pos[:, 0].max()) + xmargin)
        ax.set_ylim(float(pos[:, 1].min()) - margin, float(pos[:, 1].max()) + margin)
        ax.set_aspect("equal")
        ax.set_xlabel("body x [m] (forward)")
        ax.set_ylabel("body y [m] (left)")
        kind = "tracks" if robot.tracks else f"{len(robot.wheels)} wheels"
        ax.set_title(f"{robot.name}: top view, {kind} and normal loads")
        ax.grid(True, alpha=0.25)
        fig.legend(loc="outside lower center", ncol=3, fontsize=10)
        return save_figure(fig, path)


# ----- section 3: the quasi-kinematic map ------------------------------------------------
#: Style of the zero contour of a map: it is not labelled (the colour scale is white
#: there) and may have several branches (f2 is zero on the diagonal and on two curves
#: beside it, where the sideways slide reverses).
ZERO_CONTOUR = dict(colors="#333333", linewidths=1.6, linestyles="--")


def _map_axes(ax, m, values, title, unit, *, cmap="RdBu_r", symmetric=True, levels=8,
              fig=None, labels=True, bar_label=None):
    """One heat map of ``values[i, j]`` at ``(v1[i], v2[j])``: v2 on x, v1 on y (the
    layout of the paper's Table 1 with v1 growing upwards), with round contour levels
    labelled so that no two read alike (:func:`contour_levels`); the zero level is drawn
    dashed and not labelled (:data:`ZERO_CONTOUR`). Not-converged or undefined points are
    grey."""
    from ..base.deps import require

    matplotlib = require("matplotlib", "to draw figures")

    vals = np.ma.masked_invalid(values)
    if symmetric:
        lim = float(np.nanmax(np.abs(values))) or 1.0
        vmin, vmax = -lim, lim
    else:
        vmin, vmax = float(np.nanmin(values)), float(np.nanmax(values))
    ext = [m.v2[0], m.v2[-1], m.v1[0], m.v1[-1]]
    cm = matplotlib.colormaps[cmap].with_extremes(bad="#9a9a9a")
    im = ax.imshow(vals, origin="lower", extent=ext, aspect="equal", cmap=cm,
                   vmin=vmin, vmax=vmax, interpolation="nearest")
    if m.v1.size >= 3 and m.v2.size >= 3 and vmax > vmin:
        lev, fmt = contour_levels(vmin, vmax, levels)
        nonzero = lev[lev != 0]
        if nonzero.size:
            cs = ax.contour(m.v2, m.v1, vals, levels=nonzero, colors="black",
                            linewidths=0.7, negative_linestyles="solid")
            if labels:
                ax.clabel(cs, fontsize=9, fmt=fmt, inline_spacing=4)
        if symmetric and (lev == 0).any():
            ax.contour(m.v2, m.v1, vals, levels=[0.0], **ZERO_CONTOUR)
    cb = fig.colorbar(im, ax=ax, fraction=0.05, pad=0.02, aspect=25)
    cb.set_label(bar_label or f"{title} [{unit}]")
    ax.set_xlabel("v2, right side speed [m/s]")
    ax.set_ylabel("v1, left side speed [m/s]")
    ax.set_title(title)
    return cb


def plot_map(m, path, *, marks=()) -> Path:
    """Heat maps with contours of f1 = V_F, f2 = V_S and f3 = yaw rate over the map grid,
    two by two; the fourth cell holds the legend and a note on the zero contours.

    ``marks``: sequence of (label, (v1, v2), matplotlib style) drawn on every map (points
    outside the grid are left out).
    """
    from matplotlib.lines import Line2D

    with figure_style() as plt:
        fig, grid = plt.subplots(2, 2, figsize=(10, 8.4), layout="constrained")
        axes = [grid[0, 0], grid[0, 1], grid[1, 0]]
        _map_axes(axes[0], m, m.V_F, "f1: forward speed V_F", "m/s", fig=fig,
                  bar_label="V_F [m/s]")
        _map_axes(axes[1], m, m.V_S, "f2: lateral speed V_S", "m/s", fig=fig,
                  bar_label="V_S [m/s]")
        _map_axes(axes[2], m, m.yaw_rate, "f3: yaw rate", "rad/s", fig=fig,
                  bar_label="yaw rate [rad/s]")
        inside = [(lab, (v1, v2), st) for lab, (v1, v2), st in marks
                  if m.v1[0] <= v1 <= m.v1[-1] and m.v2[0] <= v2 <= m.v2[-1]]
        for ax in axes:
            for k, (label, (v1, v2), style) in enumerate(inside):
                ax.plot(v2, v1, style, ms=10, mec="black", mfc=f"C{k + 1}", mew=1.2,
                        label=label if ax is axes[0] else None)
        zero = Line2D([], [], color=ZERO_CONTOUR["colors"], lw=ZERO_CONTOUR["linewidths"],
                      ls=ZERO_CONTOUR["linestyles"], label="zero contour")
        note = grid[1, 1]
        note.axis("off")
        handles = axes[0].get_legend_handles_labels()[0] + [zero]
        note.legend(handles=handles, loc="upper left", fontsize=11, title="markers: inputs "
                    "of the paper's experiments", title_fontsize=11)
        note.text(0.0, 0.45, "Solid contours: labelled levels.\n"
                  "Dashed: the zero level (not labelled).\n"
                  "f2 can be zero along several curves: on\n"
                  "the diagonal v1 = v2 (straight driving)\n"
                  "and wherever the sideways slide reverses.\n"
                  "All three maps share their axes.", transform=note.transAxes, va="top",
                  fontsize=11)
        axes[1].set_ylabel("")            # f1's, beside it; keeps clear of f1's colour bar
        name = m.robot.name if m.robot is not None else "map"
        fig.suptitle(f"{name}: steady state (quasi-kinematic map, eq. 3.1) on a "
                     f"{m.v1.size} x {m.v2.size} grid")
        return save_figure(fig, path)


def robust_limits(beq, v1, v2, *, band: float = 0.1) -> tuple[float, float]:
    """Colour limits (m) of a b_eq map: the 1st and 99th percentiles of the finite values
    with ``|v2 - v1|`` above ``band`` times the speed range (the steep band beside the
    diagonal is left out); all finite values if fewer than 10 remain."""
    b = np.asarray(beq, float)
    V1, V2 = np.meshgrid(np.asarray(v1, float), np.asarray(v2, float), indexing="ij")
    span = max(float(np.ptp(v1)), float(np.ptp(v2)), 1e-12)
    ok = np.isfinite(b)
    away = ok & (np.abs(V2 - V1) > band * span)
    vals = b[away] if np.count_nonzero(away) >= 10 else b[ok]
    if vals.size == 0:
        return float("nan"), float("nan")
    lo, hi = np.percentile(vals, [1.0, 99.0])
    return float(lo), float(hi)


def plot_equivalent_map(m, beq, robot, path, *, cuts: dict, spin=None) -> Path:
    """b_eq (eq. 3.2) and chi = b_eq/b over the map (left; ``beq`` shape (n1, n2), m, NaN
    where undefined, drawn grey), and along cuts through it (right): ``cuts`` maps a label
    to ``(s, b_eq)`` arrays, where ``s`` (m/s) is the curve parameter given in the label.
    ``spin``, optional ``(spin_speed m/s, b_eq m)``: b_eq at spin in place, marked on the
    right. The linear-friction limit (:func:`~skidsteer.kinematic.equivalent.
    linear_friction_b_eq`, from the contact points: b + a^2/b for four wheels) is drawn
    there too. The colour scale spans the 1st to 99th percentile of b_eq away from the
    diagonal band (|v2 - v1| > 10 % of the range), so the steep rise beside v1 = v2 does
    not wash out the rest of the map (values beyond are drawn in the end colours)."""
    from matplotlib.patches import Patch

    from ..kinematic.equivalent import linear_friction_b_eq

    track = robot.track
    linear = linear_friction_b_eq(robot)
    formula = "b + a²/b" if not getattr(robot, "has_layout", False) else \
        "its limit at v → 0"
    with figure_style() as plt:
        fig, (a0, a1) = plt.subplots(1, 2, figsize=(11, 6.0), layout="constrained",
                                     gridspec_kw={"width_ratios": [1.2, 1]})
        vals = np.ma.masked_invalid(beq)
        import matplotlib

        cm = matplotlib.colormaps["viridis"].with_extremes(bad="#9a9a9a")
        im = a0.imshow(vals, origin="lower", extent=[m.v2[0], m.v2[-1], m.v1[0], m.v1[-1]],
                       aspect="equal", cmap=cm, interpolation="nearest")
        lo_b, hi_b = float(np.nanmin(beq)), float(np.nanmax(beq))
        c_lo, c_hi = robust_limits(beq, m.v1, m.v2)
        if m.v1.size >= 3 and c_hi > c_lo:
            lev, _ = contour_levels(c_lo, c_hi, 6)
            a0.contour(m.v2, m.v1, vals, levels=lev, colors="black", linewidths=0.6)
            im.set_clim(c_lo, c_hi)
        if m.v1.size >= 3:
            V, step = float(m.v2[-1]), float(m.v2[1] - m.v2[0])
            a0.annotate(f"beside v1 = v2: b_eq → {formula}\n= {linear:.3f} m (linear "
                        "friction)",
                        xy=(0.35 * V, 0.35 * V + 2.5 * step), xytext=(-0.95 * V, 0.72 * V),
                        fontsize=10, arrowprops=dict(arrowstyle="->", color="black", lw=1.2),
                        bbox=dict(boxstyle="round", fc="white", ec="0.5", alpha=0.9))
        ext = {(False, False): "neither", (True, False): "min", (False, True): "max",
               (True, True): "both"}[(lo_b < c_lo, hi_b > c_hi)]
        cb = fig.colorbar(im, ax=a0, fraction=0.05, pad=0.02, aspect=25, extend=ext)
        cb.set_label("b_eq [m]")
        sec = cb.ax.secondary_yaxis("left", functions=(lambda x: x / track,
                                                       lambda c: c * track))
        sec.set_ylabel(f"chi = b_eq / b  (b = {track:g} m)")
        a0.set_xlabel("v2, right side speed [m/s]")
        a0.set_ylabel("v1, left side speed [m/s]")
        a0.set_title("b_eq over the map (contours: colour bar's ticks)")
        handles = [Patch(facecolor="#9a9a9a", edgecolor="none",
                         label="v1 = v2 (grey): b_eq = 0/0, undefined")]
        if ext != "neither":
            handles.append(Patch(facecolor="none", edgecolor="none",
                                 label=f"colour scale: 1-99 % of b_eq off the band\n"
                                       f"beside v1 = v2 (all {lo_b:.3f} to {hi_b:.3f} m)"))
        a0.legend(handles=handles,
                  loc="upper center", bbox_to_anchor=(0.5, -0.14), fontsize=10)
        for k, (label, (s, b)) in enumerate(cuts.items()):
            a1.plot(s, b, color=f"C{k}", lw=2, label=label)
        a1.axhline(linear, color="0.3", lw=1.2, ls="--",
                   label=f"{formula} = {linear:.3f} m (linear friction)")
        if spin is not None:
            a1.plot(*spin, "o", ms=9, mfc="white", mec="C0", mew=2.2, zorder=5,
                    label=f"b_eq at spin in place, {spin[0]:g} m/s: {spin[1]:.3f} m")
        a1.set_xlabel("speed parameter s [m/s] (see legend)")
        a1.set_ylabel("b_eq along the line [m]")
        r = a1.secondary_yaxis("right", functions=(lambda x: x / track, lambda c: c * track))
        r.set_ylabel(f"chi = b_eq / b  (b = {track:g} m)")
        a1.set_title("b_eq along lines through the map")
        a1.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), fontsize=10, ncol=1)
        lo = min(lo_b, min(float(np.nanmin(b)) for _, b in cuts.values()), linear)
        hi = max(hi_b, max(float(np.nanmax(b)) for _, b in cuts.values()), linear)
        pad = max(0.05 * (hi - lo), 0.002 * hi)
        a1.set_ylim(lo - pad, hi + pad)
        fig.suptitle(f"{robot.name}: equivalent differential drive, b_eq = (v2 - v1)/f3 "
                     f"(eq. 3.2)")
        return save_figure(fig, path)


# ----- section 4: model against model ---------------------------------------------------
def _segment_marks(ax, comparison, *, text=True):
    for k, seg in enumerate(comparison.segments):
        if k:
            ax.axvline(seg["start"], color="grey", lw=0.6, ls=":")
        if text:
            ax.text(seg["start"] + 0.3, 1.0, str(k + 1), transform=ax.get_xaxis_transform(),
                    va="bottom", ha="left", fontsize=10, color="#444444")


def plot_manoeuvre_paths(comparison, path) -> Path:
    """COG paths of the dynamic, quasi-kinematic and differential-drive models overlaid,
    with the start of each manoeuvre segment numbered on the dynamic path."""
    with figure_style() as plt:
        fig, ax = plt.subplots(figsize=(10, 7.6), layout="constrained")
        styles = comparison.styles()
        for name, tr in comparison.trajectories.items():
            ax.plot(tr.x, tr.y, label=name, **styles[name])
        dyn = comparison.trajectories[comparison.reference]
        span = max(float(np.ptp(dyn.x)), float(np.ptp(dyn.y)), 1e-9)
        places = []     # [x, y, [segment numbers]]: segments starting at one place share a label
        for k, seg in enumerate(comparison.segments):
            i = min(int(np.searchsorted(dyn.t, seg["start"])), dyn.t.size - 1)
            for pl in places:
                if np.hypot(pl[0] - dyn.x[i], pl[1] - dyn.y[i]) < 0.01 * span:
                    pl[2].append(k + 1)
                    break
            else:
                places.append([dyn.x[i], dyn.y[i], [k + 1]])
        for n, (x, y, ks) in enumerate(places):
            ax.plot(x, y, "o", ms=6, color="black", label="segment start (number)" if n == 0
                    else None)
            ax.annotate(", ".join(map(str, ks)), (x, y), textcoords="offset points",
                        xytext=(6, 6), fontsize=11)
        for name, tr in comparison.trajectories.items():
            ax.plot(tr.x[-1], tr.y[-1], "s", ms=7, color=styles[name]["color"])
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m] (world)")
        ax.set_ylabel("y [m] (world)")
        ax.set_title(f"{comparison.robot_name}: COG paths over the {comparison.duration:g} s "
                     f"manoeuvre (squares: end)")
        fig.legend(loc="outside lower center", ncol=2, fontsize=10)
        return save_figure(fig, path)


def plot_manoeuvre_errors(comparison, path) -> Path:
    """Side-speed inputs (top), then the position error (m) and heading error (rad, not
    wrapped) of each kinematic model against the dynamic model over time, on linear axes:
    the ideal differential drive on the left, the map-based models, whose errors are tens
    of times smaller, on the right with their own scale."""
    from matplotlib.gridspec import GridSpec

    dyn = comparison.trajectories[comparison.reference]
    styles = comparison.styles()
    names = list(comparison.errors)
    ideal = [n for n in names if n.startswith("ideal differential drive")]
    rest = [n for n in names if n not in ideal]
    with figure_style() as plt:
        fig = plt.figure(figsize=(11, 8.6), layout="constrained")
        gs = GridSpec(3, 2, figure=fig, height_ratios=[0.75, 1, 1])
        a_in = fig.add_subplot(gs[0, :])
        grid = [[fig.add_subplot(gs[r, c], sharex=a_in) for c in (0, 1)] for r in (1, 2)]
        a_in.step(dyn.t, dyn.v1, where="post", color="#2b6cb0", label="v1 (left side)")
        a_in.step(dyn.t, dyn.v2, where="post", color="#c05621", ls="--",
                  label="v2 (right side)")
        a_in.set_ylabel("side speed [m/s]")
        a_in.set_title("Inputs: piecewise-constant side speeds (numbered segments)", pad=16)
        a_in.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=10)
        for col, group in enumerate((ideal, rest)):
            for name in group:
                err = comparison.errors[name]
                grid[0][col].plot(err["t"], err["position"], label=name, **styles[name])
                grid[1][col].plot(err["t"], err["heading"], label=name, **styles[name])
        for col, what in enumerate(("ideal differential drive", "map and chi models")):
            grid[0][col].set_title(f"Position error: {what}")
            grid[1][col].set_title(f"Heading error: {what}")
            grid[0][col].set_ylabel("position error [m]")
            grid[1][col].set_ylabel("heading error [rad]")
            grid[1][col].set_xlabel("time [s]")
            grid[0][col].set_ylim(bottom=0.0)
            grid[0][col].tick_params(labelbottom=False)
        handles = [h for ax in grid[1] for h in ax.get_legend_handles_labels()[0]]
        fig.legend(handles=handles, loc="outside lower center", ncol=3, fontsize=10)
        for ax in [a_in] + grid[0] + grid[1]:
            _segment_marks(ax, comparison, text=ax is a_in)
        fig.suptitle(f"{comparison.robot_name}: kinematic models against the dynamic model "
                     "(error = model minus dynamic model)")
        return save_figure(fig, path)
