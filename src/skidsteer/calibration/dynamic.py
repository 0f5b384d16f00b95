"""Fit of the dynamic model's identifiable parameters to the steady-state map (eq. 3.1).

See :func:`fit_dynamic` and doc/calibration.md ("What the dynamic model's steady state can
identify").
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..base.errors import InputError, SupportError
from ..model.robot import Robot
from .fits import DYN_FREE as _DYN_FREE
from .fits import FitResult
from .fits import fit_result as _result
from .internal import check_windows as _check_windows, mad_sigma as _mad_sigma
from .internal import measured as _measured
from .robust import CAUCHY_SCALE, OUTLIER_Z, RobustFit, robust_least_squares
from .windows import SteadyWindows

__all__ = ["fit_dynamic", "REL_SE_LIMIT"]

#: Units of the dynamic-model parameters a steady-state fit may free.
_DYN_UNITS = {"track": "m", "wheelbase": "m", "cog_position": "1", "friction": "1",
              "slip_stiffness": "N s/m", "friction_lateral": "1",
              "slip_stiffness_lateral": "N s/m", "rolling_resistance": "1"}
#: Candidates that only the ``anisotropic`` tyre law has (doc/robots.md).
_LATERAL = ("friction_lateral", "slip_stiffness_lateral")
#: The value an unset lateral parameter takes (doc/robots.md: default friction, C).
_LATERAL_DEFAULT = {"friction_lateral": "friction", "slip_stiffness_lateral": "slip_stiffness"}
#: Parameters fitted by default.
_DYN_DEFAULT_FREE = ("wheelbase", "cog_position", "friction")
#: Parameters fitted by default for the extended physics (a robot with the
#: ``friction-ellipse`` law, e.g. with a terrain applied; issue 19): the ground's
#: longitudinal and lateral friction and its rolling resistance, the geometry held at the
#: robot's dimensions.
_DYN_EXTENDED_FREE = ("friction", "friction_lateral", "rolling_resistance")
#: Start of a freed rolling resistance when the robot has none (log coordinates need > 0).
_CRR_START = 0.02
#: Why a candidate left out of ``free`` is held.
_DYN_HELD = {
    "slip_stiffness": "held at the robot's value (a default, not a finding): it sets only the "
                      "saturation slip mu0 W / C (about 0.02 m/s, the size of wheel-speed "
                      "noise), so it barely changes the steady state; its fits have local "
                      "optima far from the truth with small local errors (coverage study, "
                      "doc/calibration.md). Free it with free=(...)",
    "track": "held at the robot's measured track (a default, not a finding): track and "
             "wheelbase both set the yaw resistance and trade off against each other; a fit "
             "of both can drift to a near-ideal drive of track b_eq with a short wheelbase. "
             "Free it with free=(...)",
}
#: Why the remaining Robot parameters are not fitted (they are kept at the robot's values).
_DYN_NOT_IDENTIFIABLE = {
    "yaw_inertia": "does not enter the steady state (eq. 3.1 has no phi'')",
    "mass": "enters the steady state only through C/M and the loads M g, which scale with "
            "it: its column of the Jacobian equals minus that of slip_stiffness",
    "gravity": "known (a constant of the site, not of the robot)",
}
#: A parameter whose relative standard error exceeds this is declared not identifiable.
REL_SE_LIMIT = 0.5


def _dyn_transform(robot: Robot, names):
    """Maps between natural parameters and unbounded fit coordinates (log, logit for p)."""
    def to_theta(vals):
        return np.array([math.log(v / (1 - v)) if k == "cog_position" else math.log(v)
                         for k, v in zip(names, vals)])

    def from_theta(th):
        th = np.atleast_2d(th)
        cols = [1 / (1 + np.exp(-th[:, i])) if k == "cog_position" else np.exp(th[:, i])
                for i, k in enumerate(names)]
        return np.stack(cols, axis=-1) if cols else np.zeros((th.shape[0], 0))

    def dnat_dtheta(vals):
        return np.array([v * (1 - v) if k == "cog_position" else v for k, v in zip(names, vals)])

    return to_theta, from_theta, dnat_dtheta


def _dyn_bounds(robot: Robot, names):
    lo, hi = [], []
    for k in names:
        v = getattr(robot, k)
        if k == "cog_position":
            lo.append(math.log(0.05 / 0.95))
            hi.append(math.log(0.95 / 0.05))
        elif k in ("track", "wheelbase"):
            lo.append(math.log(v / 5))
            hi.append(math.log(v * 5))
        elif k == "friction_lateral":       # lateral grip of real tyres can exceed 2
            lo.append(math.log(0.05))
            hi.append(math.log(5.0))
        elif k == "friction":
            lo.append(math.log(0.05))
            # the extended law separates lateral resistance, and its effective friction may
            # exceed 2 (it absorbs sinkage on soft ground); the paper's law keeps 2
            hi.append(math.log(5.0 if robot.tyre_law == "friction-ellipse" else 2.0))
        elif k == "rolling_resistance":
            lo.append(math.log(1e-4))
            hi.append(math.log(0.5))
        else:
            lo.append(math.log(v * 1e-3))
            hi.append(math.log(v * 1e3))
    return np.array(lo), np.array(hi)


def _bound_value(name: str, theta: float) -> float:
    """A bound of the search in natural units (inverse of the log / logit transform)."""
    return float(1 / (1 + math.exp(-theta)) if name == "cog_position" else math.exp(theta))


def _evaluate(model: "_DynamicModel", robust: bool) -> RobustFit:
    """The robot with nothing free (every candidate held): residual scale and weights only."""
    r = model.resid(np.zeros((1, 0)))[0]
    sigma = _mad_sigma(r, np.full(r.shape[0], 1e-9)) if robust else \
        np.maximum(np.sqrt(np.mean(r ** 2, axis=-1)), 1e-9)
    z = r / sigma[:, None]
    weight = (1 / (1 + (z / CAUCHY_SCALE) ** 2)).min(axis=0)
    return RobustFit(x=np.zeros(0), x_ls=np.zeros(0), cov=np.zeros((0, 0)), sigma=sigma, z=z,
                     weight=weight, outlier=np.any(np.abs(z) > OUTLIER_Z, axis=0),
                     jac=np.zeros((r.size, 0)), success=True,
                     message="nothing left free: every candidate held", nfev=0)


class _DynamicModel:
    """Steady-state map of ``robot`` with some parameters free, for batches of parameter
    vectors (a fleet of robots solved at once)."""

    PENALTY = 10.0   # residual, in robust sigmas, of a window whose steady state failed

    def __init__(self, robot: Robot, w: SteadyWindows, names):
        self.robot, self.w, self.names = robot, w, list(names)
        self.to_theta, self.from_theta, self.dnat = _dyn_transform(robot, names)
        self.meas = _measured(w)
        self.scale = np.maximum(np.std(self.meas, axis=-1), 1e-6)
        self.failed_evaluations = 0
        self.failed_points = 0
        self.max_iter = 60          # Newton iterations per start of the steady solver

    def solve(self, theta):
        from ..model.chassis import Chassis
        from ..solve.steady import solve_steady_state

        nat = self.from_theta(theta)
        robots, feasible = [], []
        for row in nat:
            try:
                robots.append(self.robot.replace(**dict(zip(self.names, map(float, row)))))
                feasible.append(True)
            except SupportError:
                # a trial step put the COG outside the contact points' support: that
                # trial is infeasible (penalised like a failed point), not bad input
                robots.append(self.robot)
                feasible.append(False)
        fleet = Chassis.stack([r.chassis() for r in robots])
        st = solve_steady_state(fleet, self.w.v_left[:, None], self.w.v_right[:, None],
                                max_iter=self.max_iter)
        ok = np.asarray(st.converged)
        pred = np.stack([st.V_F.T, st.V_S.T, st.yaw_rate.T], axis=1)    # (k, 3, N)
        ok = np.asarray(st.converged).T & np.asarray(feasible)[:, None]
        return pred, ok                                                  # (k, N)

    def resid(self, theta):
        pred, ok = self.solve(theta)
        bad = ~ok
        if bad.any():
            self.failed_evaluations += int(np.count_nonzero(bad.any(axis=-1)))
            self.failed_points += int(np.count_nonzero(bad))
        r = self.meas[None] - np.where(bad[:, None, :], 0.0, pred)
        penalty = self.PENALTY * self.scale[None, :, None] * np.ones_like(r)
        return np.where(bad[:, None, :], penalty, r)


def fit_dynamic(windows: SteadyWindows, robot, *, free=None, robust: bool = True,
                rel_se_limit: float = REL_SE_LIMIT) -> FitResult:
    """Fit the identifiable parameters of the dynamic model to the steady-state map.

    The steady state (eq. 3.1) depends on the geometry (track ``b``, wheelbase ``a``, COG
    position ``p``), on ``mu0`` (through the centripetal terms ``M phi' V`` against the
    friction ``mu0 M g``) and on ``C/M`` (the saturation slip ``mu0 W / C``); not on ``J``,
    and not on ``M`` apart from ``C/M``. The fit starts with ``free`` (default: wheelbase,
    cog_position, friction; the track and the slip stiffness are held at the robot's, see
    ``_DYN_HELD``) in log (logit for ``p``) coordinates, robustly. Then, repeatedly: the
    parameter with the largest relative standard error above ``rel_se_limit`` is declared
    not identifiable from this data and held at the robot's value; else a parameter that
    ran to a bound of the search (within 0.1 standard error of it) is held at the bound (the
    data bound it from one side only; :mod:`skidsteer.calibration.robust`, "Bounds"); and
    the fit is repeated, until every free parameter is determined. (A last free parameter
    is never dropped for its standard error, which then tells how well it is determined;
    at a bound it is held like any other.)

    **The extended physics** (issue 19): for a robot with the ``friction-ellipse`` law (for
    example with a terrain applied, :func:`skidsteer.model.terrain.apply_terrain`) the
    default ``free`` is ``friction``, ``friction_lateral`` and ``rolling_resistance`` (the
    geometry held at the robot's dimensions), ``friction`` may reach 5 (the paper's law: 2),
    and a freed rolling resistance starts at 0.02 if the robot has none. A fit whose
    least-squares search or steady states fail returns ``success = False`` and says why in
    ``message``.

    Parameters
    ----------
    windows : SteadyWindows; robot : Robot, preset name or TOML path (start and fixed values)
    free : sequence of parameter names, optional
    robust : bool;  rel_se_limit : float (dimensionless)

    Returns
    -------
    FitResult with the free parameters (units ``_DYN_UNITS``) and, in ``info``:
    ``identifiable`` (name -> bool), ``reasons`` (name -> why not), ``singular_values``
    (of the standardised Jacobian in log coordinates, all candidates, at the start),
    ``relative_se`` (at the first fit), ``failed_evaluations``.
    """
    rob = Robot.load(robot)
    w = _check_windows(windows, 6)
    default_free = _DYN_EXTENDED_FREE if rob.tyre_law == "friction-ellipse" else \
        _DYN_DEFAULT_FREE
    names = list(default_free if free is None else free)
    if rob.tyre_law != "coulomb":   # a free lateral value unset: start at its default
        rob = rob.replace(**{k: getattr(rob, _LATERAL_DEFAULT[k]) for k in _LATERAL
                             if k in names and getattr(rob, k) is None})
    if "rolling_resistance" in names and rob.rolling_resistance <= 0:
        rob = rob.replace(rolling_resistance=_CRR_START)
    for k in names:
        if k not in _DYN_FREE:
            raise InputError("free", "is not a dynamic-model parameter the steady state can "
                             "identify", k, hint="choose from " + ", ".join(_DYN_FREE))
        if k in _LATERAL and rob.tyre_law == "coulomb":
            raise InputError("free", f"{k} is a parameter of the 'anisotropic' and "
                             "'janosi-hanamoto' tyre laws only; the robot's tyre_law is "
                             "'coulomb' (set tyre_law = 'anisotropic' in its robot file)", k)
    if not names:
        raise InputError("free", "must name at least one parameter", names)
    reasons = dict(_DYN_NOT_IDENTIFIABLE)
    for k in _DYN_FREE:
        if k in _LATERAL and rob.tyre_law == "coulomb":
            reasons[k] = f"not a parameter of the robot's tyre law '{rob.tyre_law}'"
        elif k not in names:
            reasons[k] = _DYN_HELD.get(k, "held at the robot's value (not in free)")
    w_all = w
    start = _DynamicModel(rob, w, names)
    theta0 = start.to_theta([getattr(rob, k) for k in names])
    _, ok0 = start.solve(theta0[None])
    n_start_failed = int(np.count_nonzero(~ok0[0]))
    if n_start_failed:
        # windows whose steady state fails at the start are left out of the fit (reported)
        w = w.subset(ok0[0])
        if len(w) < 6:
            raise InputError("windows", "have too few windows where the steady state of the "
                             "starting robot converges", len(w))
        start = _DynamicModel(rob, w, names)
    # sensitivities of the candidates at the start, in log coordinates and robust sigmas
    r0 = start.resid(theta0[None])[0]
    sig0 = _mad_sigma(r0, np.full(3, 1e-9))
    h = 1e-4
    steps = np.diag(np.full(len(names), h))
    jac0 = (start.resid(theta0 + steps) - start.resid(theta0 - steps)) / (2 * h)
    J0 = (np.moveaxis(jac0, 0, -1) / sig0[:, None, None]).reshape(-1, len(names))
    _, sv, vt = np.linalg.svd(J0, full_matrices=False)
    weakest = {k: float(v) for k, v in zip(names, vt[-1])}
    first_rel: dict[str, float] = {}
    history = []
    at_bounds: dict[str, dict] = {}
    base = rob
    while True:
        model = _DynamicModel(base, w, names)
        th0 = model.to_theta([getattr(rob, k) for k in names])
        lo, hi = _dyn_bounds(rob, names)

        def jac(th, model=model):
            hh = 1e-5
            X = np.concatenate([th + np.diag(np.full(th.size, hh)),
                                th - np.diag(np.full(th.size, hh))])
            rr = model.resid(X)
            return np.moveaxis((rr[:th.size] - rr[th.size:]) / (2 * hh), 0, -1)

        fit = robust_least_squares(model.resid, th0, bounds=(lo, hi), robust=robust, jac=jac)
        vals = model.from_theta(fit.x)[0]
        se_theta = np.sqrt(np.maximum(np.diag(fit.cov), 0.0))
        rel = se_theta * model.dnat(vals) / np.abs(vals)
        rel = np.where(np.isfinite(rel), rel, np.inf)
        if not first_rel:
            first_rel = {k: float(v) for k, v in zip(names, rel)}
        at_bound = np.asarray(fit.at_bound, dtype=bool)
        history.append({"free": list(names), "values": vals.tolist(),
                        "relative_se": rel.tolist(), "at_bound": at_bound.tolist()})
        worst = int(np.argmax(rel))
        if rel[worst] > rel_se_limit and len(names) > 1:
            reasons[names[worst]] = (f"relative standard error {rel[worst]:.3g} > "
                                     f"{rel_se_limit:g} with {', '.join(names)} free: the "
                                     "data cannot tell it from the other parameters; held "
                                     "at the robot's value")
            names.pop(worst)
            continue
        if at_bound.any():
            # one rule for every fit (skidsteer.calibration.robust, "Bounds"): held at the
            # bound, no uncertainty, the others refitted
            i = int(np.argmax(at_bound))
            upper = (hi[i] - fit.x[i]) <= (fit.x[i] - lo[i])
            side = "upper" if upper else "lower"
            value = _bound_value(names[i], hi[i] if upper else lo[i])
            reasons[names[i]] = (f"ran to the {side} bound {value:.4g} of the search "
                                 f"(estimate {vals[i]:.6g}, within 0.1 standard error of it): "
                                 "the data bound it only from one side; held there")
            at_bounds[names[i]] = {"value": value, "bound": side, "estimate": float(vals[i])}
            base = base.replace(**{names[i]: value})
            names.pop(i)
            if not names:
                fit, vals = _evaluate(model.__class__(base, w, []), robust), np.zeros(0)
                break
            continue
        break
    # uncertainties in natural units (delta method through the transform)
    if names:
        g = model.dnat(vals)
        cov_nat = fit.cov * np.outer(g, g)
        fixed_fit = RobustFit(x=vals, x_ls=model.from_theta(fit.x_ls)[0], cov=cov_nat,
                              sigma=fit.sigma, z=fit.z, weight=fit.weight, outlier=fit.outlier,
                              jac=fit.jac, success=fit.success, message=fit.message,
                              nfev=fit.nfev)
    else:
        fixed_fit = fit
    identifiable = {k: k in names for k in list(_DYN_FREE) + list(_DYN_NOT_IDENTIFIABLE)}
    fixed = {k: float(getattr(base, k)) for k in identifiable
             if not identifiable[k] and getattr(base, k, None) is not None}
    units = {k: _DYN_UNITS[k] for k in names}
    units.update({k: _DYN_UNITS.get(k, {"mass": "kg", "yaw_inertia": "kg m^2",
                                        "gravity": "m/s^2"}.get(k, "")) for k in fixed})
    final_rel = rel.tolist()
    info = {"identifiable": identifiable,
            "reasons": {k: v for k, v in reasons.items() if not identifiable.get(k, False)},
            "candidates": list(default_free if free is None else free),
            "singular_values": sv.tolist(),
            "weakest_direction": weakest,
            "relative_se_first_fit": first_rel,
            "relative_se": dict(zip(names, final_rel)),
            "history": history,
            "at_bound": at_bounds,
            "failed_evaluations": model.failed_evaluations,
            "failed_points": model.failed_points,
            "not_converged_at_start": n_start_failed}
    res = _result("dynamic", fixed_fit, names, units, w_all, fixed=fixed, robust=robust,
                  info=info, robot=base)
    if not fixed_fit.success:
        return dataclasses.replace(res, success=False,
                                   message="the least-squares search did not converge: "
                                   + str(fixed_fit.message))
    if res.prediction.n_failed or n_start_failed:
        return dataclasses.replace(
            res, success=False,
            message=f"steady state did not converge at {n_start_failed} windows at the start "
                    f"(left out of the fit) and at {res.prediction.n_failed} at the fit")
    return res
