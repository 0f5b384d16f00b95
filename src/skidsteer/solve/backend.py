"""Backend selection, the thread policy, and the glue to the compiled engine (numba), with
numpy as the reference.

One engine, :mod:`skidsteer.solve._engine`, runs every compiled hot loop, for any number
of contact points and any tyre law of :mod:`skidsteer.solve._laws`:

- the steady-state Newton solve (:func:`skidsteer.solve.steady.solve_steady_state`), with
  the same starts, damped Newton iteration and line search as the numpy code and the
  stability test inside; a point the kernel does not converge from any start is handed
  to the numpy solver, so both backends return the same steady states (to the solver
  tolerance) and report failures the same way;
- the fixed-step RK4 and the Rosenbrock integrators
  (:func:`skidsteer.solve.simulate.simulate_batch`), for constant inputs and
  :class:`~skidsteer.model.inputs.Schedule` inputs (a general function of time stays on
  numpy);
- the map's bilinear queries (:meth:`skidsteer.kinematic.qkmap.SteadyStateMap.twist`).

``backend="auto"`` (the default) is a function of the problem alone: numba when it is
installed and the problem has at least :data:`AUTO_MIN` points (steps, queries), numpy
below (loading numba and the cached kernels takes about 0.5 s, more than numpy needs
there); it never depends on what earlier calls loaded. ``"numpy"`` forces the reference
path; ``"numba"`` requires numba (and pays off on small problems solved many times, once
the kernels are loaded). numba is imported only when a compiled path first runs, never
by ``import skidsteer``.

Threads: the kernels run serially below :data:`PARALLEL_MIN` points (starting a thread
team costs more); above, on numba's ``workqueue`` threading layer (its threads sleep when
they have no work, where OpenMP's and TBB's spin: beside a busy process a spinning team
is slower than one thread), with as many threads as cores this process may use
(``NUMBA_THREADING_LAYER`` and ``NUMBA_NUM_THREADS`` set by the user win). The compiled
code is cached on disk; the first run on a machine compiles for about a minute, and says
so on a terminal (standard error); :func:`skidsteer.solve.warmup.warm_up` does that ahead
of time.
"""

from __future__ import annotations

import importlib.util
import math
import os
import sys

import numpy as np

from ..base.errors import InputError
from .internal import held_inputs as _held_inputs

__all__ = ["BACKENDS", "AUTO_MIN", "PARALLEL_MIN", "numba_available", "resolve_backend",
           "choose_backend", "engine", "pack", "rk4_numba", "rosenbrock_numba",
           "bilinear_numba", "settle_numba"]

#: Accepted values of the ``backend`` argument.
BACKENDS = ("auto", "numba", "numpy")

_state = {"engine": None, "available": None}


def numba_available() -> bool:
    """True if numba can be imported (checked once, without importing it)."""
    if _state["available"] is None:
        _state["available"] = importlib.util.find_spec("numba") is not None
    return bool(_state["available"])


def resolve_backend(backend: str) -> str:
    """``"numba"`` or ``"numpy"`` for a ``backend`` argument of ``"auto"``, ``"numba"`` or
    ``"numpy"``. ``"numba"`` without numba installed is an :class:`InputError`."""
    if backend not in BACKENDS:
        raise InputError("backend", "must be 'auto', 'numba' or 'numpy'", backend)
    if backend == "numpy":
        return "numpy"
    if numba_available():
        return "numba"
    if backend == "numba":
        raise InputError("backend", "'numba' needs the numba package (pip install numba); "
                         "use 'auto' or 'numpy'", backend)
    return "numpy"


#: ``backend="auto"`` uses numba from these sizes on (points, RK4 steps weighted by the
#: batch, queries), numpy below.
AUTO_MIN = {"steady_points": 1000, "rk4_steps": 5000, "queries": 1_000_000}

#: Below this many points (robots for the integrators, queries) the serial twin runs.
PARALLEL_MIN = 2048


def choose_backend(backend: str, size: float, kind: str) -> str:
    """The backend to use for a problem of ``size`` (``kind`` a key of :data:`AUTO_MIN`):
    for ``"auto"``, numba if it is installed and ``size >= AUTO_MIN[kind]``, else numpy."""
    use = resolve_backend(backend)
    if use == "numba" and backend == "auto" and size < AUTO_MIN[kind]:
        return "numpy"
    return use


def _set_threads() -> None:
    """The thread policy of the module docstring, before numba starts its threads."""
    if "NUMBA_THREADING_LAYER" not in os.environ:
        import numba

        numba.config.THREADING_LAYER = "workqueue"
    if "NUMBA_NUM_THREADS" not in os.environ and hasattr(os, "sched_getaffinity"):
        import numba

        usable = max(1, len(os.sched_getaffinity(0)))
        if usable < numba.config.NUMBA_NUM_THREADS:
            numba.set_num_threads(usable)


def _announce_compile() -> bool:
    """On a terminal (standard error), say that the first run compiles: no cached engine
    yet in ``NUMBA_CACHE_DIR`` (if set) or beside the engine. Returns True if it did."""
    if not (hasattr(sys.stderr, "isatty") and sys.stderr.isatty()):
        return False
    from pathlib import Path

    user = os.environ.get("NUMBA_CACHE_DIR")
    cache = Path(user) if user else Path(__file__).with_name("__pycache__")
    if cache.is_dir() and any(cache.rglob("_engine.*.nbi")):
        return False
    print("skidsteer: compiling the numba kernels once (about 1 minute; cached "
          "afterwards)...", file=sys.stderr, flush=True)
    return True


def engine():
    """The compiled engine module, loaded (and compiled or read from the cache) once."""
    if _state["engine"] is None:
        _announce_compile()
        _set_threads()
        from . import _engine

        _state["engine"] = _engine
    return _state["engine"]


def _serial(kernel_name: str, size: int):
    """The engine's kernel ``kernel_name``, serial twin below :data:`PARALLEL_MIN`."""
    e = engine()
    return getattr(e, kernel_name + ("_serial" if size < PARALLEL_MIN else ""))


#: Packed kernel arguments of the last few single robots (a Chassis is immutable).
_PACKED: dict = {}


def law_of(chassis) -> int:
    """The engine's law code (:data:`skidsteer.solve._laws.LAWS`) of a chassis: the paper's
    law for a Coulomb chassis with static loads and no rolling resistance, else the gain
    law of its tyre law on the anisotropic effective slip, or the friction ellipse (with
    load transfer and rolling resistance where it has some)."""
    if chassis.is_coulomb:
        return 0
    return 1 + int(chassis.law_code)


def pack(chassis, shape=()):
    """``(law, P, RB)`` of :mod:`skidsteer.solve._engine` for a chassis whose robots
    broadcast to ``shape`` (one robot: K = 1, cached by identity; a fleet: one row per
    point of ``shape``)."""
    hit = _PACKED.get(id(chassis))
    if hit is not None and hit[0] is chassis:
        return hit[1]
    one = chassis.batch_shape == ()
    from .internal import scales as _scales

    n = chassis.n_points
    fscale, mscale = _scales(chassis)
    kappa = (chassis.slip_stiffness_lateral * chassis.friction) / (
        chassis.slip_stiffness * chassis.friction_lateral)
    rho = chassis.slip_stiffness_lateral / chassis.slip_stiffness
    muw = chassis.friction * chassis.load
    cols = (chassis.x, chassis.y, chassis.side.astype(float), chassis.load,
            chassis.transfer_x, chassis.transfer_y, chassis.friction,
            chassis.slip_stiffness, kappa, rho, muw, 1.0 / (muw / chassis.slip_stiffness),
            chassis.friction / chassis.friction_lateral, chassis.slip_stiffness_lateral,
            chassis.rolling_resistance)
    per_robot = (chassis.mass, chassis.yaw_inertia, 1.0 / fscale, 1.0 / mscale)
    lead = () if one else tuple(shape)
    K = 1 if one else int(np.prod(lead, dtype=np.int64))
    P = np.empty((K, n, len(cols)))
    for c, a in enumerate(cols):
        P[:, :, c] = np.broadcast_to(a, lead + (n,)).reshape(K, n)
    RB = np.empty((K, 4))
    for c, a in enumerate(per_robot):
        RB[:, c] = np.broadcast_to(a, lead).reshape(K)
    out = (law_of(chassis), P, RB)
    if one:
        if len(_PACKED) >= 16:
            _PACKED.pop(next(iter(_PACKED)))
        _PACKED[id(chassis)] = (chassis, out)
    return out


#: The kernel's ``q0`` when the points have no starts of their own (never read).
_NO_Q0 = np.zeros((1, 3))
_NO_Q0.setflags(write=False)


def newton_numba(chassis, shape, v1, v2, q0, rows, cols, tol, max_iter, floor=(0.0, 1.0),
                 vmax=math.inf):
    """Run :func:`skidsteer.solve._engine.newton` at the points ``v1, v2`` (m/s, flat (N,),
    C-contiguous writeable float64) of the batch ``shape``; ``q0`` (N, 3) own starts or
    None; ``floor`` the constants ``(fc, fd)`` of the rounding floor the kernel computes
    per point; ``vmax`` (m/s) the largest side speed the kernel lets pass uncounted.

    Returns ``(out, its, flags, counts)`` as the kernel fills them, shaped: ``out`` (7,
    *shape) V_F, V_S, yaw_rate, residual, floor, v1, v2; ``its`` (*shape); ``flags`` bool
    (2, *shape) converged, stable; ``counts`` int64 (3,) not converged, unstable, bad
    speeds."""
    law, P, RB = pack(chassis, shape)
    N = v1.shape[0]
    out = np.empty((7,) + shape)
    its = np.empty(shape, dtype=np.int64)
    flags = np.empty((2,) + shape, dtype=np.bool_)
    counts = np.empty(3, dtype=np.int64)
    use_q0 = q0 is not None
    kern = _serial("newton", N)
    kern(law, P, RB, v1, v2, q0 if use_q0 else _NO_Q0, use_q0, rows, cols, tol, max_iter,
         vmax, floor[0], floor[1], out.reshape(7, N), its.reshape(N), flags.reshape(2, N),
         counts)
    return out, its, flags, counts


def bilinear_numba(q1, q2, grid, table, converged):
    """The map's queries with :func:`skidsteer.solve._engine.bilinear`: ``(out (3, N),
    number next to an unconverged grid point)``."""
    out = np.empty((3, q1.size))
    n_bad = _serial("bilinear", q1.size)(q1, q2, grid, table, converged, out)
    return out, int(n_bad)


def _plain(a, dtype=float):
    """A C-contiguous, writeable copy (one array type per kernel: no recompilation)."""
    return np.array(a, dtype=dtype, order="C", copy=True)


def rk4_numba(chassis, inp, s, t_out, h_max, batch):
    """Fixed-step RK4 over the sample times ``t_out`` (s) with the compiled engine.

    ``inp`` is a Constant or a Schedule (held constant over each sample interval, whose
    ends include every breakpoint); ``s`` the initial state, shape (6, *batch). Steps are
    split exactly as in :func:`skidsteer.solve.simulate.simulate_batch`.

    Returns
    -------
    out : ndarray (T, 6, *batch), the state at each sample
    vin : ndarray (2, T, *batch), m/s, the side speeds over the interval from each sample
    nsteps : int, RK4 steps taken
    """
    T = t_out.size
    a, b = t_out[:-1], t_out[1:]
    nsub = np.array([max(1, int(math.ceil((bb - aa) / h_max - 1e-9)))
                     for aa, bb in zip(a.tolist(), b.tolist())], dtype=np.int64)
    hsub = (b - a) / nsub
    V1, V2 = _held_inputs(inp, t_out, hsub, batch)
    n_rob = int(np.prod(batch)) if batch else 1
    out = np.empty((T, 6, n_rob))
    law, P, RB = pack(chassis, batch)
    parallel = n_rob > 1 and n_rob * int(nsub.sum()) >= 10 * PARALLEL_MIN
    e = engine()
    kern = e.rk4 if parallel else e.rk4_serial
    kern(law, P, RB, _plain(s).reshape(6, n_rob), _plain(V1).reshape(T - 1, n_rob),
         _plain(V2).reshape(T - 1, n_rob), nsub, _plain(hsub), out)
    vin = np.empty((2, T) + batch)
    vin[0, :-1], vin[1, :-1] = V1, V2
    vin[:, -1] = vin[:, -2] if T > 1 else 0.0
    return out.reshape((T, 6) + batch), vin, int(nsub.sum())


def rosenbrock_numba(chassis, inp, s, t_out, method, rtol, atol, h0, batch):
    """The stiff integrator :func:`skidsteer.solve._kernels_implicit.rosenbrock_flat`
    (Rosenbrock ``method``, ``"rodas3"`` or ``"rodas4"``) over the sample times ``t_out`` (s).

    ``inp`` a Constant or a Schedule (held over each sample interval); ``s`` the initial
    state (6, *batch); ``rtol``, ``atol`` the velocity error tolerances; ``h0`` the first
    step, s. Returns ``out (T, 6, *batch)``, ``vin (2, T, *batch)`` as :func:`rk4_numba`
    does, and ``(accepted, rejected)`` steps summed over the batch.
    """
    from .rosenbrock import tableau

    engine()                         # the thread policy, the compile notice
    from . import _kernels_implicit as ki

    T = t_out.size
    V1, V2 = _held_inputs(inp, t_out, 0.5 * np.diff(t_out), batch)
    n_rob = int(np.prod(batch)) if batch else 1
    law, P, RB = pack(chassis, batch)
    g, A, C, b, e, reuse, order = tableau(method)
    out = np.empty((T, 6, n_rob))
    stats = np.zeros((2, n_rob), dtype=np.int64)
    kern = ki.rosenbrock_flat if n_rob >= 4 else ki.rosenbrock_flat_serial
    kern(law, P, RB, _plain(s).reshape(6, n_rob), _plain(V1).reshape(T - 1, n_rob),
         _plain(V2).reshape(T - 1, n_rob), _plain(t_out), g, A, C, b, e, reuse, order,
         float(rtol), float(atol), float(h0), out, stats)
    vin = np.empty((2, T) + batch)
    vin[0, :-1], vin[1, :-1] = V1, V2
    vin[:, -1] = vin[:, -2] if T > 1 else 0.0
    return out.reshape((T, 6) + batch), vin, (int(stats[0].sum()), int(stats[1].sum()))


def settle_numba(chassis, shape, v1, v2, h, n_max, tol, band):
    """The paper's method on the compiled engine (:mod:`skidsteer.solve._settle`): every
    point of the batch ``shape`` (side speeds ``v1, v2`` m/s, broadcast to ``shape``)
    simulated from rest with RK4 steps of ``h`` s, at most ``n_max`` of them, until its
    accelerations are below ``tol`` (scaled by ``g`` and ``g / L``), then the settling
    time in the band ``band`` of the final value, as the numpy reference
    :func:`skidsteer.solve.by_simulation._settle_batch` does.

    Returns ``(q, ok, steps, t_settle)``: ``q`` (*shape, 3) the final V_F, V_S, yaw_rate
    (m/s, m/s, rad/s), ``ok`` bool (*shape) settled, ``steps`` int (*shape) the settle
    step (0 where not settled), ``t_settle`` (*shape) s. Raises
    :class:`~skidsteer.base.errors.SolverError` where a load-transfer loop did not
    converge (as :func:`skidsteer.model.dynamics.generalized_forces` does).
    """
    engine()                         # the thread policy, the compile notice
    from . import _settle as ks

    law, P, RB = pack(chassis, shape)
    one = chassis.batch_shape == ()
    lead = () if one else tuple(shape)
    K = P.shape[0]
    g = chassis.load.sum(-1) / chassis.mass
    radius = np.sqrt(np.mean(chassis.x ** 2 + chassis.y ** 2, axis=-1))
    scale = np.maximum(np.abs(np.asarray(chassis.load).sum(-1)) / chassis.mass, 1e-300)
    G = np.empty((K, 3))
    for c, a in enumerate((g, radius, scale)):
        G[:, c] = np.broadcast_to(a, lead).reshape(K)
    N = int(np.prod(shape, dtype=np.int64))
    a1, a2 = _plain(np.broadcast_to(v1, shape)).reshape(N), _plain(
        np.broadcast_to(v2, shape)).reshape(N)
    lt = bool(chassis.has_load_transfer)
    # parallel where the work pays for the thread team (as rk4_numba: points x steps)
    ser = N < 2 or N * n_max < 10 * PARALLEL_MIN
    first = ks.settle_serial if ser else ks.settle
    finish = ks.settle_finish_serial if ser else ks.settle_finish
    state = np.empty((3, N))
    steps = np.empty(N, dtype=np.int64)
    bad = np.empty(N, dtype=np.bool_)
    h, n_max, tol, band = float(h), int(n_max), float(tol), float(band)
    first(law, lt, P, RB, G, a1, a2, h, n_max, tol, state, steps, bad)
    ok = steps > 0
    # as the numpy loop: the final values at the slowest point's settle step (n_max if
    # some point did not settle), the second pass to the slowest settle step
    k_final = int(steps.max()) if ok.all() else n_max
    k_from = np.where(ok, steps, n_max).astype(np.int64)
    t_stop = float(steps.max()) * h
    final = np.empty((3, N))
    last_out = np.empty(N)
    finish(law, lt, P, RB, G, a1, a2, h, n_max, state, k_from, k_final, t_stop, band, final,
           last_out, bad)
    if bad.any():
        from ..base.errors import SolverError

        raise SolverError("load transfer: the body accelerations did not converge at "
                          f"{int(np.count_nonzero(bad))} points (loads depend on the "
                          "accelerations they produce)")
    q = np.moveaxis(final.reshape((3,) + tuple(shape)), 0, -1)
    return (q, ok.reshape(shape), steps.reshape(shape), last_out.reshape(shape))
