"""Figure of a calibration: predicted against measured body twist."""

from __future__ import annotations

import numpy as np

from .calibrate import CalibrationReport
from .prediction import CHANNEL_UNITS, CHANNELS

__all__ = ["plot_calibration"]


def plot_calibration(report: CalibrationReport, path, *, title: str = ""):
    """Predicted against measured ``v_x``, ``v_y`` (m/s) and yaw rate (rad/s), one row per
    model (ideal differential drive, prediction from dimensions, each fit); PNG, atomic."""
    from ..base.deps import require

    matplotlib = require("matplotlib", "to draw figures")

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    from ..base.io import atomic_open

    w = report.windows
    rows = []
    if report.ideal is not None:
        rows.append(("ideal diff drive" + (f" (b = {report.track:g} m)" if report.track else ""),
                     report.ideal))
    if report.prediction is not None:
        rows.append(("prediction from dimensions", report.prediction))
    rows += [(f"{k} fit", f.prediction) for k, f in report.fits.items()]
    fig, axes = plt.subplots(len(rows), 3, figsize=(11, 2.6 * len(rows) + 0.6),
                             constrained_layout=True, squeeze=False)
    lims = {}
    for c in CHANNELS:
        vals = [getattr(w, c)] + [p.channel(c)[p.converged] for _, p in rows]
        allv = np.concatenate(vals)
        lo, hi = float(allv.min()), float(allv.max())
        pad = 0.05 * (hi - lo or 1.0)
        lims[c] = (lo - pad, hi + pad)
    names = {"v_x": "v_x [m/s]", "v_y": "v_y [m/s]", "yaw_rate": "yaw rate [rad/s]"}
    for i, (label, pred) in enumerate(rows):
        err = pred.rmse(w)
        for j, c in enumerate(CHANNELS):
            ax = axes[i, j]
            ok = pred.converged
            ax.plot(lims[c], lims[c], color="grey", lw=0.8, label="predicted = measured")
            ax.scatter(getattr(w, c)[ok], pred.channel(c)[ok], s=7, color=f"C{i}", alpha=0.6,
                       label=label)
            ax.set_xlim(lims[c])
            ax.set_ylim(lims[c])
            ax.set_aspect("equal", adjustable="box")
            ax.grid(True, alpha=0.3)
            ax.set_title(f"{label}: RMSE {err[c]:.4f} {CHANNEL_UNITS[c]}", fontsize=9)   # as the text
            ax.set_xlabel(f"measured {names[c]}", fontsize=8)
            ax.set_ylabel(f"predicted {names[c]}", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.xaxis.set_major_locator(MaxNLocator(5))
            ax.yaxis.set_major_locator(MaxNLocator(5))
            if j == 0:
                ax.legend(loc="upper left", fontsize=7)
    fig.suptitle(title or f"Predicted against measured body twist, {len(w)} moving windows "
                 f"({report.windows.source.rsplit('/', 1)[-1] or 'data'})")
    from pathlib import Path

    p = Path(path)
    with atomic_open(p, "wb") as fh:
        fig.savefig(fh, format="png", dpi=90)
    plt.close(fig)
    return p
