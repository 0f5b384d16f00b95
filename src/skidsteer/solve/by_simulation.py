"""Steady states by the paper's method: simulate each point from rest until it settles.

:func:`steady_state_by_simulation` agrees with the direct solve
(:func:`~skidsteer.solve.steady.solve_steady_state`) to 1e-6 and also reports the settling
time of each point (MODEL.md section 3).
"""

from __future__ import annotations

import numpy as np

from ..base.errors import InputError, check_finite, check_speed_pair
from ..model.dynamics import body_accelerations
from .backend import resolve_backend
from .equations import steady_residual
from .internal import body_rhs, scaled, scales
from .steady import SteadyState

__all__ = ["steady_state_by_simulation"]


def steady_state_by_simulation(robot, v1, v2, *, method: str = "batch", tol: float = 1e-11,
                               t_max: float = 60.0, settle_band: float = 0.02,
                               dt: float | None = None, backend: str = "auto") -> SteadyState:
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
        RK4 step for ``"batch"``; default :func:`~skidsteer.solve.simulate.default_step`.
    backend : ``"auto"``, ``"numba"`` or ``"numpy"``
        For ``"batch"``: the compiled engine (the same steps, tests and stage arithmetic;
        numbers equal to the last bits) or the numpy reference; ``"auto"`` takes numba
        where installed and the batch would run at least
        ``backend.AUTO_MIN["rk4_steps"]`` point-steps.
    """
    from ..model.robot import as_chassis

    chassis = as_chassis(robot)
    if method not in ("batch", "solve_ivp"):
        raise InputError("method", "must be 'batch' or 'solve_ivp'", method)
    resolve_backend(backend)                      # checks the value
    tol = check_finite("tol", tol, positive=True)
    t_max = check_finite("t_max", t_max, positive=True)
    settle_band = check_finite("settle_band", settle_band, nonnegative=True)
    if settle_band >= 1:
        raise InputError("settle_band", "must be < 1 (a fraction of the final value)",
                         settle_band)
    a1, a2 = check_speed_pair(v1, v2)
    shape = np.broadcast_shapes(a1.shape, chassis.batch_shape)
    a1, a2 = np.broadcast_to(a1, shape), np.broadcast_to(a2, shape)
    if method == "batch":
        q, ok, steps, t_settle = _settle_batch(chassis, a1, a2, tol, t_max, settle_band, dt,
                                               backend)
    else:
        if chassis.batch_shape != ():
            raise InputError("method", "'solve_ivp' takes one robot, not a fleet",
                             chassis.batch_shape)
        q, ok, steps, t_settle = _settle_solve_ivp(chassis, a1, a2, tol, t_max, settle_band)
    fscale, mscale = scales(chassis)
    R = np.stack(steady_residual(chassis, q[..., 0], q[..., 1], q[..., 2], a1, a2), axis=-1)
    res = scaled(R, np.broadcast_to(fscale, shape), np.broadcast_to(mscale, shape))
    out = np.where(ok[..., None], q, np.nan)
    n_bad = int(np.count_nonzero(~ok))
    msg = (f"settled at all {ok.size} points" if n_bad == 0 else
           f"did not settle within t_max={t_max:g} s at {n_bad} of {ok.size} points")
    return SteadyState(v1=a1, v2=a2, V_F=out[..., 0], V_S=out[..., 1], yaw_rate=out[..., 2],
                       converged=ok, residual=res, iterations=steps,
                       settling_time=np.where(ok, t_settle, np.nan), method="simulate",
                       message=msg, integrator=method)


def _accel_norm(chassis, q, v1, v2):
    a = body_accelerations(chassis, q[0], q[1], q[2], v1, v2)
    g = chassis.load.sum(-1) / chassis.mass
    radius = np.sqrt(np.mean(chassis.x ** 2 + chassis.y ** 2, axis=-1))
    return np.maximum(np.maximum(np.abs(a[0]), np.abs(a[1])) / g, np.abs(a[2]) * radius / g)


def _band(q):
    """Magnitudes the settling band is relative to: |V|, |V|, |r|, at least 5e-3."""
    speed = np.maximum(np.hypot(q[0], q[1]), 5e-3)
    return np.stack([speed, speed, np.maximum(np.abs(q[2]), 5e-3)])


def _settle_batch(chassis, v1, v2, tol, t_max, band, dt, backend="auto"):
    from .backend import choose_backend, settle_numba
    from .simulate import default_step

    h = default_step(chassis) if dt is None else check_finite("dt", dt, positive=True)
    n_max = int(np.ceil(t_max / h))
    shape = v1.shape
    use = choose_backend(backend, float(v1.size) * n_max, "rk4_steps")
    if use == "numba" and chassis.compiled and v1.size:
        return settle_numba(chassis, shape, v1, v2, h, n_max, tol, band)

    def run(final=None):
        s = np.zeros((6,) + shape)
        steps = np.zeros(shape, dtype=int)
        settled = np.zeros(shape, dtype=bool)
        last_out = np.zeros(shape)
        for k in range(1, n_max + 1):
            k1 = body_rhs(chassis, s, v1, v2)
            k2 = body_rhs(chassis, s + 0.5 * h * k1, v1, v2)
            k3 = body_rhs(chassis, s + 0.5 * h * k2, v1, v2)
            k4 = body_rhs(chassis, s + h * k3, v1, v2)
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

    from ..model.dynamics import derivative
    from ..model.inputs import Constant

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
