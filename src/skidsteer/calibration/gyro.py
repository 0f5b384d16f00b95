"""Calibration from what every robot has: wheel encoders and a gyro (no lidar, no mocap).

A :class:`GyroLog` holds two raw streams on one clock: side speeds ``v_left``, ``v_right``
(m/s) at the encoder rate, and the gyro's z rate (rad/s) at the IMU rate, which may differ.
:func:`gyro_windows` turns it into :class:`~skidsteer.calibration.windows.SteadyWindows`
whose ``yaw_rate`` is the gyro's, ready for :func:`skidsteer.calibration.calibrate.calibrate`
(``b_eq``, ``chi`` by curvature bin, adequacy). On the way it

1. checks the streams (:func:`check_gyro_log`): a clock that jumps back or far forward, a
   gyro in degrees (``|rate| > 50 rad/s``, or a gain of 57.3 times the one the side speeds
   predict), a gyro at the wrong sample rate (its stamps span a different time than the
   encoders'), too few samples;
2. estimates the time offset between encoders and gyro and the gyro's sign
   (:func:`sign_and_offset`): the lag of the largest normalised cross-correlation between
   ``v_r - v_l`` and the gyro rate; REP 103 yaw is counter-clockwise positive, so while
   turning the yaw rate has the sign of ``v_r - v_l`` and a negative correlation means a
   gyro mounted upside down (or with a flipped axis): its sign is reversed and reported;
3. removes the gyro bias measured in standstill windows (:func:`standstill_bias`: both
   sides still for at least 1 s, 0.5 s away from any motion), or reports that there was none;
4. averages the aligned gyro over each encoder interval and cuts steady windows
   (:func:`~skidsteer.calibration.windows.detect_steady_windows`).

The forward gain needs a distance: the body speed ``v_x`` comes from a pose (GNSS, lidar)
when the log has one; else from a measured straight run (``distance``: the whole log is one
straight run of that many metres, so ``gain = distance / integral of (v_l + v_r)/2 dt``);
else it is held at 1 and the report says so (``SteadyWindows.gyro.forward_gain``, a
:class:`~skidsteer.calibration.gyroinfo.GyroInfo`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..base.errors import InputError, check_finite
from .gyroinfo import GainSource, GyroInfo
from .windows import STEADY_DEFAULTS, SteadyWindows, detect_steady_windows

__all__ = ["GyroLog", "GyroInfo", "GainSource", "check_gyro_log", "sign_and_offset",
           "standstill_bias", "gyro_windows", "window_gyro", "gyro_text", "aligned_stream",
           "DEG_PER_RAD", "MAX_GYRO_RATE", "GYRO_DEFAULTS"]

#: 180/pi: a gyro read in deg/s but taken for rad/s is this many times too large.
DEG_PER_RAD = 180.0 / math.pi
#: Largest plausible gyro rate of a ground robot, rad/s (8 turns a second); beyond it the
#: stream is in deg/s or another unit.
MAX_GYRO_RATE = 50.0
#: Defaults of the gyro pipeline (s, m/s): largest lag searched, grid step of the
#: correlation, shortest standstill, margin around motion, speed below which a side is
#: still, largest forward jump of a clock before it is called a jump (also >= 20 samples).
GYRO_DEFAULTS = {"max_lag": 1.0, "grid": 0.01, "min_still": 2.0, "still_margin": 1.0,
                 "still_speed": 0.02, "max_jump": 2.0}


@dataclass(frozen=True)
class GyroLog:
    """Encoder and gyro streams of one run, on one clock (s).

    Attributes
    ----------
    t_wheel : array (T,), s, encoder stamps;  v_left, v_right : arrays (T,), m/s
    t_gyro : array (G,), s, gyro stamps;  gyro_z : array (G,), rad/s, body z rate as
        recorded (sign and bias not corrected)
    t_pose, v_x_pose : arrays (P,), s and m/s, optional: body forward speed from a pose
        (GNSS, lidar), used for the forward gain
    v_y_pose, yaw_rate_pose : arrays (P,), m/s and rad/s, optional, the rest of that twist
        (kept for comparison only; the yaw rate used is the gyro's)
    source : str;  info : dict, how the streams were read
    """

    t_wheel: np.ndarray
    v_left: np.ndarray
    v_right: np.ndarray
    t_gyro: np.ndarray
    gyro_z: np.ndarray
    t_pose: np.ndarray | None = None
    v_x_pose: np.ndarray | None = None
    v_y_pose: np.ndarray | None = None
    yaw_rate_pose: np.ndarray | None = None
    source: str = ""
    info: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        for name in ("t_wheel", "v_left", "v_right", "t_gyro", "gyro_z", "t_pose",
                     "v_x_pose", "v_y_pose", "yaw_rate_pose"):
            a = getattr(self, name)
            if a is None:
                continue
            a = np.asarray(a, dtype=float).ravel()
            if not np.all(np.isfinite(a)):
                k = int(np.flatnonzero(~np.isfinite(a))[0])
                raise InputError(name, f"must be finite (sample {k} is not)", float(a[k]))
            object.__setattr__(self, name, a)
        for group in (("t_wheel", "v_left", "v_right"), ("t_gyro", "gyro_z")):
            sizes = {getattr(self, n).size for n in group}
            if len(sizes) != 1:
                raise InputError(group[0], "and " + ", ".join(group[1:]) + " must have the "
                                 "same length", sorted(sizes))


def _check_clock(name: str, t: np.ndarray, max_jump: float) -> None:
    if t.size < 2:
        return
    d = np.diff(t)
    if np.any(d <= 0):
        k = int(np.flatnonzero(d <= 0)[0])
        raise InputError(name, f"clock jumps back or stands still at sample {k + 1} "
                         f"({t[k]:.6g} s -> {t[k + 1]:.6g} s)", float(d[k]),
                         hint="a clock jump (time source reset?): cut the log there")
    med = float(np.median(d))
    big = d > max(max_jump, 20 * med)
    if np.any(big):
        k = int(np.flatnonzero(big)[0])
        raise InputError(name, f"clock jumps forward by {d[k]:.3g} s at sample {k + 1} "
                         f"(median step {med:.3g} s)", float(d[k]),
                         hint="a clock jump or a recording gap: cut the log there")


def check_gyro_log(log: GyroLog, track: float | None = None, *,
                   max_jump: float = GYRO_DEFAULTS["max_jump"]) -> None:
    """Refuse a log that cannot be right (an :class:`InputError` naming the cause).

    Parameters
    ----------
    log : GyroLog
    track : float, m, optional: the robot's track; with it a gyro whose gain over
        ``(v_r - v_l)/track`` is near 57.3 (deg/s taken for rad/s) is refused even below
        :data:`MAX_GYRO_RATE`
    max_jump : float, s, largest forward step of a clock that is not a jump (a step is
        also a jump only if > 20 median steps)
    """
    if log.t_wheel.size < 10:
        raise InputError("wheel speeds", "need at least 10 samples", int(log.t_wheel.size))
    if log.t_gyro.size < 10:
        raise InputError("gyro", "needs at least 10 samples", int(log.t_gyro.size))
    _check_clock("wheel stamps", log.t_wheel, max_jump)
    _check_clock("gyro stamps", log.t_gyro, max_jump)
    if log.t_pose is not None and log.t_pose.size >= 2:
        _check_clock("pose stamps", log.t_pose, max_jump)
    peak = float(np.max(np.abs(log.gyro_z)))
    if peak > MAX_GYRO_RATE:
        raise InputError("gyro", f"reads up to {peak:.4g}, more than {MAX_GYRO_RATE:g} rad/s "
                         "(no ground robot turns that fast)", peak,
                         hint="in deg/s? the gyro must be in rad/s")
    span_w = log.t_wheel[-1] - log.t_wheel[0]
    span_g = log.t_gyro[-1] - log.t_gyro[0]
    ratio = span_g / span_w if span_w > 0 else math.inf
    if not 0.5 <= ratio <= 2.0:
        raise InputError("gyro stamps", f"span {span_g:.4g} s against the wheels' "
                         f"{span_w:.4g} s", float(ratio),
                         hint="a wrong sample rate or time unit of one stream")
    overlap = min(log.t_wheel[-1], log.t_gyro[-1]) - max(log.t_wheel[0], log.t_gyro[0])
    if overlap < 0.5 * min(span_w, span_g):
        raise InputError("gyro stamps", "overlap the wheel stamps by less than half the run",
                         float(overlap), hint="the streams are not on one clock")
    if track is not None:
        dv = np.interp(log.t_gyro, log.t_wheel, log.v_right - log.v_left)
        turn = np.abs(dv) > 0.05
        if np.count_nonzero(turn) >= 10:
            x = dv[turn] / track
            gain = abs(float(x @ log.gyro_z[turn] / (x @ x)))
            # an equivalent drive has chi = b_eq/track in 1..3, so gyro/(dv/track) is 0.3..1
            # in rad/s and 17..57 in deg/s
            if 0.25 * DEG_PER_RAD <= gain <= 1.5 * DEG_PER_RAD:
                raise InputError("gyro", f"is {gain:.3g} times the yaw rate the side speeds "
                                 f"give with track {track:g} m (57.3 would be deg/s)", gain,
                                 hint="the gyro must be in rad/s")


def sign_and_offset(log: GyroLog, *, max_lag: float = GYRO_DEFAULTS["max_lag"],
                    step: float = GYRO_DEFAULTS["grid"]) -> tuple[int, float, float]:
    """The gyro's sign and its lag behind the encoders, from a cross-correlation.

    Both ``v_r - v_l`` and the gyro rate are interpolated on a grid of ``step`` s over the
    overlap of the streams; the lag ``L`` in ``[-max_lag, max_lag]`` (s) that maximises
    ``|corr(dv(t), gyro(t + L))|`` is refined by a parabola through the three best lags.

    Returns
    -------
    sign : +1 or -1, the sign of the correlation at that lag (-1: the gyro reads clockwise
        positive, against REP 103)
    offset : float, s, the gyro lags the encoders by ``offset`` (negative: it leads)
    corr : float, the peak's absolute correlation (0..1; near 0: no turning, the sign is
        not determined)
    """
    return _xcorr(log.t_wheel, log.v_right - log.v_left, log.t_gyro, log.gyro_z, max_lag,
                  step)


def _xcorr(ta, a_sig, tb, b_sig, max_lag, step) -> tuple[int, float, float]:
    """Sign, lag (s: ``b`` lags ``a``) and |correlation| of the largest normalised
    cross-correlation of two signals, each on its own stamps (see :func:`sign_and_offset`)."""
    lo, hi = max(ta[0], tb[0]), min(ta[-1], tb[-1])
    tg = np.arange(lo, hi, step)
    if tg.size < 20:
        raise InputError("gyro", "overlaps the other stream for too short a time to align",
                         float(tg.size * step))
    dv = np.interp(tg, ta, a_sig)
    g = np.interp(tg, tb, b_sig)
    dv = dv - dv.mean()
    g = g - g.mean()
    n_lag = int(round(max_lag / step))
    n_lag = min(n_lag, tg.size // 4)
    lags = np.arange(-n_lag, n_lag + 1)
    c = np.empty(lags.size)
    n = tg.size
    for i, k in enumerate(lags):
        a, b = (dv[:n - k], g[k:]) if k >= 0 else (dv[-k:], g[:n + k])
        den = math.sqrt(float(a @ a) * float(b @ b))
        c[i] = float(a @ b) / den if den > 0 else 0.0
    j = int(np.argmax(np.abs(c)))
    lag = float(lags[j])
    if 0 < j < lags.size - 1:
        y0, y1, y2 = np.abs(c[j - 1:j + 2])
        den = y0 - 2 * y1 + y2
        if den < 0:
            lag += 0.5 * (y0 - y2) / den
    return (1 if c[j] >= 0 else -1), lag * step, float(abs(c[j]))


def standstill_bias(log: GyroLog, offset: float = 0.0, *,
                    min_still: float = GYRO_DEFAULTS["min_still"],
                    margin: float = GYRO_DEFAULTS["still_margin"],
                    speed: float = GYRO_DEFAULTS["still_speed"]) -> tuple[float, float, float]:
    """Gyro bias (rad/s) from the times both sides stand still.

    A standstill is a stretch of at least ``min_still`` s in which ``|v_l|`` and ``|v_r|``
    (0.3-s moving averages) stay below ``speed`` (m/s), trimmed by ``margin`` s at both
    ends (the robot still rocks after stopping). The gyro stamps are shifted by ``-offset`` first.

    Returns ``(bias, sigma, seconds)``: the median rate (rad/s), its standard error (rad/s,
    from the MAD) and the standstill time used (s); ``(0, nan, 0)`` when there is none.
    """
    tw = log.t_wheel
    # encoder noise: test a 0.3-s moving average of each side against ``speed``
    m = max(1, int(round(0.3 / float(np.median(np.diff(tw))))))
    ker = np.ones(m) / m
    sl = np.convolve(log.v_left, ker, mode="same")
    sr = np.convolve(log.v_right, ker, mode="same")
    still = (np.abs(sl) < speed) & (np.abs(sr) < speed)
    tg = log.t_gyro - offset
    keep = np.zeros(tg.size, dtype=bool)
    used = 0.0
    i, n = 0, still.size
    while i < n:
        if not still[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and still[j + 1]:
            j += 1
        a = tw[i] if i == 0 else 0.5 * (tw[i - 1] + tw[i])
        b = tw[j] if j == n - 1 else 0.5 * (tw[j] + tw[j + 1])
        a, b = a + margin, b - margin
        if b - a >= min_still - 2 * margin and b > a:
            keep |= (tg >= a) & (tg <= b)
            used += b - a
        i = j + 1
    if np.count_nonzero(keep) < 5:
        return 0.0, math.nan, 0.0
    g = log.gyro_z[keep]
    med = float(np.median(g))
    mad = 1.4826 * float(np.median(np.abs(g - med)))
    return med, mad / math.sqrt(g.size), used


def _interval_means(t_edges: np.ndarray, t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Mean of the linear interpolant of ``x(t)`` over each interval of ``t_edges``."""
    tt = np.union1d(t, t_edges)
    xx = np.interp(tt, t, x)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (xx[1:] + xx[:-1]) * np.diff(tt))])
    c = np.interp(t_edges, tt, cum)
    return np.diff(c) / np.diff(t_edges)


def aligned_stream(log: GyroLog, *, track: float | None = None, sign: int | None = None,
                   offset: float | None = None, min_samples: int = 4):
    """The gyro on the encoder time base: checked, sign and bias corrected, shifted by the
    time offset and averaged over each encoder interval (the input of
    :class:`~skidsteer.calibration.online.OnlineCalibrator` and of :func:`gyro_windows`).

    Returns ``(t, v_left, v_right, yaw_rate, info)``: arrays (T',) in s, m/s, m/s, rad/s
    at the encoder samples inside the gyro stream, and a
    :class:`~skidsteer.calibration.gyroinfo.GyroInfo` of sign, offset and bias (its
    ``forward_gain`` is decided by :func:`gyro_windows`; here it reads ``held at 1``).
    """
    check_gyro_log(log, track)
    s_est, off_est, corr = sign_and_offset(log)
    sgn = s_est if sign is None else (1 if sign >= 0 else -1)
    off = off_est if offset is None else check_finite("offset", offset)
    bias, bias_se, still_s = standstill_bias(log, off)
    g = sgn * (log.gyro_z - bias)
    tg = log.t_gyro - off
    tw = log.t_wheel
    inside = (tw > tg[0]) & (tw < tg[-1])
    idx = np.flatnonzero(inside)
    if idx.size < min_samples + 2:
        raise InputError("gyro", "and wheel speeds overlap at too few encoder samples",
                         int(idx.size))
    t = tw[idx]
    edges = np.concatenate([[t[0] - 0.5 * (t[1] - t[0])], 0.5 * (t[1:] + t[:-1]),
                            [t[-1] + 0.5 * (t[-1] - t[-2])]])
    edges = np.clip(edges, tg[0], tg[-1])
    yaw = _interval_means(edges, tg, g)
    lag = c = None
    if log.t_pose is not None and log.yaw_rate_pose is not None and log.t_pose.size >= 20:
        # how far the pose (lidar, GNSS) lags the gyro: for aligning it, and to report
        _, lag, c = _xcorr(tg, g, log.t_pose, log.yaw_rate_pose, GYRO_DEFAULTS["max_lag"],
                           GYRO_DEFAULTS["grid"])
    info = GyroInfo(sign=int(sgn), sign_detected=int(s_est), correlation=float(corr),
                    bias_rad_s=float(bias), bias_sigma_rad_s=float(bias_se),
                    standstill_s=float(still_s), offset_s=float(off),
                    offset_estimated_s=float(off_est),
                    pose_lag_s=None if lag is None else float(lag),
                    pose_correlation=None if c is None else float(c))
    return t, log.v_left[idx], log.v_right[idx], yaw, info


def gyro_windows(log: GyroLog, *, track: float | None = None, distance: float | None = None,
                 sign: int | None = None, offset: float | None = None,
                 window: float = STEADY_DEFAULTS["window"],
                 max_std: float = STEADY_DEFAULTS["max_std"],
                 max_std_yaw: float = STEADY_DEFAULTS["max_std_yaw"],
                 min_samples: int = 4, settle: float = STEADY_DEFAULTS["settle"]
                 ) -> SteadyWindows:
    """Steady windows whose yaw rate is the aligned, sign- and bias-corrected gyro.

    Parameters
    ----------
    log : GyroLog
    track : float, m, optional: for the degree check of :func:`check_gyro_log`
    distance : float, m, optional: the log is one straight run of this length (measured);
        gives the forward gain when the log has no pose
    sign, offset : optional overrides (+1/-1; s) of :func:`sign_and_offset`'s estimates
    window, max_std, max_std_yaw, min_samples, settle : as for
        :func:`~skidsteer.calibration.windows.detect_steady_windows`, on the encoder time
        base (min_samples counts encoder samples)

    Returns
    -------
    SteadyWindows (m/s, rad/s) whose ``gyro`` (a
    :class:`~skidsteer.calibration.gyroinfo.GyroInfo`) records ``sign``, ``sign_detected``,
    ``offset_s``, ``correlation``, ``bias_rad_s``, ``bias_sigma_rad_s``, ``standstill_s``,
    ``forward_gain`` (:class:`~skidsteer.calibration.gyroinfo.GainSource`: pose, distance
    or held at 1) and, with a distance, ``distance_m``, ``distance_gain`` and
    ``wheel_distance_m``. Without a pose ``v_x`` is the gain times the mean side speed (no
    information: the equivalent fit returns that gain) and ``v_y`` is 0.
    """
    t, vl, vr, yaw, info = aligned_stream(log, track=track, sign=sign, offset=offset,
                                          min_samples=min_samples)
    vm = 0.5 * (vl + vr)
    if log.t_pose is not None and log.v_x_pose is not None and log.t_pose.size >= 2:
        # the pose on the encoders' clock: it lags the gyro by pose_lag_s, which lags the
        # encoders by offset_s
        tp = log.t_pose - info.offset_s - (info.pose_lag_s or 0.0)
        vx = np.interp(t, tp, log.v_x_pose)
        vy = np.interp(t, tp, log.v_y_pose) if log.v_y_pose is not None else 0 * t
        info = dataclasses.replace(info, forward_gain=GainSource.POSE)
    elif distance is not None:
        dist = check_finite("distance", distance, positive=True)
        travelled = float(np.trapezoid(np.abs(0.5 * (log.v_left + log.v_right)), log.t_wheel))
        if travelled <= 0:
            raise InputError("distance", "needs a log in which the robot moves", travelled)
        gain = dist / travelled
        vx, vy = gain * vm, 0 * t
        info = dataclasses.replace(info, forward_gain=GainSource.DISTANCE, distance_m=dist,
                                   distance_gain=gain, wheel_distance_m=travelled)
    else:
        vx, vy = vm.copy(), 0 * t
        info = dataclasses.replace(info, forward_gain=GainSource.HELD)
    w = detect_steady_windows(t, vl, vr, vx, vy, yaw, window=window, max_std=max_std,
                              max_std_yaw=max_std_yaw, min_samples=min_samples,
                              max_gap=max(STEADY_DEFAULTS["max_gap"],
                                          3 * float(np.median(np.diff(t)))),
                              settle=settle, source=log.source)
    return dataclasses.replace(w, info={**log.info, **w.info, "yaw_source": "imu"}, gyro=info)


def gyro_text(info: GyroInfo) -> list[str]:
    """Report lines of a gyro calibration's record (``SteadyWindows.gyro``, see
    :func:`gyro_windows`)."""
    how = "as recorded" if info.sign > 0 else "REVERSED (it read clockwise positive: " \
        "mounted upside down or axis flipped)"
    lines = [f"gyro sign: {how}"]
    if info.offset_s is not None:
        lines.append(f"gyro time offset: {info.offset_s:+.3f} s (positive: the gyro lags "
                     f"the encoders; correlation {info.correlation:.3f})")
    elif info.offset_note is not None:
        lines.append("gyro time offset: " + info.offset_note)
    if info.pose_lag_s is not None:
        lines.append(f"pose yaw rate lags the gyro by {info.pose_lag_s:+.3f} s (correlation "
                     f"{info.pose_correlation:.3f})")
    if (info.standstill_windows or 0) > 0:
        lines.append(f"gyro bias: {info.bias_rad_s:+.5f} rad/s from "
                     f"{info.standstill_windows} windows at rest (removed)")
    elif info.standstill_s > 0:
        lines.append(f"gyro bias: {info.bias_rad_s:+.5f} +- "
                     f"{info.bias_sigma_rad_s:.2g} rad/s from {info.standstill_s:.1f} s "
                     "of standstill (removed)")
    else:
        lines.append("gyro bias: no standstill in the log: not removed (record 5 s at rest)")
    if info.forward_gain == GainSource.HELD:
        lines.append("forward gain: HELD AT 1 (no distance: give --distance of a measured "
                     "straight run, or record a pose/GNSS)")
    elif info.forward_gain == GainSource.DISTANCE:
        lines.append(f"forward gain from a measured distance of {info.distance_m:g} m "
                     f"(wheels: {info.wheel_distance_m:.4g} m)")
    else:
        lines.append("forward gain from the pose")
    return lines


def window_gyro(v_left, v_right, gyro, *, still_speed: float = 1e-3
                ) -> tuple[np.ndarray, GyroInfo]:
    """Sign- and bias-corrected gyro rates of steady windows (window means, rad/s).

    Parameters
    ----------
    v_left, v_right : arrays (N,), m/s, window-mean side speeds
    gyro : array (N,), rad/s, window-mean gyro z rate as recorded

    The sign is that of the least-squares slope of the gyro over ``v_right - v_left`` on
    the moving windows (REP 103: counter-clockwise positive turns with ``v_r > v_l``); the
    bias is the mean rate of the windows at rest (both sides below ``still_speed`` m/s), or
    0 when there are none. A time offset cannot be seen in window means (the windows are
    steady): it is reported as not estimated.

    Returns ``(yaw_rate, info)``: rad/s (N,), and a
    :class:`~skidsteer.calibration.gyroinfo.GyroInfo` (``forward_gain`` ``held at 1``:
    the caller sets it).
    """
    vl, vr, g = (np.asarray(a, dtype=float) for a in (v_left, v_right, gyro))
    if not np.all(np.isfinite(g)):
        k = int(np.flatnonzero(~np.isfinite(g))[0])
        raise InputError("gyro", f"must be finite (window {k} is not)", float(g[k]))
    peak = float(np.max(np.abs(g))) if g.size else 0.0
    if peak > MAX_GYRO_RATE:
        raise InputError("gyro", f"reads up to {peak:.4g}, more than {MAX_GYRO_RATE:g} rad/s "
                         "(no ground robot turns that fast)", peak,
                         hint="in deg/s? the gyro must be in rad/s")
    rest = (np.abs(vl) < still_speed) & (np.abs(vr) < still_speed)
    bias = float(np.mean(g[rest])) if np.any(rest) else 0.0
    bias_se = float(np.std(g[rest], ddof=1) / math.sqrt(rest.sum())) if rest.sum() > 1 \
        else math.nan
    d = (vr - vl)[~rest]
    y = (g - bias)[~rest]
    slope = float(d @ y / (d @ d)) if d @ d > 0 else 0.0
    sign = -1 if slope < 0 else 1
    if abs(slope) >= 0.25 * DEG_PER_RAD / 3.0:
        # b_eq = 1/slope would be below 7 cm times the chi range: a deg/s gyro (57.3 x)
        raise InputError("gyro", f"gives an effective track of {1 / abs(slope):.3g} m "
                         f"(gain {abs(slope):.3g} 1/m; 57.3 times too much would be deg/s)",
                         abs(slope), hint="the gyro must be in rad/s")
    corr = float(abs(np.corrcoef(d, y)[0, 1])) if d.size > 2 and np.std(d) > 0 \
        and np.std(y) > 0 else math.nan
    info = GyroInfo(sign=sign, sign_detected=sign, correlation=corr, bias_rad_s=bias,
                    bias_sigma_rad_s=bias_se, standstill_s=0.0,
                    offset_note="not estimated from window means (steady windows do not "
                    "see it)", standstill_windows=int(np.count_nonzero(rest)))
    return sign * (g - bias), info
