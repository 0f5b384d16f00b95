"""Calibration of skid-steer models from recorded steady windows: the whole run.

:func:`calibrate` fits the models of :mod:`skidsteer.calibration.fits` (``equivalent``,
``icr``, ``linear``) and :mod:`skidsteer.calibration.dynamic` (``dynamic``) to
:class:`~skidsteer.calibration.windows.SteadyWindows` with the baselines of
:mod:`skidsteer.calibration.prediction` (the ideal drive, the prediction from dimensions),
and returns a :class:`CalibrationReport`, which writes the fit JSON that :func:`read_fit`
reads back. The fits are robust (:mod:`skidsteer.calibration.robust`); the figure is
:func:`skidsteer.calibration.figure.plot_calibration`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..base.kinds import ModelKind
from ..base.errors import InputError, check_finite
from ..model.robot import Robot
from .dynamic import fit_dynamic
from .fits import MODELS, FitResult, fit_equivalent, fit_icr, fit_linear
from .internal import check_windows, clean_json
from .prediction import Prediction, ideal_drive, predict
from .windows import SteadyWindows

__all__ = ["CalibrationReport", "calibrate", "read_fit", "MODELS", "MODEL_FORM_SHARE"]

#: Share of the model-form term (adequacy's between-curvature-bin random effect) kept in
#: b_eq's uncertainty as a floor under the drift term. The full term treats the four
#: curvature bins as random draws and double-counts the manoeuvre mix the block sandwich
#: already sees: with it, 71 % of half-vs-half differences of the real DRIVE sets fell
#: within 1 sigma but with median |z| 0.49 (too wide), and 83 % on other real runs (issue
#: 20); sampling + drift + half the model-form term gives 67 % with median |z| 0.73.
MODEL_FORM_SHARE = 0.5


@dataclass(frozen=True)
class CalibrationReport:
    """Baselines and fits on one set of windows.

    Attributes
    ----------
    windows : the moving windows used;  n_total : windows in the input (moving or not)
    robot : Robot or None;  track : m, of the ideal differential drive, or None
    ideal : Prediction of the ideal differential drive (None without a track)
    prediction : the dynamic model's prediction from the robot's dimensions (None without
        a robot)
    fits : dict model -> FitResult
    adequacy : :class:`~skidsteer.calibration.adequacy.Adequacy` of the equivalent fit, or
        None (no equivalent fit)
    cv : :class:`~skidsteer.calibration.crossval.CrossValidation`, or None
    provenance : dict, the data's source, checksum and how it was read
        (:func:`skidsteer.calibration.provenance.provenance`)
    sanity : dict, the robust slopes of :func:`skidsteer.calibration.checks.check_windows_sane`
    """

    windows: SteadyWindows
    n_total: int
    robot: Robot | None
    track: float | None
    ideal: Prediction | None
    prediction: Prediction | None
    fits: dict
    adequacy: Any = None
    cv: Any = None
    provenance: dict = field(default_factory=dict)
    sanity: dict = field(default_factory=dict)

    @property
    def warnings(self) -> list[str]:
        """Warning lines for the user (one per finding): the adequacy check."""
        a = self.adequacy
        return [] if a is None or a.adequate else [a.message]

    @property
    def success(self) -> bool:
        ok = all(f.success for f in self.fits.values())
        return ok and (self.prediction is None or self.prediction.n_failed == 0)

    @property
    def message(self) -> str:
        bad = [f"{k}: {f.message}" for k, f in self.fits.items() if not f.success]
        if self.prediction is not None and self.prediction.n_failed:
            bad.append(f"prediction: steady state did not converge at "
                       f"{self.prediction.n_failed} windows")
        return "; ".join(bad) if bad else "ok"

    def rmse(self) -> dict[str, dict]:
        """Row label -> RMSE dict (``v_x``, ``v_y`` m/s, ``yaw_rate`` rad/s, ``n``)."""
        rows = {}
        if self.ideal is not None:
            rows["ideal_diff_drive"] = self.ideal.rmse(self.windows)
        if self.prediction is not None:
            rows["prediction"] = self.prediction.rmse(self.windows)
        rows.update({k: f.rmse for k, f in self.fits.items()})
        return rows

    def predicted_b_eq(self) -> float | None:
        """Effective track the dynamic model predicts from the robot's dimensions, m.

        The least-squares ``b_eq`` of eq. 3.2 over the predicted yaw rates at the measured
        side speeds, so it compares directly with the ``equivalent`` fit. None without a
        robot.
        """
        p = self.prediction
        if p is None or not p.converged.any():
            return None
        ok = p.converged
        d = (self.windows.v_right - self.windows.v_left)[ok]
        k = float(d @ p.yaw_rate[ok] / (d @ d))
        return 1.0 / k if k > 0 else None

    def _head(self) -> dict:
        from .provenance import preset_of, software

        prov = dict(self.provenance)
        data = {"source": self.windows.source, "n_windows": len(self.windows),
                "n_total": self.n_total}
        if len(self.windows):       # m/s, the side speeds fitted (export c sizes its grid)
            w = self.windows
            data["speed_range"] = {
                "v_left": [float(w.v_left.min()), float(w.v_left.max())],
                "v_right": [float(w.v_right.min()), float(w.v_right.max())]}
        data.update({k: v for k, v in prov.items() if k != "source"})
        head = {"robot": None if self.robot is None else self.robot.to_dict(),
                "robot_preset": preset_of(self.robot),
                "data": data, "wheel_radius": prov.get("wheel_radius"),
                "track": self.track, "predicted_b_eq": self.predicted_b_eq(),
                "software": software()}
        if self.adequacy is not None:
            head["adequacy"] = self.adequacy.to_dict()
        if self.cv is not None:
            head["cross_validation"] = self.cv.to_dict()
        if self.windows.gyro is not None:
            head["gyro"] = clean_json(self.windows.gyro.to_dict())
        cov = self.covariance()
        if cov is not None:
            head["twist_covariance"] = clean_json(cov.to_dict())
        return head

    def covariance(self):
        """:class:`~skidsteer.calibration.covariance.TwistCovariance` of the equivalent fit's
        residuals (the model ``diff_drive_controller`` runs), or None without one."""
        eq = self.fits.get("equivalent")
        if eq is None or len(self.windows) < 4:
            return None
        from .covariance import twist_covariance

        return twist_covariance(self.windows, eq)

    def to_dict(self, model: str | None = None) -> dict:
        """The JSON document of one fit (``model``), or of all fits (``model=None``)."""
        rm = clean_json(self.rmse())
        base = {k: v for k, v in rm.items() if k in ("ideal_diff_drive", "prediction")}
        if model is not None:
            if model not in self.fits:
                raise InputError("model", "was not fitted", model,
                                 hint="fitted: " + ", ".join(self.fits))
            d = self.fits[model].to_dict()
            d["rmse"] = {**base, "fit": rm[model]}
            d.update(self._head())
            return d
        return {"model": "all", "fits": {k: {**f.to_dict(), "rmse": {**base, "fit": rm[k]},
                                             **self._head()}
                                         for k, f in self.fits.items()},
                "rmse": rm, **self._head()}

    def save(self, path, model: str | None = None) -> None:
        """Write :meth:`to_dict` as JSON, atomically."""
        from ..base.io import atomic_write

        atomic_write(path, json.dumps(self.to_dict(model), indent=2) + "\n")

    def _robot_lines(self) -> list[str]:
        """The robot's dimensions and the b_eq its dynamic model predicts (data speeds, spin)."""
        if self.robot is None:
            return []
        lines: list[str] = []
        r = self.robot
        lines.append(f"robot: {r.name}: track {r.track:g} m, wheelbase {r.wheelbase:g} m, "
                     f"mass {r.mass:g} kg")
        from ..kinematic.equivalent import B_EQ_DEFINITIONS, SPIN_SPEED
        from ..solve.steady import solve_steady_state

        pb = self.predicted_b_eq()
        if pb is not None:
            lines.append(f"b_eq {pb:.4f} m (chi {pb / r.track:.4f} for track {r.track:g}"
                         f" m): {B_EQ_DEFINITIONS['data_speeds']}, "
                         f"{int(self.prediction.converged.sum())} windows")
        spin = solve_steady_state(r, -SPIN_SPEED, SPIN_SPEED)
        if bool(np.all(spin.converged)) and float(spin.yaw_rate) > 0:
            bs = 2 * SPIN_SPEED / float(spin.yaw_rate)
            lines.append(f"b_eq {bs:.4f} m (chi {bs / r.track:.4f}): "
                         f"{B_EQ_DEFINITIONS['spin']}")
        return lines

    def text(self) -> str:
        """A plain-text report: RMSE table and each fit's parameters +- one sigma."""
        lines = [f"data: {self.windows.source or '(in memory)'}: {self.n_total} windows, "
                 f"{len(self.windows)} moving (fitted)"]
        lines += self._robot_lines()
        if self.windows.gyro is not None:
            from .gyro import gyro_text

            lines.append("yaw rate from the gyro (no lidar or mocap)")
            lines += ["  " + ln for ln in gyro_text(self.windows.gyro)]
        lines.append("")
        lines.append("RMSE over the moving windows")
        lines.append(f"  {'model':<34} {'v_x [m/s]':>10} {'v_y [m/s]':>10} "
                     f"{'yaw [rad/s]':>12} {'n':>5}")
        labels = {"ideal_diff_drive": f"ideal diff drive (b = {self.track:g} m)"
                  if self.track else "ideal diff drive",
                  "prediction": "prediction from dimensions"}
        for k, e in self.rmse().items():
            lines.append(f"  {labels.get(k, k + ' fit'):<34} {e['v_x']:>10.4f} {e['v_y']:>10.4f}"
                         f" {e['yaw_rate']:>12.4f} {e['n']:>5d}")
        for k, f in self.fits.items():
            lines += [""] + _fit_lines(k, f)
        if self.adequacy is not None:
            lines.append("")
            lines.append(self.adequacy.text())
        cov = self.covariance()
        if cov is not None:
            lines.append("")
            lines.append(cov.text())
        if self.cv is not None:
            lines.append("")
            lines.append(self.cv.text())
        return "\n".join(lines)


def _fit_lines(k, f: FitResult) -> list[str]:
    """Report lines of fit ``f`` of model ``k``: its parameters +- one sigma (or held), why
    a candidate was not fitted, b_eq's definitions and the parts of its uncertainty."""
    lines = []
    how = "robust" if f.robust else "least squares"
    lines.append(f"{k} fit ({how}; {f.n_outliers} outliers, {f.n_downweighted} "
                 f"windows down-weighted){'' if f.success else ': ' + f.message}")
    for name, val in f.parameters.items():
        unit = f.units.get(name, "")
        if name in f.uncertainty:
            lines.append(f"  {name:<16} {val:>12.5g} +- {f.uncertainty[name]:<10.3g}"
                         f" {unit}")
        else:
            lines.append(f"  {name:<16} {val:>12.5g}    (held)     {unit}")
    if k == ModelKind.DYNAMIC:
        for name, why in f.reasons.items():
            lines.append(f"  not fitted: {name}: {why}")
    if k == ModelKind.EQUIVALENT and "b_eq" in f.parameters:
        from ..kinematic.equivalent import B_EQ_DEFINITIONS

        lines.append(f"  b_eq {f.parameters['b_eq']:.4f} m: "
                     f"{B_EQ_DEFINITIONS['fit']}")
        if "forward_gain" in f.parameters:
            g = f.parameters["forward_gain"]
            lines.append(f"  S = {g * f.parameters['b_eq']:.4f} m: "
                         f"{B_EQ_DEFINITIONS['effective_separation']}")
    parts = f.uncertainty_parts.get("b_eq")
    if parts:
        lines.append(f"  b_eq sigma = sqrt(sampling {parts['sampling']:.3g}^2 + "
                     f"max(drift {parts['drift']:.3g}, model form "
                     f"{parts['model_form']:.3g}/2)^2) m (block sandwich; spread "
                     "between time blocks; between manoeuvre bins)")
    return lines


def calibrate(windows: SteadyWindows, robot=None, *, models=MODELS, track: float | None = None,
              robust: bool = True, free=None, check: bool = True, cv: int | None = None,
              wheel_radius: float | None = None, progress=None) -> CalibrationReport:
    """Baselines and fits of ``models`` on the moving windows, with checks.

    Parameters
    ----------
    windows : SteadyWindows (m/s, rad/s), in recording order
    robot : Robot, preset name, TOML path or None; needed for the prediction from dimensions
        and the ``dynamic`` fit
    models : names from :data:`MODELS`
    track : float, m, optional: the track of the ideal differential drive and of ``chi``;
        default the robot's track
    robust : bool, False for plain least squares
    free : parameter names the dynamic fit may free (see :func:`fit_dynamic`), optional
    check : bool, refuse data that cannot be right (:func:`~skidsteer.calibration.checks.
        check_windows_sane`: an InputError naming the likely cause)
    cv : int, optional: also cross-validate with ``cv`` blocked folds
        (:func:`~skidsteer.calibration.crossval.cross_validate`)
    wheel_radius : float, m, optional: recorded in the fit JSON (default: the loader's)
    progress : callable ``progress(done, total, label)``, optional, called after each step

    With an ``equivalent`` fit the report carries its adequacy check
    (:mod:`skidsteer.calibration.adequacy`), and ``b_eq``'s (and ``chi``'s) uncertainty
    adds to the sampling error (block sandwich) the larger of the drift term between time
    blocks (:func:`~skidsteer.calibration.adequacy.drift_sigma`) and half the model-form
    term ``sigma_mf`` (:data:`MODEL_FORM_SHARE`):
    ``sigma = sqrt(sigma_sampling^2 + max(sigma_drift, sigma_mf/2)^2)``; the forward gain's
    adds its drift term. The parts are in ``FitResult.uncertainty_parts``.
    """
    import dataclasses

    from .adequacy import adequacy as check_adequacy
    from .checks import check_windows_sane
    from .provenance import provenance

    rob = None if robot is None else Robot.load(robot)
    gyro = windows.gyro if isinstance(windows, SteadyWindows) else None
    no_twist = gyro is not None and not gyro.twist_measured
    models = _checked_models(models, no_twist, rob)
    b = track if track is not None else (rob.track if rob is not None else None)
    if b is not None:
        b = check_finite("track", b, positive=True)
    w = check_windows(windows, 6 if ModelKind.DYNAMIC in models else 3)
    sanity = check_windows_sane(w, b) if check else {}
    todo = [m for m in MODELS if m in models]
    total = len(todo) + (len(todo) * cv if cv else 0) + 1
    step = [0]

    def tick(label):
        step[0] += 1
        if progress is not None:
            progress(step[0], total, label)

    fits = {}
    for m in todo:
        fits[m] = _fit(m, w, b, rob, robust, free)
        tick(f"{m} fit")
    cvres = None
    if cv:
        from .crossval import cross_validate

        def cv_progress(done, _total, label):
            step[0] = len(todo) + done
            if progress is not None:
                progress(step[0], total, label)

        cvres = cross_validate(w, rob, models=todo, k=cv, track=b, robust=robust, free=free,
                               progress=cv_progress)
    ade = None
    if ModelKind.EQUIVALENT in fits:
        eq = fits[ModelKind.EQUIVALENT]
        ade = check_adequacy(w, eq, b, fits=fits, cv=cvres)
        fits[ModelKind.EQUIVALENT] = _with_equivalent_terms(eq, w, b, ade.model_form_sigma)
    for m in (ModelKind.ICR, ModelKind.LINEAR):
        if m in fits:
            fits[m] = _with_drift(fits[m], w, b, robust)
    tick("adequacy")
    if no_twist and ModelKind.EQUIVALENT in fits:
        # the forward gain of a gyro log: from the measured distance, or held at 1
        eq = fits[ModelKind.EQUIVALENT]
        g = 1.0 if gyro.distance_gain is None else float(gyro.distance_gain)
        params = {**eq.parameters, "forward_gain": g}
        unc = {k: v for k, v in eq.uncertainty.items() if k != "forward_gain"}
        fixed = {**eq.fixed, "forward_gain": g}
        fits[ModelKind.EQUIVALENT] = dataclasses.replace(eq, parameters=params,
                                                         uncertainty=unc, fixed=fixed)
    return CalibrationReport(w, len(windows), rob, b,
                             None if b is None else ideal_drive(w, b),
                             None if rob is None else predict(rob, w), fits, ade, cvres,
                             provenance(windows, wheel_radius=wheel_radius), sanity)


def _checked_models(models, no_twist: bool, rob) -> tuple:
    """``models`` checked: known names; only ``equivalent`` for a gyro log without a pose
    (``no_twist``); ``dynamic`` only with a robot."""
    if no_twist:
        # without a pose there is no v_x, v_y to fit: the icr, linear and dynamic models
        # would fit the stand-in columns (v_x = gain * mean side speed, v_y = 0)
        models = tuple(m for m in models if m == ModelKind.EQUIVALENT)
        if not models:
            raise InputError("model", "must be 'equivalent' for a gyro log without a pose "
                             "(the other models need v_x and v_y)")
    for m in models:
        if m not in MODELS:
            from ..base.errors import suggest

            raise InputError("model", "is not a calibration model", m,
                             hint=suggest(m, MODELS) or "models: " + ", ".join(MODELS))
    if ModelKind.DYNAMIC in models and rob is None:
        raise InputError("robot", "is needed for the dynamic fit (its start and fixed values)")
    return tuple(models)


def _fit(model, w: SteadyWindows, track, rob, robust: bool, free) -> FitResult:
    """One model fitted to the windows ``w`` (``track`` m or None; ``rob`` the dynamic fit's
    robot; ``free`` its free parameters)."""
    if model == ModelKind.EQUIVALENT:
        return fit_equivalent(w, track, robust=robust)
    if model == ModelKind.ICR:
        return fit_icr(w, track, robust=robust)
    if model == ModelKind.LINEAR:
        return fit_linear(w, robust=robust)
    return fit_dynamic(w, rob, robust=robust, free=free)


def _with_equivalent_terms(eq: FitResult, w: SteadyWindows, track, tau: float) -> FitResult:
    """The equivalent fit with ``b_eq``'s (and ``chi``'s) uncertainty widened by the larger
    of its drift term and ``MODEL_FORM_SHARE`` x the model-form term ``tau`` (m), and the
    forward gain's by its drift term; the parts in ``uncertainty_parts``."""
    import dataclasses
    import math

    from .adequacy import drift_sigma

    unc = dict(eq.uncertainty)
    parts = {}
    # both drift terms from one set of block fits
    drifts = drift_sigma(w, [k for k in ("b_eq", "forward_gain") if k in unc])
    if "b_eq" in unc:
        samp = unc["b_eq"]
        drift = drifts["b_eq"]
        extra = max(drift, MODEL_FORM_SHARE * tau)
        unc["b_eq"] = math.hypot(samp, extra)
        if "chi" in unc and track is not None:
            unc["chi"] = unc["b_eq"] / track
        parts["b_eq"] = {"sampling": samp, "model_form": tau, "drift": drift,
                         "added": extra}
    if "forward_gain" in unc:
        samp = unc["forward_gain"]
        drift = drifts["forward_gain"]
        unc["forward_gain"] = math.hypot(samp, drift)
        parts["forward_gain"] = {"sampling": samp, "drift": drift, "added": drift}
    if not parts:
        return eq
    return dataclasses.replace(eq, uncertainty=unc, uncertainty_parts=parts)


def _with_drift(fit, w: SteadyWindows, track, robust: bool):
    """``fit`` (icr or linear) with each uncertainty widened by its drift term: the
    DerSimonian-Laird inflation between :data:`~skidsteer.calibration.adequacy.DRIFT_BLOCKS`
    contiguous time blocks, refitted one by one (as
    :func:`~skidsteer.calibration.adequacy.drift_sigma` for b_eq). Half-vs-half coverage of
    the icr and linear parameters on the DRIVE sets was 53 % without it (median |z| 0.98)."""
    import dataclasses
    import math

    import numpy as np

    from .adequacy import DRIFT_BLOCKS, MIN_BIN
    from .internal import model_form

    n = len(w)
    g = min(DRIFT_BLOCKS, n // MIN_BIN)
    if g < 2 or not fit.success:
        return fit
    blocks = []
    for idx in np.array_split(np.arange(n), g):
        sub = w.subset(idx)
        try:
            blocks.append(fit_icr(sub, track, robust=robust) if fit.model == ModelKind.ICR
                          else fit_linear(sub, robust=robust))
        except InputError:
            continue
    if len(blocks) < 2:
        return fit
    unc = dict(fit.uncertainty)
    drift = {}
    for k, se in fit.uncertainty.items():
        pts = [{"b_eq": f.parameters[k], "b_eq_sigma": f.uncertainty.get(k, math.inf)}
               for f in blocks if k in f.parameters and math.isfinite(f.parameters[k])]
        d = model_form(pts)[1] if len(pts) >= 2 else 0.0
        drift[k] = d
        unc[k] = math.hypot(se, d)
    parts = {k: {"sampling": fit.uncertainty[k], "drift": drift[k]} for k in drift}
    return dataclasses.replace(fit, uncertainty=unc, uncertainty_parts=parts)


def read_fit(path) -> dict:
    """Read a fit JSON written by :meth:`CalibrationReport.save` and check its keys.

    Returns the document as a dict (see doc/calibration.md).
    """
    from pathlib import Path

    p = Path(path)
    from ..base.io import read_json

    d = read_json(p, "fit JSON file")
    if not isinstance(d, dict) or "model" not in d:
        raise InputError(str(p), "is not a skidsteer fit (no 'model' key)")
    need = ("fits", "rmse", "robot", "data") if d["model"] == ModelKind.ALL else \
        ("parameters", "uncertainty", "rmse", "robot", "data")
    missing = [k for k in need if k not in d]
    if missing:
        raise InputError(str(p), "is not a skidsteer fit: missing " + ", ".join(missing))
    from ..base.fitschema import check_fit_document

    check_fit_document(d, str(p))        # the schema export applies (issue 21)
    return d
