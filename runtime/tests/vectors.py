"""Test vectors for the C runtime, computed by the Python implementation (skidsteer).

Usage: ``python runtime/tests/vectors.py OUT_DIR double|float`` writes into OUT_DIR:

- ``NAME_map.h`` for the test maps (``skidsteer.export.c.map_header``, the generator under
  test), and the text files read by test_vectors.c and test_wrapper.cpp:
- ``twist.txt``     ``MAP v_left v_right STATUS V_F V_S yaw_rate``
- ``inverse.txt``   ``MAP V_F yaw_rate HAS_GUESS guess_l guess_r STATUS v_left v_right ITER``
  (ITER -1: not compared)
- ``pose.txt``      ``x y yaw V_F V_S yaw_rate dt x' y' yaw'`` (yaw' wrapped, ``wrap_yaw``)
- ``odometry.txt``  ``RUN NAME MAP N dt x0 y0 yaw0`` then N lines
  ``v_left v_right x y yaw tol_xy tol_yaw`` (the pose after the step)
- ``equivalent.txt`` ``twist|inverse b_eq gain in1 in2 STATUS out1 out2 out3``

Every expected value is what the Python package returns: ``SteadyStateMap.twist`` (scalar
path), ``SteadyStateMap.inverse`` (``map_inverse``), ``integrate_twist``, and
``DiffDrive(b_eq).twist/inverse`` with the forward gain (the equivalent fit's model). Python
errors are mapped to the C statuses: InputError "must be finite" -> SS_NOT_FINITE,
"outside the map's grid" / "must be within +-1000 m/s" -> SS_OUTSIDE, SolverError ->
SS_UNCONVERGED_CELL; an inverse that did not converge -> SS_INFEASIBLE when Python says
"outside the map", SS_UNCONVERGED_CELL when its start residual is NaN (a hole in the
map), else SS_NO_CONVERGENCE.

Float vectors hold float32-representable inputs. Their expected status comes from the
same bound check done in float32 arithmetic (numpy float32, IEEE single like the C build);
their expected values are Python's (double) at those inputs. Float inverse vectors are only
requests whose answer is unambiguous in float: solutions at least 1e-3 of the speed scale
inside the grid, requests infeasible by construction, non-finite ones; on a map with holes
only starts away from grid lines; none on the rough map, where float rounding can lead
Newton to another of the interpolant's roots.
"""

from __future__ import annotations

import math
import sys
import warnings
from pathlib import Path

import numpy as np

import skidsteer as ss
from skidsteer.export.c import map_header

NAN3 = (math.nan, math.nan, math.nan)
UNIT_ROUNDOFF = {"double": np.finfo(np.float64).eps / 2, "float": np.finfo(np.float32).eps / 2}


# ----- the maps ------------------------------------------------------------------------
def test_maps() -> dict:
    """utar: the paper's 11 x 11 grid. warthog: 17 x 24, different axes (catches a swap of
    rows and columns). holes: utar's grid with five points marked not converged (NaN, as
    the solver leaves them; one at v1 = -0.5, v2 = 0.5, so the inverse's start falls back
    on b = 2 half_track) and no robot (half_track 0.5 m). row: a single v1 value. fwd:
    forward speeds only (v1 0..0.5, v2 0.1..0.6 m/s): no spin in place, the same fallback.
    rough: random tables (seeded), an interpolant with folds, where the inverse's Newton
    iteration stalls and runs into its iteration limit: a test of the same algorithm."""
    utar = ss.SteadyStateMap.build("utar")
    ax1 = np.round(np.arange(-1.2, 1.2 + 1e-9, 0.15), 12)
    ax2 = np.round(np.linspace(-1.0, 1.3, 24), 12)
    warthog = ss.SteadyStateMap.build("warthog", ax1, ax2)
    conv = np.ones(utar.converged.shape, dtype=bool)
    for i, j in ((5, 6), (0, 0), (10, 3), (7, 10), (0, 10)):   # (0, 10): no spin-in-place
        conv[i, j] = False

    def holed(a):
        return np.where(conv, a, np.nan)

    holes = ss.SteadyStateMap(utar.v1, utar.v2, holed(utar.V_F), holed(utar.V_S),
                              holed(utar.yaw_rate), conv, robot=None)
    row = ss.SteadyStateMap.build("utar", [0.2], None)
    rng = np.random.default_rng(5)
    a1, a2 = np.round(np.linspace(-1, 1, 9), 12), np.round(np.linspace(-0.6, 0.9, 7), 12)
    rough = ss.SteadyStateMap(a1, a2, 0.5 * rng.normal(size=(9, 7)),
                              0.05 * rng.normal(size=(9, 7)), rng.normal(size=(9, 7)),
                              np.ones((9, 7), dtype=bool), robot=None)
    fwd = ss.SteadyStateMap.build("utar", np.round(np.arange(0.0, 0.5 + 1e-9, 0.05), 12),
                                  np.round(np.arange(0.1, 0.6 + 1e-9, 0.1), 12))
    maps = {"utar": utar, "warthog": warthog, "holes": holes, "row": row, "rough": rough,
            "fwd": fwd}
    for name, m in maps.items():
        if name != "holes" and not m.success:
            raise RuntimeError(f"test map {name} did not converge: {m.message}")
    return maps


def scale(m) -> float:
    """The grid's speed scale max(1, |lo|, |hi|) of both axes, m/s."""
    return float(max(1.0, abs(m.v1[0]), abs(m.v1[-1]), abs(m.v2[0]), abs(m.v2[-1])))


# ----- Python references ---------------------------------------------------------------
def py_twist(m, vl, vr, bounds="error"):
    """(status, (V_F, V_S, yaw_rate)) of SteadyStateMap.twist at Python floats.

    One input NaN or inf is SS_NOT_FINITE whatever the other (the C runtime checks both
    for finiteness first); Python, too, raises InputError there, but names a speed beyond
    +-1000 m/s first when that is v_left."""
    if not (math.isfinite(vl) and math.isfinite(vr)):
        try:
            m.twist(float(vl), float(vr), bounds=bounds)
        except ss.InputError:
            return "SS_NOT_FINITE", NAN3
        raise AssertionError(f"Python accepted a non-finite input {vl}, {vr}")
    try:
        out = m.twist(float(vl), float(vr), bounds=bounds)
    except ss.InputError as exc:
        if "finite" in exc.rule:
            return "SS_NOT_FINITE", NAN3
        if "outside the map" in exc.rule or "must be within" in exc.rule:
            return "SS_OUTSIDE", NAN3
        raise
    except ss.SolverError:
        return "SS_UNCONVERGED_CELL", NAN3
    return "SS_OK", tuple(float(x) for x in out)


def py_inverse(m, F, Y, guess=None):
    """[(status, v_left, v_right, iterations)] of SteadyStateMap.inverse for arrays F, Y."""
    F = np.asarray(F, float)
    Y = np.asarray(Y, float)
    out = [None] * F.size
    if m.v1.size < 2 or m.v2.size < 2:
        return [("SS_BAD_ARGUMENT", math.nan, math.nan, -1)] * F.size
    finite = np.isfinite(F) & np.isfinite(Y)
    if guess is not None:
        finite &= np.isfinite(guess[0]) & np.isfinite(guess[1])
    for k in np.flatnonzero(~finite):
        out[k] = ("SS_NOT_FINITE", math.nan, math.nan, -1)
    # requests beyond the package's limits (|V_F| > MAX_SPEED, |yaw_rate| > MAX_YAW_RATE)
    # are bad input to Python (InputError), so they have no Python answer to pin C to:
    # left out (None); the C runtime answers them with a status (doc/runtime.md)
    from skidsteer.base.errors import MAX_SPEED, MAX_YAW_RATE

    beyond = finite & ((np.abs(F) > MAX_SPEED) | (np.abs(Y) > MAX_YAW_RATE))
    finite &= ~beyond
    idx = np.flatnonzero(finite)
    if idx.size:
        kw = {} if guess is None else {"guess": (guess[0][idx], guess[1][idx])}
        with np.errstate(over="ignore", invalid="ignore"):    # requests near 1e308
            inv = m.inverse(F[idx], Y[idx], **kw)
        for n, k in enumerate(idx):
            its = int(inv.iterations[n])
            if inv.converged[n]:
                out[k] = ("SS_OK", float(inv.v1[n]), float(inv.v2[n]), its)
            elif np.isnan(inv.residual[n]):
                out[k] = ("SS_UNCONVERGED_CELL", math.nan, math.nan, its)
            else:      # one request alone: its message says whether it is outside the map
                kw1 = {} if guess is None else {"guess": (guess[0][k], guess[1][k])}
                with np.errstate(over="ignore", invalid="ignore"):
                    one = m.inverse(float(F[k]), float(Y[k]), **kw1)
                assert not one.converged and int(one.iterations) == its
                st = "SS_INFEASIBLE" if "outside the map" in one.message else \
                    "SS_NO_CONVERGENCE"
                out[k] = (st, math.nan, math.nan, its)
    return out


# ----- the C runtime's yaw wrap (skidsteer.h ss__wrap), operation by operation ----------
WRAP_DOUBLE = (math.pi, 6.283185303211212, 3.968374318722162e-09, 0.15915494309189535)


def wrap_yaw(y: float) -> float:
    """yaw into (-pi, pi] as ss_pose_step does it in double (skidsteer.h ``ss__wrap``:
    k = y / 2 pi rounded half away from zero, then y - k HI - k LO with 2 pi = HI + LO,
    HI of 27 significant bits, and one more turn if that lands outside): the same float64
    operations in the same order, so that a double build matches bit for bit."""
    pi, hi, lo, inv = WRAP_DOUBLE
    y = float(y)
    if not (y > pi or y <= -pi):
        return y
    k = float(int(y * inv + (0.5 if y > 0 else -0.5)))
    a = y - k * hi
    s = a + -(k * lo)
    if s > pi:
        s = (s - hi) + -lo
    elif s <= -pi:
        s = (s + hi) + lo
    else:
        return s
    return pi if (s > pi or s <= -pi) else s     # on the boundary: pi to within an ulp


# ----- float emulation of the C float build's bound check and cell choice --------------
def _f(x):
    return np.float32(x)


def float_locate(axis, q):
    """None if outside (C's float bound check, in float32 arithmetic), else (i, q clamped)."""
    lo, hi = _f(axis[0]), _f(axis[-1])
    big = max(_f(1), abs(lo), abs(hi))
    tol = _f(1e-9) * big
    q = _f(q)
    if q < lo - tol or q > hi + tol:
        return None
    q = lo if q < lo else (hi if q > hi else q)
    n = axis.size
    if n == 1:
        return 0, q
    step = _f((axis[-1] - axis[0]) / (n - 1))
    pos = (q - lo) / step
    i = 0 if not pos > 0 else (n - 2 if pos >= n - 2 else int(pos))
    return i, q


def float_twist(m, vl, vr):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        a, b = _f(vl), _f(vr)
    if not (np.isfinite(a) and np.isfinite(b)):
        return "SS_NOT_FINITE", NAN3
    la, lb = float_locate(m.v1, a), float_locate(m.v2, b)
    if la is None or lb is None:
        return "SS_OUTSIDE", NAN3
    (i, qa), (j, qb) = la, lb
    i1, j1 = min(i + 1, m.v1.size - 1), min(j + 1, m.v2.size - 1)
    c = m.converged
    if not (c[i, j] and c[i, j1] and c[i1, j] and c[i1, j1]):
        return "SS_UNCONVERGED_CELL", NAN3
    st, val = py_twist(m, float(qa), float(qb), bounds="clip")
    if st != "SS_OK":
        return None    # on a grid line next to a hole, float and double pick other cells
    return st, val


# ----- vectors -------------------------------------------------------------------------
def _fmt(x) -> str:
    if isinstance(x, str):
        return x
    if isinstance(x, (int, np.integer)) and not isinstance(x, bool):
        return str(int(x))
    x = float(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:.17g}"


def _line(*fields) -> str:
    return " ".join(_fmt(f) for f in fields)


def _as_real(x, real):
    if real == "double":
        return float(x)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return float(np.float32(x))


def twist_points(m, rng):
    lo1, hi1, lo2, hi2 = (float(m.v1[0]), float(m.v1[-1]), float(m.v2[0]),
                          float(m.v2[-1]))
    mid1, mid2 = 0.5 * (lo1 + hi1), 0.5 * (lo2 + hi2)
    pts = list(zip(rng.uniform(lo1, hi1, 400), rng.uniform(lo2, hi2, 400)))
    pts += [(a, b) for a in m.v1 for b in m.v2]                           # grid points
    pts += [(a, rng.uniform(lo2, hi2)) for a in m.v1]                    # cell edges
    pts += [(rng.uniform(lo1, hi1), b) for b in m.v2]
    t1 = 1e-9 * max(1.0, abs(lo1), abs(hi1))
    t2 = 1e-9 * max(1.0, abs(lo2), abs(hi2))
    for d in (0.0, 0.5, 0.999, 1.001, 2.0, 1e3, 1e6):                    # the bounds' tol
        pts += [(lo1 - d * t1, mid2), (hi1 + d * t1, mid2), (mid1, lo2 - d * t2),
                (mid1, hi2 + d * t2), (lo1 - d * t1, lo2 - d * t2), (hi1 + d * t1, hi2 + d * t2),
                (lo1 - d * t1, hi2 + d * t2), (hi1 + d * t1, lo2 - d * t2)]
    pts += [(lo1 - 0.05, mid2), (mid1, hi2 + 0.3), (1e300, 0.0), (0.0, -1e300),
            (2000.0, 0.0), (-5000.0, 1e6), (1e-320, -1e-320), (-0.0, 0.0)]
    nan, inf = math.nan, math.inf
    pts += [(nan, 0.0), (0.0, nan), (inf, 0.0), (0.0, -inf), (nan, nan), (nan, 1e6),
            (1e6, nan), (-inf, inf)]
    return pts


def write_twist(f, maps, real, rng):
    n = 0
    for name, m in maps.items():
        for vl, vr in twist_points(m, rng):
            vl, vr = _as_real(vl, real), _as_real(vr, real)
            got = py_twist(m, vl, vr) if real == "double" else float_twist(m, vl, vr)
            if got is None:
                continue
            st, val = got
            f.write(_line(name, vl, vr, st, *val) + "\n")
            n += 1
    return n


def _start_point(m, F, Y):
    """map_inverse's default start (re-derived, used only to keep float vectors away from
    grid lines)."""
    lo1, hi1, lo2, hi2 = m.v1[0], m.v1[-1], m.v2[0], m.v2[-1]
    half = 0.5 * (m.robot.track if m.robot is not None else 1.0)
    s = min(hi2, -lo1, -lo2, hi1)
    b_eq = 2 * half
    if s > 0:
        f3 = m.twist(-s, s, strict=False)[2]
        if np.isfinite(f3) and f3 != 0:
            b_eq = 2 * s / f3
    return (np.clip(F - 0.5 * b_eq * Y, lo1, hi1), np.clip(F + 0.5 * b_eq * Y, lo2, hi2))


def inverse_requests(m, rng):
    lo1, hi1, lo2, hi2 = m.v1[0], m.v1[-1], m.v2[0], m.v2[-1]
    n = 80 if m.robot is None and m.success else 300      # the rough map: most fail
    P1, P2 = rng.uniform(lo1, hi1, n), rng.uniform(lo2, hi2, n)
    if m.v1.size > 1:
        F, _, Y = m.twist(P1, P2, strict=False)
    else:
        F, Y = rng.uniform(-0.5, 0.5, n), rng.uniform(-1, 1, n)
    ok = np.isfinite(F)
    F, Y = list(F[ok]), list(Y[ok])
    fmax = float(np.nanmax(np.abs(m.V_F)))
    ymax = float(np.nanmax(np.abs(m.yaw_rate)))
    n_box = 30            # mostly infeasible: each costs Python a single-request call
    F += list(rng.uniform(-1.3 * fmax, 1.3 * fmax, n_box))
    Y += list(rng.uniform(-1.3 * ymax, 1.3 * ymax, n_box))
    for a in (lo1, 0.5 * (lo1 + hi1), hi1):                          # grid edges, corners
        for b in (lo2, 0.5 * (lo2 + hi2), hi2):
            st, (f1, _, f3) = py_twist(m, a, b)
            if st == "SS_OK":
                F.append(f1)
                Y.append(f3)
    F += [0.0, 0.0, 0.3 * fmax, 2 * fmax, -2 * fmax, 0.0, fmax, 0.0, 0.0, 1e300, 0.0]
    Y += [0.0, 0.5 * ymax, 0.0, 0.0, 0.0, 3 * ymax, ymax, 1e308, -1e-300, 0.0, 1e-12]
    F += [math.nan, 0.0, -math.inf, math.inf]
    Y += [0.0, math.inf, math.nan, 0.0]
    return np.array(F), np.array(Y)


def write_inverse(f, maps, real, rng):
    n = 0
    for name, m in maps.items():
        if real == "float" and name == "rough":
            continue    # on folds, float rounding can lead Newton to another root
        F, Y = inverse_requests(m, rng)
        F = np.array([_as_real(x, real) for x in F])
        Y = np.array([_as_real(x, real) for x in Y])
        groups = [(F, Y, None)]
        if m.v1.size > 1:              # starts of one's own: perturbed answers, outside ones
            k = min(60, F.size)
            base = py_inverse(m, F[:k], Y[:k])
            g1 = np.array([b[1] if b is not None and b[0] == "SS_OK" else 0.0 for b in base])
            g2 = np.array([b[2] if b is not None and b[0] == "SS_OK" else 0.0 for b in base])
            g1 = g1 + rng.normal(0, 0.05, k)
            g2 = g2 + rng.normal(0, 0.05, k)
            g1[:5] = [m.v1[0] - 1, m.v1[-1] + 1, 0.0, math.nan, 0.0]   # clipped; NaN
            g2[:5] = [m.v2[-1] + 2, m.v2[0] - 1, 0.0, 0.0, math.inf]
            g1 = np.array([_as_real(x, real) for x in g1])
            g2 = np.array([_as_real(x, real) for x in g2])
            groups.append((F[:k], Y[:k], (g1, g2)))
        sc = scale(m)
        fmax = float(np.nanmax(np.abs(m.V_F)))
        ymax = float(np.nanmax(np.abs(m.yaw_rate)))
        for Fg, Yg, guess in groups:
            res = py_inverse(m, Fg, Yg, guess)
            for k, r in enumerate(res):
                if r is None:                 # beyond the limits: no Python answer
                    continue
                st, a, b, its = r
                has = guess is not None
                gl = guess[0][k] if has else 0.0
                gr = guess[1][k] if has else 0.0
                if real == "float":
                    if not _float_inverse_clear(m, st, a, b, Fg[k], Yg[k], sc, fmax, ymax,
                                                has):
                        continue
                    its = -1
                f.write(_line(name, Fg[k], Yg[k], int(has), gl, gr, st, a, b, its) + "\n")
                n += 1
    return n


def _float_inverse_clear(m, st, a, b, F, Y, sc, fmax, ymax, has_guess) -> bool:
    """Whether a request's answer is unambiguous in float (see the module docstring)."""
    if st in ("SS_NOT_FINITE", "SS_BAD_ARGUMENT"):
        return True
    margin = 1e-3 * sc
    if not m.success:        # next to a hole, a start on a grid line may pick another cell
        if has_guess:
            return False
        q1, q2 = _start_point(m, F, Y)
        d1 = (q1 - m.v1[0]) / ((m.v1[-1] - m.v1[0]) / (m.v1.size - 1))
        d2 = (q2 - m.v2[0]) / ((m.v2[-1] - m.v2[0]) / (m.v2.size - 1))
        if min(abs(d1 - round(d1)), abs(d2 - round(d2))) <= 1e-3:
            return False
    if st == "SS_OK":
        return (m.v1[0] + margin < a < m.v1[-1] - margin
                and m.v2[0] + margin < b < m.v2[-1] - margin)
    if st == "SS_INFEASIBLE":        # no point of the grid gives it: |F| or |Y| too large
        return abs(F) > 1.01 * fmax + margin or abs(Y) > 1.01 * ymax + margin
    return st == "SS_UNCONVERGED_CELL" and not has_guess


def write_pose(f, real, rng):
    n = 600
    big = 100.0 if real == "double" else 10.0
    x, y = rng.uniform(-big, big, n), rng.uniform(-big, big, n)
    yaw = rng.uniform(-10, 10, n)
    if real == "double":
        yaw[:20] = rng.uniform(-1e3, 1e3, 20)
    vf, vs = rng.uniform(-2, 2, n), rng.uniform(-0.2, 0.2, n)
    dt = rng.choice([0.001, 0.01, 0.02, 0.1, 1.0], n)
    theta = rng.uniform(-3, 3, n)
    special = [0.0, -0.0, 1e-300, -1e-20, 1e-12, 1e-9, 1e-7, 9.999e-5, 1e-4, 1.0001e-4,
               -1e-4, 9.999e-3, 1e-2, 1.0001e-2, -1e-2, 0.5, math.pi, -math.pi, 2 * math.pi,
               10.0, -25.0]
    theta[:len(special)] = special
    theta[len(special):2 * len(special)] = special
    r = theta / dt
    vals = [np.array([_as_real(v, real) for v in a]) for a in (x, y, yaw, vf, vs, r, dt)]
    x, y, yaw, vf, vs, r, dt = vals
    X, Y_, W = ss.integrate_twist((x, y, yaw), (vf, vs, r), dt)
    W = [wrap_yaw(w) for w in W]      # ss_pose_step wraps yaw into (-pi, pi]
    for k in range(n):
        f.write(_line(x[k], y[k], yaw[k], vf[k], vs[k], r[k], dt[k], X[k], Y_[k], W[k]) + "\n")
    return n


def logged_speeds():
    """Side speeds logged by a simulated robot: runtime/examples/wheel_speeds.csv (made by
    runtime/examples/make_wheel_speeds.py: the dynamic model of U.T.A.R. driven through
    straights, curves and spins, with encoder noise), rows every 20 ms."""
    log = np.loadtxt(Path(__file__).resolve().parents[1] / "examples" / "wheel_speeds.csv",
                     delimiter=",", skiprows=1)
    return log[:, 0], log[:, 1], log[:, 2]


def odometry_reference(m, vl, vr, dt, pose0=(0.0, 0.0, 0.0)):
    """Python odometry: SteadyStateMap.twist (scalar) then integrate_twist, step by step,
    its yaw wrapped into (-pi, pi] after each step as ss_pose_step does (wrap_yaw)."""
    pose = tuple(float(p) for p in pose0)
    out, tw = [], []
    for a, b in zip(vl, vr):
        t = m.twist(float(a), float(b))
        pose = tuple(float(p) for p in ss.integrate_twist(pose, t, dt))
        pose = (pose[0], pose[1], wrap_yaw(pose[2]))
        out.append(pose)
        tw.append(t)
    return np.array(out), np.array(tw)


def odometry_bound(m, poses, twists, dt, pose0, real):
    """First-order bound on |C - Python| along a run, per step (tol_xy, tol_yaw).

    With unit roundoff u of ``real`` and the twist's error e_q = 16 u (max|table_q| + |q|):
    dyaw_k+1 = dyaw_k + dt e_yaw + 2 u (|yaw_k+1| + |theta_k|);
    dpos_k+1 = dpos_k + |d_k| dyaw_k + dt (e_VF + e_VS) + 8 u (|x_k+1| + |y_k+1| + |d_k|),
    |d_k| the step's length; doubled for safety. Rounding errors add up along the run:
    nothing in exact-arc integration amplifies them.
    """
    u = UNIT_ROUNDOFF[real]
    tab = {q: float(np.nanmax(np.abs(getattr(m, q)))) for q in ("V_F", "V_S", "yaw_rate")}
    prev = np.asarray(pose0, float)
    dyaw = dpos = 0.0
    out = []
    for p, t in zip(poses, twists):
        e = [16 * u * (tab[q] + abs(v)) for q, v in zip(("V_F", "V_S", "yaw_rate"), t)]
        d = math.hypot(p[0] - prev[0], p[1] - prev[1])
        dpos += d * dyaw + dt * (e[0] + e[1]) + 8 * u * (abs(p[0]) + abs(p[1]) + d)
        dyaw += dt * e[2] + 2 * u * (abs(p[2]) + abs(t[2] * dt))
        out.append((2 * dpos, 2 * dyaw))
        prev = p
    return out


def write_odometry(f, maps, real):
    runs = []
    t, vl, vr = logged_speeds()          # the 20 s log, driven four times over: 4000 steps
    runs.append(("utar_logged", "utar", np.tile(vl[:-1], 4), np.tile(vr[:-1], 4),
                 float(t[1] - t[0]), (0.0, 0.0, 0.0)))
    rng = np.random.default_rng(11)
    k = np.arange(5000)
    a = 1.1 * np.sin(2 * np.pi * k / 1700 + 0.3) + 0.05 * rng.normal(size=k.size)
    b = 0.9 * np.sin(2 * np.pi * k / 900) + 0.05 * rng.normal(size=k.size)
    runs.append(("warthog_sines", "warthog", np.clip(a, -1.19, 1.19), np.clip(b, -0.99, 1.29),
                 0.02, (3.0, -2.0, 0.7)))
    total = 0
    for run, mname, a, b, dt, p0 in runs:
        m = maps[mname]
        a = np.array([_as_real(x, real) for x in a])
        b = np.array([_as_real(x, real) for x in b])
        dt = _as_real(dt, real)
        p0 = tuple(_as_real(x, real) for x in p0)
        poses, twists = odometry_reference(m, a, b, dt, p0)
        bound = odometry_bound(m, poses, twists, dt, p0, real)
        f.write(_line("RUN", run, mname, len(a), dt, *p0) + "\n")
        for k in range(len(a)):
            f.write(_line(a[k], b[k], *poses[k], *bound[k]) + "\n")
        total += len(a)
    return total


def write_equivalent(f, real, rng):
    n = 0
    params = [(0.8062905200530841, 1.0), (1.762, 1.017), (0.4, 0.93)]
    bad = [(0.0, 1.0), (-1.0, 1.0), (math.nan, 1.0), (1.0, 0.0), (1.0, -2.0), (1.0, math.inf)]
    ins = list(zip(rng.uniform(-2, 2, 100), rng.uniform(-2, 2, 100)))
    ins += [(0.0, 0.0), (0.3, 0.3), (-0.25, 0.25), (math.nan, 0.0), (0.0, math.inf)]
    for b_eq, g in params + bad:
        b_eq, g = _as_real(b_eq, real), _as_real(g, real)
        good = math.isfinite(b_eq) and math.isfinite(g) and b_eq > 0 and g > 0
        for x1, x2 in ins:
            x1, x2 = _as_real(x1, real), _as_real(x2, real)
            fin = math.isfinite(x1) and math.isfinite(x2)
            if not good:
                tw = ("SS_BAD_ARGUMENT", *NAN3)
                iv = ("SS_BAD_ARGUMENT", *NAN3)
            elif not fin:
                tw = ("SS_NOT_FINITE", *NAN3)
                iv = ("SS_NOT_FINITE", *NAN3)
            else:
                d = ss.DiffDrive(b_eq)
                vf, vs, r = (float(v) for v in d.twist(x1, x2))
                tw = ("SS_OK", g * vf, vs, r)          # v_x = forward_gain (vl + vr) / 2
                lft, rgt = (float(v) for v in d.inverse(x1 / g, x2))
                iv = ("SS_OK", lft, rgt, 0.0)
            f.write(_line("twist", b_eq, g, x1, x2, *tw) + "\n")
            f.write(_line("inverse", b_eq, g, x1, x2, *iv) + "\n")
            n += 2
    return n


def write_headers(out_dir, real, maps=None) -> list[Path]:
    out = Path(out_dir)
    maps = test_maps() if maps is None else maps
    paths = []
    for name, m in maps.items():
        p = out / f"{name}_map.h"
        p.write_text(map_header(m, name=name, real=real))
        paths.append(p)
    return paths


def write_all(out_dir, real="double", seed=2024) -> dict:
    """Headers and vectors for one precision; returns the number of vectors per file."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    maps = test_maps()
    write_headers(out, real, maps)
    rng = np.random.default_rng(seed)
    counts = {}
    with open(out / "twist.txt", "w") as f:
        counts["twist"] = write_twist(f, maps, real, rng)
    with open(out / "inverse.txt", "w") as f:
        counts["inverse"] = write_inverse(f, maps, real, rng)
    with open(out / "pose.txt", "w") as f:
        counts["pose"] = write_pose(f, real, rng)
    with open(out / "odometry.txt", "w") as f:
        counts["odometry"] = write_odometry(f, maps, real)
    with open(out / "equivalent.txt", "w") as f:
        counts["equivalent"] = write_equivalent(f, real, rng)
    return counts


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[2] not in ("double", "float"):
        sys.exit("usage: vectors.py OUT_DIR double|float")
    print(write_all(sys.argv[1], sys.argv[2]))
