"""Is the equivalent differential drive the right model for these data? An adequacy check.

After the fit, the residuals must not depend on the manoeuvre any more. :func:`adequacy`
refits the equivalent model (eq. 3.2, ``chi = b_eq / track``) in bins of

- the **curvature ratio** ``k = |mean side speed| / (|side speed difference| / 2)``
  (``k = 0`` spins in place, ``k = 1`` pivots about one side, large ``k`` drives nearly
  straight), edges :data:`K_EDGES`;
- the **speed**, the faster side's ``max(|v_left|, |v_right|)``, in terciles;

each with its block-sandwich standard error (:mod:`skidsteer.calibration.robust`). It warns
when ``chi`` varies between bins by more than :data:`CHI_SPREAD` (10 %) of ``chi``, by
more than twice the standard error of the difference, *and* the constant ``chi`` predicts
the yaw rate worse than the best regressor tried by more than :data:`RMSE_TOLERANCE` (5 %)
of that regressor's RMSE (the threshold relative to the data's noise: chi per curvature
bin, chi per speed bin, the other fitted models), or when the forward gain is below
:data:`MIN_GAIN` (0.8): then a constant ``wheel_separation_multiplier`` is the wrong model,
and the warning says what the data show and which fitted model does better.

The between-bin spread also sets the **model-form term** of ``b_eq``'s uncertainty. The
DerSimonian-Laird estimate ``tau`` of the standard deviation of ``b_eq`` between curvature
bins beyond their sampling errors ``s_j`` (DerSimonian and Laird 1986) says how much the
``b_eq`` that applies depends on the manoeuvre; the single ``b_eq`` fitted to a mix of
manoeuvres is then uncertain by the random-effects inflation of its variance,
``sigma_mf^2 = 1 / sum_j 1/(s_j^2 + tau^2) - 1 / sum_j 1/s_j^2`` (about ``tau^2 / bins``),
which :func:`skidsteer.calibration.calibrate.calibrate` adds to the sampling error:
``sigma = sqrt(sigma_sampling^2 + sigma_mf^2)``. A coverage study (tests/
test_calibration_coverage.py, benchmarks/calibration_coverage.py) checks that this covers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..base.kinds import ModelKind
from .fits import fit_equivalent
from .internal import model_form
from .windows import SteadyWindows

__all__ = ["Adequacy", "adequacy", "curvature_ratio", "K_EDGES", "CHI_SPREAD", "MIN_GAIN",
           "MIN_BIN", "RMSE_TOLERANCE", "drift_sigma", "DRIFT_BLOCKS"]

#: Edges of the curvature-ratio bins: spin, tight turns, arcs, nearly straight.
K_EDGES = (0.0, 0.25, 1.0, 4.0, math.inf)
#: Relative variation of chi between bins that makes a constant multiplier inadequate.
CHI_SPREAD = 0.10
#: Forward gain below which the equivalent model's forward speed is inadequate.
MIN_GAIN = 0.8
#: Fewest windows in a bin (smaller bins are merged into their neighbour).
MIN_BIN = 12
#: The threshold relative to the data's noise: a variation of chi between bins is not a
#: warning when the constant chi predicts the yaw rate within this fraction of the RMSE of
#: the best regressor tried (chi per curvature bin, chi per speed bin, the other fits).
RMSE_TOLERANCE = 0.05


def curvature_ratio(w: SteadyWindows) -> np.ndarray:
    """``k = |v_left + v_right| / |v_right - v_left|`` per window (dimensionless; inf when
    the sides are equal)."""
    d = np.abs(w.v_right - w.v_left)
    s = np.abs(w.v_left + w.v_right)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(d > 0, s / np.where(d > 0, d, 1.0), np.inf)


@dataclass(frozen=True)
class Adequacy:
    """Outcome of :func:`adequacy`.

    Attributes
    ----------
    adequate : bool, False when a warning was raised
    warnings : list of str, what the data show (empty when adequate)
    quantity : ``"chi"`` (with a track) or ``"b_eq"`` (m, without)
    overall : dict, the whole data's ``value``, ``sigma``, ``forward_gain``
    curvature_bins, speed_bins : list of dict, per bin: ``range`` (k, or m/s), ``n``,
        ``value``, ``sigma``, ``interval`` (95 %), ``forward_gain``
    spread : dict, the largest significant difference between bins
    model_form_sigma : float, m, the model-form term of b_eq's standard error (0 when the
        curvature bins agree); ``extra["tau_b_eq"]`` the between-bin standard deviation tau
    better_model : str or None, the fitted model that does better, and by how much
    """

    adequate: bool
    warnings: list
    quantity: str
    overall: dict
    curvature_bins: list
    speed_bins: list
    spread: dict
    model_form_sigma: float
    better_model: str | None = None
    extra: dict = field(default_factory=dict)

    @property
    def message(self) -> str:
        """One line: the warnings, or that the model is adequate."""
        if self.adequate:
            sig = [f"{self.quantity} varies by {100 * v['relative']:.1f} % with the {k} "
                   f"({v['z']:.1f} sigma)" for k, v in self.spread.items() if v["z"] > 2.0]
            rm = self.extra.get("yaw_rmse")
            if sig and rm and rm["equivalent"] > 0 and any(
                    v["relative"] > CHI_SPREAD for v in self.spread.values()):
                return ("adequacy: " + ", ".join(sig) + f", but a constant {self.quantity} "
                        f"predicts the yaw rate within "
                        f"{100 * (rm['equivalent'] / rm['best'] - 1):.1f} % of the best "
                        f"regressor's RMSE ({rm['best']:.3g} rad/s; tolerance "
                        f"{100 * RMSE_TOLERANCE:.0f} %): the variation is within the data's "
                        f"noise; forward gain {self.overall['forward_gain']:.3f}: a constant "
                        "multiplier is adequate")
            if sig:
                return ("adequacy: " + ", ".join(sig) + f", within the {100 * CHI_SPREAD:.0f} % "
                        f"tolerance; forward gain {self.overall['forward_gain']:.3f}: a "
                        "constant multiplier is adequate")
            return ("adequacy: the equivalent model fits every manoeuvre bin within its "
                    f"uncertainty; forward gain {self.overall['forward_gain']:.3f}")
        return "adequacy: " + "; ".join(self.warnings)

    def to_dict(self) -> dict:
        from .internal import clean_json

        return clean_json({"adequate": self.adequate, "warnings": list(self.warnings),
                       "quantity": self.quantity, "overall": self.overall,
                       "curvature_bins": self.curvature_bins, "speed_bins": self.speed_bins,
                       "spread": self.spread, "model_form_sigma_b_eq": self.model_form_sigma,
                       "tau_b_eq": self.extra.get("tau_b_eq"),
                       "better_model": self.better_model,
                       "yaw_rmse": self.extra.get("yaw_rmse"),
                       "thresholds": {"chi_spread": CHI_SPREAD, "min_forward_gain": MIN_GAIN,
                                      "min_windows_per_bin": MIN_BIN,
                                      "rmse_tolerance": RMSE_TOLERANCE}})

    def text(self) -> str:
        q = self.quantity
        unit = "" if q == "chi" else " m"
        lines = [f"adequacy of the equivalent model ({q} per manoeuvre bin, +- 1 sigma):"]
        for label, bins, what in (("curvature ratio k", self.curvature_bins, ""),
                                  ("speed", self.speed_bins, " m/s")):
            for b in bins:
                lo, hi = b["range"]
                lines.append(f"  {label} {lo:.3g}-{hi:.3g}{what} ({b['n']:>3d} windows): "
                             f"{q} {b['value']:.4f} +- {b['sigma']:.4f}{unit}, forward gain "
                             f"{b['forward_gain']:.3f}")
        lines.append("  " + self.message)
        return "\n".join(lines)


def _bins(values: np.ndarray, edges) -> list[np.ndarray]:
    """Index arrays of the bins ``[e_i, e_i+1)``, merging bins under MIN_BIN windows into
    their neighbour (the last into the one before)."""
    groups = [np.flatnonzero((values >= lo) & (values < hi)) for lo, hi in zip(edges[:-1],
                                                                                  edges[1:])]
    merged: list[np.ndarray] = []
    for g in groups:
        if merged and merged[-1].size < MIN_BIN:
            merged[-1] = np.concatenate([merged[-1], g])
        else:
            merged.append(g)
    if len(merged) > 1 and merged[-1].size < MIN_BIN:
        last = merged.pop()
        merged[-1] = np.concatenate([merged[-1], last])
    return [g for g in merged if g.size >= MIN_BIN]


def _fit_bin(w: SteadyWindows, idx: np.ndarray, track, values: np.ndarray) -> dict | None:
    sub = w.subset(np.sort(idx))
    if np.max(np.abs(sub.v_right - sub.v_left)) < 1e-3:
        return None
    f = fit_equivalent(sub, track)
    key = "chi" if track is not None else "b_eq"
    val, se = f.parameters[key], f.uncertainty.get(key, math.inf)
    return {"range": [float(values[idx].min()), float(values[idx].max())], "n": int(idx.size),
            "value": val, "sigma": se, "interval": [val - 1.96 * se, val + 1.96 * se],
            "b_eq": f.parameters["b_eq"], "b_eq_sigma": f.uncertainty.get("b_eq", math.inf),
            "forward_gain": f.parameters["forward_gain"],
            "forward_gain_sigma": f.uncertainty.get("forward_gain", math.inf)}


def _largest_difference(bins: list[dict]) -> dict:
    """The pair of bins with the largest difference among those beyond 2 sigma (or the
    largest difference if none is)."""
    best = {"difference": 0.0, "z": 0.0, "low": None, "high": None}
    for i, a in enumerate(bins):
        for c in bins[i + 1:]:
            lo, hi = (a, c) if a["value"] <= c["value"] else (c, a)
            diff = hi["value"] - lo["value"]
            se = math.hypot(lo["sigma"], hi["sigma"])
            z = diff / se if se > 0 else math.inf
            # significant differences first, then the larger one
            if ((z > 2.0, diff) > (best["z"] > 2.0, best["difference"])):
                best = {"difference": diff, "z": z, "low": lo, "high": hi}
    return best


def adequacy(windows: SteadyWindows, fit, track: float | None = None, *, fits=None,
             cv=None) -> Adequacy:
    """Adequacy of the equivalent model on ``windows`` (module docstring).

    Parameters
    ----------
    windows : the moving SteadyWindows the fit used (m/s, rad/s)
    fit : FitResult of :func:`~skidsteer.calibration.fits.fit_equivalent` on them
    track : float, m, optional (then ``chi`` per bin; else ``b_eq``)
    fits : dict model -> FitResult, optional: the other fits, to say which does better
        (by yaw-rate RMSE over the same windows)
    cv : CrossValidation, optional: then the out-of-sample RMSE decides instead
    """
    w = windows
    key = "chi" if track is not None else "b_eq"
    k = curvature_ratio(w)
    speed = np.maximum(np.abs(w.v_left), np.abs(w.v_right))
    cbins = [b for b in (_fit_bin(w, g, track, k) for g in _bins(k, K_EDGES)) if b]
    q = np.quantile(speed, [0.0, 1 / 3, 2 / 3]).tolist() + [math.inf]
    sbins = [b for b in (_fit_bin(w, g, track, speed) for g in _bins(speed, q)) if b]
    overall = {"value": fit.parameters[key], "sigma": fit.uncertainty.get(key),
               "forward_gain": fit.parameters["forward_gain"],
               "forward_gain_sigma": fit.uncertainty.get("forward_gain")}
    warnings = []
    spread = {}
    ref = abs(fit.parameters[key])
    shows = []
    for label, bins, unit in (("curvature ratio k", cbins, ""), ("speed", sbins, " m/s")):
        big = _largest_difference(bins)
        if big["low"] is None:
            continue
        rel = big["difference"] / ref
        spread[label] = {"relative": rel, "z": big["z"],
                         "low": big["low"]["range"], "high": big["high"]["range"]}
        if rel > CHI_SPREAD and big["z"] > 2.0:
            lo, hi = big["low"], big["high"]
            shows.append(f"{key} varies with the {label} by {100 * rel:.0f} % ({lo['value']:.3f} "
                         f"+- {lo['sigma']:.3f} at {label} {lo['range'][0]:.2g}-"
                         f"{lo['range'][1]:.2g}{unit}, {hi['value']:.3f} +- {hi['sigma']:.3f} at "
                         f"{hi['range'][0]:.2g}-{hi['range'][1]:.2g}{unit}; "
                         f"{big['z']:.1f} sigma)")
    rm = _regressor_rmse(w, fit, track, k, speed, fits)
    noise_ok = rm["equivalent"] <= (1 + RMSE_TOLERANCE) * rm["best"]
    if shows and not noise_ok:
        warnings.append("; ".join(shows) + ": a constant wheel_separation_multiplier is the "
                        "wrong model for these data")
    g = fit.parameters["forward_gain"]
    if g < MIN_GAIN:
        warnings.append(f"forward gain {g:.3f} < {MIN_GAIN:g}: the robot covers only "
                        f"{100 * g:.0f} % of its wheel travel (wheels slipping along the "
                        "track, as on ice or loose ground, or a wheel radius set too large)")
    better = None
    if warnings:
        better = _better_model(fit, fits, cv)
        warnings[-1] += f"; {better}" if better else \
            "; no fitted model here does much better (fit the dynamic model: --model all " \
            "with a robot)"
    tau, sigma_mf = model_form(cbins)
    return Adequacy(not warnings, warnings, key, overall, cbins, sbins, spread,
                    sigma_mf, better, {"tau_b_eq": tau, "yaw_rmse": rm,
                                       "within_noise": bool(noise_ok)})


#: Contiguous time blocks of :func:`drift_sigma`.
DRIFT_BLOCKS = 6


def drift_sigma(windows: SteadyWindows, key="b_eq", blocks: int = DRIFT_BLOCKS):
    """The drift term of a pooled equivalent-fit parameter (``b_eq`` m or ``forward_gain``):
    the DerSimonian-Laird random-effects inflation over ``blocks`` contiguous time blocks
    of the windows (in recording order), ``1/sum 1/(s_g^2 + tau^2) - 1/sum 1/s_g^2``, as
    for the model-form term but between stretches of the run instead of manoeuvres. It is
    what two halves of one recording disagree by beyond their sampling errors (tyres warming,
    battery, patches of ground); 0 without drift or with fewer than 2 blocks of
    :data:`MIN_BIN` windows.

    ``key`` is one parameter name (returns a float, in its unit) or a sequence of them
    (returns name -> float, each block fitted once for all of them)."""
    keys = [key] if isinstance(key, str) else list(key)
    n = len(windows)
    g = min(blocks, n // MIN_BIN)
    bins: dict[str, list] = {k: [] for k in keys}
    if g >= 2:
        for idx in np.array_split(np.arange(n), g):
            sub = windows.subset(idx)
            turning = np.max(np.abs(sub.v_right - sub.v_left)) >= 1e-3
            todo = [k for k in keys if turning or k != "b_eq"]
            if not todo:
                continue
            f = fit_equivalent(sub)
            for k in todo:
                bins[k].append({"b_eq": f.parameters[k],
                                "b_eq_sigma": f.uncertainty.get(k, math.inf)})
    out = {k: model_form(b)[1] if len(b) >= 2 else 0.0 for k, b in bins.items()}
    return out[key] if isinstance(key, str) else out


def _regressor_rmse(w, fit, track, k, speed, fits) -> dict:
    """Yaw-rate RMSE (rad/s) of the constant equivalent fit and of the regressors it is
    compared with: ``b_eq`` per curvature bin, per speed bin (each refitted by least squares
    on its windows), and the other fitted models; ``best`` is the smallest."""
    d = w.v_right - w.v_left
    y = w.yaw_rate

    def rmse(pred):
        return float(np.sqrt(np.mean((y - pred) ** 2)))

    out = {"equivalent": rmse(d / fit.parameters["b_eq"])}
    q = np.quantile(speed, [0.0, 1 / 3, 2 / 3]).tolist() + [math.inf]
    for label, values, edges in (("chi_per_curvature_bin", k, K_EDGES),
                                 ("chi_per_speed_bin", speed, q)):
        pred = d / fit.parameters["b_eq"]
        for g in _bins(values, edges):
            dd = d[g]
            if dd @ dd > 0:
                pred[g] = dd * (dd @ y[g]) / (dd @ dd)
        out[label] = rmse(pred)
    for m, f in (fits or {}).items():
        if m != ModelKind.EQUIVALENT and np.isfinite(f.rmse.get("yaw_rate", math.nan)):
            out[m] = float(f.rmse["yaw_rate"])
    out["best"] = min(v for kk, v in out.items())
    return out


def _better_model(eq, fits, cv) -> str | None:
    """Which fitted model predicts the yaw rate better than the equivalent one, in words."""
    if cv is not None:
        rec = cv.recommended
        if rec and rec != ModelKind.EQUIVALENT:
            return (f"out of sample the {rec} model does better (cross-validated yaw-rate "
                    f"RMSE {cv.rmse[rec]['yaw_rate']:.3g} against "
                    f"{cv.rmse['equivalent']['yaw_rate']:.3g} rad/s)")
        return None
    if not fits:
        return None
    base = eq.rmse["yaw_rate"]
    best = min((f.rmse["yaw_rate"], m) for m, f in fits.items() if m != ModelKind.EQUIVALENT
               and np.isfinite(f.rmse["yaw_rate"])) if len(fits) > 1 else None
    if best is None or best[0] > 0.95 * base:
        return None
    return (f"the {best[1]} fit does better (yaw-rate RMSE {best[0]:.3g} against {base:.3g} "
            "rad/s in sample; check out of sample with --cv 5)")
