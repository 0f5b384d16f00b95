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
from .errors import InputError, SolverError, check_finite, check_int, check_speed_pair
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


def solve_steady_state(robot, v1, v2, *, tol: float = 1e-12, max_iter: int = 60,
                       guess=None, backend: str = "auto") -> SteadyState:
    """Steady state ``(V_F, V_S, phi')`` for each side-speed pair, by Newton's method.

    Parameters
    ----------
    robot : Robot, preset name, TOML path or Chassis (a fleet broadcasts against v1, v2)
    v1, v2 : array_like, m/s
        Left and right side speeds; any broadcastable shapes.
    tol : float
        Convergence: scaled residual (see :class:`SteadyState`) at most ``tol``, or at most
        the rounding floor ``8 eps sum(C_i) max(|v1|, |v2|) / (M g)`` where that is larger
        (double precision cannot resolve the residual below it; stiff light robots, e.g.
        1 kg with C = 1e6 N s/m, reach it). ``info["residual_floor"]`` holds it per point.
    max_iter : int
        Newton iterations per start. A point that fails from the default start is tried
        again from the differential-drive and the resting twist, then by continuation in
        the slip stiffness (solving with ``C/10^6, C/10^5.5, ..., C``, each from the last,
        which smooths the nearly pure Coulomb law of stiff wheels), and at last by
        pseudo-transient continuation from rest (up to ``50 * max_iter`` implicit
        pseudo-time steps that follow the damped dynamics, eq. 2.7, and become Newton
        steps as the pseudo-time step grows; ``info["continuation"]`` counts the points
        that needed it).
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
    max_iter = check_int("max_iter", max_iter, minimum=1, maximum=100_000)
    a1, a2 = check_speed_pair(v1, v2)
    shape = np.broadcast_shapes(a1.shape, chassis.batch_shape)
    a1, a2 = np.broadcast_to(a1, shape), np.broadcast_to(a2, shape)
    starts = []
    if guess is not None:
        if not isinstance(guess, (tuple, list)) or len(guess) != 3:
            raise InputError("guess", "must be a tuple (V_F, V_S, yaw_rate) of arrays",
                             type(guess).__name__)
        g = [np.asarray(x, dtype=float) for x in guess]
        if not all(np.all(np.isfinite(x)) for x in g):
            raise InputError("guess", "must be finite (no NaN or inf)")
        try:
            starts.append(np.stack(np.broadcast_arrays(*g, a1), axis=-1)[..., :3])
        except ValueError:
            raise InputError("guess", f"must broadcast against v1 {a1.shape}",
                             [x.shape for x in g]) from None
    fscale, mscale = _scales(chassis)
    fscale = np.broadcast_to(fscale, shape)
    mscale = np.broadcast_to(mscale, shape)
    floor = _residual_floor(chassis, a1, a2, fscale)
    from .fast import choose_backend

    if choose_backend(backend, a1.size, "steady_points") == "numba":
        from .fast import solve_steady_numba

        return solve_steady_numba(chassis, a1, a2, tol=tol, max_iter=max_iter, guess=guess,
                                  floor=floor)
    crit = np.maximum(tol, floor)
    starts.append(np.broadcast_to(initial_guess(chassis, a1, a2), shape + (3,)))
    track = np.broadcast_to(np.abs(chassis.y).mean(-1) * 2, shape)
    starts.append(np.stack([(a1 + a2) / 2, 0 * a1, (a2 - a1) / track], axis=-1))
    starts.append(np.zeros(shape + (3,)))

    # everything below works on flat arrays of the points still to solve
    size = int(np.prod(shape, dtype=np.int64))
    f1, f2 = a1.reshape(size), a2.reshape(size)
    ffs, fms, fcrit = fscale.reshape(size), mscale.reshape(size), crit.reshape(size)
    flat = _flat_chassis(chassis, shape)
    q = np.full((size, 3), np.nan)
    res = np.full(size, np.inf)
    its = np.zeros(size, dtype=int)
    done = np.zeros(size, dtype=bool)
    for q0 in starts:
        idx = np.flatnonzero(~done)
        if idx.size == 0:
            break
        q0 = np.reshape(q0, (size, 3))[idx]
        qn, rn, itn, okn = _newton(_take(flat, idx), f1[idx], f2[idx], np.array(q0, float),
                                   ffs[idx], fms[idx], fcrit[idx], max_iter)
        _keep_better(q, res, idx, qn, rn, okn)
        its[idx] += itn
        done[idx] = okn
    n_fallback = int(np.count_nonzero(~done))
    if n_fallback:
        idx = np.flatnonzero(~done)
        qn, rn, itn, okn = _fallback(_take(flat, idx), f1[idx], f2[idx], ffs[idx], fms[idx],
                                     fcrit[idx], max_iter)
        _keep_better(q, res, idx, qn, rn, okn)
        its[idx] += itn
        done[idx] = okn
    q, res = q.reshape(shape + (3,)), res.reshape(shape)
    its, done = its.reshape(shape), done.reshape(shape)
    out = np.where(done[..., None], q, np.nan)
    n_bad = int(np.count_nonzero(~done))
    msg = (f"converged at all {done.size} points" if n_bad == 0 else
           f"did not converge at {n_bad} of {done.size} points (a numerical failure: a "
           "steady state exists for every input, see doc/guarantees.md)")
    return SteadyState(v1=a1, v2=a2, V_F=out[..., 0], V_S=out[..., 1], yaw_rate=out[..., 2],
                       converged=done, residual=res, iterations=its,
                       settling_time=np.full(shape, np.nan), method="solve", message=msg,
                       info={"tol": tol, "residual_floor": floor, "fallback": n_fallback})


def _keep_better(q, res, idx, qn, rn, okn):
    """Store the new results of points ``idx`` where they converged or are better."""
    better = okn | (rn < res[idx])
    q[idx[better]] = qn[better]
    res[idx[better]] = rn[better]


def _residual_floor(chassis, v1, v2, fscale):
    """Smallest scaled residual double precision can resolve at each point (dimensionless).

    A force ``C_i s_i`` carries a rounding error of about ``eps C_i U`` with ``U`` the
    largest speed involved (a slip is a difference of speeds of size ``U``; a saturated
    force ``mu0 W s/u`` has the same bound because ``u >= mu0 W / C`` there). Summed over the
    contact points and scaled by ``M g``: ``8 eps sum(C_i) U / (M g)``.
    """
    u = np.maximum(np.abs(v1), np.abs(v2))
    csum = np.broadcast_to(chassis.slip_stiffness.sum(-1), u.shape)
    return 8 * np.finfo(float).eps * csum * np.maximum(u, 1e-3) / fscale


_FIELDS = ("x", "y", "load", "friction", "slip_stiffness")


def _flat_chassis(chassis: Chassis, shape) -> Chassis:
    """One robot as it is; a fleet broadcast to the points, as a flat fleet (size,)."""
    if chassis.batch_shape == ():
        return chassis
    n = chassis.n_points
    kw = {k: np.broadcast_to(getattr(chassis, k), shape + (n,)).reshape(-1, n)
          for k in _FIELDS}
    kw.update({k: np.broadcast_to(getattr(chassis, k), shape).reshape(-1)
               for k in ("mass", "yaw_inertia")})
    return Chassis(side=chassis.side, **kw)


def _take(chassis: Chassis, idx) -> Chassis:
    """The robots ``idx`` of a flat fleet (one robot is returned as it is)."""
    if chassis.batch_shape == ():
        return chassis
    return Chassis(side=chassis.side, mass=chassis.mass[idx],
                   yaw_inertia=chassis.yaw_inertia[idx],
                   **{k: getattr(chassis, k)[idx] for k in _FIELDS})


def _softer(chassis: Chassis, factor: float) -> Chassis:
    """The same robots with the slip stiffness ``C`` times ``factor``."""
    return Chassis(side=chassis.side, mass=chassis.mass, yaw_inertia=chassis.yaw_inertia,
                   **{k: getattr(chassis, k) * (factor if k == "slip_stiffness" else 1.0)
                      for k in _FIELDS})


def _fallback(ch, v1, v2, fscale, mscale, crit, max_iter):
    """Solve the points Newton missed: PTC from rest, then continuation in C, then PTC
    from the continuation's best point.

    Flat arrays (k,) of those points in, ``(q, res, its, ok)`` of shape (k,) out.
    """
    k = v1.shape[0]
    q = np.full((k, 3), np.nan)
    res = np.full(k, np.inf)
    its = np.zeros(k, dtype=int)
    # 1. pseudo-transient continuation from rest: follows the damped dynamics (eq. 2.7) to
    # the steady state the robot reaches from rest, and turns into Newton near it
    qn, rn, itn, ok = _ptc(ch, v1, v2, np.zeros((k, 3)), fscale, mscale, crit, 50 * max_iter)
    _keep_better(q, res, np.arange(k), qn, rn, ok)
    its += itn
    if ok.all():
        return q, res, its, ok
    # 2. continuation in the slip stiffness C, half a decade a stage: the steady state
    # moves continuously with C, and a small C makes the friction law smooth at the scale
    # of the slips; a stage that fails keeps the last start
    idx = np.flatnonzero(~ok)
    sub = _take(ch, idx)
    s1, s2, sf, sm, sc = v1[idx], v2[idx], fscale[idx], mscale[idx], crit[idx]
    qc = None
    for j in range(12, -1, -1):
        soft = sub if j == 0 else _softer(sub, 10.0 ** (-j / 2))
        if qc is None:
            qc = initial_guess(soft, s1, s2)
        fs, ms = (sf, sm) if j == 0 else (np.broadcast_to(x, s1.shape)
                                          for x in _scales(soft))
        cr = sc if j == 0 else np.maximum(sc, _residual_floor(soft, s1, s2, fs))
        qn, rn, itn, okn = _newton(soft, s1, s2, qc, fs, ms, cr, max_iter)
        its[idx] += itn
        qc = np.where(okn[:, None], qn, qc)
    _keep_better(q, res, idx, qn, rn, okn)
    ok[idx] = okn
    if not ok.all():
        # 3. PTC again, from the best point the continuation reached
        idx = np.flatnonzero(~ok)
        qn, rn, itn, okn = _ptc(_take(ch, idx), v1[idx], v2[idx], q[idx], fscale[idx],
                                mscale[idx], crit[idx], 50 * max_iter)
        _keep_better(q, res, idx, qn, rn, okn)
        its[idx] += itn
        ok[idx] = okn
    return q, res, its, ok


def _ptc(chassis, v1, v2, q, fscale, mscale, tol, max_iter):
    """Pseudo-transient continuation on eq. 3.1, flat arrays (k,).

    The residual of eq. 3.1 is ``D q'`` with ``D = diag(M, M, J)`` (eq. 2.7), so the
    linearly implicit Euler step ``(D/h - dR/dq) dq = R`` follows the damped dynamics for a
    small pseudo-time step ``h`` and is a Newton step for a large one. ``h`` starts at a
    tenth of the time the full friction force takes to change the speed by the largest
    side speed, grows after an accepted step by the ratio of successive residuals (at
    least 1.25x, so it cannot stall, and at most 4x) and shrinks 4x when a step gives a
    non-finite or more than doubled residual.
    """
    R, J = steady_jacobian(chassis, q[..., 0], q[..., 1], q[..., 2], v1, v2)
    res = _scaled(R, fscale, mscale)
    shape = res.shape
    m = np.broadcast_to(chassis.mass, shape)
    jz = np.broadcast_to(chassis.yaw_inertia, shape)
    mu_g = np.broadcast_to((chassis.friction * chassis.load).sum(-1), shape) / m
    u = np.maximum(np.maximum(np.abs(v1), np.abs(v2)), 1e-3)
    h = 0.1 * u / mu_g
    its = np.zeros(shape, dtype=int)
    ok = res <= tol
    best_q, best_res = q.copy(), res.copy()
    zero = np.zeros(shape)
    for _ in range(max_iter):
        work = ~ok
        if not work.any():
            break
        D = np.stack([np.stack([m / h, zero, zero], -1), np.stack([zero, m / h, zero], -1),
                      np.stack([zero, zero, jz / h], -1)], axis=-2)
        step, good = _solve3(D - J, R)
        step = np.where((work & good)[..., None], step, 0.0)
        q_try = q + step
        R_try, J_try = steady_jacobian(chassis, q_try[..., 0], q_try[..., 1], q_try[..., 2],
                                       v1, v2)
        r_try = _scaled(R_try, fscale, mscale)
        acc = work & good & np.isfinite(r_try) & (r_try <= 2 * res)
        grow = np.clip(res / np.where(r_try > 0, r_try, 1e-300), 1.25, 4.0)
        h = np.where(acc, h * grow, np.where(work, 0.25 * h, h))
        q = np.where(acc[..., None], q_try, q)
        R = np.where(acc[..., None], R_try, R)
        J = np.where(acc[..., None, None], J_try, J)
        res = np.where(acc, r_try, res)
        its += work
        improved = acc & (res < best_res)
        best_q = np.where(improved[..., None], q, best_q)
        best_res = np.where(improved, res, best_res)
        ok |= res <= tol
    return best_q, best_res, its, ok


def _scaled(R, fscale, mscale):
    return np.maximum(np.maximum(np.abs(R[..., 0]), np.abs(R[..., 1])) / fscale,
                      np.abs(R[..., 2]) / mscale)


def _newton(chassis, v1, v2, q, fscale, mscale, tol, max_iter):
    """Damped Newton on eq. 3.1 with a backtracking line search on the scaled residual.

    Flat arrays (k,) (``q`` (k, 3)); ``chassis`` one robot or a flat fleet (k,). Each
    iteration and each line-search trial evaluates only the points still working, so a
    few hard points do not cost a pass over the whole grid. A point whose Newton step
    gives no descent after 30 halvings stops (stalled). Returns ``(q, res, its, ok)``.
    """
    q = np.array(q, dtype=float)
    R, J = steady_jacobian(chassis, q[:, 0], q[:, 1], q[:, 2], v1, v2)
    res = _scaled(R, fscale, mscale)
    its = np.zeros(res.shape, dtype=int)
    ok = res <= tol
    alive = ~ok & np.isfinite(res)
    for _ in range(max_iter):
        w = np.flatnonzero(alive & ~ok)
        if w.size == 0:
            break
        step, good = _solve3(J[w], -R[w])
        step[~good] = 0.0
        qw, Rw, Jw, rw = q[w], R[w], J[w], res[w]
        cw = _take(chassis, w)
        alpha = np.ones(w.size)
        accepted = np.zeros(w.size, dtype=bool)
        for _ls in range(30):
            p = np.flatnonzero(~accepted)
            q_try = qw[p] + alpha[p, None] * step[p]
            R_try, J_try = steady_jacobian(_take(cw, p), q_try[:, 0], q_try[:, 1],
                                           q_try[:, 2], v1[w[p]], v2[w[p]])
            r_try = _scaled(R_try, fscale[w[p]], mscale[w[p]])
            # accept a step that reduces the residual (Armijo-like on the max norm)
            acc = r_try <= (1 - 1e-4 * alpha[p]) * rw[p]
            pa = p[acc]
            qw[pa], Rw[pa], Jw[pa], rw[pa] = q_try[acc], R_try[acc], J_try[acc], r_try[acc]
            accepted[pa] = True
            if accepted.all():
                break
            alpha[p[~acc]] *= 0.5
        q[w], R[w], J[w], res[w] = qw, Rw, Jw, rw
        its[w] += 1
        # no descent along the Newton step at these points: stop working on them
        alive[w[~accepted]] = False
        ok[w] = rw <= tol[w]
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
    settle_band = check_finite("settle_band", settle_band, nonnegative=True)
    if settle_band >= 1:
        raise InputError("settle_band", "must be < 1 (a fraction of the final value)",
                         settle_band)
    a1, a2 = check_speed_pair(v1, v2)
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
