"""Time simulation of the dynamic model (MODEL.md section 2).

Two integrators, which agree:

- :func:`simulate`: one robot, adaptive, ``scipy.integrate.solve_ivp`` on
  :func:`~skidsteer.model.dynamics.derivative` (world-frame state, eq. 2.6), stopping at every
  discontinuity of the inputs.
- :func:`simulate_batch`: a batch of robots and/or inputs at once, classical fixed-step
  Runge-Kutta 4 on the body-frame form (eq. 2.7). Its default step is ``1 / max_rate``
  (about 0.7 ms for U.T.A.R.), inside RK4's stability limit ``2.78 / max_rate`` for the
  stiff, unsaturated friction regime.
"""

from __future__ import annotations

import math

import numpy as np

from ..model.dynamics import body_velocity, derivative, world_velocity
from ..base.errors import InputError, check_finite
from .internal import body_rhs, held_inputs, initial_state
from ..model.inputs import Schedule, as_inputs, lagged_inputs, robot_lag
from ..model.chassis import Chassis
from ..model.robot import as_chassis
from .trajectory import Trajectory, time_grid

__all__ = ["Trajectory", "simulate", "simulate_batch", "default_step", "BATCH_METHODS",
           "rk4_step"]

_IVP_METHODS = ("LSODA", "Radau", "BDF", "RK45", "RK23", "DOP853")


def default_step(chassis: Chassis) -> float:
    """Default RK4 step, s: ``1 / max_rate`` of the stiffest robot in the batch.

    RK4 is stable for ``dt * rate <= 2.78`` on a real decaying mode; ``1 / max_rate``
    keeps a factor 2.78 of margin and resolves the unsaturated transients.
    """
    return float(1.0 / np.max(chassis.max_rate()))


def _check_memory(nbytes: int) -> None:
    """Refuse an output of ``nbytes`` bytes above half of the physical memory."""
    from ..base.grid import BYTES_PER_POINT, grid_limit

    budget = grid_limit() * BYTES_PER_POINT
    if nbytes > budget:
        raise InputError("duration / sample_dt", f"the samples would need {nbytes / 1e9:.3g} "
                         f"GB, more than the limit {budget / 1e9:.3g} GB; use a longer "
                         "sample_dt or a smaller batch", nbytes)


def _check_duration(duration, sample_dt):
    duration = check_finite("duration", duration, positive=True)
    sample_dt = check_finite("sample_dt", sample_dt, positive=True)
    return duration, min(sample_dt, duration)


def simulate(robot, inputs, duration: float, *, state0=None, sample_dt: float = 0.01,
             method: str = "LSODA", rtol: float = 1e-9, atol: float = 1e-11) -> Trajectory:
    """Simulate one robot with an adaptive integrator (``scipy.integrate.solve_ivp``).

    Parameters
    ----------
    robot : Robot, preset name, TOML path or Chassis
    inputs : pair (v1, v2), Schedule or callable ``f(t) -> (v1, v2)``; m/s
    duration : float, s
    state0 : array_like, shape (6,), optional
        Initial body-frame state ``[x, y, yaw, V_F, V_S, yaw_rate]`` (m, m, rad, m/s, m/s,
        rad/s); default at rest at the origin.
    sample_dt : float, s
        Output sampling interval; breakpoints of a Schedule are added to the samples.
    method, rtol, atol
        Passed to ``solve_ivp``. LSODA switches to a stiff method while the wheels are in
        the linear friction range.

    Returns
    -------
    Trajectory
        ``success`` is False, with solve_ivp's message, if the integrator failed; the
        samples up to the failure are kept.
    """
    from scipy.integrate import solve_ivp

    chassis = as_chassis(robot)
    if chassis.batch_shape != ():
        raise InputError("robot", "simulate() takes one robot; use simulate_batch() for a "
                         "fleet", chassis.batch_shape)
    inp = lagged_inputs(inputs, robot_lag(robot))   # the robot's actuator lag (issue 19)
    duration, sample_dt = _check_duration(duration, sample_dt)
    if method not in _IVP_METHODS:
        from ..base.errors import suggest

        raise InputError("method", "must be one of " + ", ".join(_IVP_METHODS), method,
                         hint=suggest(str(method), _IVP_METHODS))
    rtol = check_finite("rtol", rtol, positive=True)
    atol = check_finite("atol", atol, positive=True)
    s0 = initial_state(state0, ())
    # world-frame state of eq. 2.6: [x, y, phi, x', y', phi']
    xd, yd = world_velocity(s0[2], s0[3], s0[4])
    y0 = np.array([s0[0], s0[1], s0[2], xd, yd, s0[5]], dtype=float)
    t_out = time_grid(duration, sample_dt, inp.breakpoints)
    inner = [t_out[np.argmin(np.abs(t_out - b))] for b in inp.breakpoints if 0 < b < duration]
    edges = sorted({0.0, float(duration), *map(float, inner)})
    ys, ts, nfev, ok, msg = [], [], 0, True, "ok"
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (t_out >= a) & (t_out <= b)
        # hold a schedule's value of this segment (evaluated strictly inside it)
        seg_inp = _segment_inputs(inp, a, b)
        sol = solve_ivp(derivative, (a, b), y0, method=method, t_eval=t_out[sel],
                        args=(chassis, seg_inp), rtol=rtol, atol=atol, vectorized=True)
        nfev += sol.nfev
        if ts and sol.t.size and ts[-1][-1] == sol.t[0]:
            ts.append(sol.t[1:])
            ys.append(sol.y[:, 1:])
        else:
            ts.append(sol.t)
            ys.append(sol.y)
        if not sol.success:
            ok, msg = False, f"solve_ivp failed at t={sol.t[-1] if sol.t.size else a:.6g} s: " \
                             f"{sol.message}"
            break
        y0 = sol.y[:, -1]   # t_eval always ends on the segment end b
    t = np.concatenate(ts)
    y = np.concatenate(ys, axis=1)
    vf, vs = body_velocity(y[2], y[3], y[4])
    v1, v2 = _sampled_inputs(inp, t)
    return Trajectory(t=t, x=y[0], y=y[1], yaw=y[2], V_F=vf, V_S=vs, yaw_rate=y[5],
                      v1=v1, v2=v2, success=ok, status=0 if ok else -1, message=msg,
                      nfev=int(nfev), integrator=f"solve_ivp/{method}", rtol=rtol,
                      atol=atol)


def _segment_inputs(inp, a, b):
    if isinstance(inp, Schedule):
        v1, v2 = inp(0.5 * (a + b))
        return as_inputs((v1, v2))
    return inp


def _sampled_inputs(inp, t):
    if isinstance(inp, Schedule):
        # the value that holds over [t_k, t_k+1): evaluate just after each sample
        return inp(np.asarray(t) + 1e-9)
    vals = [inp(tt) for tt in t]
    return (np.array([np.asarray(v[0], dtype=float) for v in vals]),
            np.array([np.asarray(v[1], dtype=float) for v in vals]))


def rk4_step(chassis: Chassis, s: np.ndarray, v1, v2, h: float) -> np.ndarray:
    """One classical RK4 step of the body-frame state ``s`` (shape (6, ...)) over ``h`` s,
    with the side speeds ``v1, v2`` (m/s) held constant over the step."""
    k1 = body_rhs(chassis, s, v1, v2)
    k2 = body_rhs(chassis, s + 0.5 * h * k1, v1, v2)
    k3 = body_rhs(chassis, s + 0.5 * h * k2, v1, v2)
    k4 = body_rhs(chassis, s + h * k3, v1, v2)
    return s + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


#: Integrators of :func:`simulate_batch`.
BATCH_METHODS = ("rk4", "rodas4", "rodas3")

#: The integrator of :func:`simulate_batch` when ``method`` is not given (constant or
#: Schedule inputs, with or without load transfer): the batch's best speed at LSODA's
#: accuracy (issue 23; doc/performance.md).
DEFAULT_METHOD = "rodas4"


def simulate_batch(robot, inputs, duration: float, *, dt: float | None = None,
                   state0=None, sample_dt: float = 0.01, backend: str = "auto",
                   method: str | None = None, rtol: float = 3e-7,
                   atol: float = 3e-9) -> Trajectory:
    """Simulate a batch of robots and/or inputs, vectorised: an adaptive, L-stable
    Rosenbrock method (default, ``"rodas4"``) or fixed-step RK4.

    Parameters
    ----------
    robot : Robot, preset, TOML path, or Chassis (a fleet from ``Chassis.stack``)
    inputs : pair (v1, v2) of arrays of batch shape (...), a Schedule whose rows have
        shape (...), or a callable ``f(t) -> (v1, v2)``; m/s. Side speeds are held
        constant over each step, evaluated at its midpoint (exact for a Schedule, whose
        breakpoints are on step boundaries).
    duration : float, s
    dt : float, s, optional
        RK4: the step, default :func:`default_step`; steps are shortened to end on every
        sample and breakpoint. Rosenbrock methods: the first step (default
        ``1 / max_rate``, :func:`default_step`).
    state0 : array_like, shape (6,) or (6, ...), optional
        Initial body-frame state ``[x, y, yaw, V_F, V_S, yaw_rate]``; default at rest.
    sample_dt : float, s
        Interval of the recorded samples.
    backend : ``"auto"`` (default), ``"numba"`` or ``"numpy"``
        ``"numba"`` runs the same steps (RK4 or Rosenbrock) in a compiled kernel, one
        robot per thread (constant or Schedule inputs only; a function of time needs
        ``"numpy"``);
        ``"auto"`` uses numba when it is installed, the inputs allow it and the run is
        long enough to repay loading it (see :data:`skidsteer.solve.backend.AUTO_MIN`).
    method : ``"rodas4"``, ``"rodas3"`` or ``"rk4"``; default (None) ``"rodas4"``, except
        RK4 for inputs given as a function of time (which the Rosenbrock methods do not
        take). A robot with load transfer runs the Rosenbrock methods on their numpy
        reference, with the transient loads (the Jacobian of
        :func:`skidsteer.solve.equations.dynamic_jacobian`).
        ``"rodas4"`` (order 4) and ``"rodas3"`` (order 3) are L-stable Rosenbrock methods
        with the exact Jacobian and adaptive steps per robot, for constant or Schedule
        inputs (compiled kernel, four-wheeled robots
        :mod:`skidsteer.solve._kernels_implicit`, which states the method, or its numpy
        reference :mod:`skidsteer.solve.rosenbrock`, chosen by ``backend``; a robot with
        load transfer, whose loads follow the actual accelerations, always runs on the
        numpy reference, as with RK4). Their step is
        set by accuracy, not by the stiffness of the unsaturated friction law that bounds
        RK4's ``dt``; the pose follows exact arcs between steps. The default ``"rodas4"``
        with its default tolerances is the fastest way to a given final-state accuracy
        (doc/performance.md: several hundred times plain LSODA one robot at a time, at
        LSODA's accuracy); ``"rk4"`` takes fixed steps of ``dt`` and any input.
    rtol, atol : float
        Rosenbrock methods only: error per step of the body velocities at most
        ``atol + rtol |v|`` (m/s, rad/s). The defaults (``rtol=3e-7``, ``atol=3e-9``)
        give final states to about 1e-8 relative on the benchmark's 10 s runs, better than
        ``solve_ivp`` LSODA at ``rtol=1e-8`` (measured 9e-9 against 2.5e-8;
        doc/performance.md).

    Returns
    -------
    Trajectory with arrays of shape (T, ...).
    """
    chassis = as_chassis(robot)
    inp = lagged_inputs(inputs, robot_lag(robot))   # the robot's actuator lag (issue 19)
    duration, sample_dt = _check_duration(duration, sample_dt)
    if method is None:
        from ..model.inputs import FunctionInput

        method = "rk4" if isinstance(inp, FunctionInput) else DEFAULT_METHOD
    if method not in BATCH_METHODS:
        from ..base.errors import suggest

        raise InputError("method", "must be one of " + ", ".join(BATCH_METHODS), method,
                         hint=suggest(str(method), BATCH_METHODS))
    h_max = default_step(chassis) if dt is None else check_finite("dt", dt, positive=True)
    if method != "rk4":
        return _simulate_rosenbrock(chassis, inp, duration, h_max, state0, sample_dt,
                                    backend, method, rtol, atol)
    v1_0, v2_0 = inp(0.5 * min(h_max, duration))
    batch = np.broadcast_shapes(np.shape(v1_0), np.shape(v2_0), chassis.batch_shape,
                                np.shape(state0)[1:] if state0 is not None else ())
    s = initial_state(state0, batch)
    t_out = time_grid(duration, sample_dt, inp.breakpoints)
    _check_memory(t_out.size * s.size * 8 * 8)
    from .backend import choose_backend
    from ..model.inputs import FunctionInput

    n_rob = math.prod(batch)
    work = (duration / h_max + t_out.size) * max(1.0, n_rob / 500)   # numpy-step units
    use = choose_backend(backend, work, "rk4_steps")
    if not chassis.compiled_dynamics:   # transient load transfer: numpy only
        use = "numpy"
    if use == "numba" and isinstance(inp, FunctionInput):
        if backend == "numba":
            raise InputError("backend", "'numba' takes constant or Schedule inputs, not a "
                             "function of time; use 'numpy'", backend)
        use = "numpy"
    if use == "numba":
        from .backend import rk4_numba

        out, vin, nsteps = rk4_numba(chassis, inp, s, t_out, h_max, batch)
    else:
        out = np.empty((t_out.size,) + s.shape)
        vin = np.empty((2, t_out.size) + batch)
        out[0] = s
        nsteps = 0
        for k in range(t_out.size - 1):
            a, b = t_out[k], t_out[k + 1]
            n = max(1, int(math.ceil((b - a) / h_max - 1e-9)))
            h = (b - a) / n
            for j in range(n):
                v1, v2 = inp(a + (j + 0.5) * h)
                if j == 0:
                    vin[0, k] = np.broadcast_to(v1, batch)
                    vin[1, k] = np.broadcast_to(v2, batch)
                s = rk4_step(chassis, s, v1, v2, h)
            nsteps += n
            out[k + 1] = s
        vin[:, -1] = vin[:, -2] if t_out.size > 1 else vin[:, -1]
    finite = bool(np.all(np.isfinite(out)))
    return Trajectory(t=t_out, x=out[:, 0], y=out[:, 1], yaw=out[:, 2], V_F=out[:, 3],
                      V_S=out[:, 4], yaw_rate=out[:, 5], v1=vin[0], v2=vin[1],
                      success=finite, status=0 if finite else -1,
                      message="ok" if finite else "state became non-finite (step too large?)",
                      nfev=4 * nsteps, integrator="rk4", dt_max=h_max, backend=use)




def _simulate_rosenbrock(chassis, inp, duration, h0, state0, sample_dt, backend, method,
                         rtol, atol) -> Trajectory:
    """:func:`simulate_batch` with a Rosenbrock method: the compiled kernel, or its numpy
    reference (:mod:`skidsteer.solve.rosenbrock`)."""
    from .backend import choose_backend, rosenbrock_numba
    from ..model.inputs import FunctionInput

    rtol = check_finite("rtol", rtol, positive=True)
    atol = check_finite("atol", atol, positive=True)
    if isinstance(inp, FunctionInput):
        raise InputError("method", f"'{method}' takes constant or Schedule inputs, not a "
                         "function of time; use method='rk4'", method)
    v1_0, v2_0 = inp(0.0)
    batch = np.broadcast_shapes(np.shape(v1_0), np.shape(v2_0), chassis.batch_shape,
                                np.shape(state0)[1:] if state0 is not None else ())
    s = initial_state(state0, batch)
    t_out = time_grid(duration, sample_dt, inp.breakpoints)
    _check_memory(t_out.size * s.size * 8 * 8)
    # "auto": numba from the size at which RK4 would use it (a short run of a few robots
    # does not repay loading it), as :func:`simulate_batch`'s RK4 branch
    work = (duration / h0 + t_out.size) * max(1.0, math.prod(batch) / 500)
    use = choose_backend(backend, work, "rk4_steps")
    if not chassis.compiled_dynamics:   # transient load transfer (the actual
        # accelerations): numpy only
        use = "numpy"
    if use == "numba":
        out, vin, (acc, rej) = rosenbrock_numba(chassis, inp, s, t_out, method, rtol, atol,
                                                h0, batch)
    else:
        from .rosenbrock import rosenbrock_numpy
        from .internal import broadcast_flat

        T = t_out.size
        V1, V2 = held_inputs(inp, t_out, 0.5 * np.diff(t_out), batch)
        n_rob = math.prod(batch)
        flat = broadcast_flat(chassis, batch)
        out, (acc, rej) = rosenbrock_numpy(flat, s.reshape(6, n_rob),
                                           np.reshape(V1, (T - 1, n_rob)),
                                           np.reshape(V2, (T - 1, n_rob)), t_out, method,
                                           rtol, atol, h0)
        out = out.reshape((T, 6) + batch)
        vin = np.empty((2, T) + batch)
        vin[0, :-1], vin[1, :-1] = V1, V2
        vin[:, -1] = vin[:, -2] if T > 1 else 0.0
    finite = bool(np.all(np.isfinite(out)))
    stages = 6 if method == "rodas4" else 3
    return Trajectory(t=t_out, x=out[:, 0], y=out[:, 1], yaw=out[:, 2], V_F=out[:, 3],
                      V_S=out[:, 4], yaw_rate=out[:, 5], v1=vin[0], v2=vin[1],
                      success=finite, status=0 if finite else -1,
                      message="ok" if finite else "state became non-finite",
                      nfev=stages * acc + (stages - 1) * rej,
                      integrator=method, rtol=rtol, atol=atol, steps=acc,
                      rejected_steps=rej, backend=use)
