"""Predictions of a skid-steer model at recorded side speeds, with no fitting.

:class:`Prediction` holds a model's body twist at each window; :func:`ideal_drive` is the
ideal differential drive (eq. 1.1), :func:`predict` the dynamic model's steady state
(eq. 3.1) from the robot's dimensions, and :func:`dataset_robot` the robot of a shipped data
set.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.errors import InputError, check_finite
from ..model.robot import Robot
from .logs import DATASET_CONTEXT, DATASETS
from .internal import CHANNELS
from .windows import SteadyWindows

__all__ = ["Prediction", "ideal_drive", "predict", "dataset_robot", "CHANNELS",
           "CHANNEL_UNITS", "PhysicsScore", "score_physics", "CommandSteps", "command_steps",
           "first_window_deficit", "step_fraction", "predicted_deficit", "FirstWindowLags",
           "first_window_lags"]

#: The measured channels, their units.
CHANNEL_UNITS = {"v_x": "m/s", "v_y": "m/s", "yaw_rate": "rad/s"}


@dataclass(frozen=True)
class Prediction:
    """A model's body twist at each window; arrays of shape (N,).

    Attributes
    ----------
    name : label of the model
    v_x, v_y : m/s;  yaw_rate : rad/s  (NaN where not converged)
    converged : bool, False where the model could not be evaluated (steady-state solver)
    """

    name: str
    v_x: np.ndarray
    v_y: np.ndarray
    yaw_rate: np.ndarray
    converged: np.ndarray

    def channel(self, name: str) -> np.ndarray:
        return getattr(self, name)

    @property
    def n_failed(self) -> int:
        """Number of windows where the model did not converge."""
        return int(np.count_nonzero(~self.converged))

    def rmse(self, windows: SteadyWindows) -> dict[str, float]:
        """RMSE of ``v_x``, ``v_y`` (m/s) and ``yaw_rate`` (rad/s) over converged windows,
        with ``n`` the number of windows used."""
        ok = self.converged
        out: dict[str, float] = {}
        for c in CHANNELS:
            e = self.channel(c)[ok] - getattr(windows, c)[ok]
            out[c] = float(np.sqrt(np.mean(e * e))) if e.size else math.nan
        out["n"] = int(np.count_nonzero(ok))
        return out


def ideal_drive(windows: SteadyWindows, track: float) -> Prediction:
    """The ideal differential drive of track ``track`` (m) at the windows (eq. 1.1)."""
    b = check_finite("track", track, positive=True)
    vl, vr = windows.v_left, windows.v_right
    return Prediction("ideal diff drive", (vl + vr) / 2, np.zeros_like(vl), (vr - vl) / b,
                      np.ones(vl.shape, dtype=bool))


def predict(robot, windows: SteadyWindows, *, name: str = "prediction") -> Prediction:
    """The dynamic model's steady state (eq. 3.1) at the measured side speeds, no fitting.

    Parameters
    ----------
    robot : Robot, preset name or TOML path
    windows : SteadyWindows (side speeds in m/s)

    Points where the steady-state solver did not converge are NaN and flagged in
    ``converged``.
    """
    from ..solve.steady import solve_steady_state

    st = solve_steady_state(Robot.load(robot), windows.v_left, windows.v_right)
    return Prediction(name, st.V_F, st.V_S, st.yaw_rate, np.asarray(st.converged))


def dataset_robot(name: str) -> Robot:
    """A Robot for a shipped data set (:data:`skidsteer.calibration.logs.DATASETS`).

    Uses the preset of that robot if :mod:`skidsteer.model.presets` has one (``warthog``,
    ``husky``); otherwise builds one from the data set's vendor geometry and mass, with the
    COG at the geometric centre (``p = 0.5``), the paper's friction ``mu0 = 0.61``, a slip
    stiffness ``C = 5000 N s/m x M / 60 kg`` (U.T.A.R.'s saturation slip ``mu0 W / C``) and
    the yaw inertia of a uniform plate ``M (a^2 + b^2) / 12``. ``C`` and ``J`` barely
    change the steady state (MODEL.md, "The reference robot").
    """
    from ..model.presets import PRESETS

    if name not in DATASETS:
        raise InputError("dataset", "is not a shipped data set", name)
    preset = DATASET_CONTEXT[name][0]
    if preset in PRESETS:
        return Robot.preset(preset)
    _, _, _, track, wheelbase, mass = DATASETS[name]
    return Robot(name=f"{preset} ({name} data set geometry)", mass=mass,
                 yaw_inertia=mass * (track ** 2 + wheelbase ** 2) / 12, track=track,
                 wheelbase=wheelbase, cog_position=0.5, friction=0.61,
                 slip_stiffness=5000.0 * mass / 60.0,
                 source="skidsteer.calibration.logs.DATASETS vendor geometry; mu0 and C/M of U.T.A.R.")


@dataclass(frozen=True)
class PhysicsScore:
    """The physics of a robot (and terrain) scored against recorded windows, nothing fitted
    on them (issue 19). ``predictions`` in order: ideal drive (the robot's track), the
    vendor's odometry (track x multiplier, presets that ship one), the map (the steady state,
    eq. 3.1, at the measured side speeds), and the map's equivalent drive (``b_eq`` at spin
    in place, eq. 3.2). ``rmse[name]`` as :meth:`Prediction.rmse`; ``b_eq`` m."""

    robot: str
    terrain: str | None
    n_windows: int
    b_eq: float
    predictions: tuple
    rmse: dict

    def to_dict(self) -> dict:
        return {"robot": self.robot, "terrain": self.terrain, "n_windows": self.n_windows,
                "b_eq_spin": self.b_eq, "rmse": self.rmse}

    def text(self) -> str:
        head = (f"robot {self.robot}" + (f" on terrain {self.terrain}" if self.terrain else "")
                + f": {self.n_windows} moving windows, nothing fitted on them")
        lines = [head, "RMSE            v_x (m/s)  v_y (m/s)  yaw rate (rad/s)  model"]
        for p in self.predictions:
            r = self.rmse[p.name]
            lines.append(f"                {r['v_x']:9.4f}  {r['v_y']:9.4f}  {r['yaw_rate']:16.4f}"
                         f"  {p.name}" + (f" ({p.n_failed} not converged)" if p.n_failed
                                          else ""))
        r0 = self.rmse["zero v_y"]
        lines.append(f"                {'':9}  {r0:9.4f}  {'':16}  predicting v_y = 0")
        return "\n".join(lines) + "\n"



def score_physics(robot, windows: SteadyWindows, *, terrain=None,
                  vendor: str | None = None) -> PhysicsScore:
    """Score the physics of ``robot`` (with ``terrain`` applied, if given) on ``windows``:
    the map and its equivalent drive beside the ideal drive and the vendor's multiplier
    (``vendor`` a preset name of :data:`skidsteer.model.presets.VENDOR_ODOMETRY`; default:
    ``robot`` itself when it is such a name). Uses the moving windows; nothing is fitted.
    """
    from ..model.presets import VENDOR_ODOMETRY
    from ..solve.steady import solve_steady_state

    if vendor is None and isinstance(robot, str):
        vendor = robot.lower()
    rob = Robot.load(robot)
    if terrain is not None:
        from ..model.terrain import apply_terrain

        rob = apply_terrain(rob, terrain)
    w = windows.moving()
    if len(w) == 0:
        raise InputError("data", "has no moving windows (all side speeds zero)")
    preds = [ideal_drive(w, rob.track)]
    preds[0] = dataclasses_replace(preds[0], name=f"ideal drive (b = {rob.track:.3f} m)")
    if vendor in VENDOR_ODOMETRY:
        sep, mult, _ = VENDOR_ODOMETRY[vendor]
        preds.append(dataclasses_replace(ideal_drive(w, sep * mult),
                                         name=f"vendor odometry ({sep:g} m x {mult:g})"))
    preds.append(predict(rob, w, name="map (steady state, eq. 3.1)"))
    st = solve_steady_state(rob, -0.25, 0.25)
    if not bool(st.converged):
        raise InputError("robot", "has no converged steady state at spin in place")
    b_eq = 0.5 / float(st.yaw_rate)
    preds.append(dataclasses_replace(ideal_drive(w, b_eq),
                                     name=f"its equivalent drive (b_eq = {b_eq:.3f} m)"))
    rmse = {p.name: p.rmse(w) for p in preds}
    rmse["zero v_y"] = float(np.sqrt(np.mean(w.v_y ** 2)))
    return PhysicsScore(robot=rob.name, terrain=rob.terrain, n_windows=len(w), b_eq=b_eq,
                        predictions=tuple(preds), rmse=rmse)


def dataclasses_replace(obj, **kw):
    import dataclasses

    return dataclasses.replace(obj, **kw)


# --- the first window after a command change (issue 19) -----------------------------------

#: Window length of the DRIVE tables, s (40 samples at 20 Hz).
DRIVE_WINDOW = 2.0


@dataclass(frozen=True)
class CommandSteps:
    """The yaw rate (rad/s) around each command change of a DRIVE ``*_all`` window table.

    Row ``k`` of ``lidar`` (and of ``gyro``, ``None`` without a gyro) holds the window
    before the change (the previous step's last steady window), window 1 (DRIVE's
    ``transitory`` window, which starts at the change) and window 2 (the first ``steady``
    one), shape (K, 3). ``lidar`` is the table's ``yaw_rate`` (the least-squares slope of the
    lidar pose, data/README.md), ``gyro`` its ``yaw_rate_imu`` (window mean of the gyro).
    ``n_icp`` (K, 3): lidar poses inside each window. Only changes followed by two steady
    windows are kept."""

    source: str
    lidar: np.ndarray
    gyro: np.ndarray | None
    n_icp: np.ndarray | None

    def __len__(self) -> int:
        return int(self.lidar.shape[0])

    def same_sign(self, min_rate: float = 0.2) -> np.ndarray:
        """Mask (K,) of the changes after which the robot turns (``|window 2| > min_rate``
        rad/s) the same way as before them (window before x window 2 > 0), on the lidar and,
        where there is one, on the gyro."""
        m = (np.abs(self.lidar[:, 2]) > min_rate) & (self.lidar[:, 0] * self.lidar[:, 2] > 0)
        if self.gyro is not None:
            m &= (np.abs(self.gyro[:, 2]) > min_rate) & (self.gyro[:, 0] * self.gyro[:, 2] > 0)
        return m

    def reversing(self, min_rate: float = 0.2) -> np.ndarray:
        """Mask (K,) of the changes that reverse the turn (window before x window 2 < 0,
        ``|window 2| > min_rate`` rad/s) on the lidar and, where there is one, the gyro."""
        m = (np.abs(self.lidar[:, 2]) > min_rate) & (self.lidar[:, 0] * self.lidar[:, 2] < 0)
        if self.gyro is not None:
            m &= (np.abs(self.gyro[:, 2]) > min_rate) & (self.gyro[:, 0] * self.gyro[:, 2] < 0)
        return m


def command_steps(path, *, lidar_column: str = "yaw_rate") -> CommandSteps:
    """The :class:`CommandSteps` of a DRIVE ``*_all`` window table (a shipped name such as
    ``warthog_asphalt_all`` or a CSV path with the columns ``yaw_rate``, ``steady``,
    ``transitory`` and optionally ``yaw_rate_imu``, ``n_icp_updates``). ``lidar_column``
    picks another lidar yaw-rate column (``yaw_rate_icp``: DRIVE's own window means)."""
    from .logs import LogTable

    tab = LogTable(path)
    tab.need((lidar_column, "steady", "transitory"), "a DRIVE window table with every window")
    tr, sd = tab.column("transitory"), tab.column("steady")
    n = tr.size
    idx = np.array([i for i in range(1, n - 1) if tr[i] == 1 and sd[i + 1] == 1 and
                    tr[i - 1] == 0], dtype=int)
    if idx.size == 0:
        raise InputError(str(tab.path), "has no command change followed by a steady window")

    def around(name):
        col = np.array([float(r[name]) if r[name].strip() else math.nan for r in tab.rows])
        if not np.any(np.isfinite(col)):
            return None
        return np.stack([col[idx - 1], col[idx], col[idx + 1]], axis=1)

    lidar = around(lidar_column)
    if lidar is None:
        raise InputError(f"{tab.path}: {lidar_column}", "has no value")
    gyro = around("yaw_rate_imu") if tab.has("yaw_rate_imu") else None
    n_icp = around("n_icp_updates") if tab.has("n_icp_updates") else None
    return CommandSteps(str(path), lidar, gyro, n_icp)


def first_window_deficit(y: np.ndarray) -> float:
    """The first-window deficit, %: ``100 (1 - sum_k y1_k sgn(y2_k) / sum_k |y2_k|)`` over
    the rows of ``y`` (K, 3) (window before, window 1, window 2; rad/s): how much less the
    robot turns in the 2 s after a command change than in the next 2 s, pooled over
    changes (select the changes with :meth:`CommandSteps.same_sign`)."""
    y = np.asarray(y, dtype=float)
    return float(100.0 * (1.0 - np.sum(y[:, 1] * np.sign(y[:, 2])) / np.sum(np.abs(y[:, 2]))))


def step_fraction(tau: float, delay: float, *, window: float = DRIVE_WINDOW,
                  offset: float = 0.0, estimator: str = "mean") -> float:
    """The share of a step change not yet seen by a window estimate.

    A signal follows a step at ``t = 0`` with a first-order lag ``tau`` (s) and is reported
    ``delay`` (s) late, so the sensor sees ``1`` of the old value for ``t < delay`` and
    ``exp(-(t - delay) / tau)`` after. Returned: its weighted mean over the window
    ``[offset, offset + window]`` (s). ``estimator`` ``"mean"`` is the plain window mean
    (a gyro's ``yaw_rate_imu``; with ``offset = 0`` this is the fraction of
    :func:`skidsteer.model.inputs.lagged_window_mean`); ``"slope"`` the least-squares slope
    of the integrated signal (the lidar-pose ``yaw_rate``), whose weights are
    ``6 s (window - s) / window^3``, ``s`` the time into the window.
    """
    if estimator not in ("mean", "slope"):
        raise InputError("estimator", "must be 'mean' or 'slope'", estimator)
    tau = check_finite("tau", tau, nonnegative=True)
    delay = check_finite("delay", delay, nonnegative=True)
    T = check_finite("window", window, positive=True)
    if estimator == "mean":
        def p(u):
            return np.array([1.0 / T, 0.0, 0.0])       # weight and its two derivatives

        def P(u):
            return u / T
    else:
        def p(u):
            return np.array([6 * u * (T - u) / T**3, 6 * (T - 2 * u) / T**3, -12 / T**3])

        def P(u):
            return 3 * (u / T) ** 2 - 2 * (u / T) ** 3
    sd = min(max(delay - offset, 0.0), T)           # time into the window the change is seen
    out = P(sd) - P(0.0)
    if tau > 0 and sd < T:
        # int p(u) exp(-(u - c)/tau) du = -tau exp(-(u - c)/tau) (p + tau p' + tau^2 p'')
        c = delay - offset

        def A(u):
            return -tau * math.exp(-(u - c) / tau) * float(np.dot(p(u), [1, tau, tau**2]))
        out += A(T) - A(sd)
    return float(out)


def _lagged_windows(y: np.ndarray, tau: float, delay: float, estimator: str) -> np.ndarray:
    """Window 1 predicted from the window before and window 2 (rows of ``y``) by the lag."""
    f1 = step_fraction(tau, delay, estimator=estimator)
    f2 = step_fraction(tau, delay, offset=DRIVE_WINDOW, estimator=estimator)
    y0, y2 = y[:, 0], y[:, 2]
    y_new = y0 + (y2 - y0) / (1.0 - f2)
    return y_new - (y_new - y0) * f1


def predicted_deficit(y: np.ndarray, tau: float, delay: float = 0.0, *,
                      estimator: str = "mean") -> float:
    """The first-window deficit (%, :func:`first_window_deficit`) a first-order lag ``tau``
    (s) and a sensor delay ``delay`` (s) give: window 1 of each row predicted from the
    window before and window 2 of ``y`` (K, 3) (rad/s) with :func:`step_fraction` (the
    settled value recovered from window 2, which the lag still reaches)."""
    y = np.asarray(y, dtype=float)
    pred = np.stack([y[:, 0], _lagged_windows(y, tau, delay, estimator), y[:, 2]], axis=1)
    return first_window_deficit(pred)


def _solve(f, target: float, lo: float, hi: float) -> tuple[float, bool]:
    """x in [lo, hi] with f(x) = target for increasing f (bisection); (x, inside)."""
    if f(lo) >= target:
        return lo, False
    if f(hi) <= target:
        return hi, False
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < target else (lo, mid)
    return 0.5 * (lo + hi), True


def _change_share(y: np.ndarray, tau: float, delay: float, estimator: str) -> float:
    """Pooled share of the change from the window before to window 2 still missing in
    window 1, measured (tau None) or predicted."""
    s = np.sign(y[:, 2] - y[:, 0])
    y1 = y[:, 1] if tau is None else _lagged_windows(y, tau, delay, estimator)
    return float(np.sum((y[:, 2] - y1) * s) / np.sum(np.abs(y[:, 2] - y[:, 0])))


@dataclass(frozen=True)
class FirstWindowLags:
    """The two lags behind the first-window deficit of a data set (issue 19), s.

    ``tau`` is the robot's own first-order lag (command to body yaw rate), identified on the
    gyro (which has no localisation lag) from the same-sign changes' deficit, nothing
    removed; ``delay`` the localisation's lag, identified from the lidar's deficit on the
    same changes with ``tau`` held; ``delay_reversing`` the same from the lidar against the
    gyro on the changes that reverse the turn (the share of the change window 1 misses, both
    lags solved there; ``tau_reversing`` the robot's lag they give). ``*_ok`` False where a solution hit its bound (0-4 s for ``tau``,
    0-1.9 s for a delay): the lag model cannot reproduce that number. ``measured`` /
    ``predicted``: first-window deficit (%) of the same-sign changes per channel
    (``"gyro"``, ``"lidar"``); the lidar prediction uses both lags and the lidar's
    pose-slope estimator (:func:`step_fraction`)."""

    tau: float
    delay: float
    delay_reversing: float
    tau_reversing: float
    tau_ok: bool
    delay_ok: bool
    n_same: int
    n_reversing: int
    measured: dict
    predicted: dict


def first_window_lags(steps: CommandSteps, *, tau: float | None = None,
                      delay: float | None = None, min_rate: float = 0.2) -> FirstWindowLags:
    """Identify the robot's lag and the localisation's lag of ``steps`` (either may be given
    instead, e.g. carried from another data set of the same robot, which makes the
    ``predicted`` deficits a prediction; without a gyro both must be given) and predict the
    same-sign first-window deficit with them (see :class:`FirstWindowLags`)."""
    same, rev = steps.same_sign(min_rate), steps.reversing(min_rate)
    if steps.gyro is None and (tau is None or delay is None):
        raise InputError("tau", "and delay must be given for a data set without a gyro",
                         steps.source)
    if not np.any(same):
        raise InputError(steps.source, "has no change after which the robot turns the same way")
    tau_ok = delay_ok = True
    lid = steps.lidar[same]
    if tau is None:
        assert steps.gyro is not None          # checked above
        g = steps.gyro[same]
        tau, tau_ok = _solve(lambda x: predicted_deficit(g, x), first_window_deficit(g),
                             0.0, 4.0)
    if delay is None:
        delay, delay_ok = _solve(lambda d: predicted_deficit(lid, tau, d, estimator="slope"),
                                 first_window_deficit(lid), 0.0, 1.9)
    d_rev = t_rev = math.nan
    if steps.gyro is not None and np.count_nonzero(rev) >= 3:
        lr, gr = steps.lidar[rev], steps.gyro[rev]
        t_rev, _ = _solve(lambda x: _change_share(gr, x, 0.0, "mean"),
                          _change_share(gr, None, 0.0, "mean"), 0.0, 4.0)
        d_rev, _ = _solve(lambda d: _change_share(lr, t_rev, d, "slope"),
                          _change_share(lr, None, 0.0, "slope"), 0.0, 1.9)
    measured = {"lidar": first_window_deficit(lid)}
    predicted = {"lidar": predicted_deficit(lid, tau, delay, estimator="slope")}
    if steps.gyro is not None:
        measured["gyro"] = first_window_deficit(steps.gyro[same])
        predicted["gyro"] = predicted_deficit(steps.gyro[same], tau, 0.0)
    return FirstWindowLags(float(tau), float(delay), float(d_rev), float(t_rev), tau_ok, delay_ok,
                           int(np.count_nonzero(same)), int(np.count_nonzero(rev)),
                           measured, predicted)
