"""Blocked cross-validation of the calibration models: out-of-sample error, never shuffled.

Neighbouring windows of a recording share errors (the same stretch of ground, transients at
their edges, localisation drift), so a shuffled K-fold would test each model on near copies
of its training data. :func:`block_folds` cuts the windows, in recording order, into ``K``
blocks of consecutive windows; each block is held out once, and the ``gap`` windows on either
side of it are left out of the training set too ("h-block" cross-validation, Burman, Chow
and Nolan 1994), so no training window is a neighbour of a test window.

:func:`cross_validate` fits every model on the training windows of each fold and predicts the
held-out block; the out-of-sample RMSE of ``v_x``, ``v_y`` (m/s) and yaw rate (rad/s) pools
all held-out windows. The recommended model is the simplest one whose yaw-rate RMSE is within
one standard error of the best (the "one-standard-error rule", Hastie, Tibshirani and
Friedman, "The Elements of Statistical Learning", sec. 7.10), the standard error from the
scatter of the per-fold mean squared errors; simplest means fewest parameters:
``equivalent`` (2) < ``icr`` (3) < ``dynamic`` (up to 5) < ``linear`` (6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.kinds import ModelKind
from ..base.errors import InputError
from .prediction import CHANNELS, ideal_drive, predict
from .windows import SteadyWindows

__all__ = ["block_folds", "cross_validate", "CrossValidation", "COMPLEXITY"]

#: Order of simplicity used by the one-standard-error rule.
COMPLEXITY = ("equivalent", "icr", "dynamic", "linear")


def block_folds(n: int, k: int, gap: int = 1) -> list[tuple[np.ndarray, np.ndarray]]:
    """``k`` folds of ``n`` windows in recording order: ``(train, test)`` index arrays.

    Fold ``i`` tests the ``i``-th block of consecutive windows (blocks differ in length by
    at most one) and trains on all windows further than ``gap`` from it.
    """
    if int(k) != k or k < 2:
        raise InputError("cv", "must be an integer >= 2 (number of folds)", k)
    k, gap = int(k), int(gap)
    if n < 3 * k:
        raise InputError("cv", f"is too many folds for {n} windows (at least 3 per fold)", k)
    edges = np.linspace(0, n, k + 1).round().astype(int)
    idx = np.arange(n)
    folds = []
    for a, b in zip(edges[:-1], edges[1:]):
        test = idx[a:b]
        train = idx[(idx < a - gap) | (idx >= b + gap)]
        folds.append((train, test))
    return folds


@dataclass(frozen=True)
class CrossValidation:
    """Outcome of :func:`cross_validate`.

    Attributes
    ----------
    k : folds;  gap : windows left out on each side of a test block
    rmse : dict row -> {v_x, v_y (m/s), yaw_rate (rad/s), n}, pooled over the held-out
        windows; rows: ``ideal_diff_drive``, ``prediction`` (no fitting, for reference) and
        each model
    fold_mse : dict row -> list of per-fold yaw-rate mean squared errors, (rad/s)^2
    se : dict row -> standard error of the pooled yaw-rate RMSE, rad/s
    recommended : the model the one-standard-error rule picks
    failed : dict model -> list of folds where the fit failed (their windows count as NaN
        and are left out of that model's RMSE)
    """

    k: int
    gap: int
    rmse: dict
    fold_mse: dict
    se: dict
    recommended: str | None
    failed: dict

    def to_dict(self) -> dict:
        from .internal import clean_json

        return clean_json({"k": self.k, "gap": self.gap, "rmse": self.rmse, "se_yaw_rate": self.se,
                       "fold_mse_yaw_rate": self.fold_mse, "recommended": self.recommended,
                       "failed_folds": self.failed,
                       "rule": "simplest model within one standard error of the best "
                               "out-of-sample yaw-rate RMSE"})

    def text(self) -> str:
        lines = [f"cross-validation: {self.k} blocked folds of consecutive windows "
                 f"(gap {self.gap}), out-of-sample RMSE",
                 f"  {'model':<22} {'v_x [m/s]':>10} {'v_y [m/s]':>10} {'yaw [rad/s]':>12} "
                 f"{'+- se':>8} {'n':>5}"]
        for row, e in self.rmse.items():
            lines.append(f"  {row:<22} {e['v_x']:>10.4f} {e['v_y']:>10.4f} "
                         f"{e['yaw_rate']:>12.4f} {self.se.get(row, math.nan):>8.4f} "
                         f"{e['n']:>5d}")
        if self.recommended:
            lines.append(f"  recommended: {self.recommended} (simplest model within one "
                         "standard error of the best yaw-rate RMSE)")
        for m, bad in self.failed.items():
            if bad:
                lines.append(f"  {m}: fit failed in folds {', '.join(map(str, bad))}")
        return "\n".join(lines)


def cross_validate(windows: SteadyWindows, robot=None, *, models, k: int = 5,
                   track: float | None = None, robust: bool = True, free=None, gap: int = 1,
                   progress=None) -> CrossValidation:
    """Out-of-sample RMSE of each model by blocked K-fold cross-validation (module docstring).

    Parameters
    ----------
    windows : moving SteadyWindows in recording order (m/s, rad/s)
    robot : Robot or None (the dynamic fit's start; the prediction from dimensions)
    models : names of :data:`skidsteer.calibration.fits.MODELS` to validate
    k : folds (>= 2);  gap : windows left out on each side of a test block
    track : float, m, optional (ideal drive);  robust, free : as in :func:`calibrate`
    progress : callable ``progress(done, total, label)``, optional
    """
    from .dynamic import fit_dynamic
    from .fits import fit_equivalent, fit_icr, fit_linear

    w = windows
    n = len(w)
    folds = block_folds(n, k, gap)
    meas = np.stack([getattr(w, c) for c in CHANNELS])                 # (3, N)
    rows = list(models)
    pred = {m: np.full((3, n), np.nan) for m in rows}
    failed: dict[str, list] = {m: [] for m in rows}
    total = len(folds) * len(rows)
    done = 0
    for i, (train, test) in enumerate(folds):
        wt, wv = w.subset(train), w.subset(test)
        for m in rows:
            try:
                if m == ModelKind.EQUIVALENT:
                    f = fit_equivalent(wt, track, robust=robust)
                elif m == ModelKind.ICR:
                    f = fit_icr(wt, track, robust=robust)
                elif m == ModelKind.LINEAR:
                    f = fit_linear(wt, robust=robust)
                else:
                    f = fit_dynamic(wt, robot, robust=robust, free=free)
                p = f.predict(wv.v_left, wv.v_right)
                pred[m][:, test] = np.where(p.converged, np.stack([p.v_x, p.v_y,
                                                                   p.yaw_rate]), np.nan)
                if not f.success:
                    failed[m].append(i)
            except InputError:
                failed[m].append(i)
            done += 1
            if progress is not None:
                progress(done, total, f"cross-validation: fold {i + 1}/{len(folds)}, {m}")
    base = {}
    if track is not None:
        p = ideal_drive(w, track)
        base["ideal_diff_drive"] = np.stack([p.v_x, p.v_y, p.yaw_rate])
    if robot is not None:
        p = predict(robot, w)
        base["prediction"] = np.where(p.converged, np.stack([p.v_x, p.v_y, p.yaw_rate]),
                                      np.nan)
    allp = {**base, **pred}
    rmse, fold_mse, se = {}, {}, {}
    for row, p in allp.items():
        err = p - meas
        ok = np.all(np.isfinite(err), axis=0)
        rmse[row] = {c: float(np.sqrt(np.mean(err[j, ok] ** 2))) if ok.any() else math.nan
                     for j, c in enumerate(CHANNELS)}
        rmse[row]["n"] = int(np.count_nonzero(ok))
        per = [float(np.mean(err[2, t][ok[t]] ** 2)) if ok[t].any() else math.nan
               for _, t in folds]
        fold_mse[row] = per
        good = np.array([x for x in per if np.isfinite(x)])
        r = rmse[row]["yaw_rate"]
        # se of the RMSE from the se of the mean of per-fold MSEs (delta method)
        se[row] = float(np.std(good, ddof=1) / math.sqrt(good.size) / (2 * r)) \
            if good.size > 1 and r > 0 else math.nan
    rec = None
    cands = [m for m in COMPLEXITY if m in pred and np.isfinite(rmse[m]["yaw_rate"])
             and not failed[m]]
    if cands:
        best = min(cands, key=lambda m: rmse[m]["yaw_rate"])
        limit = rmse[best]["yaw_rate"] + (se[best] if np.isfinite(se[best]) else 0.0)
        rec = next(m for m in cands if rmse[m]["yaw_rate"] <= limit)
    return CrossValidation(len(folds), gap, rmse, fold_mse, se, rec, failed)
