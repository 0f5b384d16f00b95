"""The compiled engine (numba): the steady-state Newton solve, the RK4 batch integrator and
the map's bilinear queries, generic over the number of contact points and the tyre law.

Imports numba at its top and nothing of the package but the other kernel modules
(:mod:`._laws`, the tyre laws as force functions; :mod:`._arith`, arithmetic shared with
the numpy reference). Load it only through :mod:`skidsteer.solve.backend`.

Data, packed once per chassis by :func:`skidsteer.solve.backend.pack`:

- ``P`` float64 (K, n, len(COLUMNS)): per contact point the columns of
  :data:`._laws.COLUMNS`; K = 1 for one robot (shared by every point) or one row per point
  (a fleet);
- ``RB`` float64 (K, 4): mass (kg), yaw inertia (kg m^2), ``1/fscale`` (1/N) and
  ``1/mscale`` (1/(N m)) (the residual scales of :func:`skidsteer.solve.internal.scales`).

The kernels:

- :func:`newton`: damped Newton with Armijo backtracking on eq. 3.1, written once
  (:func:`_lanes`), points side by side in :data:`BLOCK` lanes that each take their
  next point when one is done, blocks in parallel; each point's local stability (eq. 2.7 linearised)
  from the Jacobian at its root by the Routh-Hurwitz test
  (:func:`._arith.hurwitz_stable`). The numpy reference is
  :func:`skidsteer.solve.steady._newton` with :func:`skidsteer.solve.steady.initial_guess`
  and the same starts;
- :func:`rk4`: classical RK4 for N robots, as :func:`skidsteer.solve.simulate.rk4_step`;
- :func:`bilinear`: the map's queries, as :meth:`skidsteer.kinematic.qkmap.SteadyStateMap.twist`
  (the cell arithmetic of :func:`._arith.bilinear_cell3`).

Each has a serial twin (``*_serial``, its own cache entry) for small problems.
"""

from __future__ import annotations

import math
import types

import numpy as np
from numba import njit, prange
from numba.extending import overload

from . import _arith, _cache  # noqa: F401  (_cache: the cache keyed on all kernel files)
from ._laws import P_ROLLING, forces, rolling

__all__ = ["newton", "newton_serial", "rk4", "rk4_serial", "bilinear", "bilinear_serial",
           "contact_eval", "BLOCK"]

#: Lanes of :func:`newton`: points solved side by side (a block of columns, each
#: warm-started from the point above it, or a chunk of independent points).
BLOCK = 32

# error_model="numpy": a division by zero gives inf/NaN (caught by the finiteness tests)
# instead of raising, so the loops carry no exception path.
_fast = {"cache": True, "error_model": "numpy"}


@overload(_arith.spectral_bound, inline="always")
def _spectral_bound_scalar(c2, c1, c0):
    """:func:`._arith.spectral_bound` on floats, with a branch: the cube root only where
    it can be the largest term (the same values)."""
    def impl(c2, c1, c0):
        m = np.maximum(abs(c2), np.sqrt(abs(c1)))
        t = abs(c0)
        if t > m * m * m:
            return np.maximum(m, t ** (1.0 / 3.0))
        return m
    return impl


_cell3 = njit(inline="always", **_fast)(_arith.bilinear_cell3)
_stable = njit(inline="always", **_fast)(_arith.hurwitz_stable)


@njit(inline="always", **_fast)
def _contact(law, P, k, i, va, q0, q1, q2):
    """One contact point's share of eq. 3.1 at the twist ``(q0, q1, q2) = (V_F, V_S, r)``
    with its side's speed ``va`` (m/s): ``(F, S, x S - y F)`` and their derivatives by
    ``(V_F, V_S, r)``, 12 numbers (eqs. 2.2-2.5; loads moved by load transfer,
    ``W = W0 + T^x (-r V_S) + T^y (r V_F)``, floored at ``1e-9 W0``), with the rolling
    resistance of :func:`._laws.rolling` where the point has some."""
    xi, yi = P[k, i, 0], P[k, i, 1]
    s = va - (q0 - yi * q2)                     # eqs. 2.2, 2.3
    lat = q1 + xi * q2                          # eq. 2.2
    w0 = P[k, i, 3]
    prm = (P[k, i, 6], P[k, i, 7], P[k, i, 8], P[k, i, 9], P[k, i, 10], P[k, i, 11],
           P[k, i, 12], P[k, i, 13])
    if law == 0:                                # the paper's law: static loads
        F, S, fs, fl, ss_, sl, _fw, _sw = forces(0, s, lat, w0, prm)
        dF0, dF1, dF2 = -fs, fl, fs * yi + fl * xi
        dS0, dS1, dS2 = -ss_, sl, ss_ * yi + sl * xi
    else:
        tx, ty = P[k, i, 4], P[k, i, 5]
        w = w0 + tx * (-q2 * q1) + ty * (q2 * q0)
        floor = 1e-9 * w0
        act = w > floor
        w = w if act else floor
        F, S, fs, fl, ss_, sl, fw, sw = forces(law, s, lat, w, prm)
        crr = P[k, i, P_ROLLING]
        if crr != 0.0:                          # rolling resistance, on v^F = va - s
            frr, drr_s, drr_w = rolling(crr, w, q0 - yi * q2)
            F = F + frr
            fs = fs + drr_s
            fw = fw + drr_w
        dw0 = ty * q2 if act else 0.0
        dw1 = -tx * q2 if act else 0.0
        dw2 = (ty * q0 - tx * q1) if act else 0.0
        dF0, dF1, dF2 = fw * dw0 - fs, fl + fw * dw1, fs * yi + fl * xi + fw * dw2
        dS0, dS1, dS2 = sw * dw0 - ss_, sl + sw * dw1, ss_ * yi + sl * xi + sw * dw2
    return (F, S, xi * S - yi * F, dF0, dF1, dF2, dS0, dS1, dS2,
            xi * dS0 - yi * dF0, xi * dS1 - yi * dF1, xi * dS2 - yi * dF2)


@njit(inline="always", **_fast)
def _eval_n(law, P, k, n, a1, a2, q0, q1, q2, m):
    """:func:`contact_eval` over the first ``n`` contact points (a compile-time constant
    where the caller passes one: the loop is then unrolled)."""
    sF = sS = sM = j00 = j01 = j02 = j10 = j11 = j12 = j20 = j21 = j22 = 0.0
    for i in range(n):
        c = _contact(law, P, k, i, a1 if P[k, i, 2] == 0.0 else a2, q0, q1, q2)
        sF += c[0]
        sS += c[1]
        sM += c[2]
        j00 += c[3]
        j01 += c[4]
        j02 += c[5]
        j10 += c[6]
        j11 += c[7]
        j12 += c[8]
        j20 += c[9]
        j21 += c[10]
        j22 += c[11]
    mr = m * q2
    return (sF + mr * q1, sS - mr * q0, sM,                    # eq. 3.1
            j00, j01 + mr, j02 + m * q1, j10 - mr, j11, j12 - m * q0, j20, j21, j22)


@njit(inline="always", **_fast)
def contact_eval(law, P, k, a1, a2, q0, q1, q2, m):
    """Residuals of eq. 3.1 (N, N, N m) and their Jacobian for robot ``k`` of ``P`` at one
    point: ``(R0, R1, R2, J00, J01, ..., J22)``."""
    return _eval_n(law, P, k, P.shape[1], a1, a2, q0, q1, q2, m)


@njit(inline="always", **_fast)
def _guess(P, k, a1, a2):
    """Load-weighted least-slip twist, as :func:`skidsteer.solve.steady.initial_guess`
    (weights ``mu0 W0``), by Cramer's rule (zeros if singular)."""
    sw = swx = swy = swr = b0 = b2 = 0.0
    for i in range(P.shape[1]):
        vi = a1 if P[k, i, 2] == 0.0 else a2
        w = P[k, i, 6] * P[k, i, 3]
        x, y = P[k, i, 0], P[k, i, 1]
        sw += w
        swx += w * x
        swy += w * y
        swr += w * (x * x + y * y)
        b0 += w * vi
        b2 += w * y * vi
    a00, a01, a02, a10, a11, a12, a20, a21, a22 = sw, 0.0, -swy, 0.0, sw, swx, -swy, swx, swr
    c00 = a11 * a22 - a12 * a21
    c01 = a12 * a20 - a10 * a22
    c02 = a10 * a21 - a11 * a20
    det = a00 * c00 + a01 * c01 + a02 * c02
    big = max(abs(a00), abs(a02), abs(a11), abs(a12), abs(a22))
    if not abs(det) > 1e-14 * big ** 3:
        return 0.0, 0.0, 0.0
    c = -b2
    return ((c00 * b0 + (a01 * a12 - a02 * a11) * c) / det,
            (c01 * b0 + (a02 * a10 - a00 * a12) * c) / det,
            (c02 * b0 + (a00 * a11 - a01 * a10) * c) / det)


@njit(inline="always", **_fast)
def _start(P, k, which, a1, a2):
    """Default start ``which``: 1 the least-slip twist, 2 the differential drive
    ``((v1+v2)/2, 0, (v2-v1)/b)`` with ``b = 2 mean|y|``, 3 rest."""
    if which == 1:
        return _guess(P, k, a1, a2)
    if which == 2:
        track = 0.0
        for i in range(P.shape[1]):
            track += abs(P[k, i, 1])
        track = 2.0 * track / P.shape[1]
        return (a1 + a2) / 2, 0.0 * a1, (a2 - a1) / track
    return 0.0, 0.0, 0.0


# Rows of the lanes' work arrays of :func:`_lanes`: floats ``S`` (flat, row ``r`` of lane
# ``b`` at :func:`_at`) and integers ``I`` (rows, lanes).
# (``_T`` .. ``_DN``: the last evaluation of :func:`_evaluate`, trial twist, scaled
# residual, Jacobian, Newton direction)
_Q, _D, _ALPHA, _R, _J, _BQ, _BR, _BJ, _A1, _A2 = 0, 3, 6, 7, 8, 17, 20, 21, 30, 31
_T, _RT, _JN, _DN = 32, 35, 36, 45
_LS, _ITS, _ST, _NXT, _WARM, _PT, _TOT, _NE, _ROW, _WOK, _WOK2 = range(11)
S_ROWS, I_ROWS = 48, 11


@njit(inline="always", **_fast)
def _at(row, b):
    """Index of row ``row`` of lane ``b`` in the flat float work array ``S``: rows of
    :data:`BLOCK` lanes, a compile-time stride, so that the compiler sees that the rows
    do not overlap and runs :func:`_evaluate`'s loop on several lanes at once."""
    return row * BLOCK + b


@njit(inline="always", **_fast)
def _load(P, K, v1, v2, q0, use_q0, near_max, S, I, W, b, p):
    """Put point ``p`` in lane ``b``: its speeds and its first start (its own ``q0[p]``;
    else, in a column, the converged answer of the point above it or its linear
    extrapolation from the two above, where the side speeds differ by at most
    ``near_max``; else the least-slip twist), no best answer yet."""
    k = p if K > 1 else 0
    u1, u2 = v1[p], v2[p]
    S[_at(_A1, b)], S[_at(_A2, b)] = u1, u2
    d1_, d2_ = u1 - W[3, b], u2 - W[4, b]
    wk = I[_WOK, b] == 1 and max(abs(d1_), abs(d2_)) <= near_max
    lin = wk and I[_WOK2, b] == 1 and (
        abs(d1_ - (W[3, b] - W[8, b])) + abs(d2_ - (W[4, b] - W[9, b]))
        <= 1e-9 * (abs(d1_) + abs(d2_)))
    I[_WOK, b] = 1 if wk else 0
    I[_WARM, b] = 1 if wk else 0
    if use_q0:
        S[_at(_Q, b)], S[_at(_Q + 1, b)], S[_at(_Q + 2, b)] = q0[p, 0], q0[p, 1], q0[p, 2]
        I[_NXT, b] = 1
    elif lin:
        S[_at(_Q, b)] = 2.0 * W[0, b] - W[5, b]
        S[_at(_Q + 1, b)] = 2.0 * W[1, b] - W[6, b]
        S[_at(_Q + 2, b)] = 2.0 * W[2, b] - W[7, b]
        I[_NXT, b] = 1
    elif wk:
        S[_at(_Q, b)], S[_at(_Q + 1, b)], S[_at(_Q + 2, b)] = W[0, b], W[1, b], W[2, b]
        I[_NXT, b] = 1
    else:
        S[_at(_Q, b)], S[_at(_Q + 1, b)], S[_at(_Q + 2, b)] = _start(P, k, 1, u1, u2)
        I[_NXT, b] = 2
    S[_at(_BQ, b)] = S[_at(_BQ + 1, b)] = S[_at(_BQ + 2, b)] = np.nan
    S[_at(_BR, b)] = np.inf
    I[_TOT, b] = 0
    I[_PT, b] = p


@njit(inline="always", **_fast)
def _restart(S, I, b):
    """Lane ``b`` begins the Newton iteration from the start in its ``q`` rows."""
    S[_at(_D, b)] = S[_at(_D + 1, b)] = S[_at(_D + 2, b)] = S[_at(_ALPHA, b)] = 0.0
    I[_LS, b] = -1
    I[_ITS, b] = 0
    I[_ST, b] = 0
    I[_NE, b] = 0


@njit(inline="always", **_fast)
def _evaluate(law, P, n, K, RB, S, I, nl):
    """The evaluation half of one pass of :func:`_lanes`, for every lane ``b < nl`` at
    once: eq. 3.1 at the trial twist ``q + alpha d`` (rows ``_T``), its scaled residual
    (``_RT``), its Jacobian (``_JN``) and the Newton direction there (``_DN``, by Cramer's
    rule with one reciprocal of the determinant; zero where the Jacobian is singular).
    A loop without branches on a lane's state, so that the compiler runs it on several
    lanes per instruction (SIMD); an idle lane (no point) evaluates its stale state, never
    read. :func:`_update` then decides per lane."""
    for b in range(nl):
        p = I[_PT, b]
        k = (p if p > 0 else 0) if K > 1 else 0
        alpha = S[_at(_ALPHA, b)]
        t0 = S[_at(_Q, b)] + alpha * S[_at(_D, b)]
        t1 = S[_at(_Q + 1, b)] + alpha * S[_at(_D + 1, b)]
        t2 = S[_at(_Q + 2, b)] + alpha * S[_at(_D + 2, b)]
        R0, R1, R2, a00, a01, a02, a10, a11, a12, a20, a21, a22 = _eval_n(
            law, P, k, n, S[_at(_A1, b)], S[_at(_A2, b)], t0, t1, t2, RB[k, 0])
        S[_at(_T, b)], S[_at(_T + 1, b)], S[_at(_T + 2, b)] = t0, t1, t2
        S[_at(_RT, b)] = max(max(abs(R0), abs(R1)) * RB[k, 2], abs(R2) * RB[k, 3])
        c00 = a11 * a22 - a12 * a21
        c01 = a12 * a20 - a10 * a22
        c02 = a10 * a21 - a11 * a20
        det = a00 * c00 + a01 * c01 + a02 * c02
        big = max(max(max(abs(a00), abs(a01)), max(abs(a02), abs(a10))),
                  max(max(abs(a11), abs(a12)), max(max(abs(a20), abs(a21)),
                                                   abs(a22))))
        ok = abs(det) > 1e-14 * big * big * big
        f = -1.0 / (det if ok else 1.0)            # selects, no branch (and no 1/0)
        f = f if ok else 0.0
        b0, b1, b2 = R0 * f, R1 * f, R2 * f
        S[_at(_DN, b)] = (c00 * b0 + (a02 * a21 - a01 * a22) * b1
                     + (a01 * a12 - a02 * a11) * b2)
        S[_at(_DN + 1, b)] = (c01 * b0 + (a00 * a22 - a02 * a20) * b1
                         + (a02 * a10 - a00 * a12) * b2)
        S[_at(_DN + 2, b)] = (c02 * b0 + (a01 * a20 - a00 * a21) * b1
                         + (a00 * a11 - a01 * a10) * b2)
        S[_at(_JN, b)], S[_at(_JN + 1, b)], S[_at(_JN + 2, b)] = a00, a01, a02
        S[_at(_JN + 3, b)], S[_at(_JN + 4, b)], S[_at(_JN + 5, b)] = a10, a11, a12
        S[_at(_JN + 6, b)], S[_at(_JN + 7, b)], S[_at(_JN + 8, b)] = a20, a21, a22


@njit(inline="always", **_fast)
def _update(tol, max_iter, S, I, b):
    """The decision half of one trial of lane ``b``'s damped Newton iteration
    (:func:`_lanes`), on the evaluation :func:`_evaluate` left in its rows: accept the
    trial or halve ``alpha``, update the lane's status (0 working, 3 polishing, 1
    converged, 2 stopped). Returns ``(status, residual, iterations, trials)`` of the
    lane's current start."""
    s_ = I[_ST, b]
    alpha = S[_at(_ALPHA, b)]
    rt = S[_at(_RT, b)]
    init = I[_LS, b] < 0
    r = S[_at(_R, b)]
    acc = init or (rt <= r if s_ == 3 else rt <= (1 - 1e-4 * alpha) * r)
    its = I[_ITS, b]
    if acc:
        for c in range(3):
            S[_at(_Q + c, b)] = S[_at(_T + c, b)]
            S[_at(_D + c, b)] = S[_at(_DN + c, b)]
        S[_at(_R, b)] = rt
        r = rt
        S[_at(_ALPHA, b)] = 1.0
        I[_LS, b] = 0
        for c in range(9):
            S[_at(_J + c, b)] = S[_at(_JN + c, b)]
        if not init:
            its += 1
    else:
        S[_at(_ALPHA, b)] = 0.5 * alpha
        I[_LS, b] += 1
    ne = I[_NE, b] + 1
    I[_NE, b] = ne
    if s_ == 3:
        s_ = 1
    else:
        stalled = not acc and I[_LS, b] >= 30
        if stalled:
            its += 1
        if r <= tol:
            s_ = 3 if I[_WARM, b] == 1 and r > 1e-3 * tol else 1
        elif stalled or not (r < np.inf) or its >= max_iter:
            s_ = 2
    I[_ITS, b] = its
    I[_ST, b] = s_
    return s_, r, its, ne


@njit(inline="always", **_fast)
def _lanes(law, P, n, K, RB, v1, v2, q0, use_q0, rows, cols, lo, hi, near_max, tol,
           max_iter, vmax, fc, fd, out, its_out, flags, S, I, W):
    """Damped Newton with Armijo backtracking on eq. 3.1, the Newton loop of the engine,
    written once: several points side by side in lanes, one trial of each per pass, a
    lane taking its next point as soon as its point is done. A pass evaluates every
    lane's trial in one loop without branches on the lanes' states (:func:`_evaluate`,
    which the compiler turns into SIMD instructions, four lanes an instruction with AVX2),
    then decides lane by lane (:func:`_update`, scalar). ``law``, ``n`` (contact points) and ``K`` (robots) are
    compile-time constants where the caller passes constants, so that the contact
    points' loop is unrolled.

    With ``rows > 1`` the lanes are the columns ``lo .. hi - 1``, each walking down its
    column row by row (a point can start from the answers above it, :func:`_load`); else
    the lanes share the points ``lo .. hi - 1`` in turn.

    A trial ``q + alpha d`` is accepted if its scaled residual fell by the Armijo factor
    ``1 - 1e-4 alpha``; then the Newton direction there by Cramer's rule with one
    reciprocal of the determinant (zero where the Jacobian is singular) and ``alpha =
    1``; else ``alpha`` halves (30 halvings without descent: stalled). A start has
    converged at a scaled residual at most ``tol``; a warm-started point then takes one
    more (polishing) step, kept if the residual does not grow (unless already at a
    thousandth of ``tol``). It stops when stalled, non-finite or out of iterations, and
    the point goes on from its next default start (:func:`_start`; 1, 2, 3 in turn),
    keeping its converged answer, else the one of least residual. State per lane: ``S``
    and ``I`` (rows ``_Q`` ...), ``W`` the two answers above it (column lanes). Returns
    ``(not converged, converged but unstable, speeds beyond vmax or not finite)``.
    """
    n_bad = n_unst = n_speed = 0
    column = rows > 1
    nl = min(BLOCK, hi - lo)
    nxt_pt = lo + nl
    for b in range(nl):
        I[_WOK, b] = 0
        I[_WOK2, b] = 0
        I[_ROW, b] = 0
        _load(P, K, v1, v2, q0, use_q0, near_max, S, I, W, b, lo + b)
        _restart(S, I, b)
    live = nl
    cap = 31 * max_iter + 2
    while live > 0:
        _evaluate(law, P, n, K, RB, S, I, nl)
        for b in range(nl):
            p = I[_PT, b]
            if p < 0:
                continue
            k = p if K > 1 else 0
            m = RB[k, 0]
            s_, r, its, ne = _update(tol, max_iter, S, I, b)
            if (s_ == 0 or s_ == 3) and ne < cap:
                continue
            # this start is done: keep its answer if converged or better
            I[_TOT, b] += its
            conv = s_ == 1
            if conv or r < S[_at(_BR, b)]:
                S[_at(_BQ, b)], S[_at(_BQ + 1, b)], S[_at(_BQ + 2, b)] = S[_at(_Q, b)], S[_at(_Q + 1, b)], S[_at(_Q + 2, b)]
                S[_at(_BR, b)] = r
                for c in range(9):
                    S[_at(_BJ + c, b)] = S[_at(_J + c, b)]
            if not conv and I[_NXT, b] <= 3:
                S[_at(_Q, b)], S[_at(_Q + 1, b)], S[_at(_Q + 2, b)] = _start(P, k, I[_NXT, b], S[_at(_A1, b)],
                                                              S[_at(_A2, b)])
                I[_NXT, b] += 1
                I[_WARM, b] = 0
                _restart(S, I, b)
                continue
            # the point is done
            u1, u2 = S[_at(_A1, b)], S[_at(_A2, b)]
            if not (abs(u1) <= vmax and abs(u2) <= vmax):
                n_speed += 1
            x0, x1, x2 = S[_at(_BQ, b)], S[_at(_BQ + 1, b)], S[_at(_BQ + 2, b)]
            out[0, p], out[1, p], out[2, p], out[3, p] = x0, x1, x2, S[_at(_BR, b)]
            out[4, p] = fc * max(max(abs(u1), abs(u2)), 1e-3) / fd    # the rounding floor
            out[5, p], out[6, p] = u1, u2
            its_out[p] = I[_TOT, b]
            flags[0, p] = conv
            if conv:
                stab = _stable(S[_at(_BJ, b)], S[_at(_BJ + 1, b)], S[_at(_BJ + 2, b)], S[_at(_BJ + 3, b)],
                               S[_at(_BJ + 4, b)], S[_at(_BJ + 5, b)], S[_at(_BJ + 6, b)], S[_at(_BJ + 7, b)],
                               S[_at(_BJ + 8, b)], m, RB[k, 1])
                flags[1, p] = stab
                n_unst += 0 if stab else 1
            else:
                flags[1, p] = False
                n_bad += 1
            if column:
                for r_ in range(5):
                    W[5 + r_, b] = W[r_, b]
                I[_WOK2, b] = I[_WOK, b]
                W[0, b], W[1, b], W[2, b] = x0, x1, x2
                I[_WOK, b] = 1 if conv else 0
                W[3, b], W[4, b] = u1, u2
                row = I[_ROW, b] + 1
                I[_ROW, b] = row
                nxt = row * cols + lo + b if row < rows else -1
            else:
                nxt = nxt_pt if nxt_pt < hi else -1
                nxt_pt += 1
            if nxt < 0:
                I[_PT, b] = -1
                live -= 1
            else:
                _load(P, K, v1, v2, q0, use_q0, near_max, S, I, W, b, nxt)
                _restart(S, I, b)
    return n_bad, n_unst, n_speed


@njit(**_fast)
def _block(law, P, RB, v1, v2, q0, use_q0, rows, cols, lo, hi, near_max, tol, max_iter,
           vmax, fc, fd, out, its_out, flags, S, I, W):
    """:func:`_lanes`, specialised for the paper's law on one robot of four contact points
    (the common case: the same source with the law and the sizes as constants, which the
    compiler unrolls)."""
    if law == 0 and P.shape[0] == 1 and P.shape[1] == 4:
        return _lanes(0, P, 4, 1, RB, v1, v2, q0, use_q0, rows, cols, lo, hi, near_max, tol,
                      max_iter, vmax, fc, fd, out, its_out, flags, S, I, W)
    return _lanes(law, P, P.shape[1], P.shape[0], RB, v1, v2, q0, use_q0, rows, cols, lo, hi,
                  near_max, tol, max_iter, vmax, fc, fd, out, its_out, flags, S, I, W)


@njit(parallel=True, **_fast)
def newton(law, P, RB, v1, v2, q0, use_q0, rows, cols, tol, max_iter, vmax, fc, fd, out,
           its_out, flags, counts):
    """Damped Newton on eq. 3.1 at N = rows * cols points ``v1, v2`` (m/s, (N,), C order),
    with per point the starts of :func:`skidsteer.solve.steady.solve_steady_state` tried
    in its order: ``q0[p]`` (m/s, m/s, rad/s; if ``use_q0``), the least-slip twist, the
    differential-drive twist, rest (:func:`_lanes`).

    Without starts of one's own and for one robot (K = 1), a point of row i > 0 starts
    from the converged answer of the point above it (same column; extrapolated linearly
    from the two above when the speed step repeats) where their side speeds differ by at
    most twice the smallest saturation slip ``mu0 W / C`` (where the map is smooth), and
    polishes its root by one more step; else from the least-slip twist. ``rows = 1``
    makes every point independent. Columns go in blocks of :data:`BLOCK` (a lane a
    column), independent points in chunks shared by :data:`BLOCK` lanes; blocks and
    chunks in parallel.

    Fills ``out`` float64 (7, N): rows ``V_F, V_S, yaw_rate`` (m/s, m/s, rad/s; where not
    converged those of the least residual), the scaled residual, the rounding floor
    ``fc max(|v1|, |v2|, 1e-3) / fd`` (:func:`skidsteer.solve.steady._residual_floor`
    with ``fc = 8 eps sum(C_i)``, ``fd = M g``), and copies of ``v1``, ``v2``;
    ``its_out`` (N,) iterations summed over starts; ``flags`` bool (2, N): converged,
    and converged and stable (eq. 2.7 linearised at the root, the Routh-Hurwitz test of
    :func:`._arith.hurwitz_stable` on the Jacobian there); ``counts`` int64 (3,): points
    not converged, converged but unstable, and with a side speed not finite or beyond
    ``vmax`` (m/s; the caller then raises the input checks' error).
    """
    K = P.shape[0]
    n = P.shape[1]
    near_max = np.inf
    if K == 1 and not use_q0 and rows > 1:
        for i in range(n):
            near_max = min(near_max, 2.0 * P[0, i, 6] * P[0, i, 3] / P[0, i, 7])
    # work: with rows > 1, blocks of BLOCK columns (one lane a column); else the points
    # in chunks, BLOCK lanes sharing a chunk's points
    column = rows > 1
    n_work = (cols + BLOCK - 1) // BLOCK if column else (cols + 4 * BLOCK - 1) // (4 * BLOCK)
    n_chunks = min(n_work, 64)               # work arrays are allocated once per chunk
    n_bad = n_unst = n_speed = 0
    for c in prange(n_chunks):
        S = np.empty(S_ROWS * BLOCK)
        I = np.zeros((I_ROWS, BLOCK), dtype=np.int64)
        # the two answers above a column's point: solutions (0-2, 5-7), speeds (3-4, 8-9)
        W = np.zeros((10, BLOCK))
        if column:
            b0, b1 = c * n_work // n_chunks, (c + 1) * n_work // n_chunks
            for blk in range(b0, b1):
                lo = blk * BLOCK
                cb, cu, cs = _block(law, P, RB, v1, v2, q0, use_q0, rows, cols, lo,
                                    min(lo + BLOCK, cols), near_max, tol, max_iter, vmax,
                                    fc, fd, out, its_out, flags, S, I, W)
                n_bad += cb
                n_unst += cu
                n_speed += cs
        else:
            lo, hi = c * cols // n_chunks, (c + 1) * cols // n_chunks
            cb, cu, cs = _block(law, P, RB, v1, v2, q0, use_q0, rows, cols, lo, hi,
                                near_max, tol, max_iter, vmax, fc, fd, out, its_out, flags,
                                S, I, W)
            n_bad += cb
            n_unst += cu
            n_speed += cs
    counts[0], counts[1], counts[2] = n_bad, n_unst, n_speed
    return 0


@njit(inline="always", **_fast)
def _accel(law, P, k, m, jz, vf, vs, r, a1, a2):
    """Body-frame accelerations ``(V_F', V_S', phi'')`` of eq. 2.7 (forces of eq. 3.1's
    residual, divided by ``M``, ``M``, ``J``)."""
    sF = sS = sM = 0.0
    for i in range(P.shape[1]):
        c = _contact(law, P, k, i, a1 if P[k, i, 2] == 0.0 else a2, vf, vs, r)
        sF += c[0]
        sS += c[1]
        sM += c[2]
    return sF / m + r * vs, sS / m - r * vf, sM / jz   # eq. 2.7


#: :func:`_accel` for the kernels of the other modules (:mod:`._settle`).
body_accel = _accel


@njit(parallel=True, **_fast)
def rk4(law, P, RB, s0, v1, v2, nsub, hsub, out):
    """Classical RK4 for N robots, in parallel over robots, as
    :func:`skidsteer.solve.simulate.rk4_step` (body-frame state, section 1 and eq. 2.7).

    ``s0`` float64 (6, N) initial state [x, y, yaw, V_F, V_S, yaw_rate]; ``v1, v2`` (T-1, N)
    m/s held over sample interval k; ``nsub`` int64 (T-1,) steps in interval k, ``hsub``
    (T-1,) their length, s; ``out`` (T, 6, N) filled with the state at each sample.
    """
    n_rob = s0.shape[1]
    K = P.shape[0]
    T = out.shape[0]
    for p in prange(n_rob):
        k0 = np.int64(p) if K > 1 else np.int64(0)
        m, jz = RB[k0, 0], RB[k0, 1]
        px, py, yaw = s0[0, p], s0[1, p], s0[2, p]
        vf, vs, r = s0[3, p], s0[4, p], s0[5, p]
        for a in range(6):
            out[0, a, p] = s0[a, p]
        for k in range(T - 1):
            a1, a2 = v1[k, p], v2[k, p]
            h = hsub[k]
            for _j in range(nsub[k]):
                # stage 1..4: pose rates (section 1) and accelerations (eq. 2.7)
                c, sn = math.cos(yaw), math.sin(yaw)
                x1, y1, p1 = vf * c - vs * sn, vf * sn + vs * c, r
                f1, s1, r1 = _accel(law, P, k0, m, jz, vf, vs, r, a1, a2)
                yw, vf2, vs2, rr = yaw + 0.5 * h * p1, vf + 0.5 * h * f1, vs + 0.5 * h * s1, \
                    r + 0.5 * h * r1
                c, sn = math.cos(yw), math.sin(yw)
                x2, y2, p2 = vf2 * c - vs2 * sn, vf2 * sn + vs2 * c, rr
                f2, s2, r2 = _accel(law, P, k0, m, jz, vf2, vs2, rr, a1, a2)
                yw, vf3, vs3, rr = yaw + 0.5 * h * p2, vf + 0.5 * h * f2, vs + 0.5 * h * s2, \
                    r + 0.5 * h * r2
                c, sn = math.cos(yw), math.sin(yw)
                x3, y3, p3 = vf3 * c - vs3 * sn, vf3 * sn + vs3 * c, rr
                f3, s3, r3 = _accel(law, P, k0, m, jz, vf3, vs3, rr, a1, a2)
                yw, vf4, vs4, rr = yaw + h * p3, vf + h * f3, vs + h * s3, r + h * r3
                c, sn = math.cos(yw), math.sin(yw)
                x4, y4, p4 = vf4 * c - vs4 * sn, vf4 * sn + vs4 * c, rr
                f4, s4, r4 = _accel(law, P, k0, m, jz, vf4, vs4, rr, a1, a2)
                g = h / 6.0
                px = px + g * (x1 + 2.0 * x2 + 2.0 * x3 + x4)
                py = py + g * (y1 + 2.0 * y2 + 2.0 * y3 + y4)
                yaw = yaw + g * (p1 + 2.0 * p2 + 2.0 * p3 + p4)
                vf = vf + g * (f1 + 2.0 * f2 + 2.0 * f3 + f4)
                vs = vs + g * (s1 + 2.0 * s2 + 2.0 * s3 + s4)
                r = r + g * (r1 + 2.0 * r2 + 2.0 * r3 + r4)
            out[k + 1, 0, p] = px
            out[k + 1, 1, p] = py
            out[k + 1, 2, p] = yaw
            out[k + 1, 3, p] = vf
            out[k + 1, 4, p] = vs
            out[k + 1, 5, p] = r
    return out


@njit(inline="always", **_fast)
def _axis_cell(q, lo, hi, step, n):
    """Cell index and fraction of ``q`` on a regular axis (clamped), as
    ``SteadyStateMap._cell``."""
    q = min(max(q, lo), hi)
    if n == 1:
        return 0, 0.0
    pos = (q - lo) / step
    i = min(max(np.int64(math.floor(pos)), 0), n - 2)
    return i, pos - i


@njit(parallel=True, **_fast)
def bilinear(q1, q2, grid, table, converged, out):
    """Bilinear interpolation of a steady-state map at N queries (bounds checked by the
    caller; queries clamped to the grid).

    ``q1, q2`` float64 (N,) m/s; ``grid`` float64 (6,): lo1, hi1, step1, lo2, hi2, step2
    (m/s); ``table`` (3, n1, n2) the map's V_F, V_S, yaw_rate; ``converged`` bool (n1, n2);
    ``out`` (3, N) filled (NaN next to a grid point that did not converge). Returns the
    number of such queries.
    """
    n1, n2 = table.shape[1], table.shape[2]
    nq = q1.shape[0]
    bad = 0
    for p in prange(nq):
        i, fi = _axis_cell(q1[p], grid[0], grid[1], grid[2], n1)
        j, fj = _axis_cell(q2[p], grid[3], grid[4], grid[5], n2)
        i1 = min(i + 1, n1 - 1)
        j1 = min(j + 1, n2 - 1)
        if converged[i, j] and converged[i, j1] and converged[i1, j] and converged[i1, j1]:
            out[0, p], out[1, p], out[2, p] = _cell3(
                (table[0, i, j], table[1, i, j], table[2, i, j]),
                (table[0, i, j1], table[1, i, j1], table[2, i, j1]),
                (table[0, i1, j], table[1, i1, j], table[2, i1, j]),
                (table[0, i1, j1], table[1, i1, j1], table[2, i1, j1]), fi, fj)
        else:
            bad += 1
            for a in range(3):
                out[a, p] = np.nan
    return bad


def serial_twin(kernel):
    """A serial twin of a parallel kernel, under its own name, so that the on-disk cache
    keeps the two compilations apart (sharing one Python function, the twin could load
    the parallel machine code)."""
    f = getattr(kernel, "py_func", kernel)        # NUMBA_DISABLE_JIT: the function
    g = types.FunctionType(f.__code__, f.__globals__, f.__name__ + "_serial", f.__defaults__,
                           f.__closure__)
    g.__qualname__ = f.__qualname__ + "_serial"
    g.__doc__ = f.__doc__
    return njit(**_fast)(g)


#: Single-threaded twins, for small problems (starting the thread team costs more than a
#: few thousand points take).
newton_serial = serial_twin(newton)
rk4_serial = serial_twin(rk4)
bilinear_serial = serial_twin(bilinear)
