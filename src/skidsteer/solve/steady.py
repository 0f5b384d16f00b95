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

import math
from dataclasses import dataclass, field

import numpy as np

from ..base.errors import (MAX_SPEED, InputError, SolverError, check_finite, check_int,
                           check_speed_pair)
from ..model.chassis import POINT_FIELDS, Chassis
from ..model.robot import as_chassis
from .backend import choose_backend
from .equations import steady_jacobian
from .internal import broadcast_flat as _flat_chassis, scaled as _scaled, scales as _scales
from .internal import solve3 as _solve3
from .stability import attach_stability

__all__ = ["SteadyState", "SolverError", "solve_steady_state", "initial_guess"]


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
    stable : bool, the state is locally stable (eq. 2.7 linearised,
        :mod:`skidsteer.solve.stability`); None where not computed. ``solve_steady_state``
        replaces an unstable root by the stable state reached from rest, or marks it

    The solver's record (``solve`` only, None or 0 for ``simulate`` unless stated):

    tol : dimensionless, the residual tolerance used (as ``residual``)
    residual_floor : dimensionless, per point (batch shape): the rounding floor of the
        scaled residual; a converged point has ``residual <= max(tol, residual_floor)``
    backend : ``"numpy"`` or ``"numba"``, the path that solved the batch
    fallback_points : points no Newton start converged, handed to the fallbacks
        (continuation in the slip stiffness, pseudo-transient continuation from rest)
    numpy_fallback_points : points the compiled kernel left unconverged, solved again by
        the numpy path (``backend="numba"`` only)
    unstable_repaired : unstable roots replaced by the stable state reached from rest
    unstable : converged points left unstable (``stable`` False)
    growth_rate : 1/s, per point, the largest real part of the eigenvalues of eq. 2.7
        linearised; only with ``attach_stability(..., growth=True)``
    integrator : ``simulate`` only: ``"batch"`` or ``"solve_ivp"``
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
    stable: np.ndarray | None = field(default=None, compare=False)
    tol: float | None = None
    residual_floor: np.ndarray | None = field(default=None, compare=False)
    backend: str = "numpy"
    fallback_points: int = 0
    numpy_fallback_points: int = 0
    unstable_repaired: int | None = None
    unstable: int | None = None
    growth_rate: np.ndarray | None = field(default=None, compare=False)
    integrator: str | None = None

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


def _convergence_message(n_bad: int, n: int) -> str:
    """The solve's message, the same on every backend."""
    if n_bad == 0:
        return f"converged at all {n} points"
    return (f"did not converge at {n_bad} of {n} points (a numerical failure: a steady "
            "state exists for every input, see doc/guarantees.md)")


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
        1 kg with C = 1e6 N s/m, reach it). ``residual_floor`` holds it per point.
    max_iter : int
        Newton iterations per start. A point that fails from the default start is tried
        again from the differential-drive and the resting twist, then by continuation in
        the slip stiffness (solving with ``C/10^6, C/10^5.5, ..., C``, each from the last,
        which smooths the nearly pure Coulomb law of stiff wheels), and at last by
        pseudo-transient continuation from rest (up to ``50 * max_iter`` implicit
        pseudo-time steps that follow the damped dynamics, eq. 2.7, and become Newton
        steps as the pseudo-time step grows; ``fallback_points`` counts the points
        that needed it).
    guess : tuple of arrays (V_F, V_S, yaw_rate), optional
        A start of your own (for example a neighbouring solution).
    backend : ``"auto"`` (default), ``"numba"`` or ``"numpy"``
        ``"numba"`` runs the same Newton iteration from the same starts in a compiled,
        parallel kernel and hands the points that no start converges to the numpy path
        (same results to the tolerance); ``"auto"`` uses numba if it is installed. See
        :mod:`skidsteer.solve.backend`.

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

    chassis = _chassis_of(robot)
    tol = check_finite("tol", tol, positive=True)
    max_iter = check_int("max_iter", max_iter, minimum=1, maximum=100_000)
    if guess is None and _plain_pair(v1, v2) and not chassis.batch_shape \
            and choose_backend(backend, v1.size, "steady_points") == "numba":
        # the common case (one robot, two float arrays of one shape): the kernel checks
        # the speeds as check_speed_pair does and copies them; a bad one raises below
        st = _solve_numba(chassis, v1, v2, tol=tol, max_iter=max_iter, guess=None,
                          one=True, checked=False)
        if st is not None:
            return st
    a1, a2 = check_speed_pair(v1, v2)
    bshape = chassis.batch_shape
    shape = np.broadcast_shapes(a1.shape, bshape) if bshape else a1.shape
    if a1.shape != shape:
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
    if choose_backend(backend, a1.size, "steady_points") == "numba":
        return _solve_numba(chassis, a1, a2, tol=tol, max_iter=max_iter,
                            guess=starts[0] if guess is not None else None, one=not bshape)
    fscale, mscale = _scales(chassis)
    fscale = np.broadcast_to(fscale, shape)
    mscale = np.broadcast_to(mscale, shape)
    floor = _residual_floor(chassis, a1, a2, fscale)
    crit = np.maximum(tol, floor)
    # the default starts, each made only if some point is left for it
    starts.append(lambda: np.broadcast_to(initial_guess(chassis, a1, a2), shape + (3,)))
    track = np.broadcast_to(np.abs(chassis.y).mean(-1) * 2, shape)
    starts.append(lambda: np.stack([(a1 + a2) / 2, 0 * a1, (a2 - a1) / track], axis=-1))
    starts.append(lambda: np.zeros(shape + (3,)))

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
        q0 = np.reshape(q0() if callable(q0) else q0, (size, 3))[idx]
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
    msg = _convergence_message(n_bad, done.size)
    st = SteadyState(v1=a1, v2=a2, V_F=out[..., 0], V_S=out[..., 1], yaw_rate=out[..., 2],
                     converged=done, residual=res, iterations=its,
                     settling_time=np.full(shape, np.nan), method="solve", message=msg,
                     tol=tol, residual_floor=np.broadcast_to(floor, shape),
                     fallback_points=n_fallback)
    # local stability of every point (eq. 2.7); unstable roots -> the state from rest
    return attach_stability(chassis, st)


#: Chassis of the last few Robots solved (a Robot is frozen), by identity.
_CHASSIS: dict = {}


def _chassis_of(robot) -> Chassis:
    """:func:`as_chassis`, remembering the Chassis of the last few Robot objects."""
    if isinstance(robot, Chassis):
        return robot
    hit = _CHASSIS.get(id(robot))
    if hit is not None and hit[0] is robot:
        return hit[1]
    chassis = as_chassis(robot)
    if not isinstance(robot, str):
        if len(_CHASSIS) >= 16:
            _CHASSIS.pop(next(iter(_CHASSIS)))
        _CHASSIS[id(robot)] = (robot, chassis)
    return chassis


def _one_robot(chassis: Chassis) -> bool:
    """True if the chassis is one robot (every array one row of contact points)."""
    return (chassis.mass.ndim == 0 and chassis.yaw_inertia.ndim == 0
            and all(getattr(chassis, k).ndim == 1 for k in _FIELDS))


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
    csum = np.broadcast_to(np.maximum(chassis.slip_stiffness,
                                      chassis.slip_stiffness_lateral).sum(-1), u.shape)
    return 8 * np.finfo(float).eps * csum * np.maximum(u, 1e-3) / fscale


_FIELDS = POINT_FIELDS


def _take(chassis: Chassis, idx) -> Chassis:
    """The robots ``idx`` of a flat fleet (one robot is returned as it is)."""
    if _one_robot(chassis):
        return chassis
    return chassis.with_arrays(mass=chassis.mass[idx], yaw_inertia=chassis.yaw_inertia[idx],
                               **{k: getattr(chassis, k)[idx] for k in _FIELDS})


def _softer(chassis: Chassis, factor: float) -> Chassis:
    """The same robots with the slip stiffness ``C`` times ``factor``."""
    return chassis.with_arrays(slip_stiffness=chassis.slip_stiffness * factor,
                               slip_stiffness_lateral=chassis.slip_stiffness_lateral * factor)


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


def _rows_cols(shape, block):
    """How :func:`skidsteer.solve._engine.newton` walks the points: rows of the last
    axis (warm-started from the row before) when that axis fills a block of lanes, else
    one row of independent points."""
    size = math.prod(shape)
    if len(shape) >= 2 and shape[-1] >= block:
        return size // shape[-1], shape[-1]
    return 1, size


def _kernel_input(a) -> np.ndarray:
    """``a`` flat for a kernel: the array itself when it is C-contiguous, writeable
    float64 (one array type per kernel: no recompilation), else a copy."""
    if a.dtype == np.float64 and a.flags.c_contiguous and a.flags.writeable:
        return a.reshape(-1)
    return np.array(a, dtype=float, order="C").reshape(-1)


#: Per single robot (by identity, a Chassis is immutable): the constants of its rounding
#: floor from the packed robot, ``(8 eps sum(C_i), 1 / (M g))``.
_FLOOR: dict = {}


def _floor_constants(chassis):
    hit = _FLOOR.get(id(chassis))
    if hit is not None and hit[0] is chassis:
        return hit[1]
    from .backend import pack

    _law, P, RB = pack(chassis)
    csum = float(np.sum(np.maximum(P[0, :, 7], P[0, :, 7] * P[0, :, 9])))
    out = (8 * float(np.finfo(float).eps) * csum, 1.0 / float(RB[0, 2]))
    if len(_FLOOR) >= 16:
        _FLOOR.pop(next(iter(_FLOOR)))
    _FLOOR[id(chassis)] = (chassis, out)
    return out


#: Read-only NaN arrays by shape (``settling_time`` of a solve; shared, never written).
_NAN: dict = {}


def _nan_view(shape):
    hit = _NAN.get(shape)
    if hit is None:
        if len(_NAN) >= 16:
            _NAN.pop(next(iter(_NAN)))
        hit = _NAN[shape] = np.broadcast_to(np.nan, shape)
    return hit


_F8 = np.dtype(np.float64)


def _plain_pair(v1, v2) -> bool:
    """True if ``v1, v2`` are non-empty float64 numpy arrays of one shape that a kernel
    reads as they are (C-contiguous, writeable)."""
    if type(v1) is not np.ndarray or type(v2) is not np.ndarray or v1.dtype != _F8 \
            or v2.dtype != _F8 or v1.shape != v2.shape or not v1.size:
        return False
    f1, f2 = v1.flags, v2.flags
    return f1.c_contiguous and f2.c_contiguous and f1.writeable and f2.writeable


#: Convergence messages by number of points (all converged).
_MESSAGES: dict = {}


def _solve_numba(chassis, a1, a2, *, tol, max_iter, guess, one, checked=True):
    """Steady states at points ``a1, a2`` (m/s, one common shape) with the compiled engine
    (:func:`skidsteer.solve._engine.newton`), for any chassis, stability included.

    ``guess`` the own starts (shape + (3,)) or None; ``one``: the chassis is one robot.
    ``checked``: the speeds passed :func:`check_speed_pair` (else they are the caller's
    plain arrays, :func:`_plain_pair`: the kernel applies the same test, and copies them;
    returns None if one fails it, for the caller to raise the check's error).

    The kernel converges to ``tol``; the points it leaves unconverged (including those
    whose rounding floor, :func:`_residual_floor`, lies above ``tol``) are solved again by
    the numpy path, with its further fallbacks; ``numpy_fallback_points`` counts
    them. The stability flags are the kernel's Routh-Hurwitz test at each root (or the
    numpy path's for the points it solved); when no converged point is unstable the
    result is the one :func:`~skidsteer.solve.stability.attach_stability` would return
    (nothing to repair or mark), built once; else it repairs or marks them. For a chassis
    with load transfer, whose kernel flags are those of eq. 3.1's Jacobian (the
    steady-motion loads), ``attach_stability`` decides on the dynamics of eq. 2.7.
    """
    from .backend import newton_numba

    shape = a1.shape
    v1, v2 = _kernel_input(a1), _kernel_input(a2)
    if guess is None:
        q0 = None
        rows, cols = _rows_cols(shape, 32) if one else (1, v1.size)
    else:
        q0 = np.array(guess, dtype=float, order="C").reshape(-1, 3)
        rows, cols = 1, v1.size
    out, its, flags, counts = newton_numba(
        chassis, shape, v1, v2, q0, rows, cols, tol, max_iter,
        _floor_constants(chassis) if one else (0.0, 1.0), math.inf if checked else MAX_SPEED)
    if counts[2]:
        return None               # a speed the checks refuse: they raise the error
    n_bad, n_unstable = int(counts[0]), int(counts[1])
    N = v1.size
    if not checked:
        a1, a2 = out[5, ...], out[6, ...]      # (index with ...: 0-d arrays stay arrays)
    if one:                 # _residual_floor from the packed robot (the same numbers)
        floor = out[4, ...]
    else:
        floor = _residual_floor(chassis, a1, a2,
                                np.broadcast_to(_scales(chassis)[0], shape))
    n_fallback = n_numpy = 0
    if n_bad:
        q, res, it, ok, stable = (out[:3].reshape(3, N), out[3].reshape(N), its.reshape(N),
                                  flags[0].reshape(N), flags[1].reshape(N))
        bad = np.flatnonzero(~ok)
        n_numpy = int(bad.size)
        sub = chassis if one else _take(_flat_chassis(chassis, shape), bad)
        g = None if q0 is None else (q0[bad, 0], q0[bad, 1], q0[bad, 2])
        st = solve_steady_state(sub, v1[bad], v2[bad], tol=tol, max_iter=max_iter, guess=g,
                                backend="numpy")
        q[0, bad], q[1, bad], q[2, bad] = st.V_F, st.V_S, st.yaw_rate
        res[bad] = st.residual
        it[bad] = st.iterations     # the numpy path repeats the first start
        ok[bad] = st.converged
        stable[bad] = st.stable
        n_fallback = st.fallback_points
        q[:, ~ok] = np.nan
        n_bad = int(np.count_nonzero(~ok))
        n_unstable = int(np.count_nonzero(ok & ~stable))
        msg = _convergence_message(n_bad, N)
    else:
        msg = _MESSAGES.get(N)
        if msg is None:
            if len(_MESSAGES) >= 64:
                _MESSAGES.pop(next(iter(_MESSAGES)))
            msg = _MESSAGES[N] = _convergence_message(0, N)
    done = n_unstable == 0 and not chassis.has_load_transfer
    # done: attach_stability's result when it has nothing to repair or mark
    st = _new_state(v1=a1, v2=a2, V_F=out[0, ...], V_S=out[1, ...], yaw_rate=out[2, ...],
                    converged=flags[0, ...], residual=out[3, ...], iterations=its,
                    settling_time=_nan_view(shape), method="solve", message=msg,
                    stable=flags[1, ...] if done else None, tol=tol, residual_floor=floor,
                    backend="numba", fallback_points=n_fallback,
                    numpy_fallback_points=n_numpy, unstable_repaired=0 if done else None,
                    unstable=0 if done else None, growth_rate=None, integrator=None)
    if done:
        return st
    if chassis.has_load_transfer:
        # the kernel's Routh-Hurwitz test reads eq. 3.1's Jacobian, whose loads move
        # with the steady-motion accelerations; the stability of eq. 2.7 with the
        # actual accelerations is decided on the numpy path (solve/stability.py)
        return attach_stability(chassis, st, stable=None)
    return attach_stability(chassis, st, stable=flags[1, ...])


def _new_state(**fields) -> SteadyState:
    """``SteadyState(**fields)``, every field given, without the frozen dataclass's
    ``__init__`` (one ``object.__setattr__`` a field: 2 us, a few percent of a solve of the
    paper's grid); tests/test_speed.py checks that both give the same object."""
    st = object.__new__(SteadyState)
    st.__dict__.update(fields)
    return st
