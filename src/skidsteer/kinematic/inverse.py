"""Inverse quasi-kinematic model: the side speeds that give a wanted twist (a ``cmd_vel``).

The forward steady state (eq. 3.1) maps two inputs ``(v1, v2)`` to three outputs
``(V_F, V_S, phi')``. Only two outputs can be chosen: the inverse takes the forward speed
``V_F`` (m/s) and the yaw rate ``phi'`` (rad/s) that a controller asks for, and returns the
side speeds that produce them in steady state together with the lateral speed ``V_S`` that
comes with them (it is not controllable).

Two inverses:

- :func:`inverse_steady_state` solves eq. 3.1 directly, with ``V_F`` and ``phi'`` given and
  ``(v1, v2, V_S)`` unknown: damped Newton with the exact Jacobian, all points at once.
- :func:`map_inverse` inverts the bilinear interpolant of a stored
  :class:`~skidsteer.kinematic.qkmap.SteadyStateMap` (damped Newton on the interpolant, cell by cell).

Both report every point: ``converged``, ``residual``, ``feasible`` (converged and within the
wheel-speed limit ``v_max``) and a message naming the infeasible requests. Speeds beyond
``v_max`` are never clipped silently; ``saturate=True`` scales them down explicitly and
flags the points it changed.

This is the slip feed-forward that a ROS ``diff_drive_controller`` lacks: it turns a
``cmd_vel`` into wheel speeds that account for skidding.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.dynamics import contact_state
from ..base.errors import MAX_SPEED, InputError, check_finite
from ..solve._arith import bilinear_cell3, bilinear_slopes
from ..solve.equations import contact_partials, steady_jacobian
from ..solve.internal import broadcast_flat, scaled, scales, solve3, take_robots
from ..solve.steady import solve_steady_state

__all__ = ["InverseResult", "inverse_steady_state", "map_inverse", "spin_multiplier"]


@dataclass(frozen=True)
class InverseResult:
    """Side speeds for requested twists. Arrays have the batch shape (...) of the request.

    Attributes
    ----------
    V_F : m/s, requested forward speed of the COG
    yaw_rate : rad/s, requested yaw rate
    v1, v2 : m/s, left and right side speeds; NaN where not converged. With
        ``saturate=True`` the speeds of points beyond ``v_max`` are the scaled-down ones.
    V_S : m/s, lateral speed of the COG that comes with ``(v1, v2)`` in steady state (for
        saturated points: the lateral speed of the scaled-down speeds)
    converged : bool, the inverse problem was solved to the tolerance
    residual : dimensionless, scaled residual of the equations solved (see
        :class:`~skidsteer.solve.steady.SteadyState`; for :func:`map_inverse` the max of
        ``|dV_F|`` (m/s) and ``|d phi'| b/2`` (m/s) of the interpolant)
    feasible : bool, converged and ``max(|v1|, |v2|) <= v_max``
    saturated : bool, ``saturate=True`` scaled these points' speeds down to ``v_max``
    iterations : int, Newton iterations used
    v_max : m/s or None, the wheel-speed limit checked
    method : ``"solve"`` or ``"map"``
    message : summary naming the first infeasible request
    infeasible : bool, proven to have no steady state (``solve`` only; see
        :func:`inverse_steady_state`); a request not converged and not proven infeasible
        was not found
    """

    V_F: np.ndarray
    yaw_rate: np.ndarray
    v1: np.ndarray
    v2: np.ndarray
    V_S: np.ndarray
    converged: np.ndarray
    residual: np.ndarray
    feasible: np.ndarray
    saturated: np.ndarray
    iterations: np.ndarray
    v_max: float | None
    method: str
    message: str
    info: dict = field(default_factory=dict, compare=False)
    infeasible: np.ndarray | None = None

    @property
    def success(self) -> bool:
        """True if every request was solved and is within the wheel-speed limit."""
        return bool(np.all(self.feasible))

    @property
    def status(self) -> int:
        """0 if every request is feasible, else the number of infeasible requests."""
        return int(np.size(self.feasible) - np.count_nonzero(self.feasible))


def _requests(V_F, yaw_rate):
    """The requests, checked as every input is (real numbers, finite, the speed limits)."""
    from ..base.errors import MAX_YAW_RATE, check_speeds, real_array

    a = check_speeds("V_F", V_F)
    r = real_array("yaw_rate", yaw_rate, "numbers (rad/s)")
    if not np.all(np.isfinite(r)):
        raise InputError("yaw_rate", "must be finite (no NaN or inf)")
    if r.size and float(np.max(np.abs(r))) > MAX_YAW_RATE:
        raise InputError("yaw_rate", f"must be within +-{MAX_YAW_RATE:g} rad/s",
                         float(r.flat[int(np.argmax(np.abs(r)))]))
    try:
        return np.broadcast_arrays(a, r)
    except ValueError:
        raise InputError("yaw_rate", f"must broadcast against V_F {a.shape}", r.shape) from None


def _check_vmax(v_max):
    return None if v_max is None else check_finite("v_max", v_max, positive=True)


def spin_multiplier(robot, spin_speed: float = 0.25) -> float:
    """``chi = b_eq / b`` at spin in place (eq. 3.2), dimensionless.

    ``b_eq = 2 spin_speed / f3(-spin_speed, spin_speed)``; ``b`` is twice the mean lateral
    distance of the contact points (the track of a four-wheel robot).
    """
    from ..model.robot import as_chassis

    chassis = as_chassis(robot)
    spin_speed = check_finite("spin_speed", spin_speed, positive=True)
    return float(np.squeeze(_spin_chi(chassis, spin_speed)))


def _spin_chi(chassis, spin_speed: float = 0.25) -> np.ndarray:
    """:func:`spin_multiplier` of each robot of a chassis (shape ``chassis.batch_shape``)."""
    st = solve_steady_state(chassis, -spin_speed, spin_speed).check()
    track = 2.0 * np.abs(chassis.y).mean(-1)
    return 2.0 * spin_speed / st.yaw_rate / track


def _inverse_system(chassis, V_F, r, q):
    """Residuals of eq. 3.1 and their Jacobian with respect to ``q = (v1, v2, V_S)``."""
    v1, v2, vs = q[..., 0], q[..., 1], q[..., 2]
    R, Jq = steady_jacobian(chassis, V_F, vs, r, v1, v2)
    c = contact_state(chassis, V_F, vs, r, v1, v2)
    fs, _fl, ss_, _sl = contact_partials(chassis, c)
    x, y = chassis.x, chassis.y
    left = chassis.is_left
    cols = []
    for mask in (left, ~left):                  # ds_i/dv_side = 1 on that side (eq. 2.3)
        dF, dS = np.where(mask, fs, 0.0), np.where(mask, ss_, 0.0)
        cols.append(np.stack([dF.sum(-1), dS.sum(-1), (x * dS - y * dF).sum(-1)], axis=-1))
    cols.append(Jq[..., :, 1])                  # d/dV_S, from the forward Jacobian
    return R, np.stack(np.broadcast_arrays(*cols), axis=-1)


def inverse_steady_state(robot, V_F, yaw_rate, *, v_max: float | None = None,
                         saturate: bool = False, tol: float = 1e-12, max_iter: int = 60,
                         guess=None) -> InverseResult:
    """Side speeds ``(v1, v2)`` whose steady state has forward speed ``V_F`` and yaw rate
    ``yaw_rate``, by solving eq. 3.1 with the inputs as unknowns.

    Parameters
    ----------
    robot : Robot, preset name, TOML path or Chassis
    V_F : array_like, m/s
        Requested forward speed of the COG.
    yaw_rate : array_like, rad/s
        Requested yaw rate (counter-clockwise positive); broadcasts against ``V_F``.
    v_max : float, m/s, optional
        Wheel-speed limit of the robot: a solution with ``|v1|`` or ``|v2| > v_max`` is
        reported infeasible (``feasible`` False, named in ``message``).
    saturate : bool
        If True, an infeasible solution's speeds are multiplied by
        ``v_max / max(|v1|, |v2|)`` (the curvature of the path is kept approximately, the
        speed is reduced), ``saturated`` is set, and ``V_S`` is that of the scaled speeds.
        They stay ``feasible=False``: the requested twist is not delivered.
    tol : float
        Convergence: scaled residual at most ``tol``.
    max_iter : int
        Newton iterations per start.
    guess : tuple (v1, v2, V_S) of arrays, m/s, optional
        A start of your own (for example the previous control step's solution), tried
        first.

    Starts, in order, for the points not yet solved: ``guess``; the equivalent
    differential drive at spin in place (``chi``, eq. 3.2) with the forward model's
    ``V_S``; then the nearest points of a forward map (``(V_F, phi')`` of a 41 x 41 grid
    of side speeds wide enough for the request), up to eight of them, each also by
    continuation from its twist to the request in four stages (at high yaw rates the
    twist is far from the differential drive's).

    A request is *proven infeasible* (``infeasible`` True, never "not found") when the
    centripetal force it needs exceeds what friction can give: in steady state
    ``(sum F_i, sum S_i) = M phi' (-V_S, V_F)`` (eq. 3.1) and every contact force is at
    most ``mu0 W_i`` (eq. 2.4), so ``M |phi' V_F| <= sum mu0 W_i``. A request that is not
    proven infeasible and that no start solves is "not found".

    Returns
    -------
    InverseResult

    Examples
    --------
    >>> import skidsteer as ss
    >>> from skidsteer.kinematic.inverse import inverse_steady_state
    >>> inv = inverse_steady_state("utar", 0.3, 0.2)
    >>> bool(inv.converged), round(float(inv.v1), 3), round(float(inv.v2), 3)
    (True, 0.219, 0.381)
    """
    from ..model.robot import as_chassis

    chassis = as_chassis(robot)
    v_max = _check_vmax(v_max)
    tol = check_finite("tol", tol, positive=True)
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) or max_iter < 1:
        raise InputError("max_iter", "must be a whole number >= 1", max_iter)
    a, r = _requests(V_F, yaw_rate)
    shape = np.broadcast_shapes(a.shape, chassis.batch_shape)
    a, r = np.broadcast_to(a, shape), np.broadcast_to(r, shape)
    user = None
    if guess is not None:
        try:
            user = np.stack(np.broadcast_arrays(*[np.asarray(g, dtype=float) for g in guess],
                                                a), axis=-1)[..., :3].copy()
        except (ValueError, TypeError):
            raise InputError("guess", "must be three arrays (v1, v2, V_S) that broadcast "
                             f"against the request {shape}") from None
        if not np.all(np.isfinite(user)):
            raise InputError("guess", "must be finite")
    size = int(np.prod(shape, dtype=np.int64))
    flat = broadcast_flat(chassis, shape)
    fa, fr = a.reshape(size), r.reshape(size)
    fscale, mscale = (np.broadcast_to(s_, shape).reshape(size) for s_ in scales(chassis))
    # proof of infeasibility: M |r V_F| > sum mu0 W_i (eq. 3.1 with eq. 2.4's bound)
    muw = np.broadcast_to((chassis.friction * chassis.load).sum(-1), shape).reshape(size)
    mass = np.broadcast_to(chassis.mass, shape).reshape(size)
    proven = mass * np.abs(fr * fa) > muw * (1 + 1e-12)
    q = np.full((size, 3), np.nan)
    res = np.full(size, np.inf)
    its = np.zeros(size, dtype=int)
    ok = np.zeros(size, dtype=bool)
    neighbours = []
    for start in _starts(chassis, flat, fa, fr, user, size, shape, neighbours):
        _attempt(flat, fa, fr, start, ~ok & ~proven, q, res, its, ok, fscale, mscale, tol,
                 max_iter)
        if not np.any(~ok & ~proven):
            break       # every request solved or proven: the next starts would not be tried
    # continuation from the forward map: from a neighbour's own twist to the request in
    # four stages, each solved from the last (follows the branch through folds)
    for start, twist in neighbours:
        idx = np.flatnonzero(~ok & ~proven)
        if idx.size == 0:
            break
        qc = start.q[idx].copy()
        done = np.ones(idx.size, dtype=bool)
        for t in (0.25, 0.5, 0.75, 1.0):
            ta = (1 - t) * twist[idx, 0] + t * fa[idx]
            tr = (1 - t) * twist[idx, 1] + t * fr[idx]
            qn, rn, itn, okn = _newton_inverse(_take(flat, idx), ta, tr, qc, fscale[idx],
                                               mscale[idx], tol, max_iter)
            its[idx] += itn
            qc = np.where(okn[:, None], qn, qc)
            done &= okn
        better = done & (rn < res[idx])
        q[idx[better]], res[idx[better]] = qn[better], rn[better]
        ok[idx[done]] = True
    q = np.where(ok[:, None], q, np.nan).reshape(shape + (3,))
    ok, res, its = ok.reshape(shape), res.reshape(shape), its.reshape(shape)
    v1, v2, vs = q[..., 0], q[..., 1], q[..., 2]
    out = _finish(chassis, a, r, v1, v2, vs, ok, res, its, v_max, saturate, "solve",
                  proven=proven.reshape(shape))
    return out


@dataclass(frozen=True)
class _Start:
    q: np.ndarray          # (size, 3) starts (v1, v2, V_S)
    valid: np.ndarray      # (size,) where the start is defined


def _attempt(flat, fa, fr, start, todo, q, res, its, ok, fscale, mscale, tol, max_iter):
    """Newton from ``start`` at the points ``todo`` where it is defined; keeps the better."""
    idx = np.flatnonzero(todo & start.valid)
    if idx.size == 0:
        return
    qn, rn, itn, okn = _newton_inverse(_take(flat, idx), fa[idx], fr[idx], start.q[idx],
                                       fscale[idx], mscale[idx], tol, max_iter)
    better = okn | (rn < res[idx])
    q[idx[better]], res[idx[better]] = qn[better], rn[better]
    its[idx] += itn
    ok[idx] = okn


def _starts(chassis, flat, a, r, user, size, shape, neighbours):
    """The starts of :func:`inverse_steady_state`, made only when needed (a generator);
    the forward-map starts are also appended to ``neighbours`` with their twists
    ``(V_F, yaw_rate)`` (size, 2), for the continuation."""
    if user is not None:
        yield _Start(user.reshape(size, 3), np.ones(size, dtype=bool))
    chi = _spin_chi(chassis)         # one per robot of a fleet
    track = 2.0 * np.abs(chassis.y).mean(-1)
    half = np.broadcast_to(0.5 * chi * track, shape).reshape(size) * r
    g1, g2 = a - half, a + half
    # a request whose equivalent-drive start lies beyond the speed check (a huge yaw rate)
    # gets no such start: its side speeds would not be a valid input of the forward solve
    inside = (np.abs(g1) <= MAX_SPEED) & (np.abs(g2) <= MAX_SPEED)
    g1, g2 = np.where(inside, g1, 0.0), np.where(inside, g2, 0.0)
    st = solve_steady_state(flat, g1, g2)
    yield _Start(np.stack([g1, g2, np.where(st.converged, st.V_S, 0.0)], axis=-1), inside)
    # continuation from a forward map: the nearest grid points in (V_F, r b/2) space
    from scipy.spatial import cKDTree

    n = 41
    span = float(min(MAX_SPEED, 2.5 * np.max(np.abs(a) + np.abs(half)) + 0.5))
    axis = np.linspace(-span, span, n)
    V1, V2 = (x.ravel() for x in np.meshgrid(axis, axis, indexing="ij"))
    if chassis.batch_shape == ():
        fw = solve_steady_state(chassis, V1, V2)
        hb = float(np.mean(track)) / 2
        keep = fw.converged & (fw.stable if fw.stable is not None else True)
        pts = np.stack([fw.V_F[keep], fw.yaw_rate[keep] * hb], axis=-1)
        if pts.shape[0] == 0:
            return
        tree = cKDTree(pts)
        kmax = min(8, pts.shape[0])
        _, nearest = tree.query(np.stack([a, r * hb], axis=-1), k=kmax)
        nearest = nearest.reshape(size, kmax)
        fv1, fv2, fvs = V1[keep], V2[keep], fw.V_S[keep]
        fvf, fyr = fw.V_F[keep], fw.yaw_rate[keep]
        for j in range(kmax):
            kk = nearest[:, j]
            start = _Start(np.stack([fv1[kk], fv2[kk], fvs[kk]], axis=-1),
                           np.ones(size, dtype=bool))
            neighbours.append((start, np.stack([fvf[kk], fyr[kk]], axis=-1)))
            yield start


def _take(chassis, idx):

    return take_robots(chassis, idx)


def _damped_newton(system, solve, q, tol, max_iter, halvings, project=None):
    """Damped Newton with a backtracking (Armijo) line search, all points at once: the
    numpy loop of both inverses.

    ``system(q) -> (R, J, res)``: residuals (..., k), Jacobian (..., k, k) and scaled
    residual (...); ``solve(J, R) -> (step, good)`` the Newton step ``-J^-1 R`` and where
    it exists; ``project(q)`` maps a trial onto the admissible set (the map's grid), or
    None. A point stops when ``res <= tol``, when ``halvings`` halvings of its step give
    no descent, or after ``max_iter`` iterations. Returns ``(q, res, its, ok)``.
    """
    q = np.array(q, dtype=float)
    R, J, res = system(q)
    shape = res.shape
    its = np.zeros(shape, dtype=int)
    active = np.isfinite(res)
    for _ in range(max_iter):
        work = active & (res > tol)
        if not work.any():
            break
        step, good = solve(J, R)
        step = np.where((work & good)[..., None], step, 0.0)
        alpha = np.ones(shape)
        accepted = ~work
        for _ls in range(halvings):
            q_try = q + alpha[..., None] * step
            if project is not None:
                q_try = project(q_try)
            q_try = np.where(accepted[..., None], q, q_try)
            R_try, J_try, r_try = system(q_try)
            acc = ~accepted & np.isfinite(r_try) & (r_try <= (1 - 1e-4 * alpha) * res)
            q = np.where(acc[..., None], q_try, q)
            R = np.where(acc[..., None], R_try, R)
            J = np.where(acc[..., None, None], J_try, J)
            res = np.where(acc, r_try, res)
            accepted |= acc
            if accepted.all():
                break
            alpha = np.where(accepted, alpha, 0.5 * alpha)
        its += work
        active &= accepted | ~work          # no descent: stop working on the point
    return q, res, its, res <= tol


def _newton_inverse(chassis, a, r, q, fscale, mscale, tol, max_iter):
    """Damped Newton on eq. 3.1 for ``q = (v1, v2, V_S)``, flat arrays (k,) (``q`` (k, 3)),
    with a backtracking line search on the scaled residual. Returns ``(q, res, its, ok)``."""
    def system(qq):
        R, J = _inverse_system(chassis, a, r, qq)
        return R, J, scaled(R, fscale, mscale)

    def solve(J, R):
        return solve3(J, -R)

    return _damped_newton(system, solve, q, tol, max_iter, 30)


def _finish(chassis, a, r, v1, v2, vs, ok, res, its, v_max, saturate, method,
            outside=None, proven=None):
    peak = np.maximum(np.abs(v1), np.abs(v2))
    within = np.ones(a.shape, dtype=bool) if v_max is None else peak <= v_max * (1 + 1e-12)
    feasible = ok & within
    saturated = np.zeros(a.shape, dtype=bool)
    if saturate:
        if v_max is None:
            raise InputError("saturate", "needs v_max")
        saturated = ok & ~within
        if saturated.any():
            k = np.where(saturated, v_max / np.where(saturated, peak, 1.0), 1.0)
            v1, v2 = v1 * k, v2 * k
            if method == "solve":
                st = solve_steady_state(chassis, np.where(saturated, v1, 0.0),
                                        np.where(saturated, v2, 0.0))
                vs = np.where(saturated, st.V_S, vs)
            else:
                vs = np.where(saturated, chassis.twist(v1, v2, bounds="clip")[1], vs)
    n = a.size
    bad = ~feasible
    if not bad.any():
        msg = f"all {n} requests feasible" + ("" if v_max is None else
                                              f" within |v| <= {v_max:g} m/s")
    else:
        idx = tuple(np.argwhere(bad)[0]) if bad.ndim else ()
        why = []
        proven_ = np.zeros(a.shape, dtype=bool) if proven is None else proven
        n_proven = int(np.count_nonzero(~ok & proven_))
        n_nc = int(np.count_nonzero(~ok & ~proven_))
        n_out = int(np.count_nonzero(ok & ~within))
        if n_proven:
            why.append(f"{n_proven} proven infeasible (the centripetal force M |yaw_rate "
                       "V_F| exceeds the friction limit sum mu0 W_i: no steady state has "
                       "this twist)")
        if n_nc:
            why.append(f"{n_nc} not solved" + (" (outside the map)" if outside is not None
                                                and np.any(outside) else
                                                " (no steady state with this twist found; "
                                                "not proven infeasible)"))
        if n_out:
            why.append(f"{n_out} need a side speed beyond v_max = {v_max:g} m/s"
                       + (" (scaled down: saturate=True)" if saturate else ""))
        msg = (f"{int(bad.sum())} of {n} requests infeasible: " + ", ".join(why)
               + f"; first at V_F={a[idx]:.4g} m/s, yaw_rate={r[idx]:.4g} rad/s")
    return InverseResult(V_F=a, yaw_rate=r, v1=v1, v2=v2, V_S=vs, converged=ok, residual=res,
                         feasible=feasible, saturated=saturated, iterations=its, v_max=v_max,
                         method=method, message=msg,
                         infeasible=(np.zeros(a.shape, dtype=bool) if proven is None
                                     else np.asarray(proven) & ~ok))


def map_inverse(steady_map, V_F, yaw_rate, *, v_max: float | None = None,
                saturate: bool = False, tol: float = 1e-12, max_iter: int = 50,
                guess=None) -> InverseResult:
    """Side speeds at which a map's bilinear interpolant gives ``(V_F, yaw_rate)``.

    Damped Newton on the two equations ``f1(v1, v2) = V_F``, ``f3(v1, v2) = yaw_rate`` of
    the interpolant (section 3), with the interpolant's exact derivative in the current
    cell; points whose solution leaves the map's grid are reported not converged
    (``converged`` False, "outside the map"), never extrapolated.

    Parameters
    ----------
    steady_map : SteadyStateMap
    V_F : array_like, m/s;  yaw_rate : array_like, rad/s
    v_max : float, m/s, optional;  saturate : bool
        As in :func:`inverse_steady_state` (saturated ``V_S`` from the map).
    tol : float, m/s
        On ``max(|dV_F|, |d phi'| * b/2)`` with ``b`` the track of the map's robot (or 1 m).
    max_iter : int
    guess : tuple (v1, v2) of arrays, m/s, optional; default the map's own equivalent
        differential drive at the largest spin-in-place point of its grid.

    Returns
    -------
    InverseResult (``V_S`` from the interpolant, ``method="map"``)
    """
    m = steady_map
    v_max = _check_vmax(v_max)
    tol = check_finite("tol", tol, positive=True)
    if m.v1.size < 2 or m.v2.size < 2:
        raise InputError("map", "needs at least 2 x 2 grid points to be inverted",
                         (m.v1.size, m.v2.size))
    a, r = _requests(V_F, yaw_rate)
    half_track = 0.5 * (m.robot.track if m.robot is not None else 1.0)
    lo1, hi1, lo2, hi2 = m.v1[0], m.v1[-1], m.v2[0], m.v2[-1]
    if guess is None:
        s = min(hi2, -lo1, -lo2, hi1)
        if s > 0:
            f3 = m.twist(-s, s, strict=False)[2]
            b_eq = float(2 * s / f3) if np.isfinite(f3) and f3 != 0 else 2 * half_track
        else:
            b_eq = 2 * half_track
        q = np.stack([a - 0.5 * b_eq * r, a + 0.5 * b_eq * r], axis=-1)
    else:
        q = np.stack(np.broadcast_arrays(*[np.asarray(g, dtype=float) for g in guess[:2]], a),
                     axis=-1)[..., :2].copy()
    def project(qq):
        qq = np.array(qq, dtype=float)
        qq[..., 0] = np.clip(qq[..., 0], lo1, hi1)
        qq[..., 1] = np.clip(qq[..., 1], lo2, hi2)
        return qq

    def system(qq):
        f, g = _bilinear_with_gradient(m, qq)
        R = np.stack([f[0] - a, f[2] - r], axis=-1)
        J = np.stack([np.stack([g[0][0], g[0][1]], -1), np.stack([g[2][0], g[2][1]], -1)],
                     axis=-2)
        return R, J, np.maximum(np.abs(R[..., 0]), np.abs(R[..., 1]) * half_track)

    def solve(J, R):
        J00, J01, J10, J11 = J[..., 0, 0], J[..., 0, 1], J[..., 1, 0], J[..., 1, 1]
        det = J00 * J11 - J01 * J10
        good = np.abs(det) > 1e-300
        sd = np.where(good, det, 1.0)
        return np.stack([-(J11 * R[..., 0] - J01 * R[..., 1]) / sd,
                         -(-J10 * R[..., 0] + J00 * R[..., 1]) / sd], axis=-1), good

    q, res, its, ok = _damped_newton(system, solve, project(q), tol, max_iter, 40, project)
    fvals = _bilinear_with_gradient(m, q)[0]
    on_edge = ((q[..., 0] <= lo1) | (q[..., 0] >= hi1) | (q[..., 1] <= lo2)
               | (q[..., 1] >= hi2))
    outside = ~ok & on_edge
    v1 = np.where(ok, q[..., 0], np.nan)
    v2 = np.where(ok, q[..., 1], np.nan)
    vs = np.where(ok, fvals[1], np.nan)
    out = _finish(_MapTwist(m), a, r, v1, v2, vs, ok, res, its, v_max, saturate, "map",
                  outside=outside)
    return out


@dataclass(frozen=True)
class _MapTwist:
    map: object

    def twist(self, v1, v2, **kw):
        return self.map.twist(v1, v2, **kw)


def _bilinear_with_gradient(m, q):
    """Bilinear interpolant of V_F, V_S, yaw_rate at ``q = (v1, v2)`` (inside the grid) and
    its derivatives ``d/dv1``, ``d/dv2`` in the cell (the right cell on a grid line)."""
    v1, v2 = q[..., 0], q[..., 1]
    s1 = (m.v1[-1] - m.v1[0]) / (m.v1.size - 1)
    s2 = (m.v2[-1] - m.v2[0]) / (m.v2.size - 1)
    p1 = (v1 - m.v1[0]) / s1
    p2 = (v2 - m.v2[0]) / s2
    i = np.clip(np.floor(p1).astype(int), 0, m.v1.size - 2)
    j = np.clip(np.floor(p2).astype(int), 0, m.v2.size - 2)
    fi, fj = p1 - i, p2 - j
    grids = (m.V_F, m.V_S, m.yaw_rate)
    corners = [tuple(g[a, b] for g in grids) for a, b in ((i, j), (i, j + 1), (i + 1, j),
                                                          (i + 1, j + 1))]
    vals = list(bilinear_cell3(*corners, fi, fj))
    grads = [list(bilinear_slopes(*(c[k] for c in corners), fi, fj, s1, s2))
             for k in range(3)]
    return vals, grads
