"""Recorded robot data: steady windows of measured side speeds and body twist.

A :class:`SteadyWindows` table holds one row per window in which a constant command was held
and the robot had settled: mean measured side speeds and mean body twist. The DRIVE data
sets shipped in ``skidsteer/data`` (see its README for source and license) are in this
form and load with :func:`load_steady_csv` as they are.

CSV columns (SI units; extra columns are ignored):

| column | unit | meaning |
|---|---|---|
| ``v_left``, ``v_right`` | m/s | side circumferential speeds |
| ``wheel_left_rad_s``, ``wheel_right_rad_s`` | rad/s | used with a wheel radius when ``v_left``/``v_right`` are absent |
| ``v_x``, ``v_y`` | m/s | body-frame velocity (x forward, y left) |
| ``yaw_rate`` | rad/s | counter-clockwise positive |

Optional columns ``v_left_std``, ``v_right_std``, ``v_x_std``, ``v_y_std``, ``yaw_rate_std``
(standard deviation inside each window, same units), ``n_samples``, ``t_start``, ``t_end`` (s)
are read when present; :meth:`SteadyWindows.to_csv` writes them.

Time series (recorded logs) are loaded as a :class:`TimeSeries` and reduced to steady
windows by :func:`detect_steady_windows`. A time-series CSV has a ``t`` column (s) and the
wheel columns above, plus either the body twist ``v_x``, ``v_y``, ``yaw_rate`` or a world
pose ``x``, ``y`` (m), ``yaw`` (rad) from which the twist is derived
(:func:`body_twist_from_poses`). ROS 1 and ROS 2 bags are read by :mod:`skidsteer.bags`.
:func:`load_log` reads any of these. See doc/data-formats.md.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InputError, check_finite

__all__ = ["SteadyWindows", "load_steady_csv", "dataset_path", "DATASETS", "TimeSeries",
           "load_timeseries_csv", "body_twist_from_poses", "detect_steady_windows",
           "load_timeseries", "load_log", "LOG_FORMATS", "STEADY_DEFAULTS"]

#: Shipped data sets: name -> (file, wheel radius m, nominal track m, vendor track m,
#: vendor wheelbase m, robot mass kg). From the DRIVE data sets (data/README.md).
DATASETS = {
    "warthog_asphalt": ("warthog_asphalt_steady.csv", 0.30, 1.08, 1.136, 0.915, 260.0),
    "husky_deflated_tile": ("husky_deflated_tile_steady.csv", 0.165, 0.55, 0.571, 0.512, 50.0),
}


_CHANNELS = ("v_left", "v_right", "v_x", "v_y", "yaw_rate")
_OPTIONAL = ("v_left_std", "v_right_std", "v_x_std", "v_y_std", "yaw_rate_std", "n_samples",
             "t_start", "t_end")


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

    def __post_init__(self) -> None:
        _check_columns(self, _CHANNELS + _OPTIONAL, nonnegative=_OPTIONAL[:6])

    def __len__(self) -> int:
        return int(self.v_left.size)

    def moving(self, min_speed: float = 1e-3) -> "SteadyWindows":
        """The windows in which some side speed exceeds ``min_speed`` (m/s)."""
        keep = np.maximum(np.abs(self.v_left), np.abs(self.v_right)) > min_speed
        return self.subset(keep)

    def subset(self, mask) -> "SteadyWindows":
        """The windows selected by a boolean mask or index array."""
        opt = {k: (None if getattr(self, k) is None else getattr(self, k)[mask])
               for k in _OPTIONAL}
        return SteadyWindows(self.v_left[mask], self.v_right[mask], self.v_x[mask],
                             self.v_y[mask], self.yaw_rate[mask], self.source, **opt)

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns: the five means, then the optional columns that are known."""
        cols = {k: getattr(self, k) for k in _CHANNELS}
        cols.update({k: getattr(self, k) for k in _OPTIONAL if getattr(self, k) is not None})
        return cols

    def to_csv(self, path) -> None:
        """Write the windows as a steady-window CSV (SI units, atomically) that
        :func:`load_steady_csv` reads back."""
        _write_csv(path, self.columns())


def dataset_path(name: str) -> Path:
    """Path of a shipped data set (see :data:`DATASETS`)."""
    if name not in DATASETS:
        from .errors import suggest

        raise InputError("dataset", "is not a shipped data set", name,
                         hint=suggest(name, DATASETS) or "data sets: " + ", ".join(DATASETS))
    return Path(__file__).with_name("data") / DATASETS[name][0]


def _write_csv(path, cols: dict) -> None:
    from .io import atomic_write

    lines = [",".join(cols)]
    lines += [",".join(f"{float(v):.10g}" for v in row) for row in zip(*cols.values())]
    atomic_write(path, "\n".join(lines) + "\n")


class _Table:
    """A CSV file read as named columns of numbers (lines starting with ``#`` skipped)."""

    def __init__(self, path) -> None:
        p = dataset_path(str(path)) if str(path) in DATASETS else Path(path)
        from .io import read_text

        text = read_text(p, "CSV file")
        lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
        reader = csv.DictReader(lines)
        self.path = p
        self.cols = [c.strip() for c in (reader.fieldnames or [])]
        reader.fieldnames = self.cols
        self.rows = list(reader)

    def has(self, *names: str) -> bool:
        return all(n in self.cols for n in names)

    def need(self, names, what: str = "") -> None:
        missing = [c for c in names if c not in self.cols]
        if missing:
            raise InputError(f"{self.path}", "needs the columns " + ", ".join(missing)
                             + (f" ({what})" if what else ""), self.cols)
        if not self.rows:
            raise InputError(str(self.path), "has no data rows")

    def column(self, name: str) -> np.ndarray:
        try:
            return np.array([float(r[name]) for r in self.rows])
        except (TypeError, ValueError) as exc:
            raise InputError(f"{self.path}: {name}", f"has a value that is not a number ({exc})") \
                from None

    def wheels(self, wheel_radius) -> tuple[np.ndarray, np.ndarray]:
        if self.has("v_left", "v_right"):
            return self.column("v_left"), self.column("v_right")
        if self.has("wheel_left_rad_s", "wheel_right_rad_s"):
            if wheel_radius is None:
                raise InputError("wheel_radius", "is needed: the file has wheel angular speeds "
                                 "(rad/s) but no v_left, v_right (m/s)")
            r = check_finite("wheel_radius", wheel_radius, positive=True)
            return r * self.column("wheel_left_rad_s"), r * self.column("wheel_right_rad_s")
        raise InputError(str(self.path), "needs the columns v_left, v_right (m/s) or "
                         "wheel_left_rad_s, wheel_right_rad_s (rad/s)", self.cols)


def load_steady_csv(path, *, wheel_radius: float | None = None) -> SteadyWindows:
    """Read a CSV of steady windows (columns in the module docstring).

    Parameters
    ----------
    path : file path, or the name of a shipped data set (``warthog_asphalt``,
        ``husky_deflated_tile``)
    wheel_radius : float, m, optional
        Needed only if the file has wheel angular speeds but no ``v_left``/``v_right``.
    """
    tab = _Table(path)
    tab.need(("v_x", "v_y", "yaw_rate"))
    vl, vr = tab.wheels(wheel_radius)
    opt = {k: tab.column(k) for k in _OPTIONAL if tab.has(k)}
    try:
        return SteadyWindows(vl, vr, tab.column("v_x"), tab.column("v_y"),
                             tab.column("yaw_rate"), source=str(tab.path), **opt)
    except InputError as exc:
        raise InputError(f"{tab.path}: {exc.field}", exc.rule, exc.value) from None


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
        options.setdefault("source", self.source)
        return detect_steady_windows(self.t, self.v_left, self.v_right, self.v_x, self.v_y,
                                     self.yaw_rate, **options)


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
    from .dynamics import body_velocity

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


def load_timeseries_csv(path, *, wheel_radius: float | None = None) -> TimeSeries:
    """Read a time-series CSV (one row per sample; columns in doc/data-formats.md).

    Columns: ``t`` (s); ``v_left``, ``v_right`` (m/s) or ``wheel_left_rad_s``,
    ``wheel_right_rad_s`` (rad/s, times ``wheel_radius`` m); and either ``v_x``, ``v_y``
    (m/s), ``yaw_rate`` (rad/s) or world poses ``x``, ``y`` (m), ``yaw`` (rad). When both
    are present the twist is used. Rows must be in time order.
    """
    tab = _Table(path)
    tab.need(("t",), "time in seconds")
    t = tab.column("t")
    vl, vr = tab.wheels(wheel_radius)
    if tab.has("v_x", "v_y", "yaw_rate"):
        vx, vy, r = tab.column("v_x"), tab.column("v_y"), tab.column("yaw_rate")
        how = "twist"
    elif tab.has("x", "y", "yaw"):
        try:
            vx, vy, r = body_twist_from_poses(t, tab.column("x"), tab.column("y"),
                                              tab.column("yaw"))
        except InputError as exc:
            raise InputError(f"{tab.path}: {exc.field}", exc.rule, exc.value) from None
        how = "pose"
    else:
        raise InputError(str(tab.path), "needs the body twist columns v_x, v_y, yaw_rate or "
                         "the pose columns x, y, yaw", tab.cols)
    try:
        return TimeSeries(t, vl, vr, vx, vy, r, source=str(tab.path),
                          info={"format": "timeseries-csv", "ground_truth": how})
    except InputError as exc:
        raise InputError(f"{tab.path}: {exc.field}", exc.rule, exc.value) from None


# ----- steady-window detection ----------------------------------------------------------
#: Default thresholds of :func:`detect_steady_windows`.
STEADY_DEFAULTS = {"window": 1.0, "max_std": 0.05, "max_std_wheel": 0.05, "max_std_yaw": 0.05,
                   "min_samples": 10, "max_gap": 0.5, "settle": 0.0, "smooth": 0.0}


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


def detect_steady_windows(t, v_left, v_right, v_x, v_y, yaw_rate, *,
                          window: float = STEADY_DEFAULTS["window"],
                          max_std: float = STEADY_DEFAULTS["max_std"],
                          max_std_wheel: float | None = None,
                          max_std_yaw: float = STEADY_DEFAULTS["max_std_yaw"],
                          min_samples: int = STEADY_DEFAULTS["min_samples"],
                          max_gap: float = STEADY_DEFAULTS["max_gap"],
                          settle: float = STEADY_DEFAULTS["settle"],
                          smooth: float = STEADY_DEFAULTS["smooth"],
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
    window : float, s, shortest steady window (default 1.0)
    max_std : float, m/s, threshold of ``v_x``, ``v_y`` (default 0.05)
    max_std_wheel : float, m/s, threshold of the side speeds (default: ``max_std``)
    max_std_yaw : float, rad/s, threshold of the yaw rate (default 0.05)
    min_samples : int, fewest samples in a window (default 10)
    max_gap : float, s, a larger gap between samples ends a window (default 0.5)
    settle : float, s, dropped at the start of each window (default 0); what is left must
        still hold ``min_samples``
    smooth : float, s, optional centred moving average applied to the signals for the
        steadiness test only (means and deviations use the raw samples); helps with
        noisy velocities differentiated from poses (default 0, off)
    source : str, stored in the result

    Returns
    -------
    SteadyWindows, in time order. Raises InputError when there are too few samples or no
    steady window, naming the threshold to relax.
    """
    window = check_finite("window", window, positive=True)
    max_std = check_finite("max_std", max_std, positive=True)
    max_std_wheel = max_std if max_std_wheel is None else \
        check_finite("max_std_wheel", max_std_wheel, positive=True)
    max_std_yaw = check_finite("max_std_yaw", max_std_yaw, positive=True)
    min_samples = _check_int("min_samples", min_samples, 2)
    max_gap = check_finite("max_gap", max_gap, positive=True)
    settle = check_finite("settle", settle, nonnegative=True)
    smooth = check_finite("smooth", smooth, nonnegative=True)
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
        for r0, r1 in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
            for p0, p1 in _split_until_steady(cum, tt, int(r0), int(r1), window - eps,
                                              min_samples):
                if settle > 0:
                    p0 = int(np.searchsorted(tt, tt[p0] + settle - eps, side="left"))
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


# ----- one entry point ------------------------------------------------------------------
#: Formats :func:`load_log` reads (``"auto"`` picks one from the path).
LOG_FORMATS = ("auto", "steady-csv", "timeseries-csv", "rosbag1", "rosbag2")


def detect_format(path) -> str:
    """The format of ``path``: a shipped data set name or a CSV without a ``t`` column is
    ``steady-csv``; a CSV with one ``timeseries-csv``; ``*.bag`` ``rosbag1``; a folder
    with ``metadata.yaml``, ``*.mcap`` or ``*.db3`` ``rosbag2``."""
    text = str(path)
    if text in DATASETS:
        return "steady-csv"
    p = Path(path)
    if p.is_dir():
        if (p / "metadata.yaml").is_file():
            return "rosbag2"
        raise InputError(text, "is a folder but not a ROS 2 bag (it has no metadata.yaml)")
    suffix = p.suffix.lower()
    if suffix == ".bag":
        return "rosbag1"
    if suffix in (".mcap", ".db3"):
        return "rosbag2"
    tab = _Table(p)
    if not tab.cols:
        raise InputError(text, "is empty (no CSV header)")
    return "timeseries-csv" if "t" in tab.cols else "steady-csv"


def _format(path, format: str) -> str:
    if format not in LOG_FORMATS:
        from .errors import suggest

        raise InputError("format", "is not a log format", format,
                         hint=suggest(str(format), LOG_FORMATS) or
                         "formats: " + ", ".join(LOG_FORMATS))
    return detect_format(path) if format == "auto" else format


def load_timeseries(path, *, format: str = "auto", wheel_radius: float | None = None,
                    left_joints=None, right_joints=None, wheel_topic: str | None = None,
                    odom_topic: str | None = None, odom_source: str = "auto",
                    stamps: str = "header",
                    max_gap: float = STEADY_DEFAULTS["max_gap"]) -> TimeSeries:
    """Read a time-series CSV or a ROS bag as a :class:`TimeSeries` (options as in
    :func:`load_log`)."""
    fmt = _format(path, format)
    if fmt == "steady-csv":
        raise InputError(str(path), "is a table of steady windows, not a time series "
                         "(it has no t column)")
    if fmt == "timeseries-csv":
        return load_timeseries_csv(path, wheel_radius=wheel_radius)
    from .bags import read_bag

    return read_bag(path, wheel_radius=wheel_radius, left_joints=left_joints,
                    right_joints=right_joints, wheel_topic=wheel_topic, odom_topic=odom_topic,
                    odom_source=odom_source, stamps=stamps, max_gap=max_gap, format=fmt)


def load_log(path, *, format: str = "auto", wheel_radius: float | None = None,
             left_joints=None, right_joints=None, wheel_topic: str | None = None,
             odom_topic: str | None = None, odom_source: str = "auto", stamps: str = "header",
             window: float = STEADY_DEFAULTS["window"],
             max_std: float = STEADY_DEFAULTS["max_std"],
             max_std_wheel: float | None = None,
             max_std_yaw: float = STEADY_DEFAULTS["max_std_yaw"],
             min_samples: int = STEADY_DEFAULTS["min_samples"],
             max_gap: float = STEADY_DEFAULTS["max_gap"],
             settle: float = STEADY_DEFAULTS["settle"],
             smooth: float = STEADY_DEFAULTS["smooth"]) -> SteadyWindows:
    """Steady windows from any recorded log: the one loader behind ``skidsteer calibrate``.

    Parameters
    ----------
    path : str or Path
        A steady-window CSV (or a shipped data set name: ``warthog_asphalt``,
        ``husky_deflated_tile``), a time-series CSV, a ROS 1 bag (``*.bag``) or a ROS 2 bag
        (its folder with ``metadata.yaml``, or its ``*.mcap`` / ``*.db3`` file).
    format : ``"auto"`` (default: from the path, see :func:`detect_format`),
        ``"steady-csv"``, ``"timeseries-csv"``, ``"rosbag1"`` or ``"rosbag2"``
    wheel_radius : float, m
        Converts wheel angular speeds (rad/s: CSV ``wheel_*_rad_s`` columns, JointState
        velocities) to side speeds. Required for bags; for CSVs only without ``v_left``,
        ``v_right``.

    Bag options (ignored for CSV files; see :func:`skidsteer.bags.read_bag`)

    left_joints, right_joints : comma-separated str or list of str, optional
        JointState names of each side's wheels (their speeds are averaged). A name prefixed
        with ``-`` is negated (a wheel whose axis points the other way). Default: guessed
        from names containing ``left``/``right`` (and ``wheel``).
    wheel_topic : str, optional
        The ``sensor_msgs/JointState`` topic (default: the only one, or the one named
        ``*joint_states``).
    odom_topic : str, optional
        Ground truth: a ``nav_msgs/Odometry``, ``geometry_msgs/PoseStamped`` or
        ``geometry_msgs/PoseWithCovarianceStamped`` topic (default: the only one). Not the
        wheel odometry of the robot's own controller, which is no ground truth.
    odom_source : ``"auto"`` (Odometry twist if it is not all zero, else the pose),
        ``"twist"`` or ``"pose"``
    stamps : ``"header"`` (message header stamps; a topic whose stamps are zero falls back
        to bag time) or ``"bag"`` (recording time)

    Steady-window options (ignored for steady-window CSVs; see
    :func:`detect_steady_windows`)

    window : float, s (1.0);  max_std : float, m/s, for ``v_x``, ``v_y`` (0.05);
    max_std_wheel : float, m/s, for the side speeds (default ``max_std``);
    max_std_yaw : float, rad/s (0.05);  min_samples : int (10);
    max_gap : float, s (0.5), also the largest gap of a stream that is interpolated over;
    settle : float, s (0);  smooth : float, s (0)

    Returns
    -------
    SteadyWindows (m/s, rad/s); for logs with the per-window std, count and time span.

    Raises
    ------
    InputError for an unreadable file, missing columns or topics, wheel joints that are not
    found (listing the names seen), too few samples, or no steady window (naming the
    threshold to relax).
    """
    fmt = _format(path, format)
    if fmt == "steady-csv":
        return load_steady_csv(path, wheel_radius=wheel_radius)
    series = load_timeseries(path, format=fmt, wheel_radius=wheel_radius,
                             left_joints=left_joints, right_joints=right_joints,
                             wheel_topic=wheel_topic, odom_topic=odom_topic,
                             odom_source=odom_source, stamps=stamps, max_gap=max_gap)
    return series.steady_windows(window=window, max_std=max_std, max_std_wheel=max_std_wheel,
                                 max_std_yaw=max_std_yaw, min_samples=min_samples,
                                 max_gap=max_gap, settle=settle, smooth=smooth)
