"""Simulated calibration logs of robots with known parameters: steady windows with realistic
errors, for checking a calibration pipeline (and this package's uncertainties) against the
truth.

:func:`simulate_windows` draws, for each robot of a fleet, a recording of ``n`` held side-speed
commands (in recording order), solves the steady state of each (MODEL.md eq. 3.1, one call of
:func:`skidsteer.solve.steady.solve_steady_state` for the whole fleet) and corrupts the window
means the way real logs are corrupted:

- **noise**: heavy-tailed (Student t, 4 degrees of freedom) errors of the measured twist and,
  smaller, of the wheel speeds (errors in the inputs too);
- **outliers**: a fraction of windows with a gross localisation error (a jump of the pose
  estimate: all three twist channels off by up to 0.5 m/s or rad/s);
- **transients at window edges**: in a fraction of windows the first part (up to
  ``transient_max`` of the window) still carries the previous command's motion; the body lags
  more than the wheels, so the twist mean is blended with the previous window's steady state by
  ``f`` and the wheel speeds by ``f / 4``. These errors are shared by neighbouring windows and
  depend on the manoeuvre: they are not independent noise. As in a real log, a window whose
  transient makes it unsteady is rejected by the steady-window detector
  (:func:`skidsteer.calibration.windows.detect_steady_windows`): the standard deviation inside
  a window blended by ``f`` with a jump ``delta`` is ``|delta| sqrt(f (1 - f))``; windows above
  ``max_std`` (m/s for ``v_x``, ``v_y``, rad/s for the yaw rate) are dropped, the rest keep
  their contamination.

:func:`pseudo_true_b_eq` gives the effective track that an equivalent fit of such logs
estimates: the least-squares ``b_eq`` (eq. 3.2) of the noise-free steady states over the
distribution of commands.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base.kinds import ModelKind
from ..base.errors import InputError, check_finite
from ..model.robot import Robot
from .windows import SteadyWindows

__all__ = ["simulate_windows", "SimulatedLogs", "pseudo_true_b_eq", "draw_commands", "draw_robots",
           "coverage_study", "draw_terrain_robots", "dynamic_coverage"]


@dataclass(frozen=True)
class SimulatedLogs:
    """Simulated recordings of a fleet.

    Attributes
    ----------
    windows : list of SteadyWindows, one per robot, windows in recording order (m/s, rad/s)
    robots : list of Robot, the truth
    clean : ndarray (R, 3, N), noise-free steady twist ``V_F, V_S`` (m/s), yaw rate (rad/s)
    outlier : ndarray (R, N) bool, windows given a gross error
    transient : ndarray (R, N), fraction ``f`` of the window blended with the previous one
    kept : ndarray (R, N) bool, windows the steady-window detector keeps (the ones in
        ``windows``)
    """

    windows: list
    robots: list
    clean: np.ndarray
    outlier: np.ndarray
    transient: np.ndarray
    kept: np.ndarray


def draw_commands(rng: np.random.Generator, shape, v_max: float) -> tuple[np.ndarray, np.ndarray]:
    """Side-speed commands (m/s) of a calibration run: uniform on the square
    ``[-v_max, v_max]^2`` (spins, arcs and straight runs in both directions), redrawn where
    both sides are slower than ``0.05 v_max`` (a window that hardly moves)."""
    vl = rng.uniform(-v_max, v_max, shape)
    vr = rng.uniform(-v_max, v_max, shape)
    slow = np.maximum(np.abs(vl), np.abs(vr)) < 0.05 * v_max
    vl = np.where(slow, v_max * np.sign(vl + 1e-12) * 0.5, vl)
    return vl, vr


def simulate_windows(robots, n: int, *, seed: int = 0, v_max: float = 1.5,
                     noise: tuple[float, float, float] = (0.01, 0.01, 0.02),
                     wheel_noise: float = 0.005, outlier_fraction: float = 0.05,
                     transient_fraction: float = 0.3, transient_max: float = 0.15,
                     max_std: float | None = 0.05, backend: str = "auto") -> SimulatedLogs:
    """Simulated steady-window logs of each robot (module docstring).

    Parameters
    ----------
    robots : Robot, preset name, or a list of them (a fleet, one recording each)
    n : windows per recording
    seed : int, of ``numpy.random.default_rng``
    v_max : float, m/s, largest commanded side speed
    noise : standard deviations of the ``v_x``, ``v_y`` (m/s) and yaw-rate (rad/s) errors of a
        window mean (Student t with 4 degrees of freedom, scaled to these)
    wheel_noise : float, m/s, standard deviation of the side-speed errors
    outlier_fraction, transient_fraction : fractions of windows with a gross error, with a
        transient at the start
    transient_max : largest fraction of a window taken by the transient
    max_std : float, the steady-window detector's threshold (its default 0.05), or None to
        keep every window
    backend : of the steady-state solver
    """
    from ..model.chassis import Chassis
    from ..solve.steady import solve_steady_state

    fleet = [Robot.load(r) for r in (robots if isinstance(robots, (list, tuple)) else [robots])]
    if not fleet:
        raise InputError("robots", "must hold at least one robot", [])
    if int(n) != n or n < 2:
        raise InputError("n", "must be an integer >= 2", n)
    n = int(n)
    v_max = check_finite("v_max", v_max, positive=True)
    for name, frac in (("outlier_fraction", outlier_fraction),
                       ("transient_fraction", transient_fraction),
                       ("transient_max", transient_max)):
        if not 0.0 <= check_finite(name, frac) <= 1.0:
            raise InputError(name, "must be between 0 and 1", frac)
    rng = np.random.default_rng(seed)
    R = len(fleet)
    vl, vr = draw_commands(rng, (R, n), v_max)
    chassis = Chassis.stack([r.chassis() for r in fleet])
    st = solve_steady_state(chassis, vl.T, vr.T, backend=backend).check()  # (N, R)
    clean = np.stack([st.V_F.T, st.V_S.T, st.yaw_rate.T], axis=1)           # (R, 3, N)

    # transients: blend with the previous window's steady state (the body lags the wheels)
    f = np.where(rng.random((R, n)) < transient_fraction,
                 rng.uniform(0.0, transient_max, (R, n)), 0.0)
    f[:, 0] = 0.0
    prev = np.concatenate([clean[:, :, :1], clean[:, :, :-1]], axis=-1)
    twist = (1 - f[:, None, :]) * clean + f[:, None, :] * prev
    fw = f / 4
    ml = (1 - fw) * vl + fw * np.concatenate([vl[:, :1], vl[:, :-1]], axis=-1)
    mr = (1 - fw) * vr + fw * np.concatenate([vr[:, :1], vr[:, :-1]], axis=-1)

    # heavy-tailed noise, scaled to the given standard deviations (t4 has variance 2)
    def t4(shape):
        return rng.standard_t(4, shape) / np.sqrt(2.0)

    twist = twist + np.asarray(noise, dtype=float)[None, :, None] * t4((R, 3, n))
    ml = ml + wheel_noise * t4((R, n))
    mr = mr + wheel_noise * t4((R, n))

    # outliers: a jump of the localisation, all channels off
    out = rng.random((R, n)) < outlier_fraction
    jump = rng.uniform(0.2, 0.5, (R, 3, n)) * rng.choice([-1.0, 1.0], (R, 3, n))
    twist = np.where(out[:, None, :], twist + jump, twist)

    # the detector rejects windows made unsteady by their transient
    spread = np.abs(prev - clean) * np.sqrt(f * (1 - f))[:, None, :]
    kept = np.ones((R, n), dtype=bool) if max_std is None else np.all(spread <= max_std, axis=1)
    windows = [SteadyWindows(ml[i, k], mr[i, k], twist[i, 0, k], twist[i, 1, k],
                             twist[i, 2, k],
                             source=f"simulated: {fleet[i].name}, seed {seed}, robot {i}")
               for i, k in enumerate(kept)]
    return SimulatedLogs(windows, fleet, clean, out, f, kept)


def pseudo_true_b_eq(robot, v_max: float = 1.5, *, n: int = 20000, seed: int = 12345,
                     backend: str = "auto") -> np.ndarray:
    """The ``b_eq`` (m) an equivalent fit of :func:`simulate_windows` logs estimates: the
    least-squares ``b_eq = sum d^2 / sum d r`` (eq. 3.2, ``d = v_right - v_left``) over ``n``
    noise-free steady states at commands drawn as there. One value per robot (array (R,))."""
    from ..model.chassis import Chassis
    from ..solve.steady import solve_steady_state

    fleet = [Robot.load(r) for r in (robot if isinstance(robot, (list, tuple)) else [robot])]
    rng = np.random.default_rng(seed)
    vl, vr = draw_commands(rng, (n, 1), v_max)
    st = solve_steady_state(Chassis.stack([r.chassis() for r in fleet]), vl, vr,
                            backend=backend).check()          # (n, R)
    d = vr - vl
    return np.sum(d * d, axis=0) / np.sum(d * st.yaw_rate, axis=0)


def draw_robots(n: int, *, seed: int = 0, base="utar") -> list:
    """``n`` robots around ``base`` with known, varied parameters: wheelbase 0.35-0.5 m,
    COG position 0.45-0.6, friction 0.5-0.9, slip stiffness 3000-8000 N s/m (uniform; the
    rest ``base``'s; U.T.A.R.'s size, MODEL.md)."""
    rng = np.random.default_rng(seed)
    rob = Robot.load(base)
    return [rob.replace(wheelbase=float(rng.uniform(0.35, 0.5)),
                        cog_position=float(rng.uniform(0.45, 0.6)),
                        friction=float(rng.uniform(0.5, 0.9)),
                        slip_stiffness=float(rng.uniform(3000, 8000))) for _ in range(n)]


def coverage_study(n_robots: int, *, seed: int = 0, n_windows: int = 200, v_max: float = 1.0,
                   start="utar", models=("equivalent", "dynamic"), **log_options) -> dict:
    """Calibrate simulated logs of robots with known parameters and compare the one-sigma
    intervals with the truth.

    Each robot of :func:`draw_robots` gets one log of :func:`simulate_windows` (options
    ``log_options``), calibrated by :func:`skidsteer.calibration.calibrate.calibrate` from
    the robot ``start`` (the dynamic fit's start and held values). Truth: ``b_eq`` of
    :func:`pseudo_true_b_eq`; the robots' own dynamic parameters.

    Returns
    -------
    dict parameter -> ndarray of ``(estimate - truth) / sigma`` over the robots where the
    parameter was fitted (a held one has no interval); ``coverage[name]`` is the fraction
    with ``|z| < 1``.
    """
    from .calibrate import calibrate

    robots = draw_robots(n_robots, seed=seed)
    truth_b = pseudo_true_b_eq(robots, v_max)
    logs = simulate_windows(robots, n_windows, seed=seed + 1, v_max=v_max, **log_options)
    z: dict[str, list] = {}
    for i, (w, truth) in enumerate(zip(logs.windows, robots)):
        rep = calibrate(w, start, models=models)
        if ModelKind.EQUIVALENT in rep.fits:
            e = rep.fits["equivalent"]
            z.setdefault("b_eq", []).append((e.parameters["b_eq"] - truth_b[i]) /
                                            e.uncertainty["b_eq"])
        if ModelKind.DYNAMIC in rep.fits:
            d = rep.fits["dynamic"]
            for k, se in d.uncertainty.items():
                z.setdefault(k, []).append((d.parameters[k] - getattr(truth, k)) / se)
    out = {k: np.array(v) for k, v in z.items()}
    return {"z": out, "coverage": {k: float(np.mean(np.abs(v) < 1)) for k, v in out.items()},
            "n": {k: int(v.size) for k, v in out.items()},
            "kept_windows": float(logs.kept.mean())}


def draw_terrain_robots(n: int, *, seed: int = 0, base="utar", terrain="gravel") -> list:
    """``n`` robots of ``base``'s geometry on ``terrain`` (the extended physics, the
    ``friction-ellipse`` law, :func:`skidsteer.model.terrain.apply_terrain`) with known,
    varied ground: friction 0.45-0.8, lateral friction 0.5-1.0, rolling resistance
    0.03-0.12, slip stiffness 3000-8000 N s/m (longitudinal and lateral alike; uniform)."""
    from ..model.terrain import apply_terrain

    rng = np.random.default_rng(seed)
    rob = apply_terrain(Robot.load(base), terrain)
    out = []
    for _ in range(n):
        c = float(rng.uniform(3000, 8000))
        out.append(rob.replace(friction=float(rng.uniform(0.45, 0.8)),
                               friction_lateral=float(rng.uniform(0.5, 1.0)),
                               rolling_resistance=float(rng.uniform(0.03, 0.12)),
                               slip_stiffness=c, slip_stiffness_lateral=c))
    return out


def dynamic_coverage(robots, start, *, n_windows: int = 160, seed: int = 0,
                     v_max: float = 1.0, **log_options) -> dict:
    """One-sigma coverage of the dynamic fit (:func:`skidsteer.calibration.dynamic.fit_dynamic`)
    against the truth and half against half.

    Each robot of ``robots`` gets one log of :func:`simulate_windows` (``n_windows``
    commands, seed ``seed``, options ``log_options``); its moving windows are halved in
    recording order and each half fitted from ``start`` (a Robot or preset name: the start
    and the held values, e.g. the slip stiffness). Returns ``z_truth`` (estimate minus the
    robot's value over its sigma, both halves, every fitted parameter), ``z_half``
    (``(x_A - x_B) / sqrt(s_A^2 + s_B^2)``), each a dict parameter -> ndarray, and
    ``fits`` (the FitResults, two per robot)."""
    import math

    from .dynamic import fit_dynamic

    logs = simulate_windows(list(robots), n_windows, seed=seed, v_max=v_max, **log_options)
    z_truth: dict[str, list] = {}
    z_half: dict[str, list] = {}
    fits = []
    for w, truth in zip(logs.windows, logs.robots):
        m = w.moving()
        idx = np.arange(len(m))
        a, b = (fit_dynamic(m.subset(part), start)
                for part in (idx[:len(m) // 2], idx[len(m) // 2:]))
        fits += [a, b]
        for k in a.uncertainty.keys() & b.uncertainty.keys():
            z_half.setdefault(k, []).append((a.parameters[k] - b.parameters[k]) /
                                            math.hypot(a.uncertainty[k], b.uncertainty[k]))
        for f in (a, b):
            for k, se in f.uncertainty.items():
                z_truth.setdefault(k, []).append((f.parameters[k] - getattr(truth, k)) / se)
    return {"z_truth": {k: np.array(v) for k, v in z_truth.items()},
            "z_half": {k: np.array(v) for k, v in z_half.items()}, "fits": fits}
