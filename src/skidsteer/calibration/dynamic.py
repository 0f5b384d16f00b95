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
#: Cochran's Q quantile above which the dynamic fit's drift and model-form terms apply.
HETEROGENEITY_LEVEL = 0.9
#: Share of the model-form term kept in the dynamic fit's uncertainties. The whole term
#: (b_eq keeps half, ``calibrate.MODEL_FORM_SHARE``): here it applies only where the
#: curvature bins differ beyond chance (:data:`HETEROGENEITY_LEVEL`), which removes the
#: chance part that halving compensates for b_eq.
MODEL_FORM_SHARE = 1.0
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


#: Newton iterations of the warm-started steady solve of the dynamic fit, and its tolerance
#: on the residuals of eq. 3.1 scaled by the weight M g (forces) and M g L (moment).
_WARM_ITER, _WARM_TOL = 30, 1e-11
#: Scaled residual at which the search accepts a warm-started steady state (a force error
#: of 1e-8 M g moves the twist by about 1e-8 M g / C, some 1e-9 m/s, far below the data's
#: noise of about 1e-2; a kink of the tyre law can stall Newton just above 1e-11). The
#: fit's final prediction solves every window to the steady solver's own tolerance.
_SEARCH_TOL = 1e-8


def _scaler(chassis):
    """The scaled residual of eq. 3.1 of one robot: forces over ``M g``, moment over
    ``M g L`` (``L`` the RMS contact-point radius), max-norm (dimensionless)."""
    weight = float(np.asarray(chassis.load).sum())
    arm = float(np.sqrt(np.mean(chassis.x ** 2 + chassis.y ** 2)))

    def scaled(R):
        return np.maximum(np.maximum(np.abs(R[..., 0]), np.abs(R[..., 1])) / weight,
                          np.abs(R[..., 2]) / (weight * arm))
    return scaled


def _compiled_newton(chassis, q, v1, v2):
    """The compiled engine's damped Newton (:func:`skidsteer.solve.backend.newton_numba`)
    from the starts ``q`` (n, 3), for :func:`_warm_newton` to check and finish.

    Returns the engine's roots where it converged to :data:`_WARM_TOL` (in the scales of
    :func:`_scaler`, which are the engine's), ``q`` itself elsewhere, without numba, and
    for the paper's law: there the numpy Jacobian is cheap and loading the engine (about
    1 s of CPU in a fresh process) would cost a small fit more than it saves; the tyre
    laws' numpy Jacobian costs about 0.4 ms a call. Only a faster path to the same roots:
    :func:`_warm_newton` evaluates every point with the numpy reference afterwards and
    iterates on those still above its tolerance.
    """
    from ..solve.backend import newton_numba, numba_available

    n = q.shape[0]
    if n == 0 or chassis.is_coulomb or chassis.batch_shape != () or not numba_available():
        return q
    vl = np.array(v1, dtype=float, order="C").reshape(n)
    vr = np.array(v2, dtype=float, order="C").reshape(n)
    out, _its, flags, _counts = newton_numba(chassis, (n,), vl, vr,
                                             np.ascontiguousarray(q), 1, n, _WARM_TOL,
                                             _WARM_ITER)
    ok = flags[0] & np.isfinite(out[:3]).all(axis=0)
    return np.where(ok[:, None], out[:3].T, q)


def _warm_newton(chassis, q, v1, v2):
    """Newton on eq. 3.1 from a nearby steady state (the dynamic fit's warm start).

    One robot ``chassis``, ``q`` (n, 3) starts, ``v1, v2`` (n,) m/s. The compiled engine
    goes first (:func:`_compiled_newton`); then, on the numpy reference, full Newton steps,
    halved (up to 20 times) where the scaled residual does not fall; each iteration and
    each halving evaluates only the points still working. Returns ``(q, res)`` with the
    scaled residual ``res`` (n,); the caller decides what converged.
    """
    from ..solve.equations import steady_jacobian

    scaled = _scaler(chassis)
    q = _compiled_newton(chassis, np.array(q, dtype=float), v1, v2)
    R, J = steady_jacobian(chassis, q[:, 0], q[:, 1], q[:, 2], v1, v2)
    res = scaled(R)
    alive = np.isfinite(res)
    for _ in range(_WARM_ITER):
        w = np.flatnonzero(alive & ~(res <= _WARM_TOL))
        if w.size == 0:
            break
        Jw = J[w]
        det = np.linalg.det(Jw)
        good = np.isfinite(det) & (np.abs(det) > 0)
        Js = np.where(good[:, None, None], Jw, np.eye(3))
        step = -np.linalg.solve(Js, np.where(good[:, None], R[w], 0.0)[..., None])[..., 0]
        alive[w[~good]] = False
        alpha = np.ones(w.size)
        todo = np.flatnonzero(good)
        for _h in range(20):
            if todo.size == 0:
                break
            pts = w[todo]
            qt = q[pts] + alpha[todo, None] * step[todo]
            Rt, Jt = steady_jacobian(chassis, qt[:, 0], qt[:, 1], qt[:, 2], v1[pts], v2[pts])
            rt = scaled(Rt)
            acc = np.isfinite(rt) & (rt < res[pts])
            pa = pts[acc]
            q[pa], R[pa], J[pa], res[pa] = qt[acc], Rt[acc], Jt[acc], rt[acc]
            todo = todo[~acc]
            alpha[todo] *= 0.5
        alive[w[todo]] = False          # no descent along the Newton step: stalled
    return q, res



#: Pseudo-time steps of the dynamic fit's warm pseudo-transient continuation.
_PTC_ITER = 150


def _warm_ptc(chassis, q, v1, v2):
    """Pseudo-transient continuation on eq. 3.1 from nearby steady states, for the points
    :func:`_warm_newton` misses (a kink of the tyre law can stall Newton's line search).

    One robot ``chassis``; ``q`` (n, 3) starts, ``v1, v2`` (n,) m/s. The linearly implicit
    Euler step ``(D/h - dR/dq) dq = R`` with ``D = diag(M, M, J)`` follows the damped
    dynamics (eq. 2.7) for a small pseudo-time step ``h`` and is Newton's for a large one:
    ``h`` starts at a tenth of the time the friction force takes to change the speed by the
    largest side speed, grows by the ratio of successive residuals (1.25x to 4x) after an
    accepted step and shrinks 4x after a rejected one (as
    :func:`skidsteer.solve.steady.solve_steady_state`'s last fallback, but from the warm
    start and with :data:`_PTC_ITER` steps). Returns ``(q, res)`` (scaled residual)."""
    from ..solve.equations import steady_jacobian

    scaled = _scaler(chassis)
    q = np.array(q, dtype=float)
    m, jz = float(chassis.mass), float(chassis.yaw_inertia)
    mu_g = float((chassis.friction * chassis.load).sum()) / m
    h = 0.1 * np.maximum(np.maximum(np.abs(v1), np.abs(v2)), 1e-3) / mu_g
    R, J = steady_jacobian(chassis, q[:, 0], q[:, 1], q[:, 2], v1, v2)
    res = scaled(R)
    D = np.diag([m, m, jz])
    for _ in range(_PTC_ITER):
        work = ~(res <= _WARM_TOL) & np.isfinite(res)
        if not work.any():
            break
        A = D[None] / h[:, None, None] - J
        good = work & np.isfinite(np.linalg.det(A))
        A = np.where(good[:, None, None], A, np.eye(3))
        step = np.linalg.solve(A, np.where(good[:, None], R, 0.0)[..., None])[..., 0]
        qt = q + step
        Rt, Jt = steady_jacobian(chassis, qt[:, 0], qt[:, 1], qt[:, 2], v1, v2)
        rt = scaled(Rt)
        acc = good & np.isfinite(rt) & (rt <= 2 * res)
        grow = np.clip(res / np.where(rt > 0, rt, 1e-300), 1.25, 4.0)
        h = np.where(acc, h * grow, np.where(work, 0.25 * h, h))
        q = np.where(acc[:, None], qt, q)
        R = np.where(acc[:, None], Rt, R)
        J = np.where(acc[:, None, None], Jt, J)
        res = np.where(acc, rt, res)
    return q, res



class _DynamicModel:
    """Steady-state map of ``robot`` with some parameters free, for batches of parameter
    vectors (a fleet of robots solved at once).

    Speed (issue 19 item 5): each solve starts Newton from the last converged steady state
    of each window (the parameters move little between the optimiser's evaluations, so a
    few iterations suffice and the solver's slow fallbacks are rarely needed; a point that
    fails from there is tried from the solver's own starts), the last solve is remembered
    (the optimiser asks for the residuals and the Jacobian at the same parameters), and
    :meth:`jac` differentiates the steady state implicitly instead of solving it again at
    perturbed parameters.
    """

    PENALTY = 10.0   # residual, in robust sigmas, of a window whose steady state failed

    def __init__(self, robot: Robot, w: SteadyWindows, names):
        self.robot, self.w, self.names = robot, w, list(names)
        self.to_theta, self.from_theta, self.dnat = _dyn_transform(robot, names)
        self.meas = _measured(w)
        self.scale = np.maximum(np.std(self.meas, axis=-1), 1e-6)
        self.failed_evaluations = 0
        self.failed_points = 0
        self.max_iter = 60          # Newton iterations per start of the steady solver
        # (3, N) last converged steady state of each window
        self.guess: np.ndarray | None = None
        # (theta bytes, pred, ok, robots) of the last solve
        self._last: tuple | None = None
        # (theta, dq/dtheta (3, N, p)) of the last Jacobian
        self._tangent: tuple[np.ndarray, np.ndarray] | None = None
        # parameters at which every window of guess converged
        self._theta_guess: np.ndarray | None = None

    def _robots(self, nat):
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
        return robots, feasible

    def solve(self, theta):
        from ..model.chassis import Chassis
        from ..solve.steady import initial_guess, solve_steady_state

        theta = np.atleast_2d(np.asarray(theta, dtype=float))
        key = theta.tobytes()
        if self._last is not None and self._last[0] == key:
            return self._last[1], self._last[2]
        robots, feasible = self._robots(self.from_theta(theta))
        k, n = theta.shape[0], len(self.w)
        fleet = Chassis.stack([r.chassis() for r in robots])
        pred = np.full((k, 3, n), np.nan)
        ok = np.zeros((k, n), dtype=bool)
        one = robots[0].chassis() if k == 1 else None
        if self.guess is not None and k == 1:
            starts = [self.guess]
            if self._tangent is not None:
                # first-order prediction of the steady state at the new parameters
                th, dq = self._tangent
                step = dq @ (theta[0] - th)
                starts.insert(0, np.where(np.isfinite(step), self.guess + step, self.guess))
            for g in starts:
                idx = np.flatnonzero(~ok[0])
                q, r = _warm_newton(one, g[:, idx].T, self.w.v_left[idx], self.w.v_right[idx])
                conv = r <= _SEARCH_TOL
                pred[0][:, idx[conv]] = q[conv].T
                ok[0, idx[conv]] = True
                if ok.all():
                    break
        if k == 1 and self.guess is not None and self._theta_guess is not None \
                and not ok.all():
            # continuation in the parameters for the points missed: from the last converged
            # states, through the midpoints of the parameter step
            miss = np.flatnonzero(~ok[0])
            q_c, ok_c = self._continue(theta[0], miss)
            pred[0][:, miss] = np.where(ok_c[None], q_c, pred[0][:, miss])
            ok[0, miss] = ok_c
        if k == 1 and self.guess is not None:
            # the windows warm Newton missed: pseudo-transient continuation from their last
            # steady states. A window none of the warm solves converges is penalised at
            # this trial (PENALTY) and tried again at the next: the steady solver's slow
            # fallbacks (seconds a point) are left to the first solve and to the fit's
            # final prediction, which solves every window to the solver's own tolerance
            todo = np.flatnonzero(~ok[0])
            if todo.size:
                q_p, r_p = _warm_ptc(one, self.guess[:, todo].T, self.w.v_left[todo],
                                     self.w.v_right[todo])
                ok_p = r_p <= _SEARCH_TOL
                pred[0][:, todo] = np.where(ok_p[None], q_p.T, pred[0][:, todo])
                ok[0, todo] = ok_p
        elif not ok.all():
            # the first solve (or a fleet): the steady solver with its own starts and
            # fallbacks
            st = solve_steady_state(fleet, self.w.v_left[:, None], self.w.v_right[:, None],
                                    max_iter=self.max_iter)
            full = np.stack([st.V_F.T, st.V_S.T, st.yaw_rate.T], axis=1)    # (k, 3, N)
            pred = np.where(ok[:, None, :], pred, full)
            ok = ok | np.asarray(st.converged).T
        ok = ok & np.asarray(feasible)[:, None]
        if k == 1:
            if self.guess is None:
                ig = initial_guess(robots[0].chassis(), self.w.v_left, self.w.v_right)
                self.guess = np.array(np.moveaxis(ig, -1, 0), dtype=float)
            self.guess = np.where(ok[0][None], np.nan_to_num(pred[0]), self.guess)
            if ok[0].all():
                self._theta_guess = theta[0].copy()
            self._last = (key, pred, ok, robots)
        return pred, ok                                                  # (k, N)

    def _continue(self, theta, idx, depth: int = 4):
        """Steady states of windows ``idx`` at ``theta`` by continuation from
        ``_theta_guess`` (where ``guess`` holds them): ``2**depth`` equal parameter steps,
        each solved by :func:`_warm_newton` from the last. Returns ``(q (3, n), ok (n,))``."""
        th0, guess = self._theta_guess, self.guess
        if th0 is None or guess is None:            # nothing solved yet to continue from
            return np.full((3, idx.size), np.nan), np.zeros(idx.size, dtype=bool)
        q = guess[:, idx].T                                              # (n, 3)
        vl, vr = self.w.v_left[idx], self.w.v_right[idx]
        ok = np.ones(idx.size, dtype=bool)
        steps = 2 ** depth
        for j in range(1, steps + 1):
            th = th0 + (theta - th0) * j / steps
            robots, feasible = self._robots(self.from_theta(th[None]))
            if not feasible[0]:
                return q.T, np.zeros(idx.size, dtype=bool)
            qn, r = _warm_newton(robots[0].chassis(), q, vl, vr)
            conv = r <= _SEARCH_TOL
            ok &= conv
            q = np.where(conv[:, None], qn, q)
        return q.T, ok

    def resid(self, theta):
        pred, ok = self.solve(theta)
        bad = ~ok
        if bad.any():
            self.failed_evaluations += int(np.count_nonzero(bad.any(axis=-1)))
            self.failed_points += int(np.count_nonzero(bad))
        r = self.meas[None] - np.where(bad[:, None, :], 0.0, pred)
        penalty = self.PENALTY * self.scale[None, :, None] * np.ones_like(r)
        return np.where(bad[:, None, :], penalty, r)

    def jac(self, theta, h: float = 1e-6):
        """Jacobian (3, N, p) of :meth:`resid` at ``theta`` (p,), by the implicit function
        theorem on eq. 3.1: at a steady state ``q`` (``R(q, theta) = 0``),
        ``dq/dtheta = -(dR/dq)^-1 dR/dtheta``; ``dR/dq`` is the solver's exact Jacobian
        (:func:`skidsteer.solve.equations.steady_jacobian`) and ``dR/dtheta`` a central
        difference of the residuals at the fixed ``q`` (no steady solve). A window whose
        steady state failed carries a constant penalty (derivative 0)."""
        from ..model.chassis import Chassis
        from ..solve.equations import steady_jacobian

        theta = np.asarray(theta, dtype=float)
        p = theta.size
        pred, ok = self.solve(theta[None])
        ok = ok[0]
        q = np.where(ok[None], pred[0], 0.0)                    # (3, N)
        vl, vr = self.w.v_left, self.w.v_right
        robot = self._last[3][0] if self._last is not None and \
            self._last[0] == theta[None].tobytes() else self._robots(self.from_theta(theta))[0][0]
        _, J = steady_jacobian(robot.chassis(), q[0], q[1], q[2], vl, vr)     # (N, 3, 3)
        X = np.concatenate([theta + np.diag(np.full(p, h)), theta - np.diag(np.full(p, h))])
        robots, feasible = self._robots(self.from_theta(X))
        fleet = Chassis.stack([r.chassis() for r in robots])
        R, _ = steady_jacobian(fleet, q[0][:, None], q[1][:, None], q[2][:, None],
                               vl[:, None], vr[:, None])                      # (N, 2p, 3)
        dR = (R[:, :p] - R[:, p:]) / (2 * h)                                  # (N, p, 3)
        good = ok & np.all(feasible) & np.all(np.isfinite(dR), axis=(1, 2))
        Jg = np.where(good[:, None, None], J, np.eye(3))
        dq = -np.linalg.solve(Jg, np.moveaxis(dR, 1, 2))                     # (N, 3, p)
        dq = np.where(good[:, None, None] & np.isfinite(dq), dq, 0.0)
        self._tangent = (theta.copy(), np.moveaxis(dq, 0, 1))
        return -np.moveaxis(dq, 0, 1)                                          # (3, N, p)


def _block_spread(z, J, wt, g_nat, groups) -> np.ndarray:
    """DerSimonian-Laird inflation (natural units, one per parameter) between the one-step
    estimates of the window ``groups`` (see :func:`_drift_parts`)."""
    from .internal import model_form

    p = J.shape[-1]
    est: list[list[dict]] = [[] for _ in range(p)]
    for idx in groups:
        Jg = J[:, idx].reshape(-1, p)
        wg, zg = wt[:, idx].ravel(), z[:, idx].ravel()
        A = Jg.T @ (wg[:, None] * Jg)
        w_, v_ = np.linalg.eigh(0.5 * (A + A.T))
        if w_.size == 0 or len(zg) <= p or w_.min() <= 1e-9 * max(w_.max(), 1e-300):
            continue                    # a group that does not determine every parameter
        Ainv = (v_ / w_) @ v_.T
        step = -Ainv @ (Jg.T @ (wg * zg))
        infl = Jg * (wg * zg)[:, None]
        cov = Ainv @ (infl.T @ infl) @ Ainv * len(zg) / (len(zg) - p)
        for i in range(p):
            est[i].append({"b_eq": float(g_nat[i] * step[i]),
                           "b_eq_sigma": float(abs(g_nat[i]) * math.sqrt(max(cov[i, i], 0)))})
    from scipy.stats import chi2


    out = np.zeros(p)
    for i, e in enumerate(est):
        if len(e) < 2:
            continue
        b = np.array([x["b_eq"] for x in e])
        s2 = np.array([x["b_eq_sigma"] for x in e]) ** 2
        ok = s2 > 0
        if np.count_nonzero(ok) < 2:
            continue
        wt_ = 1 / s2[ok]
        q = float(np.sum(wt_ * (b[ok] - np.sum(wt_ * b[ok]) / wt_.sum()) ** 2))
        # the random effect only where the groups differ beyond chance (Cochran's Q above
        # its 90 % point): with few groups the DerSimonian-Laird estimate is positive by
        # chance alone (without the gate, half-vs-half coverage of simulated logs was 83 %)
        if q > chi2.ppf(HETEROGENEITY_LEVEL, np.count_nonzero(ok) - 1):
            out[i] = model_form(e)[1]
    return out


def _drift_parts(fit: RobustFit, g_nat: np.ndarray, names, w: SteadyWindows) -> dict:
    """The terms the dynamic fit adds to each fitted parameter's sampling error, as for
    b_eq (:func:`skidsteer.calibration.calibrate.calibrate`, which keeps half the model-form
    term): ``sigma = sqrt(sampling^2 +
    max(drift, model_form)^2)`` (:data:`MODEL_FORM_SHARE`), each term only where the
    groups differ beyond chance (Cochran's Q above its :data:`HETEROGENEITY_LEVEL` point). ``drift`` is the DerSimonian-Laird random-effects inflation
    between :data:`~skidsteer.calibration.adequacy.DRIFT_BLOCKS` contiguous time blocks of
    the windows (:func:`~skidsteer.calibration.adequacy.drift_sigma`), ``model_form`` the
    same between the curvature-ratio bins :data:`~skidsteer.calibration.adequacy.K_EDGES`
    (what the estimate owes to the mix of manoeuvres). A group's estimate is the one
    Gauss-Newton step of the robust (Cauchy-weighted) fit from the whole fit's estimate on
    that group's residuals alone, ``theta_g = theta - (J_g' W_g J_g)^-1 J_g' W_g z_g``
    (``z`` standardised residuals, ``J`` their Jacobian, ``W`` the Cauchy weights), with
    its sandwich standard error: the group's influence, so no steady state is solved
    again. Half-vs-half differences of the shipped DRIVE sets (both halves fitted from the
    preset, and from the preset with its terrain) fell within one sigma in 39 % of the
    cases without these terms (median |z| 1.47), in 67 % with them (median |z| 0.77); on
    simulated logs (:mod:`~skidsteer.calibration.synthetic`, 8 seeds of 30 robots,
    ``benchmarks/calibration.py --dynamic``) 68 % of the intervals hold the true
    parameters and 68 % of the half-vs-half differences fall within one sigma (64 % and
    64 % without the terms; one seed alone ranges 59-78 %).

    Returns name -> ``{"sampling", "drift", "model_form", "added"}`` (natural units)."""
    from .adequacy import DRIFT_BLOCKS, K_EDGES, MIN_BIN, curvature_ratio

    z = np.asarray(fit.z)
    n_ch, n = z.shape
    p = len(names)
    if np.asarray(fit.jac).size != n_ch * n * p:
        return {}
    J = np.asarray(fit.jac).reshape(n_ch, n, p)
    wt = 1 / (1 + (z / CAUCHY_SCALE) ** 2)
    se = np.sqrt(np.maximum(np.diag(fit.cov), 0.0)) * np.abs(g_nat)
    g = min(DRIFT_BLOCKS, n // MIN_BIN)
    drift = _block_spread(z, J, wt, g_nat, np.array_split(np.arange(n), g)) if g >= 2 \
        else np.zeros(p)
    k = curvature_ratio(w)
    bins = [np.flatnonzero((k >= lo) & (k < hi)) for lo, hi in zip(K_EDGES[:-1], K_EDGES[1:])]
    bins = [b for b in bins if b.size >= MIN_BIN]
    mf = _block_spread(z, J, wt, g_nat, bins) if len(bins) >= 2 else np.zeros(p)
    add = np.maximum(drift, MODEL_FORM_SHARE * mf)
    return {nm: {"sampling": float(se[i]), "drift": float(drift[i]),
                 "model_form": float(mf[i]), "added": float(add[i])}
            for i, nm in enumerate(names)}


#: Friction values of the profile over friction of the extended fit (the search's range,
#: a factor 1.93 apart; :func:`_friction_profile`).
PROFILE_FRICTION = tuple(float(x) for x in np.geomspace(0.05, 5.0, 8))
#: Cost (Cauchy, in the fit's robust sigmas) by which a profile point must beat the fit
#: for the fit to restart from it: a better basin, not rounding.
_RESTART_GAIN = 0.5
#: Ratio of the profile jackknife's standard error to the local one above which the
#: jackknife replaces it and the parameter is declared not identifiable (parts of the data
#: prefer different minima). Below it the jackknife is not used: on simulated logs with one
#: minimum it exceeded the local error by chance and by the profile's coarse grid (nodes a
#: factor 1.93 apart) in 42 % of the parameters (median 1.35 x), and the intervals
#: over-covered (halves 77 %, median |z| 0.44; doc/calibration.md).
JACKKNIFE_RATIO = 2.0
#: Least-squares evaluations per profile point.
_PROFILE_NFEV = 12
#: Rise of the cost (Cauchy, robust sigmas) above the fit's at which the profile stops
#: walking in that direction (the one-sigma levels are of order 1).
_PROFILE_STOP = 60.0


def _cauchy_cost(r: np.ndarray, sigma: np.ndarray) -> float:
    """The robust fit's Cauchy cost ``sum c^2/2 log(1 + (r / (sigma c))^2)`` of raw
    residuals ``r`` (C, N) standardised by ``sigma`` (C,) (scipy's ``loss="cauchy"``)."""
    u = r / (sigma[:, None] * CAUCHY_SCALE)
    return float(0.5 * CAUCHY_SCALE ** 2 * np.sum(np.log1p(u * u)))


def _fit_cost(fit: RobustFit, sigma: np.ndarray) -> float:
    """Cauchy cost of a fit's residuals at its estimate, standardised by ``sigma``."""
    return _cauchy_cost(np.asarray(fit.z) * np.asarray(fit.sigma)[:, None], sigma)


def _friction_profile(rob: Robot, w: SteadyWindows, names, start: "_DynamicModel",
                      sigma: np.ndarray) -> dict:
    """The fit's cost over friction: at each :data:`PROFILE_FRICTION` value friction is
    held and the other free parameters fitted (Cauchy loss at the fixed robust scale
    ``sigma``, bounded as the fit), walking outwards from the robot's friction, each point
    started from its neighbour's parameters and steady states.

    Returns ``friction`` (G,), ``others`` (names), ``values`` (G, p-1) natural units,
    ``resid`` (G, C, N) raw residuals, ``cost`` (G,), ``sigma``, ``failed_points`` (G,)
    and ``bounds`` (the others' search bounds in fit coordinates)."""
    from scipy.optimize import least_squares

    others = [k for k in names if k != "friction"]
    grid = np.array(PROFILE_FRICTION)
    lo, hi = _dyn_bounds(rob, names)
    jf = names.index("friction")
    keep = np.array([k != "friction" for k in names])
    n_ch = 3
    values = np.full((grid.size, len(others)), np.nan)
    resid = np.full((grid.size, n_ch, len(w)), np.nan)
    failed = np.zeros(grid.size, dtype=int)
    # one model for the whole profile: its steady states, continuation in the parameters
    # and record of hopeless windows carry from one point to the next
    model = _DynamicModel(rob, w, names)
    model.guess = start.guess
    model._theta_guess = start._theta_guess
    i0 = int(np.argmin(np.abs(np.log(grid / rob.friction))))
    theta_rob = model.to_theta([getattr(rob, k) for k in names])
    cost_rob = _cauchy_cost(model.resid(theta_rob[None])[0], sigma)
    for walk in (range(i0, grid.size), range(i0 - 1, -1, -1)):
        x_prev = theta_rob[keep]
        model._theta_guess = theta_rob.copy()
        model.guess = start.guess
        for gi in walk:
            tf = math.log(grid[gi])

            def full(th, tf=tf):
                return np.insert(th, jf, tf)

            def fun(th):
                return (model.resid(full(th)[None])[0] / sigma[:, None]).ravel()

            def fjac(th):
                return (model.jac(full(th))[..., keep] / sigma[:, None, None]).reshape(
                    -1, th.size)

            sol = least_squares(fun, np.clip(x_prev, lo[keep], hi[keep]), jac=fjac,
                                bounds=(lo[keep], hi[keep]), loss="cauchy",
                                f_scale=CAUCHY_SCALE, x_scale="jac", method="trf",
                                max_nfev=_PROFILE_NFEV)
            x_prev = sol.x
            th = full(sol.x)
            values[gi] = model.from_theta(th)[0][keep]
            r = model.resid(th[None])[0]
            resid[gi] = r
            failed[gi] = int(np.count_nonzero(~model.solve(th[None])[1][0]))
            if _cauchy_cost(r, sigma) > cost_rob + _PROFILE_STOP:
                break               # far up the valley's wall: no basin beyond is sought
    cost = np.array([_cauchy_cost(r, sigma) if np.all(np.isfinite(r)) else np.nan
                     for r in resid])
    return {"friction": grid, "others": others, "values": values, "resid": resid,
            "cost": cost, "sigma": sigma, "failed_points": failed,
            "bounds": (lo[keep], hi[keep])}


def _valley(profile: dict, fit: RobustFit, names, vals, unc: dict,
            corner: bool = False) -> dict | None:
    """The one-sigma region of friction from the profile, where it is wider than the local
    interval (a flat valley or several near-equal minima).

    The level is the profile's quadratic one scaled to the fit's whole uncertainty: at
    ``sigma`` (sampling, drift and model form, log coordinates) from the estimate a
    quadratic profile rises by ``T = sigma^2 / (2 [H^-1]_ff)``, ``H = J' diag(psi') J`` the
    Cauchy cost's Gauss-Newton Hessian at the fit. Every profile point whose cost (at the
    fit's robust scale) is within ``T`` of the fit's lies in the region, which ends where
    the profile crosses ``T`` (linear between points) or at a bound of the search. If a
    point farther than 1.5 sigma from the estimate lies in it, returns the interval
    ``(lo, hi)`` of friction, the half-span of each free parameter over the region, and
    whether it reaches a bound; else None (the local interval holds).

    ``corner``: the fit holds a parameter at a bound of the search (the data push it out of
    the physical range, so the box, not the data, sets the minimum and the local interval
    is conditional on the bound). The region is then the profile points inside the search
    (no parameter at a bound) whose cost is within ``T`` of the best of them, joined to the
    fit's estimate: what the data support within the range, next to where the box stops
    them."""
    i = names.index("friction")
    z = np.asarray(fit.z).ravel()
    J = np.asarray(fit.jac)
    u2 = (z / CAUCHY_SCALE) ** 2
    H = J.T @ (((1 - u2) / (1 + u2) ** 2)[:, None] * J)
    if not np.all(np.linalg.eigvalsh(0.5 * (H + H.T)) > 0):
        H = J.T @ ((1 / (1 + u2))[:, None] * J)
    try:
        var_h = float(np.linalg.inv(H)[i, i])
    except np.linalg.LinAlgError:
        return None
    if not (var_h > 0 and np.isfinite(var_h)) or not np.isfinite(unc.get("friction", np.inf)):
        return None
    s = unc["friction"] / vals[i]                     # log coordinates
    level = 0.5 * s * s / var_h
    sigma = np.asarray(fit.sigma)
    best = _fit_cost(fit, sigma)
    delta = np.array([_cauchy_cost(r, sigma) for r in profile["resid"]]) - best
    tg, th = np.log(profile["friction"]), math.log(vals[i])
    inside = np.isfinite(delta) & (delta <= level)
    if corner:
        lo_b, hi_b = profile["bounds"]
        v = np.log(np.maximum(profile["values"], 1e-300))
        free_in = np.all((v > lo_b + 1e-6) & (v < hi_b - 1e-6), axis=1)
        free_in[[0, -1]] = False                    # friction at its own bounds
        interior = np.isfinite(delta) & free_in
        if interior.any():
            inside = interior & (delta - delta[interior].min() <= level)
    if not np.any(inside & (np.abs(tg - th) > 1.5 * s)):
        return None
    k_hi, k_lo = int(np.flatnonzero(inside).max()), int(np.flatnonzero(inside).min())

    def cross(k, step):
        j = k + step
        if j < 0 or j >= tg.size or not np.isfinite(delta[j]):
            return None
        return tg[k] + (level - delta[k]) / (delta[j] - delta[k]) * (tg[j] - tg[k])

    hi_t, lo_t = cross(k_hi, 1), cross(k_lo, -1)
    reach = [side for side, t in (("lower", lo_t), ("upper", hi_t)) if t is None]
    lo_t = math.log(PROFILE_FRICTION[0]) if lo_t is None else lo_t
    hi_t = math.log(PROFILE_FRICTION[-1]) if hi_t is None else hi_t
    lo_t, hi_t = min(lo_t, th - s), max(hi_t, th + s)
    span = {"friction": 0.5 * (math.exp(hi_t) - math.exp(lo_t))}
    for k in names:
        if k in profile["others"]:
            v = np.append(profile["values"][inside, profile["others"].index(k)],
                          vals[names.index(k)])
            span[k] = 0.5 * float(np.nanmax(v) - np.nanmin(v))
    return {"interval": (math.exp(lo_t), math.exp(hi_t)), "half_span": span,
            "reaches_bound": reach, "level": level,
            "inside": profile["friction"][inside].tolist()}


def _profile_jackknife(profile: dict, fit: RobustFit, names, vals) -> dict | None:
    """Delete-a-block jackknife of the profile's minimum (natural units, per free
    parameter), from the residuals the profile stored: no steady state is solved again.

    The windows are cut into :data:`~skidsteer.calibration.adequacy.DRIFT_BLOCKS`
    contiguous time blocks; leaving out block ``b``, the cost at each profile point and at
    the fit is the sum over the other blocks (Cauchy, the fit's robust scale), and its
    minimiser the node of least cost refined by a parabola through it and its neighbours
    (log friction; the other parameters interpolated linearly between the nodes). The
    jackknife standard error ``sqrt((G-1)/G sum (x_b - mean)^2)`` (Efron and Stein 1981)
    sees what the local curvature and the one-step block terms cannot: halves of the data
    that prefer different minima of the cost. Each is capped at half the span of the
    parameter over the profile. Returns name -> standard error, or None."""
    from .adequacy import DRIFT_BLOCKS, MIN_BIN

    sigma = np.asarray(fit.sigma)
    n = np.asarray(fit.z).shape[1]
    g = min(DRIFT_BLOCKS, n // MIN_BIN)
    if g < 3:
        return None
    ok = np.array([np.all(np.isfinite(r)) for r in profile["resid"]])
    r_fit = np.asarray(fit.z) * sigma[:, None]
    nodes_r = np.concatenate([profile["resid"][ok], r_fit[None]])
    t = np.log(np.append(profile["friction"][ok], vals[names.index("friction")]))
    others = [k for k in names if k != "friction" and k in profile["others"]]
    oth = np.array([np.append(profile["values"][ok, profile["others"].index(k)],
                              vals[names.index(k)]) for k in others]).reshape(len(others),
                                                                            t.size)
    order = np.argsort(t)
    t, nodes_r, oth = t[order], nodes_r[order], oth[:, order]
    u = nodes_r / (sigma[None, :, None] * CAUCHY_SCALE)
    per_window = 0.5 * CAUCHY_SCALE ** 2 * np.log1p(u * u).sum(axis=1)     # (nodes, N)
    blocks = np.array_split(np.arange(n), g)
    rows: list[list[float]] = []
    for b in blocks:
        c = per_window.sum(axis=1) - per_window[:, b].sum(axis=1)
        i = int(np.argmin(c))
        x = t[i]
        if 0 < i < t.size - 1:
            # vertex of the parabola through the three nodes (unequal spacing)
            t0, t1, t2 = t[i - 1:i + 2]
            c0, c1, c2 = c[i - 1:i + 2]
            den = (t0 - t1) * (t0 - t2) * (t1 - t2)
            a = (t2 * (c1 - c0) + t1 * (c0 - c2) + t0 * (c2 - c1)) / den
            bb = (t2 ** 2 * (c0 - c1) + t1 ** 2 * (c2 - c0) + t0 ** 2 * (c1 - c2)) / den
            if a > 0:
                x = float(np.clip(-bb / (2 * a), t0, t2))
        rows.append([math.exp(x)] + [float(np.interp(x, t, row)) for row in oth])
    est = np.array(rows)
    se = np.sqrt((g - 1) / g * np.sum((est - est.mean(axis=0)) ** 2, axis=0))
    # no more than half the span each parameter takes over the profile (an uncertainty
    # wider than the search says nothing more)
    span = 0.5 * np.concatenate([[np.ptp(np.exp(t))], np.ptp(oth, axis=1)])
    return dict(zip(["friction"] + others, map(float, np.minimum(se, span))))


def _final_prediction(base: Robot, names, vals, w_all: SteadyWindows, w: SteadyWindows,
                      model: "_DynamicModel"):
    """The fitted robot's steady state at every window (full solver tolerance), Newton
    started from the search's last steady states where it has them (the windows of the fit;
    the solver's own starts and fallbacks remain for the points that fail from there)."""
    from ..solve.steady import solve_steady_state
    from .prediction import Prediction

    fitted = base.replace(**{k: float(v) for k, v in zip(names, vals)})
    guess = None
    if model.guess is not None and len(w) == len(w_all) and \
            np.all(np.isfinite(model.guess)):
        guess = tuple(model.guess)
    st = solve_steady_state(fitted, w_all.v_left, w_all.v_right, guess=guess)
    return Prediction("dynamic", st.V_F, st.V_S, st.yaw_rate, np.asarray(st.converged))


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
    ``message``. The extended fit's cost can have several minima and flat valleys (the
    Husky sets): it is profiled over friction (:data:`PROFILE_FRICTION`, the others
    refitted at each value, ``info["friction_profile"]``), restarted from a profile point
    that beats it, and its uncertainties widened to the delete-a-block jackknife of the
    profile's minimum (:func:`_profile_jackknife`) and to the valley (:func:`_valley`);
    a parameter so widened is reported not identifiable, with the reason
    (doc/calibration.md, "Several minima and flat valleys of the extended fit").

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
    ``relative_se`` (at the first fit), ``failed_evaluations``, ``uncertainty_parts``
    (name -> ``sampling``, ``drift``, ``model_form``, ``added``: each uncertainty is
    ``sqrt(sampling^2 + added^2)``, :func:`_drift_parts`).
    """
    rob = Robot.load(robot)
    w_all = _check_windows(windows, 6)
    candidates = list((_DYN_EXTENDED_FREE if rob.tyre_law == "friction-ellipse" else
                       _DYN_DEFAULT_FREE) if free is None else free)
    rob, names = _free_parameters(rob, candidates)
    search = _DynamicSearch(rob, w_all, names, robust, rel_se_limit)
    fit, model, names_fit, base, reasons, at_bounds, vals, rel = search.descend(rob)
    profile = None
    if rob.tyre_law == "friction-ellipse" and "friction" in names and len(names) > 1 \
            and fit.success:
        profile, restart = search.profile(fit, base, names_fit, vals)
        if restart is not None:
            fit, model, names_fit, base, reasons, at_bounds, vals, rel = \
                search.descend(restart)
    names = names_fit
    fixed_fit = _natural_fit(fit, model, vals) if names else fit
    identifiable = {k: k in names for k in list(_DYN_FREE) + list(_DYN_NOT_IDENTIFIABLE)}
    fixed = {k: float(getattr(base, k)) for k in identifiable
             if not identifiable[k] and getattr(base, k, None) is not None}
    units = {k: _DYN_UNITS[k] for k in names}
    units.update({k: _DYN_UNITS.get(k, {"mass": "kg", "yaw_inertia": "kg m^2",
                                        "gravity": "m/s^2"}.get(k, "")) for k in fixed})
    info = {"identifiable": identifiable,
            "reasons": {k: v for k, v in reasons.items() if not identifiable.get(k, False)},
            "candidates": candidates, **search.start_record(),
            "relative_se": dict(zip(names, rel.tolist())),
            "history": search.history,
            "at_bound": at_bounds,
            "failed_evaluations": model.failed_evaluations,
            "failed_points": model.failed_points,
            "not_converged_at_start": search.n_start_failed}
    if names and fit.success:
        info["uncertainty_parts"] = _drift_parts(fit, model.dnat(vals), names, search.w)
    res = _result("dynamic", fixed_fit, names, units, w_all, fixed=fixed, robust=robust,
                  info=info, robot=base,
                  prediction=_final_prediction(base, names, vals, w_all, search.w, model))
    res = _with_drift(res, info.get("uncertainty_parts", {}))
    if profile is not None and "friction" in names and fit.success:
        res = _widen_by_profile(res, profile, fit, names, vals, corner=bool(at_bounds))
    return _final_status(res, fixed_fit, search.n_start_failed)


def _free_parameters(rob: Robot, candidates: list) -> tuple[Robot, list]:
    """Check the parameters to free (``fit_dynamic``'s ``free``) against the robot's tyre
    law, and give the robot a start for a freed lateral value or rolling resistance it does
    not set. Returns ``(robot, names)``."""
    names = list(candidates)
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
    return rob, names


def _held_reasons(rob: Robot, names) -> dict:
    """Why each candidate not in ``names`` is held (name -> reason), before any fit."""
    reasons = dict(_DYN_NOT_IDENTIFIABLE)
    for k in _DYN_FREE:
        if k in _LATERAL and rob.tyre_law == "coulomb":
            reasons[k] = f"not a parameter of the robot's tyre law '{rob.tyre_law}'"
        elif k not in names:
            reasons[k] = _DYN_HELD.get(k, "held at the robot's value (not in free)")
    return reasons


class _DynamicSearch:
    """The state :func:`fit_dynamic` shares between its steps: the windows fitted (those
    whose steady state converges at the start), the starting model (whose steady states
    are Newton's starts for every later model), the sensitivities at the start, the
    relative standard errors of the first fit and the history of the descent."""

    def __init__(self, rob: Robot, w: SteadyWindows, names: list, robust: bool,
                 rel_se_limit: float):
        self.rob, self.names, self.robust, self.rel_se_limit = rob, names, robust, \
            rel_se_limit
        self.reasons0 = _held_reasons(rob, names)
        start = _DynamicModel(rob, w, names)
        self.theta0 = start.to_theta([getattr(rob, k) for k in names])
        _, ok0 = start.solve(self.theta0[None])
        self.n_start_failed = int(np.count_nonzero(~ok0[0]))
        if self.n_start_failed:
            # windows whose steady state fails at the start are left out of the fit
            # (reported)
            w = w.subset(ok0[0])
            if len(w) < 6:
                raise InputError("windows", "have too few windows where the steady state of "
                                 "the starting robot converges", len(w))
            guess = None if start.guess is None else start.guess[:, ok0[0]]
            start = _DynamicModel(rob, w, names)
            start.guess = guess
        self.w, self.start = w, start
        # sensitivities of the candidates at the start, in log coordinates and robust sigmas
        r0 = start.resid(self.theta0[None])[0]
        sig0 = _mad_sigma(r0, np.full(3, 1e-9))
        J0 = (start.jac(self.theta0) / sig0[:, None, None]).reshape(-1, len(names))
        _, self.sv, vt = np.linalg.svd(J0, full_matrices=False)
        self.weakest = {k: float(v) for k, v in zip(names, vt[-1])}
        self.first_rel: dict[str, float] = {}
        self.history: list[dict] = []

    def start_record(self) -> dict:
        """The ``info`` entries of the start: singular values, weakest direction, the
        relative standard errors of the first fit."""
        return {"singular_values": self.sv.tolist(), "weakest_direction": self.weakest,
                "relative_se_first_fit": self.first_rel}

    def fit_once(self, base: Robot, start_robot: Robot, nm: list):
        """One robust least-squares fit of ``nm`` from ``start_robot``'s values, the rest
        of the robot ``base``'s. Returns ``(fit, model, vals, rel, lo, hi)``: the values in
        natural units and their relative standard errors (inf where not finite)."""
        model = _DynamicModel(base, self.w, nm)
        model.guess = self.start.guess   # the steady states solved so far: Newton's starts
        th0 = model.to_theta([getattr(start_robot, k) for k in nm])
        lo, hi = _dyn_bounds(self.rob, nm)
        fit = robust_least_squares(model.resid, th0, bounds=(lo, hi), robust=self.robust,
                                   jac=model.jac)
        if model.guess is not None:
            self.start.guess = model.guess
        vals = model.from_theta(fit.x)[0]
        se_theta = np.sqrt(np.maximum(np.diag(fit.cov), 0.0))
        rel = se_theta * model.dnat(vals) / np.abs(vals)
        rel = np.where(np.isfinite(rel), rel, np.inf)
        if not self.first_rel:
            self.first_rel.update({k: float(v) for k, v in zip(nm, rel)})
        return fit, model, vals, rel, lo, hi

    def descend(self, start_robot: Robot):
        """The fit from ``start_robot``, dropping parameters not identifiable and holding
        those at a bound, until every free parameter is determined. Returns ``(fit,
        model, names, base, reasons, at_bounds, vals, rel)``."""
        nm = list(self.names)
        rs, base = dict(self.reasons0), start_robot
        atb: dict[str, dict] = {}
        while True:
            fit, model, vals, rel, lo, hi = self.fit_once(base, start_robot, nm)
            at_bound = np.asarray(fit.at_bound, dtype=bool)
            self.history.append({"free": list(nm), "values": vals.tolist(),
                                 "relative_se": rel.tolist(), "at_bound": at_bound.tolist()})
            worst = int(np.argmax(rel))
            if rel[worst] > self.rel_se_limit and len(nm) > 1:
                rs[nm[worst]] = (f"relative standard error {rel[worst]:.3g} > "
                                 f"{self.rel_se_limit:g} with {', '.join(nm)} free: the "
                                 "data cannot tell it from the other parameters; held "
                                 "at the robot's value")
                nm.pop(worst)
                continue
            if not at_bound.any():
                break
            # one rule for every fit (skidsteer.calibration.robust, "Bounds"): held at the
            # bound, no uncertainty, the others refitted
            base = _hold_at_bound(base, nm, int(np.argmax(at_bound)), fit, vals, lo, hi,
                                  rs, atb)
            if not nm:
                fit = _evaluate(model.__class__(base, self.w, []), self.robust)
                vals = np.zeros(0)
                break
        return fit, model, nm, base, rs, atb, vals, rel

    def profile(self, fit: RobustFit, base: Robot, names_fit: list, vals):
        """The extended fit can have several minima and flat valleys (the Husky sets: the
        data fix the ratio of rolling resistance to friction, not friction): the cost
        profiled over friction, and the robot to restart from when a profile point beats
        the fit by more than ``_RESTART_GAIN`` (else None). Returns ``(profile, restart)``."""
        fitted = base.replace(**{k: float(v) for k, v in zip(names_fit, vals)})
        profile = _friction_profile(fitted, self.w, self.names, self.start,
                                    np.asarray(fit.sigma))
        best = _fit_cost(fit, profile["sigma"])
        g = int(np.nanargmin(profile["cost"]))
        if not profile["cost"][g] < best - _RESTART_GAIN:
            return profile, None
        restart = fitted.replace(friction=float(profile["friction"][g]),
                                 **dict(zip(profile["others"], profile["values"][g])))
        self.history.append({"restart": {"friction": float(profile["friction"][g]),
                                         "cost_gain": float(best - profile["cost"][g])}})
        return profile, restart


def _hold_at_bound(base: Robot, nm: list, i: int, fit: RobustFit, vals, lo, hi, rs: dict,
                   atb: dict) -> Robot:
    """Hold parameter ``nm[i]``, which ran to a bound of the search, at that bound: record
    why in ``rs`` and where in ``atb``, drop it from ``nm``; returns ``base`` with it set."""
    upper = (hi[i] - fit.x[i]) <= (fit.x[i] - lo[i])
    side = "upper" if upper else "lower"
    value = _bound_value(nm[i], hi[i] if upper else lo[i])
    rs[nm[i]] = (f"ran to the {side} bound {value:.4g} of the search "
                 f"(estimate {vals[i]:.6g}, within 0.1 standard error of it): "
                 "the data bound it only from one side; held there")
    atb[nm[i]] = {"value": value, "bound": side, "estimate": float(vals[i])}
    base = base.replace(**{nm[i]: value})
    nm.pop(i)
    return base


def _natural_fit(fit: RobustFit, model: "_DynamicModel", vals) -> RobustFit:
    """``fit`` in natural units: values and covariance (delta method through the log /
    logit transform)."""
    g = model.dnat(vals)
    cov_nat = fit.cov * np.outer(g, g)
    return RobustFit(x=vals, x_ls=model.from_theta(fit.x_ls)[0], cov=cov_nat,
                     sigma=fit.sigma, z=fit.z, weight=fit.weight, outlier=fit.outlier,
                     jac=fit.jac, success=fit.success, message=fit.message, nfev=fit.nfev)


def _with_drift(res: FitResult, parts: dict) -> FitResult:
    """``res`` with each uncertainty widened by its drift term (``sqrt(se^2 + added^2)``,
    :func:`_drift_parts`)."""
    if not parts:
        return res
    unc = {k: (math.hypot(se, parts[k]["added"]) if k in parts else se)
           for k, se in res.uncertainty.items()}
    return dataclasses.replace(res, uncertainty=unc)


def _widen_by_profile(res: FitResult, profile: dict, fit: RobustFit, names, vals, *,
                      corner: bool) -> FitResult:
    """``res`` with the profile over friction recorded (``info["friction_profile"]``) and
    the uncertainties widened to its delete-a-block jackknife and to its valley, each
    parameter so widened reported not identifiable (:func:`_profile_jackknife`,
    :func:`_valley`)."""
    valley = _valley(profile, fit, names, vals, res.uncertainty, corner=corner)
    info_p = {"friction": profile["friction"].tolist(),
              "cost_rise": (np.array([_cauchy_cost(r, np.asarray(fit.sigma))
                                      for r in profile["resid"]])
                            - _fit_cost(fit, np.asarray(fit.sigma))).tolist(),
              "failed_points": profile["failed_points"].tolist(),
              "values": {k: profile["values"][:, j].tolist()
                         for j, k in enumerate(profile["others"])}}
    res.info["friction_profile"] = info_p
    jack = _profile_jackknife(profile, fit, names, vals)
    info_p["jackknife"] = jack
    if jack:
        res = _widen_to_jackknife(res, jack)
    if valley is not None:
        info_p.update(valley)
        res = _widen_to_valley(res, valley)
    return res


def _widen_to_jackknife(res: FitResult, jack: dict) -> FitResult:
    """``res`` with each uncertainty replaced by the jackknife's standard error (``jack``:
    name -> s.e.) where that is more than ``JACKKNIFE_RATIO`` times the local one, the
    parameter then not identifiable; below the ratio the local error stands."""
    unc, ident, why = dict(res.uncertainty), dict(res.identifiable), dict(res.reasons)
    for k, se in jack.items():
        # only where the jackknife sees different minima (JACKKNIFE_RATIO): below that its
        # excess over the local error is chance and the profile's coarse grid
        # (doc/calibration.md, "The dynamic fit's uncertainty")
        if se > JACKKNIFE_RATIO * unc.get(k, math.inf):
            ident[k] = False
            why[k] = ("parts of the data prefer different minima of the cost: "
                      "the delete-a-block jackknife of the profile over friction "
                      f"gives a standard error {se:.3g}, more than "
                      f"{JACKKNIFE_RATIO:g} times the local one ({unc[k]:.3g}); "
                      "reported as the uncertainty")
            unc[k] = se
    return dataclasses.replace(res, uncertainty=unc, identifiable=ident, reasons=why)


def _widen_to_valley(res: FitResult, valley: dict) -> FitResult:
    """``res`` with each uncertainty at least half the span of the valley
    (:func:`_valley`), a parameter so widened not identifiable."""
    unc, ident, why = dict(res.uncertainty), dict(res.identifiable), dict(res.reasons)
    lo_v, hi_v = valley["interval"]
    bound = (" (it reaches the " + " and ".join(valley["reaches_bound"]) +
             " bound of the search)") if valley["reaches_bound"] else ""
    for k, half in valley["half_span"].items():
        if half > unc.get(k, math.inf):
            unc[k] = half
            ident[k] = False
            why[k] = ("a flat valley or several near-equal minima of the cost: "
                      "profiled over friction (the others refitted), the cost stays "
                      f"within its one-sigma level for friction {lo_v:.3g}-{hi_v:.3g}"
                      f"{bound}; the uncertainty is half the span of {k} over "
                      "that region, not the local curvature's")
    return dataclasses.replace(res, uncertainty=unc, identifiable=ident, reasons=why)


def _final_status(res: FitResult, fixed_fit: RobustFit, n_start_failed: int) -> FitResult:
    """``res`` with ``success`` False and the reason when the search did not converge or a
    steady state failed (at the start or at the fit)."""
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
