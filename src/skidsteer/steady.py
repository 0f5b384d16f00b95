"""Steady states of the dynamic model (MODEL.md section 3), vectorised over any (v1, v2).

Two methods, which agree to 1e-6:

- :func:`solve_steady_state`: solves the body-frame steady-state equations (eq. 3.1)
      sum F_i = -M phi' V_S,   sum S_i = M phi' V_F,   sum (x_i S_i - y_i F_i) = 0
  for ``(V_F, V_S, phi')`` by damped Newton iteration with the exact Jacobian, all points at
  once. Each point reports whether it converged, its residual and its iteration count.
- :func:`steady_state_by_simulation`: the paper's method, simulating each point from rest
  until the accelerations vanish, and reporting the settling time.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .dynamics import body_accelerations, contact_state
from .errors import InputError, SolverError, check_finite
from .robot import Chassis

__all__ = ["SteadyState", "SolverError", "solve_steady_state", "steady_state_by_simulation",
           "steady_residual", "steady_jacobian", "contact_partials", "initial_guess"]


@dataclass(frozen=True)
class SteadyState:
    """Steady states at a batch of side-speed pairs. Arrays have the batch shape (...).

    Attributes
    ----------
    v1, v2 : m/s, the side speeds (left, right)
    V_F, V_S : m/s, forward and lateral velocity of the COG; NaN where not converged
    yaw_rate : rad/s; NaN where not converged
    converged : bool
    residual : dimensionless, max-norm of the steady-state equations scaled by ``M g``
        (forces) and ``M g L`` (moment, ``L`` the RMS contact-point radius)
    iterations : Newton iterations used (``solve``), or integration steps (``simulate``)
    settling_time : s, 2 % settling time from rest (``simulate`` only, else NaN)
    method : ``"solve"`` or ``"simulate"``
    message : summary of the outcome
    """

    v1: np.ndarray
    v2: np.ndarray
    V_F: np.ndarray
    V_S: np.ndarray
    yaw_rate: np.ndarray
    converged: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray
    settling_time: np.ndarray
    method: str
    message: str
    info: dict = field(default_factory=dict, compare=False)

    @property
    def success(self) -> bool:
        """True if every point converged."""
        return bool(np.all(self.converged))

    @property
    def status(self) -> int:
        """0 if every point converged, else the number of points that did not."""
        return int(np.size(self.converged) - np.count_nonzero(self.converged))

    @property
    def speed(self) -> np.ndarray:
        """COG speed ``sqrt(V_F^2 + V_S^2)``, m/s."""
        return np.hypot(self.V_F, self.V_S)

    def check(self) -> "SteadyState":
        """Return self, or raise :class:`SolverError` naming the first failed points."""
        if not self.success:
            bad = np.argwhere(~np.asarray(self.converged))[:5]
            pts = ", ".join(f"(v1={np.asarray(self.v1)[tuple(i)]:.4g}, "
                            f"v2={np.asarray(self.v2)[tuple(i)]:.4g})" for i in bad)
            raise SolverError(f"{self.message}; first: {pts}")
        return self


def _scales(chassis: Chassis):
    """Force scale ``M g`` (N, from the loads) and moment scale ``M g L`` (N m)."""
    weight = chassis.load.sum(axis=-1)
    radius = np.sqrt(np.mean(chassis.x ** 2 + chassis.y ** 2, axis=-1))
    return weight, weight * radius


def steady_residual(chassis: Chassis, V_F, V_S, yaw_rate, v1, v2):
    """Residuals of eq. 3.1, in N, N, N m: ``(sum F + M r V_S, sum S - M r V_F, moment)``."""
    c = contact_state(chassis, V_F, V_S, yaw_rate, v1, v2)
    m, r = chassis.mass, np.asarray(yaw_rate)
    return (c.F.sum(-1) + m * r * V_S,
            c.S.sum(-1) - m * r * V_F,
            (chassis.x * c.S - chassis.y * c.F).sum(-1))


def contact_partials(chassis: Chassis, c):
    """Per-point partial derivatives of the contact forces with respect to the slips.

    Parameters
    ----------
    chassis : Chassis
    c : ContactState from :func:`~skidsteer.dynamics.contact_state`

    Returns
    -------
    (dF/ds, dF/dv^S, dS/ds, dS/dv^S) : arrays of shape (..., n), N s/m
        With ``k = P/u`` and ``g = (dk/du)/u`` (0 unsaturated, ``-k/u^2`` saturated,
        eq. 2.4): ``dF/ds = k + g s^2``, ``dF/dv^S = g s v^S``, ``dS/ds = -g s v^S``,
        ``dS/dv^S = -(k + g (v^S)^2)`` (eq. 2.5). The slip ``s_i = v_i - (V_F - y_i r)``
        (eqs. 2.2, 2.3) has ``ds_i/dv_i = 1``, which is what the inverse model uses.
    """
    muw = chassis.friction * chassis.load
    sat = c.speed * chassis.slip_stiffness > muw
    u = np.where(sat, c.speed, 1.0)
    g = np.where(sat, -c.gain / (u * u), 0.0)
    s, l, k = c.slip, c.lateral, c.gain
    return k + g * s * s, g * s * l, -g * s * l, -(k + g * l * l)


def steady_jacobian(chassis: Chassis, V_F, V_S, yaw_rate, v1, v2):
    """Residuals and their exact Jacobian with respect to ``(V_F, V_S, yaw_rate)``.

    Returns ``(R, J)`` with shapes (..., 3) and (..., 3, 3). Per contact point, with
    ``k = P/u`` and ``g = (dk/du)/u`` (0 unsaturated, ``-k/u^2`` saturated, eq. 2.4):
    ``dF/ds = k + g s^2``, ``dF/dv^S = g s v^S``, ``dS/ds = -g s v^S``,
    ``dS/dv^S = -(k + g (v^S)^2)``, and ``ds = -dV_F + y dr``, ``dv^S = dV_S + x dr``
    (eqs. 2.2, 2.3).
    """
    c = contact_state(chassis, V_F, V_S, yaw_rate, v1, v2)
    x, y = chassis.x, chassis.y
    fs, fl, ss_, sl = contact_partials(chassis, c)
    # derivatives of F and S with respect to (V_F, V_S, r)
    dF = (-fs, fl, fs * y + fl * x)
    dS = (-ss_, sl, ss_ * y + sl * x)
    m = np.asarray(chassis.mass)
    vf, vs, r = (np.asarray(a, dtype=float) for a in (V_F, V_S, yaw_rate))
    R = np.stack([c.F.sum(-1) + m * r * vs, c.S.sum(-1) - m * r * vf,
                  (x * c.S - y * c.F).sum(-1)], axis=-1)
    row1 = [dF[0].sum(-1), dF[1].sum(-1) + m * r, dF[2].sum(-1) + m * vs]
    row2 = [dS[0].sum(-1) - m * r, dS[1].sum(-1), dS[2].sum(-1) - m * vf]
    row3 = [(x * dS[j] - y * dF[j]).sum(-1) for j in range(3)]
    shape = R.shape[:-1]
    J = np.stack([np.stack([np.broadcast_to(e, shape) for e in row], axis=-1)
                  for row in (row1, row2, row3)], axis=-2)
    return R, J


def initial_guess(chassis: Chassis, v1, v2):
    """Start of the Newton iteration: the load-weighted least-slip twist.

    Minimises ``sum mu_i W_i |slip_i|^2`` over ``(V_F, V_S, r)``, ignoring the centripetal
    terms: a linear 3x3 problem per point, exact for a symmetric robot in the linear range.
    """
    w = chassis.friction * chassis.load
    x, y = chassis.x, chassis.y
    vi = chassis.drive_speed(v1, v2)
    A = np.empty(np.broadcast_shapes(vi.shape[:-1], w.shape[:-1]) + (3, 3))
    sw, swx, swy = w.sum(-1), (w * x).sum(-1), (w * y).sum(-1)
    A[..., 0, 0], A[..., 0, 1], A[..., 0, 2] = sw, 0.0, -swy
    A[..., 1, 0], A[..., 1, 1], A[..., 1, 2] = 0.0, sw, swx
    A[..., 2, 0], A[..., 2, 1], A[..., 2, 2] = -swy, swx, (w * (x * x + y * y)).sum(-1)
    b = np.stack(np.broadcast_arrays((w * vi).sum(-1), 0.0 * vi.sum(-1),
                                     -(w * y * vi).sum(-1)), axis=-1)
    return _solve3(A, b)[0]


def _solve3(A, b):
    """Solve batched 3x3 systems by Cramer's rule; returns (x, ok) with ok = nonsingular."""
    a = A
    c00 = a[..., 1, 1] * a[..., 2, 2] - a[..., 1, 2] * a[..., 2, 1]
    c01 = a[..., 1, 2] * a[..., 2, 0] - a[..., 1, 0] * a[..., 2, 2]
    c02 = a[..., 1, 0] * a[..., 2, 1] - a[..., 1, 1] * a[..., 2, 0]
    det = a[..., 0, 0] * c00 + a[..., 0, 1] * c01 + a[..., 0, 2] * c02
    scale = np.abs(A).max(axis=(-1, -2)) ** 3
    ok = np.abs(det) > 1e-14 * scale
    inv = np.empty_like(A)
    inv[..., 0, 0], inv[..., 1, 0], inv[..., 2, 0] = c00, c01, c02
    inv[..., 0, 1] = a[..., 0, 2] * a[..., 2, 1] - a[..., 0, 1] * a[..., 2, 2]
    inv[..., 1, 1] = a[..., 0, 0] * a[..., 2, 2] - a[..., 0, 2] * a[..., 2, 0]
    inv[..., 2, 1] = a[..., 0, 1] * a[..., 2, 0] - a[..., 0, 0] * a[..., 2, 1]
    inv[..., 0, 2] = a[..., 0, 1] * a[..., 1, 2] - a[..., 0, 2] * a[..., 1, 1]
    inv[..., 1, 2] = a[..., 0, 2] * a[..., 1, 0] - a[..., 0, 0] * a[..., 1, 2]
    inv[..., 2, 2] = a[..., 0, 0] * a[..., 1, 1] - a[..., 0, 1] * a[..., 1, 0]
    safe = np.where(ok, det, 1.0)
    xsol = np.einsum("...ij,...j->...i", inv, b) / safe[..., None]
    return np.where(ok[..., None], xsol, 0.0), ok


def _as_speeds(v1, v2):
    a1 = np.asarray(v1, dtype=float)
    a2 = np.asarray(v2, dtype=float)
    for name, a in (("v1", a1), ("v2", a2)):
        if not np.all(np.isfinite(a)):
            raise InputError(name, "must be finite (no NaN or inf)")
    try:
        return np.broadcast_arrays(a1, a2)
    except ValueError:
        raise InputError("v2", f"must broadcast against v1 {a1.shape}", a2.shape) from None


def solve_steady_state(robot, v1, v2, *, tol: float = 1e-12, max_iter: int = 60,
                       guess=None, backend: str = "auto") -> SteadyState:
    """Steady state ``(V_F, V_S, phi')`` for each side-speed pair, by Newton's method.

    Parameters
    ----------
    robot : Robot, preset name, TOML path or Chassis (a fleet broadcasts against v1, v2)
    v1, v2 : array_like, m/s
        Left and right side speeds; any broadcastable shapes.
    tol : float
        Convergence: scaled residual (see :class:`SteadyState`) at most ``tol``.
    max_iter : int
        Newton iterations per start. A point that fails from the default start is tried
        again from the differential-drive and the resting twist.
    guess : tuple of arrays (V_F, V_S, yaw_rate), optional
        A start of your own (for example a neighbouring solution).
    backend : ``"auto"`` (default), ``"numba"`` or ``"numpy"``
        ``"numba"`` runs the same Newton iteration from the same starts in a compiled,
        parallel kernel and hands the points that no start converges to the numpy path
        (same results to the tolerance); ``"auto"`` uses numba if it is installed. See
        :mod:`skidsteer.fast`.

    Returns
    -------
    SteadyState

    Examples
    --------
    >>> import numpy as np, skidsteer as ss
    >>> st = ss.solve_steady_state("utar", -0.12, 0.12)
    >>> bool(st.converged), round(float(st.yaw_rate), 3)
    (True, 0.298)
    """
    from .simulate import as_chassis

    chassis = as_chassis(robot)
    tol = check_finite("tol", tol, positive=True)
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) or max_iter < 1:
        raise InputError("max_iter", "must be a whole number >= 1", max_iter)
    a1, a2 = _as_speeds(v1, v2)
    shape = np.broadcast_shapes(a1.shape, chassis.batch_shape)
    a1, a2 = np.broadcast_to(a1, shape), np.broadcast_to(a2, shape)
    from .fast import choose_backend

    if choose_backend(backend, a1.size, "steady_points") == "numba":
        from .fast import solve_steady_numba

        return solve_steady_numba(chassis, a1, a2, tol=tol, max_iter=max_iter, guess=guess)
    fscale, mscale = _scales(chassis)
    fscale = np.broadcast_to(fscale, shape)
    mscale = np.broadcast_to(mscale, shape)
    starts = []
    if guess is not None:
        starts.append(np.stack(np.broadcast_arrays(*[np.asarray(g, float) for g in guess],
                                                   a1), axis=-1)[..., :3])
    starts.append(np.broadcast_to(initial_guess(chassis, a1, a2), shape + (3,)))
    track = np.broadcast_to(np.abs(chassis.y).mean(-1) * 2, shape)
    starts.append(np.stack([(a1 + a2) / 2, 0 * a1, (a2 - a1) / track], axis=-1))
    starts.append(np.zeros(shape + (3,)))

    q = np.full(shape + (3,), np.nan)
    res = np.full(shape, np.inf)
    its = np.zeros(shape, dtype=int)
    done = np.zeros(shape, dtype=bool)
    for q0 in starts:
        todo = ~done
        if not todo.any():
            break
        qn, rn, itn, okn = _newton(chassis, a1, a2, np.array(q0, dtype=float), fscale, mscale,
                                   tol, max_iter, todo)
        better = todo & (okn | (rn < res))
        q[better], res[better] = qn[better], rn[better]
        its[todo] += itn[todo]
        done |= todo & okn
    out = np.where(done[..., None], q, np.nan)
    n_bad = int(np.count_nonzero(~done))
    msg = (f"converged at all {done.size} points" if n_bad == 0 else
           f"did not converge at {n_bad} of {done.size} points")
    return SteadyState(v1=a1, v2=a2, V_F=out[..., 0], V_S=out[..., 1], yaw_rate=out[..., 2],
                       converged=done, residual=res, iterations=its,
                       settling_time=np.full(shape, np.nan), method="solve", message=msg)


def _scaled(R, fscale, mscale):
    return np.maximum(np.maximum(np.abs(R[..., 0]), np.abs(R[..., 1])) / fscale,
                      np.abs(R[..., 2]) / mscale)


def _newton(chassis, v1, v2, q, fscale, mscale, tol, max_iter, active):
    """Damped Newton on eq. 3.1 with a backtracking line search on the scaled residual."""
    R, J = steady_jacobian(chassis, q[..., 0], q[..., 1], q[..., 2], v1, v2)
    res = _scaled(R, fscale, mscale)
    its = np.zeros(res.shape, dtype=int)
    ok = active & (res <= tol)
    for _ in range(max_iter):
        work = active & ~ok & np.isfinite(res)
        if not work.any():
            break
        step, good = _solve3(J, -R)
        step = np.where(work[..., None] & good[..., None], step, 0.0)
        alpha = np.ones(res.shape)
        accepted = ~work
        q_try = q
        for _ls in range(30):
            q_try = np.where(accepted[..., None], q, q + alpha[..., None] * step)
            R_try, J_try = steady_jacobian(chassis, q_try[..., 0], q_try[..., 1],
                                           q_try[..., 2], v1, v2)
            r_try = _scaled(R_try, fscale, mscale)
            # accept a step that reduces the residual (Armijo-like on the max norm)
            acc = ~accepted & (r_try <= (1 - 1e-4 * alpha) * res)
            q = np.where(acc[..., None], q_try, q)
            R = np.where(acc[..., None], R_try, R)
            J = np.where(acc[..., None, None], J_try, J)
            res = np.where(acc, r_try, res)
            accepted |= acc
            if accepted.all():
                break
            alpha = np.where(accepted, alpha, alpha * 0.5)
        its += work
        stalled = work & ~accepted
        ok |= active & (res <= tol)
        if stalled.any():
            # no descent along the Newton step at these points: stop working on them
            active = active & ~stalled
    return q, res, its, ok


def steady_state_by_simulation(robot, v1, v2, *, method: str = "batch", tol: float = 1e-11,
                               t_max: float = 60.0, settle_band: float = 0.02,
                               dt: float | None = None) -> SteadyState:
    """Steady states by the paper's method: simulate from rest until settled.

    Parameters
    ----------
    robot : Robot, preset, TOML path or Chassis
    v1, v2 : array_like, m/s
    method : ``"batch"`` (all points at once, fixed-step RK4) or ``"solve_ivp"`` (each
        point alone, adaptive LSODA, as one would do it with scipy)
    tol : float
        Settled when the body accelerations, scaled by ``g`` (and ``g / L`` for yaw),
        are below ``tol``.
    t_max : float, s
        Give up (report not converged) after this much simulated time.
    settle_band : float
        Settling time is the last time the twist was farther from its final value than
        ``settle_band`` times the final value's magnitude (``|V|`` for V_F and V_S, ``|r|``
        for the yaw rate), the magnitude taken at least 5e-3 m/s or rad/s so that a
        quantity that settles at zero has a finite band.
    dt : float, s, optional
        RK4 step for ``"batch"``; default :func:`~skidsteer.simulate.default_step`.
    """
    from .simulate import as_chassis

    chassis = as_chassis(robot)
    if method not in ("batch", "solve_ivp"):
        raise InputError("method", "must be 'batch' or 'solve_ivp'", method)
    tol = check_finite("tol", tol, positive=True)
    t_max = check_finite("t_max", t_max, positive=True)
    a1, a2 = _as_speeds(v1, v2)
    shape = np.broadcast_shapes(a1.shape, chassis.batch_shape)
    a1, a2 = np.broadcast_to(a1, shape), np.broadcast_to(a2, shape)
    if method == "batch":
        q, ok, steps, t_settle = _settle_batch(chassis, a1, a2, tol, t_max, settle_band, dt)
    else:
        if chassis.batch_shape != ():
            raise InputError("method", "'solve_ivp' takes one robot, not a fleet",
                             chassis.batch_shape)
        q, ok, steps, t_settle = _settle_solve_ivp(chassis, a1, a2, tol, t_max, settle_band)
    fscale, mscale = _scales(chassis)
    R = np.stack(steady_residual(chassis, q[..., 0], q[..., 1], q[..., 2], a1, a2), axis=-1)
    res = _scaled(R, np.broadcast_to(fscale, shape), np.broadcast_to(mscale, shape))
    out = np.where(ok[..., None], q, np.nan)
    n_bad = int(np.count_nonzero(~ok))
    msg = (f"settled at all {ok.size} points" if n_bad == 0 else
           f"did not settle within t_max={t_max:g} s at {n_bad} of {ok.size} points")
    return SteadyState(v1=a1, v2=a2, V_F=out[..., 0], V_S=out[..., 1], yaw_rate=out[..., 2],
                       converged=ok, residual=res, iterations=steps,
                       settling_time=np.where(ok, t_settle, np.nan), method="simulate",
                       message=msg, info={"integrator": method})


def _accel_norm(chassis, q, v1, v2):
    a = body_accelerations(chassis, q[0], q[1], q[2], v1, v2)
    g = chassis.load.sum(-1) / chassis.mass
    radius = np.sqrt(np.mean(chassis.x ** 2 + chassis.y ** 2, axis=-1))
    return np.maximum(np.maximum(np.abs(a[0]), np.abs(a[1])) / g, np.abs(a[2]) * radius / g)


def _band(q):
    """Magnitudes the settling band is relative to: |V|, |V|, |r|, at least 5e-3."""
    speed = np.maximum(np.hypot(q[0], q[1]), 5e-3)
    return np.stack([speed, speed, np.maximum(np.abs(q[2]), 5e-3)])


def _settle_batch(chassis, v1, v2, tol, t_max, band, dt):
    from .simulate import _rhs, default_step

    h = default_step(chassis) if dt is None else check_finite("dt", dt, positive=True)
    n_max = int(np.ceil(t_max / h))
    shape = v1.shape

    def run(final=None):
        s = np.zeros((6,) + shape)
        steps = np.zeros(shape, dtype=int)
        settled = np.zeros(shape, dtype=bool)
        last_out = np.zeros(shape)
        for k in range(1, n_max + 1):
            k1 = _rhs(chassis, s, v1, v2)
            k2 = _rhs(chassis, s + 0.5 * h * k1, v1, v2)
            k3 = _rhs(chassis, s + 0.5 * h * k2, v1, v2)
            k4 = _rhs(chassis, s + h * k3, v1, v2)
            s = s + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
            if final is not None:
                dev = np.abs(s[3:] - final) > band * _band(final)
                out = dev.any(axis=0)
                last_out = np.where(out, k * h, last_out)
                if k * h >= t_stop:
                    break
                continue
            now = ~settled & (_accel_norm(chassis, s[3:], v1, v2) <= tol)
            steps[now] = k
            settled |= now
            if settled.all():
                break
        return s, settled, steps, last_out

    s, ok, steps, _ = run()
    final = s[3:].copy()
    t_stop = float(steps.max()) * h if steps.size else 0.0
    _, _, _, last_out = run(final)
    q = np.moveaxis(final, 0, -1)
    return q, ok, steps, last_out


def _settle_solve_ivp(chassis, v1, v2, tol, t_max, band):
    from scipy.integrate import solve_ivp

    from .dynamics import derivative
    from .inputs import Constant

    q = np.full(v1.shape + (3,), np.nan)
    ok = np.zeros(v1.shape, dtype=bool)
    nfev = np.zeros(v1.shape, dtype=int)
    t_settle = np.full(v1.shape, np.nan)
    for idx in np.ndindex(v1.shape):
        inp = Constant(float(v1[idx]), float(v2[idx]))
        y0 = np.zeros(6)
        t0, t1, pieces = 0.0, 2.0, []
        while True:
            sol = solve_ivp(derivative, (t0, t1), y0, method="LSODA", args=(chassis, inp),
                            rtol=1e-11, atol=1e-13, dense_output=True, vectorized=True)
            nfev[idx] += sol.nfev
            pieces.append(sol)
            y0 = sol.y[:, -1]
            vf = y0[3] * np.cos(y0[2]) + y0[4] * np.sin(y0[2])
            vs = -y0[3] * np.sin(y0[2]) + y0[4] * np.cos(y0[2])
            qq = np.array([vf, vs, y0[5]])
            if not sol.success:
                break
            if _accel_norm(chassis, qq, inp.v1, inp.v2) <= tol:
                ok[idx] = True
                break
            if t1 >= t_max:
                break
            t0, t1 = t1, min(2 * t1, t_max)
        q[idx] = qq
        # 2 % settling time from the dense output, on a 1 ms grid
        tt = np.arange(0.0, t1, 1e-3)
        ys = np.concatenate([p.sol(tt[(tt >= p.t[0]) & (tt <= p.t[-1])]) for p in pieces], 1)
        tt = np.concatenate([tt[(tt >= p.t[0]) & (tt <= p.t[-1])] for p in pieces])
        c, s_ = np.cos(ys[2]), np.sin(ys[2])
        tw = np.stack([ys[3] * c + ys[4] * s_, -ys[3] * s_ + ys[4] * c, ys[5]])
        dev = (np.abs(tw - qq[:, None]) > band * _band(qq)[:, None]).any(axis=0)
        t_settle[idx] = tt[dev][-1] + 1e-3 if dev.any() else 0.0
    return q, ok, nfev, t_settle
