"""Issue 19: the first 2-s window after a command change turns less than the second; the
robot's own lag (gyro) and the localisation's lag (lidar) identified separately
(calibration/prediction.py, doc/fidelity.md "First-window deficit")."""

import numpy as np
import pytest

from skidsteer.calibration.prediction import (CommandSteps, command_steps,
                                              first_window_deficit, first_window_lags,
                                              step_fraction)
from skidsteer.model.inputs import lagged_window_mean


def test_step_fraction_closed_forms():
    # mean estimator: the fraction of lagged_window_mean (model/inputs.py):
    # v = v_cmd - (v_cmd - v_prev) F  with v_prev = 1, v_cmd = 0
    for tau, d in ((0.4, 0.0), (0.9, 0.3), (1e-9, 0.5)):
        assert step_fraction(tau, d) == pytest.approx(lagged_window_mean(1.0, 0.0, 2.0, tau, d),
                                                      abs=1e-6)
    # pose-slope estimator, pure delay d: int_0^d 6 s (T - s) / T^3 ds = 3 x^2 - 2 x^3, x = d/T
    for d in (0.2, 0.65, 1.4):
        x = d / 2.0
        assert step_fraction(0.0, d, estimator="slope") == pytest.approx(3 * x**2 - 2 * x**3,
                                                                         abs=1e-6)
    # window 2 of a first-order lag without delay: mean of exp(-t/tau) over [2, 4] s
    tau = 0.8
    assert step_fraction(tau, 0.0, offset=2.0) == pytest.approx(
        tau * (np.exp(-2 / tau) - np.exp(-4 / tau)) / 2.0, rel=1e-6)


def _simulated_steps(tau, delay, seed):
    """Yaw rates of a robot with a first-order lag tau (s) over random 6-s command steps:
    the gyro's window means (no delay) and the lidar's least-squares slopes of the yaw
    angle sampled at 10 Hz and reported delay s late, windows of 2 s."""
    rng = np.random.default_rng(seed)
    levels = rng.uniform(-1.5, 1.5, 80)
    dt = 0.001
    t = np.arange(0, 6.0 * levels.size, dt)
    cmd = levels[np.minimum((t // 6.0).astype(int), levels.size - 1)]
    y = np.empty_like(t)
    y[0] = cmd[0]
    a = np.exp(-dt / tau)
    for i in range(1, t.size):                  # exact first-order step response per sample
        y[i] = cmd[i] + (y[i - 1] - cmd[i]) * a
    angle = np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * dt)])
    seen = np.interp(t - delay, t, angle)         # the lidar's yaw angle, delay s late

    def window(k, j):                            # window j (0..2) of step k
        lo = int(round((6.0 * k + 2.0 * j) / dt))
        hi = int(round((6.0 * k + 2.0 * (j + 1)) / dt))
        g = y[lo:hi].mean()
        s = np.arange(lo, hi, 100)               # 10 Hz poses
        lid = np.polyfit(t[s], seen[s], 1)[0]
        return g, lid

    rows_g, rows_l = [], []
    for k in range(1, levels.size):
        w = [window(k - 1, 2), window(k, 0), window(k, 1)]
        rows_g.append([x[0] for x in w])
        rows_l.append([x[1] for x in w])
    return CommandSteps("simulated", np.array(rows_l), np.array(rows_g), None)


def test_lags_identified_separately_on_a_simulated_robot():
    # a robot with tau = 0.6 s and a localisation 0.3 s late (seeded): the gyro gives the
    # robot's lag, the lidar against it the delay; both recovered, deficits reproduced
    st = _simulated_steps(0.6, 0.3, seed=19)
    r = first_window_lags(st)
    assert r.tau_ok and r.delay_ok
    assert r.tau == pytest.approx(0.6, abs=0.03)
    assert r.delay == pytest.approx(0.3, abs=0.05)
    assert r.delay_reversing == pytest.approx(0.3, abs=0.05)
    for c in ("gyro", "lidar"):
        assert abs(r.predicted[c] - r.measured[c]) < 0.5


def test_husky_lags_predict_the_wet_grass_run():
    # DRIVE husky_deflated_tile_all (gyro and lidar, ICP at 10 Hz): the lidar's first-window
    # deficit is the gyro's (no visible localisation lag; doc/fidelity.md: 8.0 % against
    # 8.7 %), the robot's lag is about half a second; carried to the same robot's wet-grass
    # run (husky_wetgrass_all, no gyro, nothing identified on it) it predicts that run's
    # lidar deficit within the 3 points
    tile = first_window_lags(command_steps("husky_deflated_tile_all"))
    assert abs(tile.measured["lidar"] - tile.measured["gyro"]) < 1.0
    assert tile.tau_ok and 0.3 < tile.tau < 0.6 and tile.delay < 0.2
    grass = first_window_lags(command_steps("husky_wetgrass_all"), tau=tile.tau,
                              delay=tile.delay)
    assert grass.n_same >= 15
    assert abs(grass.predicted["lidar"] - grass.measured["lidar"]) < 3.0


def test_warthog_lidar_deficit_is_more_than_a_delay():
    # DRIVE warthog_asphalt_all, warthog_sand_all (ICP at 5 Hz): on the changes that reverse
    # the turn the lidar lags the gyro by about half a second (issue 19: 0.18-0.65 s), but on
    # the same-sign changes its first-window deficit (20-22 %) is 3-4 times the gyro's
    # (6-7 %), more than any delay up to 1.9 s makes of the robot's lag
    for name in ("warthog_asphalt_all", "warthog_sand_all"):
        st = command_steps(name)
        r = first_window_lags(st)
        assert 0.3 < r.delay_reversing < 0.8
        assert r.measured["lidar"] > 2.5 * r.measured["gyro"] > 0
        assert not r.delay_ok and r.predicted["lidar"] < r.measured["lidar"] - 3.0
        # window 1 holds fewer lidar poses than window 2 (the localisation drops scans)
        assert st.n_icp[:, 1].mean() < st.n_icp[:, 2].mean() - 1.0


def test_deficit_definition():
    # 100 (1 - sum y1 sgn(y2) / sum |y2|): window 1 at half of window 2 is a 50 % deficit
    y = np.array([[0.2, 0.5, 1.0], [-0.1, -0.25, -0.5]])
    assert first_window_deficit(y) == pytest.approx(50.0)
