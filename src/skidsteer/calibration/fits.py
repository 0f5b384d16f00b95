"""Fits of the kinematic calibration models, and the result type shared by all fits.

Four models are fitted to :class:`~skidsteer.calibration.logs.SteadyWindows` (measured side speeds
``v_left``, ``v_right`` and the body twist ``v_x``, ``v_y``, ``yaw_rate``):

- ``equivalent`` (:func:`fit_equivalent`): the equivalent differential drive of MODEL.md
  section 3, ``yaw_rate = (v_right - v_left) / b_eq`` (eq. 3.2) and
  ``v_x = forward_gain * (v_left + v_right) / 2`` (eq. 1.1 with a gain), ``v_y = 0``.
  ``chi = b_eq / track`` is ROS ``wheel_separation_multiplier``.
- ``icr`` (:func:`fit_icr`): constant instantaneous centres of rotation (Mandow et al.,
  "Experimental kinematics for wheeled skid-steer mobile robots", IROS 2007). With this
  project's convention (:mod:`skidsteer.kinematic.equivalent`: left side ICR at
  ``y_l = (V_F - v1)/phi'``, right at ``y_r = (V_F - v2)/phi'``, body ICR at
  ``x = -V_S/phi'``), solving for the twist gives::

      yaw_rate = (v_right - v_left) / (y_l - y_r)
      v_x      = (y_l v_right - y_r v_left) / (y_l - y_r)
      v_y      = -x_icr (v_right - v_left) / (y_l - y_r)

  The side efficiency factors ``alpha = (b/2) / |y_side|`` (the form used by Pentzer,
  Brennan and Reichard, J. Field Robotics 2014) are reported as an equivalent
  parametrisation, with their uncertainty.
- ``linear`` (:func:`fit_linear`): the 3 x 2 matrix ``A`` of
  ``[v_x, v_y, yaw_rate] = A [v_left, v_right]`` (Anousaki and Kyriakopoulos, IEEE
  Robotics & Automation Magazine 2007).
- ``dynamic`` (:func:`fit_dynamic`): the parameters of MODEL.md's dynamic model that the

Every fit is robust (:mod:`skidsteer.calibration.robust`). Only moving windows are fitted
(``windows.moving()``): at rest every model predicts zero whatever its parameters, so those
windows carry no information and would only add the localisation jitter at rest to the
residual scale. The ``dynamic`` fit lives in :mod:`skidsteer.calibration.dynamic`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..base.kinds import FIT_KINDS, ModelKind
from ..base.errors import InputError, check_finite
from ..model.robot import Robot
from .prediction import CHANNELS, Prediction, predict
from .robust import RobustFit, robust_least_squares
from .internal import check_windows, clean_json, measured
from .windows import SteadyWindows

__all__ = ["FitResult", "model_twist", "fit_equivalent", "fit_icr", "fit_linear", "MODELS",
           "DYN_FREE"]

#: Fitted models, in report order (:class:`~skidsteer.base.kinds.ModelKind` members, each
#: equal to its name: ``"equivalent"``, ``"icr"``, ``"linear"``, ``"dynamic"``).
MODELS = FIT_KINDS
#: Dynamic-model parameters a steady-state fit may free (:mod:`skidsteer.calibration.dynamic`).
DYN_FREE = ("track", "wheelbase", "cog_position", "friction", "slip_stiffness",
            "friction_lateral", "slip_stiffness_lateral", "rolling_resistance")


@dataclass(frozen=True)
class FitResult:
    """One fitted model.

    Attributes
    ----------
    model : ``"equivalent"``, ``"icr"``, ``"linear"`` or ``"dynamic"``
    parameters : dict name -> value (units in ``units``); fitted, derived and given ones
    uncertainty : dict name -> one-sigma standard error, for fitted and derived parameters
    units : dict name -> unit
    fixed : dict name -> value of parameters given, not fitted (and why, in ``notes``)
    prediction : Prediction at the fitted windows
    rmse : dict, RMSE of ``v_x``, ``v_y`` (m/s), ``yaw_rate`` (rad/s) and ``n``
    n_windows : windows fitted;  n_downweighted : windows whose robust weight is < 0.5
        (standardised residual beyond the Cauchy scale 2.385);
    n_outliers : windows with a standardised residual > 3
    robust : bool, False for plain least squares
    success : bool;  message : str
    info : further diagnostics, by name (the linear fit's ``matrix``; the dynamic fit's
        ``singular_values``, ``relative_se``, ``history``, ``failed_evaluations``,
        ``not_converged_at_start``, ...). Reading a key that became a field below from it
        still works, with a DeprecationWarning.
    robot : Robot or None, the robot of a dynamic fit (its fixed values; predictions)
    at_bound : dict name -> ``{"value": ...}`` (and for the dynamic fit ``"bound"``:
        ``"lower"``/``"upper"``), parameters held at a bound of the search
    identifiable : dict name -> bool, which candidate parameters the data determine
        (dynamic fit; empty for the others)
    reasons : dict name -> str, why a candidate was not fitted (dynamic fit)
    uncertainty_parts : dict name -> ``{"sampling", "drift", "added", ...}`` (in the
        parameter's unit): how :func:`skidsteer.calibration.calibrate.calibrate` built an
        uncertainty from the fit's sampling error and the terms it added
    """

    model: str
    parameters: dict[str, float]
    uncertainty: dict[str, float]
    units: dict[str, str]
    fixed: dict[str, float]
    prediction: Prediction
    rmse: dict[str, float]
    n_windows: int
    n_downweighted: int
    n_outliers: int
    robust: bool
    success: bool
    message: str
    info: dict = field(default_factory=dict)
    robot: Robot | None = None
    at_bound: dict[str, dict] = field(default_factory=dict)
    identifiable: dict[str, bool] = field(default_factory=dict)
    reasons: dict[str, str] = field(default_factory=dict)
    uncertainty_parts: dict[str, dict] = field(default_factory=dict)

    def __post_init__(self) -> None:
        # keys of ``info`` that are fields now (given by an older caller): moved to them
        info = dict(self.info)
        for k in INFO_FIELDS:
            if k in info:
                value = info.pop(k)
                if not getattr(self, k):
                    object.__setattr__(self, k, value)
        object.__setattr__(self, "info", _Info(info, self))

    def predict(self, v_left, v_right) -> Prediction:
        """This model's twist at side speeds ``v_left``, ``v_right`` (m/s, arrays (N,))."""
        vl, vr = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (v_left, v_right))
        return model_twist(self.model, self.parameters, vl, vr, self.robot)

    def to_dict(self) -> dict[str, Any]:
        """Plain data of this fit (see doc/calibration.md for the JSON format)."""
        d = {"model": self.model, "parameters": clean_json(self.parameters),
             "uncertainty": clean_json(self.uncertainty), "units": dict(self.units),
             "fixed": clean_json(self.fixed),
             "robust": {"robust": self.robust, "n_windows": self.n_windows,
                        "n_downweighted": self.n_downweighted, "n_outliers": self.n_outliers,
                        "success": self.success, "message": self.message}}
        # the fit file keeps one "info" object (doc/calibration.md): the fields, then the rest
        extra = {k: getattr(self, k) for k in INFO_FIELDS if k != "robot" and getattr(self, k)}
        extra.update(dict(self.info))
        if extra:
            d["info"] = clean_json(extra)
        return d


#: FitResult fields that were keys of its ``info`` (read from ``info`` with a warning).
INFO_FIELDS = ("robot", "at_bound", "identifiable", "reasons", "uncertainty_parts")


class _Info(dict):
    """``FitResult.info``: a plain dict of the further diagnostics, which still answers the
    keys that became fields (``info["identifiable"]``), with a DeprecationWarning."""

    def __init__(self, data: dict, owner: "FitResult") -> None:
        super().__init__(data)
        self._owner = owner

    def _moved(self, key):
        import warnings

        warnings.warn(f"FitResult.info[{key!r}] is deprecated: read FitResult.{key}",
                      DeprecationWarning, stacklevel=3)
        return getattr(self._owner, key)

    def __missing__(self, key):
        if key in INFO_FIELDS:
            return self._moved(key)
        raise KeyError(key)

    def get(self, key, default=None):
        if key in self:
            return super().get(key)
        if key in INFO_FIELDS:
            value = self._moved(key)
            return default if value is None else value
        return default


def model_twist(model: str, params: dict, vl: np.ndarray, vr: np.ndarray,
                robot: Robot | None = None) -> Prediction:
    """Twist of a fitted model at side speeds (m/s, arrays (N,)); see the module docstring."""
    ok = np.ones(vl.shape, dtype=bool)
    if model == ModelKind.EQUIVALENT:
        return Prediction(model, params["forward_gain"] * (vl + vr) / 2, np.zeros_like(vl),
                          (vr - vl) / params["b_eq"], ok)
    if model == ModelKind.ICR:
        yl, yr, x = params["y_icr_left"], params["y_icr_right"], params["x_icr"]
        return Prediction(model, (yl * vr - yr * vl) / (yl - yr), -x * (vr - vl) / (yl - yr),
                          (vr - vl) / (yl - yr), ok)
    if model == ModelKind.LINEAR:
        out = [params[f"{c}_left"] * vl + params[f"{c}_right"] * vr for c in ("vx", "vy", "yaw")]
        return Prediction(model, *out, ok)
    if model == ModelKind.DYNAMIC:
        if robot is None:
            raise InputError("robot", "is needed to evaluate the dynamic model")
        fitted = robot.replace(**{k: params[k] for k in DYN_FREE if k in params})
        return predict(fitted, SteadyWindows(vl, vr, 0 * vl, 0 * vl, 0 * vl), name=model)
    raise InputError("model", "is not a calibration model", model,
                     hint="models: " + ", ".join(MODELS))


def fit_result(model, fit: RobustFit, names, units, w: SteadyWindows, *, derived=None,
            fixed=None, robust=True, info=None, robot=None, success=None,
            message=None, prediction: Prediction | None = None) -> FitResult:
    params = {k: float(v) for k, v in zip(names, fit.x)}
    unc = {k: float(math.sqrt(fit.cov[i, i])) if fit.cov[i, i] >= 0 else math.inf
           for i, k in enumerate(names)}
    for k, (val, se) in (derived or {}).items():
        params[k], unc[k] = float(val), float(se)
    params.update({k: float(v) for k, v in (fixed or {}).items()})
    inf = dict(info or {})
    held = dict(inf.pop("at_bound", None) or {})
    fixed = dict(fixed or {})
    if fit.at_bound is not None and np.any(fit.at_bound):
        # one rule for every fit (skidsteer.calibration.robust, "Bounds"): a parameter at a
        # bound of the search is reported held there, without an uncertainty
        hit = [k for k, b in zip(names, fit.at_bound) if b]
        held.update({k: {"value": params[k]} for k in hit})
        for k in hit:
            unc.pop(k, None)
            fixed[k] = params[k]
        message = (message or fit.message) + "; at a bound of the search (held): " + \
            ", ".join(hit)
    # a caller that solved the fitted model already passes its prediction (the dynamic
    # fit: warm-started steady states); else the model is evaluated here
    pred = model_twist(model, params, w.v_left, w.v_right, robot) if prediction is None \
        else prediction
    ok = fit.success if success is None else success
    return FitResult(model=model, parameters=params, uncertainty=unc, units=units,
                     fixed=fixed, prediction=pred, rmse=pred.rmse(w), n_windows=len(w),
                     n_downweighted=int(np.count_nonzero(fit.weight < 0.5)),
                     n_outliers=int(np.count_nonzero(fit.outlier)), robust=robust,
                     success=bool(ok and pred.n_failed == 0),
                     message=message or fit.message, info=inf, robot=robot, at_bound=held)


# ----- the four models ------------------------------------------------------------------
def fit_equivalent(windows: SteadyWindows, track: float | None = None, *,
                   robust: bool = True) -> FitResult:
    """Equivalent differential drive: effective track ``b_eq`` and forward gain.

    ``yaw_rate = (v_right - v_left) / b_eq`` (eq. 3.2) and
    ``v_x = forward_gain (v_left + v_right) / 2`` (eq. 1.1), fitted separately (their
    residuals are independent). ``chi = b_eq / track`` if ``track`` (m) is given.

    Parameters
    ----------
    windows : SteadyWindows (m/s, rad/s); only moving windows are used
    track : float, m, optional, the robot's geometric track
    robust : bool, False for plain least squares

    Returns
    -------
    FitResult with ``parameters`` ``b_eq`` (m), ``forward_gain`` (-), and with a track also
    ``track`` (m, given) and ``chi`` (-).
    """
    w = check_windows(windows, 2)
    b = None if track is None else check_finite("track", track, positive=True)
    d, s = w.v_right - w.v_left, (w.v_left + w.v_right) / 2
    if np.max(np.abs(d)) < 1e-3:
        raise InputError("windows", "have no turning (|v_right - v_left| < 1e-3 m/s): "
                         "b_eq cannot be fitted")
    k0 = float(d @ w.yaw_rate / (d @ d))
    b0 = 1 / k0 if k0 > 0 else (b or 1.0)
    yaw = robust_least_squares(lambda X: (w.yaw_rate - d / X[:, :1])[:, None, :], [b0],
                               bounds=([1e-3], [np.inf]), robust=robust)
    g0 = float(s @ w.v_x / (s @ s)) if s @ s > 0 else 1.0
    fwd = robust_least_squares(lambda X: (w.v_x - X[:, :1] * s)[:, None, :], [g0],
                               robust=robust)
    both = RobustFit(x=np.r_[yaw.x, fwd.x], x_ls=np.r_[yaw.x_ls, fwd.x_ls],
                     cov=np.diag([yaw.cov[0, 0], fwd.cov[0, 0]]),
                     sigma=np.r_[fwd.sigma, yaw.sigma], z=np.r_[fwd.z, yaw.z],
                     weight=np.minimum(yaw.weight, fwd.weight),
                     outlier=yaw.outlier | fwd.outlier, jac=np.zeros((0, 2)),
                     success=yaw.success and fwd.success, message=yaw.message,
                     nfev=yaw.nfev + fwd.nfev, at_bound=np.r_[yaw.at_bound, fwd.at_bound])
    derived, fixed = {}, {}
    units = {"b_eq": "m", "forward_gain": "1"}
    if b is not None:
        se_b = math.sqrt(yaw.cov[0, 0])
        derived["chi"] = (yaw.x[0] / b, se_b / b)
        fixed["track"] = b
        units.update(chi="1", track="m")
    return fit_result("equivalent", both, ["b_eq", "forward_gain"], units, w, derived=derived,
                   fixed=fixed, robust=robust)


def fit_icr(windows: SteadyWindows, track: float | None = None, *,
            robust: bool = True) -> FitResult:
    """Constant-ICR model (Mandow et al. 2007), fitted to ``v_x``, ``v_y`` and yaw rate.

    Parameters ``y_icr_left`` (> 0), ``y_icr_right`` (< 0), ``x_icr`` (m, body frame,
    relative to the measured reference point); derived ``b_icr = y_icr_left - y_icr_right``
    (m) and, with ``track`` (m), the side efficiency factors ``alpha_left = (b/2)/y_icr_left``
    and ``alpha_right = (b/2)/|y_icr_right|`` (Pentzer et al. 2014's parametrisation).
    Equations in the module docstring.
    """
    w = check_windows(windows, 3)
    b = None if track is None else check_finite("track", track, positive=True)
    meas = measured(w)
    vl, vr = w.v_left, w.v_right

    def resid(X):
        yl, yr, x = X[:, 0:1], X[:, 1:2], X[:, 2:3]
        den = yl - yr
        return meas[None] - np.stack([(yl * vr - yr * vl) / den, -x * (vr - vl) / den,
                                      (vr - vl) / den], axis=1)

    eq = fit_equivalent(w, robust=False)
    half = eq.parameters["b_eq"] / 2
    fit = robust_least_squares(resid, [half, -half, 0.0], robust=robust,
                               bounds=([1e-3, -np.inf, -np.inf], [np.inf, -1e-3, np.inf]))
    yl, yr = fit.x[0], fit.x[1]
    c = fit.cov
    derived = {"b_icr": (yl - yr, math.sqrt(max(c[0, 0] + c[1, 1] - 2 * c[0, 1], 0.0)))}
    units = {"y_icr_left": "m", "y_icr_right": "m", "x_icr": "m", "b_icr": "m"}
    fixed = {}
    if b is not None:
        derived["alpha_left"] = (b / 2 / yl, b / 2 / yl ** 2 * math.sqrt(c[0, 0]))
        derived["alpha_right"] = (b / 2 / -yr, b / 2 / yr ** 2 * math.sqrt(c[1, 1]))
        fixed["track"] = b
        units.update(alpha_left="1", alpha_right="1", track="m")
    return fit_result("icr", fit, ["y_icr_left", "y_icr_right", "x_icr"], units, w,
                   derived=derived, fixed=fixed, robust=robust)


_LINEAR_NAMES = ["vx_left", "vx_right", "vy_left", "vy_right", "yaw_left", "yaw_right"]


def fit_linear(windows: SteadyWindows, *, robust: bool = True) -> FitResult:
    """The 3 x 2 matrix ``A`` with ``[v_x, v_y, yaw_rate] = A [v_left, v_right]``.

    Each row is an independent robust linear regression (Anousaki and Kyriakopoulos 2007).
    Parameters ``vx_left, vx_right, vy_left, vy_right`` (dimensionless) and
    ``yaw_left, yaw_right`` (1/m); ``info["matrix"]`` holds ``A`` as nested lists.
    """
    w = check_windows(windows, 3)
    X = np.stack([w.v_left, w.v_right], axis=-1)              # (N, 2)
    fits = []
    for c in CHANNELS:
        y = getattr(w, c)
        x0 = np.linalg.lstsq(X, y, rcond=None)[0]
        fits.append(robust_least_squares(lambda P, y=y: (y - P @ X.T)[:, None, :], x0,
                                         robust=robust, jac=lambda _x: -X[None]))
    cov = np.zeros((6, 6))
    for i, f in enumerate(fits):
        cov[2 * i:2 * i + 2, 2 * i:2 * i + 2] = f.cov
    both = RobustFit(x=np.concatenate([f.x for f in fits]),
                     x_ls=np.concatenate([f.x_ls for f in fits]), cov=cov,
                     sigma=np.concatenate([f.sigma for f in fits]),
                     z=np.concatenate([f.z for f in fits]),
                     weight=np.min([f.weight for f in fits], axis=0),
                     outlier=np.any([f.outlier for f in fits], axis=0), jac=np.zeros((0, 6)),
                     success=all(f.success for f in fits), message=fits[0].message,
                     nfev=sum(f.nfev for f in fits),
                     at_bound=np.concatenate([f.at_bound for f in fits]))
    units = {k: ("1/m" if k.startswith("yaw") else "1") for k in _LINEAR_NAMES}
    return fit_result("linear", both, _LINEAR_NAMES, units, w, robust=robust,
                   info={"matrix": both.x.reshape(3, 2).tolist()})
