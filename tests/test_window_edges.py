"""Steady windows never hold the tail of a transient or the start of the next command
(calibration/windows.py, WindowOptions.edge_trim; doc/calibration.md, "Window edges are
trimmed")."""

import math

import numpy as np

from skidsteer.calibration.windows import detect_steady_windows


def _lagged_log(seed=0, tau=0.15, delay=0.1, step=6.0, n_steps=40):
    """Side speeds following 6-s constant commands through a first-order lag ``tau`` (s),
    sampled at 20 Hz with 0.005 m/s noise; the body twist that of an ideal drive of track
    0.6 m, ``delay`` s behind the wheels, with 0.01 noise."""
    rng = np.random.default_rng(seed)
    cmd = rng.uniform(-1.0, 1.0, (n_steps, 2))
    t = np.arange(0.0, n_steps * step, 0.05)

    def wheels(tt):
        # exact response of the lag to the step at each change (the previous command's
        # speed decays as exp(-(t - t_change) / tau))
        j = np.minimum((tt // step).astype(int), n_steps - 1)
        prev = np.where(j[:, None] > 0, cmd[np.maximum(j - 1, 0)], 0.0)
        a = np.exp(-(tt - j * step) / tau)[:, None]
        return cmd[j] + (prev - cmd[j]) * a

    w = wheels(t)
    wd = wheels(np.maximum(t - delay, 0.0))
    noise = rng.normal(0.0, 1.0, (5, t.size))
    vl, vr = w[:, 0] + 0.005 * noise[0], w[:, 1] + 0.005 * noise[1]
    vx = 0.5 * (wd[:, 0] + wd[:, 1]) + 0.01 * noise[2]
    yaw = (wd[:, 1] - wd[:, 0]) / 0.6 + 0.01 * noise[3]
    return t, vl, vr, vx, 0.01 * noise[4], yaw, cmd, step


def test_trimmed_windows_hold_neither_transient_tail_nor_next_command():
    t, vl, vr, vx, vy, yaw, cmd, step = _lagged_log()
    tau = 0.15
    jump = np.abs(np.diff(np.vstack([np.zeros((1, 2)), cmd]), axis=0)).max(axis=1)  # m/s
    for trim in (True, False):
        w = detect_steady_windows(t, vl, vr, vx, vy, yaw, edge_trim=trim)
        j = np.floor(w.t_start / step).astype(int)
        since = w.t_start - j * step                                # s after the change
        # reference: what is left of a step of the lag (first order) is the step times
        # exp(-t / tau), in m/s; 0.01 m/s is twice the wheel-speed noise
        tail = jump[j] * np.exp(-since / tau)
        # a window holds no change of command larger than twice the detector's 0.05 m/s
        # threshold (smaller ones it cannot see)
        inside = [np.flatnonzero((np.arange(1, len(cmd)) * step > a) &
                                 (np.arange(1, len(cmd)) * step < b)) + 1
                  for a, b in zip(w.t_start, w.t_end)]
        straddle = np.array([bool(np.any(jump[i] > 0.1)) for i in inside])
        if trim:
            assert len(w) >= 30
            assert tail.mean() < 0.01 and tail.max() < 0.05, tail    # m/s
            assert not straddle.any()
            trimmed = tail.mean()
        else:
            # the old windows, the regression this guards against: the lag's tail several
            # times larger, and windows across the next command
            assert tail.mean() > 4 * trimmed and straddle.sum() >= 5


def test_edge_trim_keeps_the_window_means_of_a_constant_command():
    # no transient at all (one command): trimming leaves the mean unchanged within noise
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 20.0, 0.05)
    vl = 0.4 + 0.005 * rng.standard_normal(t.size)
    vr = 0.6 + 0.005 * rng.standard_normal(t.size)
    z = 0.01 * rng.standard_normal(t.size)
    w = detect_steady_windows(t, vl, vr, 0.5 + z, z, 1 / 3 + z)
    assert len(w) == 1
    # reference: the means of 0.4 and 0.6 m/s with 0.005 noise over >= 200 samples
    assert abs(w.v_left[0] - 0.4) < 0.002 and abs(w.v_right[0] - 0.6) < 0.002
    assert w.t_end[0] - w.t_start[0] > 0.9 * 20.0 - math.ulp(1.0)
