"""A fit on other data: does it still beat the ideal drive and the vendor's multiplier?

A calibration is only as good as the conditions it was taken in (two Husky data sets in
different conditions differ by 37 % in ``b_eq``). :func:`evaluate_fit` predicts new windows
with a fit JSON and compares its errors with two references that need no data:

- the **ideal differential drive** of the robot's track (eq. 1.1);
- the **vendor's odometry**: the ideal drive of the effective track the vendor's
  controller is configured with, ``wheel_separation x wheel_separation_multiplier``
  (:data:`skidsteer.model.presets.VENDOR_ODOMETRY`), when the fit's robot is a preset with
  one.

For each reference and channel it gives the RMSE difference ``fit - reference`` with a 90 %
interval from a moving-block bootstrap over windows (blocks of ``round(N^(1/3))``
consecutive windows, Kuensch 1989), and says when the fit loses (the whole interval above 0)
or is no better (the interval holds 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.kinds import ModelKind
from ..base.errors import InputError
from .fits import MODELS, model_twist
from .prediction import CHANNELS
from .robust import default_block
from .windows import SteadyWindows

__all__ = ["evaluate_fit", "FitEvaluation", "fit_document"]


def fit_document(doc: dict, model: str | None = None) -> tuple[dict, dict]:
    """``(fit, head)`` of a fit JSON document: the one fit (``model``, default the
    equivalent one of an ``all`` document) and the document's shared keys."""
    if doc.get("model") == ModelKind.ALL:
        fits = doc.get("fits") or {}
        name = model or (ModelKind.EQUIVALENT if ModelKind.EQUIVALENT in fits
                         else next(iter(fits), None))
        if name not in fits:
            raise InputError("model", "is not a fit in the document", name,
                             hint="fits: " + ", ".join(fits))
        return fits[name], doc
    if model is not None and model != doc.get("model"):
        raise InputError("model", f"is not the fit in the document (it holds "
                         f"{doc.get('model')!r})", model)
    return doc, doc


@dataclass(frozen=True)
class FitEvaluation:
    """Outcome of :func:`evaluate_fit`.

    Attributes
    ----------
    model : the fit's model;  n : windows evaluated
    rmse : dict row -> {v_x, v_y (m/s), yaw_rate (rad/s)}; rows ``fit``, ``ideal_diff_drive``,
        ``vendor`` (if known)
    differences : dict reference -> channel -> {difference, low, high} (RMSE of the fit
        minus RMSE of the reference; 90 % block-bootstrap interval), channel units
    verdicts : dict reference -> ``"better"``, ``"worse"`` or ``"no better"`` (yaw rate)
    references : dict reference -> how it is built
    warnings : list of str, one per reference the fit loses to (or does not beat)
    """

    model: str
    n: int
    rmse: dict
    differences: dict
    verdicts: dict
    references: dict
    warnings: list

    def to_dict(self) -> dict:
        from .internal import clean_json

        return clean_json({"model": self.model, "n_windows": self.n, "rmse": self.rmse,
                       "differences": self.differences, "verdicts": self.verdicts,
                       "references": self.references, "warnings": self.warnings,
                       "interval": "90 % moving-block bootstrap over windows"})

    def text(self) -> str:
        lines = [f"{self.model} fit on {self.n} moving windows: RMSE",
                 f"  {'':<22} {'v_x [m/s]':>10} {'v_y [m/s]':>10} {'yaw [rad/s]':>12}"]
        for row, e in self.rmse.items():
            lines.append(f"  {row:<22} {e['v_x']:>10.4f} {e['v_y']:>10.4f} "
                         f"{e['yaw_rate']:>12.4f}")
        for ref, chans in self.differences.items():
            lines.append(f"fit minus {ref} ({self.references[ref]}), 90 % interval:")
            for c, d in chans.items():
                lines.append(f"  {c:<9} {d['difference']:+.4f} [{d['low']:+.4f}, "
                             f"{d['high']:+.4f}]")
            lines.append(f"  yaw rate: the fit is {self.verdicts[ref]} than the {ref}")
        return "\n".join(lines)


def _twist(p) -> np.ndarray:
    return np.stack([p.v_x, p.v_y, p.yaw_rate])


def evaluate_fit(doc: dict, windows: SteadyWindows, *, model: str | None = None,
                 n_boot: int = 2000, seed: int = 0, level: float = 0.90,
                 progress=None) -> FitEvaluation:
    """Evaluate a fit JSON document (:func:`skidsteer.calibration.calibrate.read_fit`) on
    other windows (module docstring).

    Parameters
    ----------
    doc : dict, the fit JSON;  windows : SteadyWindows (m/s, rad/s), in recording order
    model : which fit of an ``all`` document (default ``equivalent``)
    n_boot : bootstrap replicates;  seed : of the bootstrap;  level : of the intervals
    progress : callable ``progress(done, total, label)``, optional
    """
    from ..model.presets import VENDOR_ODOMETRY
    from ..model.robot import Robot

    fit, head = fit_document(doc, model)
    name = fit.get("model")
    if name not in MODELS:
        raise InputError("model", "is not a calibration model", name)
    w = windows.moving()
    if len(w) < 3:
        raise InputError("windows", "needs at least 3 moving windows to evaluate", len(w))
    robot = None
    if head.get("robot"):
        robot = Robot.from_dict(head["robot"])
    track = head.get("track") or (robot.track if robot is not None else None)
    p = model_twist(name, fit["parameters"], w.v_left, w.v_right, robot)
    meas = np.stack([getattr(w, c) for c in CHANNELS])
    preds = {"fit": np.where(p.converged, _twist(p), np.nan)}
    refs = {}
    s, d = (w.v_left + w.v_right) / 2, w.v_right - w.v_left
    if track:
        preds["ideal_diff_drive"] = np.stack([s, 0 * s, d / track])
        refs["ideal_diff_drive"] = f"ideal differential drive, track {track:g} m"
    preset = head.get("robot_preset")
    if preset in VENDOR_ODOMETRY:
        sep, mult, src = VENDOR_ODOMETRY[preset]
        preds["vendor"] = np.stack([s, 0 * s, d / (sep * mult)])
        refs["vendor"] = (f"vendor odometry: wheel_separation {sep:g} m x multiplier {mult:g} "
                          f"= {sep * mult:g} m ({src.split(' ')[0]})")
    err2 = {k: (v - meas) ** 2 for k, v in preds.items()}
    ok = np.all(np.isfinite(err2["fit"]), axis=0)
    if not ok.all():
        raise InputError("fit", f"cannot be evaluated at {np.count_nonzero(~ok)} windows (the "
                         "dynamic model's steady state did not converge there)")
    n = len(w)
    rmse = {k: {c: float(np.sqrt(np.mean(e[j]))) for j, c in enumerate(CHANNELS)}
            for k, e in err2.items()}
    # moving-block bootstrap: resample blocks of consecutive windows
    rng = np.random.default_rng(seed)
    L = default_block(n)
    n_blocks = int(math.ceil(n / L))
    starts = rng.integers(0, n - L + 1, (n_boot, n_blocks))
    idx = (starts[:, :, None] + np.arange(L)).reshape(n_boot, -1)[:, :n]      # (B, n)
    boot = {k: np.sqrt(np.mean(e[:, idx], axis=-1)) for k, e in err2.items()}   # (3, B)
    if progress is not None:
        progress(1, 1, "bootstrap")
    a = (1 - level) / 2
    diffs, verdicts, warns = {}, {}, []
    for ref in refs:
        diffs[ref] = {}
        for j, c in enumerate(CHANNELS):
            dd = boot["fit"][j] - boot[ref][j]
            lo, hi = np.quantile(dd, [a, 1 - a])
            diffs[ref][c] = {"difference": rmse["fit"][c] - rmse[ref][c],
                             "low": float(lo), "high": float(hi)}
        y = diffs[ref]["yaw_rate"]
        verdicts[ref] = "worse" if y["low"] > 0 else ("better" if y["high"] < 0 else
                                                      "no better")
        if verdicts[ref] != "better":
            what = "loses to" if verdicts[ref] == "worse" else "is no better than"
            warns.append(f"the {name} fit {what} the {refs[ref]} on these data (yaw-rate RMSE "
                         f"{rmse['fit']['yaw_rate']:.3g} against {rmse[ref]['yaw_rate']:.3g} "
                         f"rad/s, difference {y['difference']:+.3g} [{y['low']:+.3g}, "
                         f"{y['high']:+.3g}]): a calibration holds only for the conditions "
                         "it was taken in")
    return FitEvaluation(name, n, rmse, diffs, verdicts, refs, warns)
