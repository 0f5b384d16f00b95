"""The quasi-kinematic model (MODEL.md section 3): a steady-state map on a regular grid.

:class:`SteadyStateMap` holds ``f1 = V_F``, ``f2 = V_S`` and ``f3 = phi'`` on a regular
``(v1, v2)`` grid, interpolates them bilinearly, and is used as a kinematic model: its
``twist`` method replaces the differential drive's eq. 1.1, and the pose is integrated
exactly as in section 1 (:func:`~skidsteer.kinematic.diffdrive.integrate_twist`).

Queries outside the grid raise :class:`~skidsteer.base.errors.InputError` by default
(``bounds="error"``); ``bounds="clip"`` holds the edge value instead (the side speeds are
clamped to the grid, which is what a robot with saturated motors would see). The map never
extrapolates.
"""

from __future__ import annotations

import contextvars
import json
import math
import types
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..base.errors import InputError
from ..base.grid import check_grid_size, paper_axis
from . import mapfile
from .mapfile import format_table
from ..model.robot import Robot
from ..solve._arith import bilinear_cell3
from .scalarquery import scalar_twist
from ..solve.steady import SolverError, solve_steady_state
from ..solve.by_simulation import steady_state_by_simulation

__all__ = ["SteadyStateMap", "QUANTITIES", "format_table"]

#: Quantities of the map: name -> (unit, meaning).
QUANTITIES = {"V_F": ("m/s", "forward speed f1"), "V_S": ("m/s", "lateral speed f2"),
              "yaw_rate": ("rad/s", "yaw rate f3")}
_FORMAT_VERSION = 1
#: True while :meth:`SteadyStateMap.build` constructs a map from arrays it owns (fresh
#: results of the solver): they are made read-only instead of copied.
_OWNED = contextvars.ContextVar("skidsteer_map_owned", default=False)


def _bounds_tol(lo: float, hi: float) -> float:
    """How far (m/s) a query may lie outside an axis ``[lo, hi]`` and still count as on
    the grid (rounding of the caller's arithmetic): every query path uses this one."""
    return 1e-9 * max(1.0, abs(lo), abs(hi))


#: the scalar fast path's corner table holds at most this many cells (152 bytes each)
FAST_QUERY_MAX_CELLS = 250_000

@dataclass(frozen=True, eq=False)
class SteadyStateMap:
    """Steady-state map ``(v1, v2) -> (V_F, V_S, yaw_rate)`` on a regular grid.

    Attributes
    ----------
    v1 : ndarray, shape (n1,), m/s, increasing, evenly spaced
    v2 : ndarray, shape (n2,), m/s, increasing, evenly spaced
    V_F, V_S : ndarray, shape (n1, n2), m/s
    yaw_rate : ndarray, shape (n1, n2), rad/s
    converged : ndarray of bool, shape (n1, n2)
    robot : Robot or None
        The robot the map was computed for (kept in the JSON form).
    method : str
        ``"solve"`` or ``"simulate"``.
    residual : ndarray, shape (n1, n2), optional
        Scaled residual of each grid point's steady state (see
        :class:`~skidsteer.solve.steady.SteadyState`), when the map was computed here.
    stable : ndarray of bool, shape (n1, n2), optional
        Local stability of each grid point's state (eq. 2.7 linearised,
        :mod:`skidsteer.solve.stability`); a map built here always has it, and an
        unstable point is counted in :attr:`message` (``n_unstable``).
    interpolation_error : dict
        Largest difference, per quantity, between the bilinear interpolation and the
        direct solver at the cell centres and edge midpoints (``build(...,
        estimate_error=True)``); empty if not estimated. Those are where the leading
        bilinear error term ``s(1-s) h1^2 f_11/2 + t(1-t) h2^2 f_22/2`` peaks in each cell;
        a query anywhere inside the grid is within 2x this value (property-tested over
        the robots of doc/guarantees.md), not a proof.

    Examples
    --------
    >>> import skidsteer as ss
    >>> m = ss.SteadyStateMap.build("utar")          # the paper's 11 x 11 grid
    >>> round(float(m.twist(-0.12, 0.12)[2]), 2)
    0.3
    """

    v1: np.ndarray
    v2: np.ndarray
    V_F: np.ndarray
    V_S: np.ndarray
    yaw_rate: np.ndarray
    converged: np.ndarray
    robot: Robot | None = None
    method: str = "solve"
    interpolation_error: dict = field(default_factory=dict)
    residual: np.ndarray | None = None
    stable: np.ndarray | None = None
    #: the scalar fast path of :meth:`twist`, built on the first query of two floats and
    #: then also the map's ``twist`` (:meth:`_make_fast`; None: not available)
    _fast = False

    def __post_init__(self) -> None:
        v1 = _axis("v1", self.v1)
        v2 = _axis("v2", self.v2)
        shape = (v1.size, v2.size)
        owned = _OWNED.get()        # build's own arrays: read-only, not copied
        for name in ("V_F", "V_S", "yaw_rate", "converged"):
            arr = np.asarray(getattr(self, name), dtype=bool if name == "converged" else float)
            if arr.shape != shape:
                raise InputError(name, f"must have shape (len(v1), len(v2)) = {shape}",
                                 arr.shape)
            if not owned:
                arr = arr.copy()
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        for name, kind in (("residual", float), ("stable", bool)):
            if getattr(self, name) is not None:
                arr = (np.asarray if owned else np.array)(getattr(self, name), dtype=kind)
                if arr.shape != shape:
                    raise InputError(name, f"must have shape (len(v1), len(v2)) = {shape}",
                                     arr.shape)
                arr.setflags(write=False)
                object.__setattr__(self, name, arr)
        conv = self.converged
        every = bool(conv.all())
        for name in ("V_F", "V_S", "yaw_rate"):
            x = getattr(self, name)
            if not np.isfinite(x if every else x[conv]).all():
                raise InputError(name, "must be finite where converged is true")
        object.__setattr__(self, "v1", v1)
        object.__setattr__(self, "v2", v2)
        # cached scalars for the fast interpolation path
        object.__setattr__(self, "_lo", (float(v1[0]), float(v2[0])))
        object.__setattr__(self, "_hi", (float(v1[-1]), float(v2[-1])))
        object.__setattr__(self, "_step", (_step(v1), _step(v2)))

    # ----- construction -------------------------------------------------------------
    @classmethod
    def build(cls, robot="utar", v1=None, v2=None, *, method: str = "solve",
              estimate_error: bool = False) -> "SteadyStateMap":
        """Compute the map for a robot on a grid.

        Parameters
        ----------
        robot : Robot, preset name or TOML path
        v1, v2 : array_like, m/s, optional
            Evenly spaced increasing axes; default the paper's -0.5..0.5 step 0.1.
        method : ``"solve"`` (direct Newton solve, milliseconds) or ``"simulate"`` (the
            paper's method: simulate each point from rest to steady state)
        estimate_error : bool
            Also solve at cell centres and edge midpoints and store the largest
            interpolation error per quantity in ``interpolation_error``.
        """
        rob = Robot.load(robot)
        a1 = paper_axis() if v1 is None else _axis("v1", v1)
        a2 = paper_axis() if v2 is None else _axis("v2", v2)
        check_grid_size(a1.size, a2.size)
        V1, V2 = np.meshgrid(a1, a2, indexing="ij", copy=False)   # the solver copies
        if method == "solve":
            st = solve_steady_state(rob, V1, V2)
        elif method == "simulate":
            st = steady_state_by_simulation(rob, V1, V2)
        else:
            raise InputError("method", "must be 'solve' or 'simulate'", method)
        if st.stable is None:      # every state of a map carries its local stability
            from ..solve.stability import attach_stability

            st = attach_stability(rob.chassis(), st, repair=False)
        token = _OWNED.set(True)        # st's arrays are the map's alone
        try:
            m = cls(a1, a2, st.V_F, st.V_S, st.yaw_rate, st.converged, robot=rob,
                    method=method, residual=st.residual, stable=st.stable)
        finally:
            _OWNED.reset(token)
        if estimate_error:
            object.__setattr__(m, "interpolation_error", m.measure_error(rob))
        return m

    def measure_error(self, robot=None) -> dict[str, float]:
        """Largest |interpolated - direct| per quantity at cell centres and edge midpoints.

        Units: m/s for V_F and V_S, rad/s for yaw_rate. Needs at least 2 x 2 points.
        """
        rob = Robot.load(robot if robot is not None else self._need_robot())
        if self.v1.size < 2 or self.v2.size < 2:
            raise InputError("grid", "needs at least 2 x 2 points to estimate the error",
                             (self.v1.size, self.v2.size))
        m1 = np.concatenate([self.v1, 0.5 * (self.v1[1:] + self.v1[:-1])])
        m2 = np.concatenate([self.v2, 0.5 * (self.v2[1:] + self.v2[:-1])])
        Q1, Q2 = np.meshgrid(m1, m2, indexing="ij")
        st = solve_steady_state(rob, Q1, Q2)
        got = self.twist(Q1, Q2, strict=False)
        out = {}
        for name, g in zip(("V_F", "V_S", "yaw_rate"), got):
            d = np.abs(g - getattr(st, name))
            ok = np.isfinite(d)
            out[name] = float(d[ok].max()) if ok.any() else float("nan")
        return out

    def _need_robot(self) -> Robot:
        if self.robot is None:
            raise InputError("robot", "this map carries no robot; pass one")
        return self.robot

    # ----- evaluation ---------------------------------------------------------------
    @property
    def success(self) -> bool:
        """True if the steady state converged at every grid point."""
        return bool(self.converged.all())

    @property
    def n_unstable(self) -> int:
        """Converged grid points whose state is unstable (``stable`` False: eq. 2.7
        linearised has a growing mode; the robot does not hold the state)."""
        if self.stable is None:
            return 0
        return int(np.count_nonzero(self.converged & ~self.stable))

    @property
    def message(self) -> str:
        """Summary of convergence (and stability) over the grid."""
        bad = int(self.converged.size - np.count_nonzero(self.converged))
        unstable = ""
        if self.n_unstable:
            i, j = np.argwhere(self.converged & ~self.stable)[0]
            unstable = (f"; {self.n_unstable} grid points are unstable states (first at "
                        f"v1={self.v1[i]:g}, v2={self.v2[j]:g} m/s), marked stable=0")
        if bad == 0:
            return f"converged at all {self.converged.size} grid points" + unstable
        i, j = np.argwhere(~self.converged)[0]
        return (f"steady state did not converge at {bad} of {self.converged.size} grid "
                f"points (first at v1={self.v1[i]:g}, v2={self.v2[j]:g} m/s); they are "
                "marked converged=0 and left empty" + unstable)

    def render(self, fmt: str = "table", quantity: str = "yaw_rate") -> str:
        """The map as text: ``"table"`` (paper's Table 1 layout), ``"csv"`` or ``"json"``."""
        if fmt == "table":
            unit = QUANTITIES[quantity][0] if quantity in QUANTITIES else ""
            from ..base.errors import printable

            return (f"{quantity} [{unit}] of "
                    f"{printable(self.robot.name) if self.robot else 'map'}, "
                    f"rows v1 [m/s], columns v2 [m/s]\n" + self.table(quantity))
        if fmt == "csv":
            return self.to_csv_text()
        if fmt == "json":
            return json.dumps(self.to_dict(), indent=1)
        raise InputError("format", "must be 'table', 'csv' or 'json'", fmt)

    def _cell(self, q, axis: int, bounds: str):
        lo, hi, step = self._lo[axis], self._hi[axis], self._step[axis]
        n = (self.v1 if axis == 0 else self.v2).size
        q = np.asarray(q, dtype=float)
        if not np.all(np.isfinite(q)):
            raise InputError(f"v{axis + 1}", "must be finite")
        tol = _bounds_tol(lo, hi)
        if bounds == "error":
            if np.any(q < lo - tol) or np.any(q > hi + tol):
                bad = q[(q < lo - tol) | (q > hi + tol)].ravel()[0]
                raise InputError(f"v{axis + 1}", f"is outside the map's grid [{lo:g}, {hi:g}] "
                                 "m/s (use bounds='clip' to hold the edge value)", float(bad))
        elif bounds != "clip":
            raise InputError("bounds", "must be 'error' or 'clip'", bounds)
        q = np.clip(q, lo, hi)
        if n == 1:
            return np.zeros(q.shape, dtype=int), np.zeros(q.shape)
        pos = (q - lo) / step
        i = np.clip(np.floor(pos).astype(int), 0, n - 2)
        return i, pos - i

    def twist(self, v1, v2, *, bounds: str = "error", strict: bool = True):
        """Interpolated steady twist ``(V_F, V_S, yaw_rate)`` (m/s, m/s, rad/s).

        Parameters
        ----------
        v1, v2 : array_like, m/s (broadcast together)
        bounds : ``"error"`` (default) or ``"clip"``; see the module docstring.
        strict : bool
            If True (default), a query that needs a grid point whose steady state did not
            converge raises :class:`~skidsteer.solve.steady.SolverError`; if False it gives NaN.
        """
        if type(v1) is float and type(v2) is float and bounds == "error" \
                and self._fast is False:
            # the first query from Python (a control loop's): build the scalar fast path,
            # which becomes this map's ``twist`` (:meth:`_make_fast`)
            fast = self._make_fast()
            if fast is not None:
                return fast(v1, v2, strict=strict)
        from ..base.errors import MAX_SPEED, check_speed_pair

        if type(v1) in (float, int) and type(v2) in (float, int) \
                and abs(v1) <= MAX_SPEED and abs(v2) <= MAX_SPEED:    # False for NaN
            return self._twist_scalar(float(v1), float(v2), bounds, strict)
        v1, v2 = check_speed_pair(v1, v2)
        if bounds in ("error", "clip"):
            from ..solve.backend import choose_backend

            if choose_backend("auto", v1.size, "queries") == "numba":
                return self._twist_kernel(v1, v2, bounds, strict)
        i, fi = self._cell(v1, 0, bounds)
        j, fj = self._cell(v2, 1, bounds)
        i1 = np.minimum(i + 1, self.v1.size - 1)
        j1 = np.minimum(j + 1, self.v2.size - 1)
        grids = (self.V_F, self.V_S, self.yaw_rate)
        out = list(bilinear_cell3(tuple(a[i, j] for a in grids), tuple(a[i, j1] for a in grids),
                                  tuple(a[i1, j] for a in grids),
                                  tuple(a[i1, j1] for a in grids), fi, fj))
        if not self.success:
            c = self.converged
            bad = ~(c[i, j] & c[i, j1] & c[i1, j] & c[i1, j1])
            if bad.any():
                if strict:
                    k = np.argwhere(bad)[0] if bad.ndim else ()
                    raise SolverError(f"the map has no converged steady state next to "
                                      f"v1={v1[tuple(k)]:.4g}, v2={v2[tuple(k)]:.4g} m/s")
                out = [np.where(bad, np.nan, o) for o in out]
        return tuple(out)

    def _make_fast(self):
        """Build (once) the scalar fast path of :meth:`twist` and install it as this map's
        ``twist`` (an instance attribute, which Python finds before the method, so a
        control loop's query skips the method's preamble). It is a closure over the grid as
        a flat list of per-cell corner 12-tuples of Python floats doing
        :meth:`_cell`'s arithmetic and ``bilinear_cell3``'s operations
        (:func:`~skidsteer.kinematic.scalarquery.scalar_twist`, so the same bits). It
        answers a query of two floats strictly inside the grid whose four neighbours
        converged, with ``bounds="error"``, and
        hands any other call to the method (the checked paths, their messages). Returns
        it, or None (a one-point axis, or more than ``FAST_QUERY_MAX_CELLS`` cells, whose
        table would take over ~40 MB: the method's scalar path answers, a few us a query)."""
        n1, n2 = self.v1.size, self.v2.size
        if n1 < 2 or n2 < 2 or (n1 - 1) * (n2 - 1) > FAST_QUERY_MAX_CELLS:
            object.__setattr__(self, "_fast", None)
            return None
        lo1, lo2 = self._lo
        hi1, hi2 = self._hi
        st1, st2 = self._step
        F, S, R = (a.tolist() for a in (self.V_F, self.V_S, self.yaw_rate))
        c = self.converged
        cell_ok = (c[:-1, :-1] & c[:-1, 1:] & c[1:, :-1] & c[1:, 1:]).tolist()
        # one flat 12-tuple of corners per cell (row-major over the cells), None where a
        # corner did not converge (that query goes to the checked method: its message)
        cells = [(F[i][j], S[i][j], R[i][j], F[i][j + 1], S[i][j + 1], R[i][j + 1],
                  F[i + 1][j], S[i + 1][j], R[i + 1][j],
                  F[i + 1][j + 1], S[i + 1][j + 1], R[i + 1][j + 1]) if cell_ok[i][j] else None
                 for i in range(n1 - 1) for j in range(n2 - 1)]
        fast = scalar_twist(cells, lo1, hi1, lo2, hi2, st1, st2, n1, n2,
                            types.MethodType(type(self).twist, self))
        fast.__doc__ = SteadyStateMap.twist.__doc__
        object.__setattr__(self, "_fast", fast)
        object.__setattr__(self, "twist", fast)
        return fast

    def _twist_scalar(self, v1: float, v2: float, bounds: str, strict: bool):
        """:meth:`twist` for one pair of Python floats: the same arithmetic on cached
        lists, without numpy's per-call overhead (a control loop's query)."""
        cache = self.__dict__.get("_lists")
        if cache is None:
            cache = (self.V_F.tolist(), self.V_S.tolist(), self.yaw_rate.tolist(),
                     self.converged.tolist(), self.v1.size, self.v2.size)
            object.__setattr__(self, "_lists", cache)
        f_, s_, r_, conv, n1, n2 = cache
        i, fi = self._cell_scalar(v1, 0, n1, bounds)
        j, fj = self._cell_scalar(v2, 1, n2, bounds)
        i1 = i + 1 if i + 1 < n1 else n1 - 1
        j1 = j + 1 if j + 1 < n2 else n2 - 1
        if not (conv[i][j] and conv[i][j1] and conv[i1][j] and conv[i1][j1]):
            if strict:
                raise SolverError(f"the map has no converged steady state next to "
                                  f"v1={v1:.4g}, v2={v2:.4g} m/s")
            return (float("nan"),) * 3
        grids = (f_, s_, r_)
        return bilinear_cell3(tuple(a[i][j] for a in grids), tuple(a[i][j1] for a in grids),
                              tuple(a[i1][j] for a in grids),
                              tuple(a[i1][j1] for a in grids), fi, fj)

    def _cell_scalar(self, q: float, axis: int, n: int, bounds: str):
        """:meth:`_cell` for one Python float (same checks, same messages)."""
        lo, hi, step = self._lo[axis], self._hi[axis], self._step[axis]
        if not math.isfinite(q):
            raise InputError(f"v{axis + 1}", "must be finite")
        if bounds == "error":
            tol = _bounds_tol(lo, hi)
            if q < lo - tol or q > hi + tol:
                raise InputError(f"v{axis + 1}", f"is outside the map's grid [{lo:g}, {hi:g}] "
                                 "m/s (use bounds='clip' to hold the edge value)", q)
        elif bounds != "clip":
            raise InputError("bounds", "must be 'error' or 'clip'", bounds)
        q = lo if q < lo else (hi if q > hi else q)
        if n == 1:
            return 0, 0.0
        pos = (q - lo) / step
        i = min(max(math.floor(pos), 0), n - 2)
        return i, pos - i

    def _twist_kernel(self, v1, v2, bounds: str, strict: bool):
        """:meth:`twist` for large arrays with the compiled engine (same values: the
        cell arithmetic of :func:`skidsteer.solve._arith.bilinear_cell3`)."""
        from ..solve.backend import bilinear_numba

        for axis, q in enumerate((v1, v2)):
            lo, hi = self._lo[axis], self._hi[axis]
            qmin, qmax = float(q.min()), float(q.max())
            tol = _bounds_tol(lo, hi)
            if not (math.isfinite(qmin) and math.isfinite(qmax)) or (
                    bounds == "error" and (qmin < lo - tol or qmax > hi + tol)):
                self._cell(q, axis, bounds)         # raises the numpy path's error
        cache = self.__dict__.get("_table")
        if cache is None:
            cache = (np.stack([self.V_F, self.V_S, self.yaw_rate]),
                     np.array(self.converged, dtype=bool),
                     np.array([self._lo[0], self._hi[0], self._step[0], self._lo[1],
                               self._hi[1], self._step[1]]))
            object.__setattr__(self, "_table", cache)
        table, conv, grid = cache
        q1 = np.ascontiguousarray(v1, dtype=float).reshape(-1)
        q2 = np.ascontiguousarray(v2, dtype=float).reshape(-1)
        out, n_bad = bilinear_numba(q1, q2, grid, table, conv)
        if n_bad and strict:
            k = int(np.flatnonzero(np.isnan(out[0]))[0])
            raise SolverError(f"the map has no converged steady state next to "
                              f"v1={q1[k]:.4g}, v2={q2[k]:.4g} m/s")
        return tuple(o.reshape(v1.shape) for o in out)

    def __call__(self, v1, v2, **kw):
        """Same as :meth:`twist`."""
        return self.twist(v1, v2, **kw)

    def inverse(self, V_F, yaw_rate, **kw):
        """Side speeds at which the interpolant gives ``V_F`` (m/s) and ``yaw_rate``
        (rad/s): :func:`skidsteer.kinematic.inverse.map_inverse` (same keywords)."""
        from .inverse import map_inverse

        return map_inverse(self, V_F, yaw_rate, **kw)

    def simulate(self, inputs, duration: float, *, dt: float = 0.01, pose0=(0, 0, 0),
                 bounds: str = "error"):
        """Use the map as a kinematic model: exact-arc pose integration (section 3)."""
        from .diffdrive import kinematic_simulate

        model = _Bounded(self, bounds)
        return kinematic_simulate(model, inputs, duration, dt=dt, pose0=pose0)

    def grid(self, quantity: str) -> np.ndarray:
        """The tabulated values of one quantity, shape (n1, n2)."""
        if quantity not in QUANTITIES:
            raise InputError("quantity", "must be one of " + ", ".join(QUANTITIES), quantity)
        return getattr(self, quantity)

    def table(self, quantity: str = "yaw_rate", decimals: int = 2) -> str:
        """The quantity laid out like the paper's Table 1 (see :func:`format_table`)."""
        return format_table(self.v1, self.v2, self.grid(quantity), self.converged, decimals)

    # ----- files (:mod:`skidsteer.kinematic.mapfile`) --------------------------------
    def rows(self) -> list[tuple]:
        """One row per grid point: ``v1, v2, V_F, V_S, yaw_rate, converged``."""
        return mapfile.rows(self)

    def to_csv_text(self) -> str:
        """CSV text: header ``v1,v2,V_F,V_S,yaw_rate,converged,residual,stable``; SI units.

        A point that did not converge has empty V_F, V_S, yaw_rate and ``converged=0``.
        """
        return mapfile.to_csv_text(self)

    def to_dict(self) -> dict:
        """JSON-ready form carrying the robot, the grid and the values."""
        return mapfile.to_dict(self, _FORMAT_VERSION)

    def save(self, path) -> Path:
        """Write the map atomically: ``.json`` (with robot and grid) or ``.csv``."""
        return mapfile.save(self, path, _FORMAT_VERSION)

    @classmethod
    def load(cls, path, robot=None) -> "SteadyStateMap":
        """Read a map written by :meth:`save` (``.json`` or ``.csv``); a CSV map carries
        no robot, so ``robot`` (a Robot, preset name or TOML path) may give it one."""
        fields = mapfile.load_fields(path)
        if fields.get("robot") is None and robot is not None:
            fields["robot"] = Robot.load(robot)
        return cls(**fields)


@dataclass(frozen=True)
class _Bounded:
    map: SteadyStateMap
    bounds: str

    def twist(self, v1, v2):
        return self.map.twist(v1, v2, bounds=self.bounds)


def _axis(name: str, values) -> np.ndarray:
    from ..base.errors import check_speeds

    a = check_speeds(name, values).ravel()
    if a.size == 0:
        raise InputError(name, "must have at least one value")
    if not np.all(np.isfinite(a)):
        raise InputError(name, "must be finite")
    if a.size > 1:
        d = np.diff(a)
        if np.any(d <= 0):
            raise InputError(name, "must be strictly increasing", a[:5].tolist())
        if np.max(np.abs(d - d.mean())) > 1e-6 * max(abs(d.mean()), 1e-300) + 1e-12:
            raise InputError(name, "must be evenly spaced (a regular grid)", a[:5].tolist())
    return a


def _step(a: np.ndarray) -> float:
    return float((a[-1] - a[0]) / (a.size - 1)) if a.size > 1 else 1.0
