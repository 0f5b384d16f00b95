"""Recorded data in memory: time series, steady windows, and finding the one in the other.

A :class:`TimeSeries` holds measured side speeds (m/s) and the body twist (v_x, v_y in m/s,
yaw_rate in rad/s; REP 103) over time ``t`` (s). :func:`detect_steady_windows` reduces it
to a :class:`SteadyWindows` table: one row per window in which a constant command was
held and the robot had settled, with the means and standard deviations inside it. The
file formats are read by :mod:`skidsteer.calibration.logs` and
:mod:`skidsteer.calibration.bags`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..base.errors import MAX_SPEED, MAX_YAW_RATE, InputError, check_finite
from .gyroinfo import GyroInfo

__all__ = ["SteadyWindows", "TimeSeries", "body_twist_from_poses", "detect_steady_windows",
           "STEADY_DEFAULTS", "WindowOptions"]


_CHANNELS = ("v_left", "v_right", "v_x", "v_y", "yaw_rate")


#: Columns a SteadyWindows table may carry besides the five channels (units in its docstring).
OPTIONAL_COLUMNS = ("v_left_std", "v_right_std", "v_x_std", "v_y_std", "yaw_rate_std",
                    "n_samples", "t_start", "t_end")


#: Plausibility limits of recorded values (the same as for every other input).
_LIMITS = {"v_left": (MAX_SPEED, "m/s"), "v_right": (MAX_SPEED, "m/s"),
           "v_x": (MAX_SPEED, "m/s"), "v_y": (MAX_SPEED, "m/s"),
           "yaw_rate": (MAX_YAW_RATE, "rad/s")}


def _check_columns(obj, names, *, nonnegative=()) -> int | None:
    """Check the named array attributes of a frozen dataclass (``None`` skipped): 1-D, one
    common length, finite, and >= 0 for those in ``nonnegative``; store them as float
    arrays. Returns the common length."""
    n, first = None, None
    for name in names:
        raw = getattr(obj, name)
        if raw is None:
            continue
        a = np.asarray(raw, dtype=float)
        if a.ndim != 1:
            raise InputError(name, "must be a 1-D array", a.shape)
        if n is None:
            n, first = a.size, name
        elif a.size != n:
            raise InputError(name, f"must have {n} values like {first}", a.size)
        if not np.all(np.isfinite(a)):
            bad = int(np.flatnonzero(~np.isfinite(a))[0])
            raise InputError(name, f"must be finite (no NaN or inf; sample {bad} is not)")
        limit = _LIMITS.get(name.removesuffix("_std"))
        if limit is not None and a.size and float(np.max(np.abs(a))) > limit[0]:
            k = int(np.argmax(np.abs(a)))
            raise InputError(name, f"must be within +-{limit[0]:g} {limit[1]} (the limits of "
                             f"skidsteer.base.errors; sample {k} is not)", float(a[k]))
        if name in nonnegative and np.any(a < 0):
            raise InputError(name, "must be >= 0", float(a.min()))
        object.__setattr__(obj, name, a)
    return n


@dataclass(frozen=True)
class SteadyWindows:
    """Steady windows: arrays of shape (N,).

    Attributes
    ----------
    v_left, v_right : m/s, measured side speeds (window means)
    v_x, v_y : m/s, measured body-frame velocity (window means)
    yaw_rate : rad/s, measured yaw rate (window mean)
    source : str, where the data came from
    v_left_std, v_right_std, v_x_std, v_y_std : m/s, optional, standard deviation of the
        samples inside each window (None when unknown, e.g. for the DRIVE tables)
    yaw_rate_std : rad/s, optional, likewise
    n_samples : optional, number of samples in each window
    t_start, t_end : s, optional, first and last sample time of each window
    info : dict, how the data were read (format, wheel radius, joints, topics; for the fit
        JSON), not compared
    gyro : :class:`~skidsteer.calibration.gyroinfo.GyroInfo` when the yaw rate is a gyro's
        (sign, time offset, bias, forward gain: :func:`skidsteer.calibration.gyro.gyro_windows`),
        else None; not compared
    """

    v_left: np.ndarray
    v_right: np.ndarray
    v_x: np.ndarray
    v_y: np.ndarray
    yaw_rate: np.ndarray
    source: str = ""
    v_left_std: np.ndarray | None = None
    v_right_std: np.ndarray | None = None
    v_x_std: np.ndarray | None = None
    v_y_std: np.ndarray | None = None
    yaw_rate_std: np.ndarray | None = None
    n_samples: np.ndarray | None = None
    t_start: np.ndarray | None = None
    t_end: np.ndarray | None = None
    info: dict = field(default_factory=dict, compare=False)
    gyro: GyroInfo | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        _check_columns(self, _CHANNELS + OPTIONAL_COLUMNS, nonnegative=OPTIONAL_COLUMNS[:6])

    def __len__(self) -> int:
        return int(self.v_left.size)

    def moving(self, min_speed: float = 1e-3) -> "SteadyWindows":
        """The windows in which some side speed exceeds ``min_speed`` (m/s)."""
        keep = np.maximum(np.abs(self.v_left), np.abs(self.v_right)) > min_speed
        return self.subset(keep)

    def subset(self, mask) -> "SteadyWindows":
        """The windows selected by a boolean mask or index array."""
        opt = {k: (None if getattr(self, k) is None else getattr(self, k)[mask])
               for k in OPTIONAL_COLUMNS}
        return SteadyWindows(self.v_left[mask], self.v_right[mask], self.v_x[mask],
                             self.v_y[mask], self.yaw_rate[mask], self.source, **opt,
                             info=self.info, gyro=self.gyro)

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns: the five means, then the optional columns that are known."""
        cols = {k: getattr(self, k) for k in _CHANNELS}
        cols.update({k: getattr(self, k) for k in OPTIONAL_COLUMNS if getattr(self, k) is not None})
        return cols

    def to_csv(self, path) -> None:
        """Write the windows as a steady-window CSV (SI units, atomically) that
        :func:`load_steady_csv` reads back."""
        _write_csv(path, self.columns())


def _write_csv(path, cols: dict) -> None:
    from ..base.io import atomic_write

    lines = [",".join(cols)]
    lines += [",".join(f"{float(v):.10g}" for v in row) for row in zip(*cols.values())]
    atomic_write(path, "\n".join(lines) + "\n")


# ----- time series ----------------------------------------------------------------------
@dataclass(frozen=True)
class TimeSeries:
    """A recorded log on one time base: arrays of shape (T,).

    Attributes
    ----------
    t : s, strictly increasing (relative to ``info["t0"]`` for bags)
    v_left, v_right : m/s, measured side speeds
    v_x, v_y : m/s, measured body-frame velocity of the robot (x forward, y left)
    yaw_rate : rad/s, counter-clockwise positive
    source : str, where the data came from
    info : dict, how it was read (topics, joints, ...)
    """

    t: np.ndarray
    v_left: np.ndarray
    v_right: np.ndarray
    v_x: np.ndarray
    v_y: np.ndarray
    yaw_rate: np.ndarray
    source: str = ""
    info: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        n = _check_columns(self, ("t",) + _CHANNELS)
        if n and np.any(np.diff(self.t) <= 0):
            k = int(np.flatnonzero(np.diff(self.t) <= 0)[0])
            raise InputError("t", f"must be strictly increasing (sample {k + 1} is not after "
                             f"sample {k})", float(self.t[k + 1]))

    def __len__(self) -> int:
        return int(self.t.size)

    def columns(self) -> dict[str, np.ndarray]:
        """The time-series CSV columns ``t,v_left,v_right,v_x,v_y,yaw_rate``."""
        return {k: getattr(self, k) for k in ("t",) + _CHANNELS}

    def to_csv(self, path) -> None:
        """Write a time-series CSV (SI units, atomically) that :func:`load_timeseries_csv`
        reads back."""
        _write_csv(path, self.columns())

    def steady_windows(self, **options) -> SteadyWindows:
        """:func:`detect_steady_windows` on this series (options as there)."""
        import dataclasses

        options.setdefault("source", self.source)
        w = detect_steady_windows(self.t, self.v_left, self.v_right, self.v_x, self.v_y,
                                  self.yaw_rate, **options)
        return dataclasses.replace(w, info={**self.info, **w.info})


def body_twist_from_poses(t, x, y, yaw) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Body-frame velocity and yaw rate from world poses sampled at times ``t``.

    Parameters
    ----------
    t : array (T,), s, strictly increasing, T >= 2
    x, y : arrays (T,), m, world position of the reference point
    yaw : array (T,), rad; wrapped or not (it is unwrapped first)

    Returns
    -------
    ``(v_x, v_y, yaw_rate)``: arrays (T,), m/s, m/s, rad/s. World rates are second-order
    central differences (one-sided at the ends); the body frame uses eq. 2.1.
    """
    from ..model.dynamics import body_velocity

    t, x, y, yaw = (np.asarray(a, dtype=float) for a in (t, x, y, yaw))
    if t.ndim != 1 or t.size < 2:
        raise InputError("t", "needs at least 2 pose samples to differentiate", t.size)
    if np.any(np.diff(t) <= 0):
        raise InputError("t", "must be strictly increasing")
    phi = np.unwrap(yaw)
    edge = 2 if t.size >= 3 else 1
    xd = np.gradient(x, t, edge_order=edge)
    yd = np.gradient(y, t, edge_order=edge)
    rate = np.gradient(phi, t, edge_order=edge)
    vx, vy = body_velocity(phi, xd, yd)                                       # eq. 2.1
    return vx, vy, rate


# ----- steady-window detection ----------------------------------------------------------
#: Default thresholds of :func:`detect_steady_windows`.
STEADY_DEFAULTS = {"window": 1.0, "max_std": 0.05, "max_std_wheel": 0.05, "max_std_yaw": 0.05,
                   "min_samples": 10, "max_gap": 0.5, "settle": 0.0, "smooth": 0.0,
                   "edge_trim": True}


#: Edge trim of a steady run (``WindowOptions.edge_trim``): its start is moved on by
#: ``EDGE_TRIM_LEAD`` times the unsteady stretch before it (the transient the detector saw;
#: its tail, below the thresholds, lasts about as long again for a first-order lag) and its
#: end moved back by ``EDGE_TRIM_TAIL`` times the unsteady stretch after it (a run's end can
#: reach past the next command change while the signals have not yet moved beyond the
#: thresholds). Measured on simulated logs of a robot that is not a preset (80 kg, track
#: 0.62 m, wheelbase 0.45 m, COG 0.56, mu0 0.8; the protocol's sweep, 900 s, a 0.15 s motor
#: lag, twist 0.1 s behind the wheels, seeds 1-3): dynamic-fit friction 0.806-0.815 (z +1.3
#: to +2.1), COG z -1.3 to -3.8 untrimmed; 0.797-0.800 (|z| <= 1.0), wheelbase z +0.4 to
#: +1.6 trimmed (half the stretch after a run left some windows across the next change).
#: A start trim alone (``settle = 1``) left the wheelbase 0.2 % short (z -3 to -7). Where a run is split at a change too small to leave an unsteady stretch, the
#: pieces' edges there are trimmed by the median unsteady stretch of that part of the log.
EDGE_TRIM_LEAD, EDGE_TRIM_TAIL = 1.0, 1.0


class _Cum:
    """Prefix sums of signals (C, n) for O(1) means and variances of any sample range."""

    def __init__(self, s: np.ndarray) -> None:
        d = s - np.median(s, axis=1, keepdims=True)        # small numbers: no cancellation
        z = np.zeros((s.shape[0], 1))
        self.c1 = np.concatenate([z, np.cumsum(d, axis=1)], axis=1)
        self.c2 = np.concatenate([z, np.cumsum(d * d, axis=1)], axis=1)

    def mean_var(self, i, j):
        """Mean (shifted) and variance over samples [i, j) (arrays broadcast), shape (C, ...)."""
        i, j = np.broadcast_arrays(np.asarray(i), np.asarray(j))
        n = np.asarray(j - i, dtype=float)
        m = (self.c1[:, j] - self.c1[:, i]) / n
        v = np.maximum((self.c2[:, j] - self.c2[:, i]) / n - m * m, 0.0)
        return m, v


def _moving_average(t: np.ndarray, s: np.ndarray, width: float) -> np.ndarray:
    """Centred moving average of s (C, n) over ``width`` seconds."""
    lo = np.searchsorted(t, t - width / 2, side="left")
    hi = np.searchsorted(t, t + width / 2, side="right")
    c = np.concatenate([np.zeros((s.shape[0], 1)), np.cumsum(s, axis=1)], axis=1)
    return (c[:, hi] - c[:, lo]) / (hi - lo)


def _check_int(name: str, value, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InputError(name, f"must be a whole number >= {minimum}", value)
    return int(value)


@dataclass(frozen=True)
class WindowOptions:
    """The thresholds of steady-window detection (:func:`detect_steady_windows`), shared by
    :func:`skidsteer.calibration.logs.load_log` and the ``calibrate`` command. Frozen and
    checked when built: a bad value raises InputError naming the field.

    Attributes
    ----------
    window : float, s, shortest steady window (default 1.0; > 0)
    max_std : float, m/s, threshold of ``v_x``, ``v_y`` (default 0.05; > 0)
    max_std_wheel : float, m/s, threshold of the side speeds; None (default): ``max_std``
    max_std_yaw : float, rad/s, threshold of the yaw rate (default 0.05; > 0)
    min_samples : int, fewest samples in a window (default 10; >= 2)
    max_gap : float, s, a larger gap between samples ends a window (default 0.5; > 0); for
        logs also the largest gap of a stream that is interpolated over
    settle : float, s, dropped at the start of each window (default 0; >= 0)
    smooth : float, s, width of the centred moving average of the steadiness test
        (default 0, off; >= 0)
    edge_trim : bool, trim each steady run's start by the unsteady stretch before it and
        its end by the one after it (default True; :data:`EDGE_TRIM_LEAD`), so
        windows hold neither the tail of a transient nor the start of the next command

    Example: ``load_log(path, options=WindowOptions(window=2.0, max_std=0.03))``.
    """

    window: float = STEADY_DEFAULTS["window"]
    max_std: float = STEADY_DEFAULTS["max_std"]
    max_std_wheel: float | None = None
    max_std_yaw: float = STEADY_DEFAULTS["max_std_yaw"]
    min_samples: int = STEADY_DEFAULTS["min_samples"]
    max_gap: float = STEADY_DEFAULTS["max_gap"]
    settle: float = STEADY_DEFAULTS["settle"]
    smooth: float = STEADY_DEFAULTS["smooth"]
    edge_trim: bool = STEADY_DEFAULTS["edge_trim"]

    def __post_init__(self) -> None:
        put = object.__setattr__            # frozen: store the checked (float) values
        for name in ("window", "max_std", "max_std_yaw", "max_gap"):
            put(self, name, check_finite(name, getattr(self, name), positive=True))
        for name in ("settle", "smooth"):
            put(self, name, check_finite(name, getattr(self, name), nonnegative=True))
        if self.max_std_wheel is not None:
            put(self, "max_std_wheel",
                check_finite("max_std_wheel", self.max_std_wheel, positive=True))
        put(self, "min_samples", _check_int("min_samples", self.min_samples, 2))
        if not isinstance(self.edge_trim, (bool, np.bool_)):
            raise InputError("edge_trim", "must be True or False", self.edge_trim)
        put(self, "edge_trim", bool(self.edge_trim))

    @property
    def wheel_threshold(self) -> float:
        """m/s, the side-speed threshold in use: ``max_std_wheel``, else ``max_std``."""
        return self.max_std if self.max_std_wheel is None else self.max_std_wheel

    @classmethod
    def of(cls, options: "WindowOptions | None" = None, **given) -> "WindowOptions":
        """``options`` (default: the defaults) with each keyword in ``given`` that is not None
        replacing its field: how the functions that take both resolve them."""
        import dataclasses

        base = cls() if options is None else options
        if not isinstance(base, cls):
            raise InputError("options", "must be a WindowOptions", type(base).__name__)
        given = {k: v for k, v in given.items() if v is not None}
        return dataclasses.replace(base, **given) if given else base


def detect_steady_windows(t, v_left, v_right, v_x, v_y, yaw_rate, *,
                          options: WindowOptions | None = None,
                          window: float | None = None, max_std: float | None = None,
                          max_std_wheel: float | None = None,
                          max_std_yaw: float | None = None, min_samples: int | None = None,
                          max_gap: float | None = None, settle: float | None = None,
                          smooth: float | None = None, edge_trim: bool | None = None,
                          source: str = "") -> SteadyWindows:
    """Find the windows of a time series in which side speeds and body twist are constant.

    A stretch of samples is steady when, for each signal, its standard deviation and the
    difference between the means of its first and second halves are both at most the
    signal's threshold: ``max_std_wheel`` for ``v_left``, ``v_right``, ``max_std`` for
    ``v_x``, ``v_y``, ``max_std_yaw`` for ``yaw_rate``. Every ``window``-second stretch is
    tested; overlapping steady stretches are merged; a merged stretch that is no longer
    steady (a small step or a slow drift) is split where the split best explains it (the
    largest drop of the threshold-scaled variance) until every piece is steady or shorter
    than ``window``. The transient after a change of speeds fails the test, so it is left
    out. Each window is reported with its means, standard deviations (ddof = 1), sample
    count and time span.

    Parameters
    ----------
    t : array (T,), s, strictly increasing
    v_left, v_right : arrays (T,), m/s
    v_x, v_y : arrays (T,), m/s;  yaw_rate : array (T,), rad/s
    options : WindowOptions, optional, the thresholds (default ``WindowOptions()``)
    window, max_std, max_std_wheel, max_std_yaw, min_samples, max_gap, settle, smooth :
        optional, each replaces that field of ``options`` (units and defaults in
        :class:`WindowOptions`). ``window`` s, shortest steady window; ``max_std`` m/s,
        threshold of ``v_x``, ``v_y``; ``max_std_wheel`` m/s, of the side speeds
        (default ``max_std``); ``max_std_yaw`` rad/s; ``min_samples``, fewest samples in
        a window; ``max_gap`` s, a larger gap between samples ends a window; ``settle``
        s, dropped at the start of each window (what is left must still hold
        ``min_samples``); ``smooth`` s, a centred moving average applied to the signals
        for the steadiness test only (means and deviations use the raw samples; helps
        with noisy velocities differentiated from poses); ``edge_trim`` (default True)
        trims each steady run's start by the unsteady stretch before it and its end by
        the one after it (:data:`EDGE_TRIM_LEAD`), so that windows hold neither the
        tail of a transient nor the start of the next command
    source : str, stored in the result

    Returns
    -------
    SteadyWindows, in time order. Raises InputError when there are too few samples or no
    steady window, naming the threshold to relax.
    """
    opts = WindowOptions.of(options, window=window, max_std=max_std,
                            max_std_wheel=max_std_wheel, max_std_yaw=max_std_yaw,
                            min_samples=min_samples, max_gap=max_gap, settle=settle,
                            smooth=smooth, edge_trim=edge_trim)
    window, max_std, max_std_wheel = opts.window, opts.max_std, opts.wheel_threshold
    max_std_yaw, min_samples, max_gap = opts.max_std_yaw, opts.min_samples, opts.max_gap
    settle, smooth, edge_trim = opts.settle, opts.smooth, opts.edge_trim
    series = TimeSeries(t, v_left, v_right, v_x, v_y, yaw_rate, source=source)
    t = series.t
    raw = np.stack([getattr(series, k) for k in _CHANNELS])
    thr = np.array([max_std_wheel, max_std_wheel, max_std, max_std, max_std_yaw])[:, None]
    names = {0: ("max_std_wheel", "m/s"), 1: ("max_std_wheel", "m/s"), 2: ("max_std", "m/s"),
             3: ("max_std", "m/s"), 4: ("max_std_yaw", "rad/s")}
    if t.size < min_samples:
        raise InputError(source or "log", f"has too few samples ({t.size}) for a steady window "
                         f"of min_samples = {min_samples}")
    eps = 1e-9 * window
    cuts = np.flatnonzero(np.diff(t) > max_gap) + 1
    bounds = np.r_[0, cuts, t.size]
    found: list[tuple[int, int]] = []
    best = (np.inf, None, None, None)           # (score, channel, std, t) of the steadiest try
    for a, b in zip(bounds[:-1], bounds[1:]):
        tt = t[a:b]
        test = raw[:, a:b] if smooth == 0 else _moving_average(tt, raw[:, a:b], smooth)
        cum = _Cum(test / thr)                  # scaled: steady means every value <= 1
        n = tt.size
        start = np.arange(n)
        end = np.searchsorted(tt, tt + window - eps, side="left")    # last sample, inclusive
        ok = (end < n)
        end = np.minimum(end, n - 1) + 1                             # half-open
        ok &= (end - start) >= min_samples
        if not np.any(ok):
            continue
        s, e = start[ok], end[ok]
        score = _steadiness(cum, tt, s, e)                           # (C, k)
        worst = score.max(axis=0)
        k = int(np.argmin(worst))
        if worst[k] < best[0]:
            c = int(np.argmax(score[:, k]))
            best = (float(worst[k]), c, float(worst[k] * thr[c, 0]), float(tt[s[k]]))
        steady = worst <= 1.0
        if not np.any(steady):
            continue
        cover = np.zeros(n + 1, dtype=int)
        np.add.at(cover, s[steady], 1)
        np.add.at(cover, e[steady], -1)
        covered = np.cumsum(cover[:-1]) > 0
        edges = np.diff(np.r_[0, covered.astype(int), 0])
        runs = list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)))
        # the typical transient of this stretch of log: the median unsteady stretch between
        # runs, used where a run is split at a change too small to leave one
        gaps = [tt[r0] - tt[runs[j - 1][1] - 1] for j, (r0, _) in enumerate(runs) if j]
        typical = float(np.median(gaps)) if gaps else 0.0
        for j, (r0, r1) in enumerate(runs):
            # the transients either side of the run: the unsteady stretches to the runs
            # before and after it (or to the ends of the segment)
            before = tt[r0] - (tt[runs[j - 1][1] - 1] if j else tt[0])
            after = (tt[runs[j + 1][0]] if j + 1 < len(runs) else tt[-1]) - tt[r1 - 1]
            for p0, p1 in _split_until_steady(cum, tt, int(r0), int(r1), window - eps,
                                              min_samples):
                lead = settle
                tail = 0.0
                if edge_trim:
                    lead = max(lead, EDGE_TRIM_LEAD * (before if p0 == r0 else typical))
                    tail = EDGE_TRIM_TAIL * (after if p1 == r1 else typical)
                if lead > 0:
                    p0 = int(np.searchsorted(tt, tt[p0] + lead - eps, side="left"))
                if tail > 0:
                    p1 = int(np.searchsorted(tt, tt[p1 - 1] - tail + eps, side="right"))
                if p1 - p0 >= min_samples:
                    found.append((a + p0, a + p1))
    if not found:
        if best[1] is None:
            span = float(t[-1] - t[0])
            raise InputError(source or "log", f"has no stretch of window = {window:g} s with "
                             f"min_samples = {min_samples} samples and no gap over max_gap = "
                             f"{max_gap:g} s (it spans {span:.3g} s, {t.size} samples)",
                             hint="lower window or min_samples, or raise max_gap")
        _, c, std, at = best
        name, unit = names[c]
        limit = float(thr[c, 0])
        raise InputError(source or "log", f"has no steady window: the steadiest {window:g} s "
                         f"stretch (at t = {at:.3g} s) varies by {std:.3g} {unit} in "
                         f"{_CHANNELS[c]}, over {name} = {limit:g} {unit}",
                         hint=f"relax {name} (e.g. to {1.5 * std:.2g}) or shorten window")
    idx = [np.arange(i, j) for i, j in found]
    mean = np.stack([raw[:, ix].mean(axis=1) for ix in idx], axis=1)
    std = np.stack([raw[:, ix].std(axis=1, ddof=1) for ix in idx], axis=1)
    return SteadyWindows(*mean, source=source, **{f"{k}_std": std[i]
                                                  for i, k in enumerate(_CHANNELS)},
                         n_samples=np.array([len(ix) for ix in idx], dtype=float),
                         t_start=np.array([t[i] for i, _ in found]),
                         t_end=np.array([t[j - 1] for _, j in found]))


def _steadiness(cum: _Cum, tt: np.ndarray, s, e) -> np.ndarray:
    """Threshold-scaled steadiness of samples [s, e): max of the standard deviation and of
    the difference of the half means, per channel, shape (C, k). <= 1 is steady."""
    s = np.asarray(s)
    e = np.asarray(e)
    mid = np.searchsorted(tt, 0.5 * (tt[s] + tt[e - 1]), side="left")
    mid = np.clip(mid, s + 1, e - 1)
    _, var = cum.mean_var(s, e)
    m1, _ = cum.mean_var(s, mid)
    m2, _ = cum.mean_var(mid, e)
    return np.maximum(np.sqrt(var), np.abs(m1 - m2))


def _split_until_steady(cum: _Cum, tt, a: int, b: int, min_span: float, min_samples: int):
    """Pieces [p0, p1) of [a, b) that are steady, splitting at the best variance drop."""
    out, todo = [], [(a, b)]
    while todo:
        p0, p1 = todo.pop()
        if p1 - p0 < min_samples or tt[p1 - 1] - tt[p0] < min_span:
            continue
        if _steadiness(cum, tt, np.array([p0]), np.array([p1]))[:, 0].max() <= 1.0:
            out.append((p0, p1))
            continue
        k = np.arange(p0 + 1, p1)
        m1, _ = cum.mean_var(p0, k)
        m2, _ = cum.mean_var(k, p1)
        gain = np.sum((m1 - m2) ** 2, axis=0) * (k - p0) * (p1 - k)
        cut = int(k[np.argmax(gain)])
        todo += [(cut, p1), (p0, cut)]
    return sorted(out)
