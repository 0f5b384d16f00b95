"""Twist covariance from a fit's residuals (skidsteer.calibration.covariance), its export,
and predict's departure judgement (skidsteer.calibration.departure), on the DRIVE sets."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from skidsteer.calibration.calibrate import calibrate
from skidsteer.calibration.covariance import (TwistCovariance, coverage,
                                              robot_localization_yaml, twist_covariance)
from skidsteer.calibration.departure import judge_departure
from skidsteer.calibration.fits import fit_equivalent
from skidsteer.calibration.logs import load_steady_csv

DATA = Path(__file__).parent / "data" / "drive"
SETS = ["husky_deflated_tile_2023_12_12_16h16_steady.csv",
        "warthog_asphalt_2024_8_7_11h30s30_steady.csv",
        "warthog_sand_2024_9_25_14h32s32_steady.csv"]


def _halves(name):
    w = load_steady_csv(DATA / name).moving()       # *_pose columns (README: unbiased)
    n = len(w)
    i = np.arange(n)
    return w.subset(i < n // 2), w.subset(i >= n // 2)


def test_held_out_coverage_is_near_68_percent():
    # fit + covariance on one time half, coverage on the other, both ways (issue 20's goal:
    # 60-75 % at 1 sigma on held-out data)
    per_set = []
    for name in SETS:
        a, b = _halves(name)
        c = []
        for fit_on, test_on in ((a, b), (b, a)):
            fit = fit_equivalent(fit_on)
            cov = twist_covariance(fit_on, fit)
            got = coverage(test_on, fit.predict, cov)
            c += [got["v_x"], got["v_y"], got["yaw_rate"]]
        per_set.append(np.mean(c))
        assert 0.55 <= per_set[-1] <= 0.80, (name, c)
    assert 0.60 <= np.mean(per_set) <= 0.75, per_set


def test_covariance_round_trip_and_ros2_export(tmp_path):
    from skidsteer.export.ros2 import ros2_control_params

    w = load_steady_csv(DATA / SETS[0])
    rep = calibrate(w, track=0.555, models=("equivalent",))
    cov = rep.covariance()
    back = TwistCovariance.from_dict(cov.to_dict())
    np.testing.assert_allclose(back.sigma, cov.sigma)
    path = tmp_path / "fit.json"
    rep.save(path)
    p = ros2_control_params(fit=path, wheel_radius=0.161827)
    params = p["diff_drive_controller"]["ros__parameters"]
    tw = params["twist_covariance_diagonal"]
    assert len(tw) == 6 and len(params["pose_covariance_diagonal"]) == 6
    # the yaw-rate variance is the square of the overall robust residual sigma
    assert tw[5] == pytest.approx(cov.overall[2] ** 2)
    assert tw[2] == tw[3] == tw[4] == 1e6


def test_gyro_only_fit_exports_no_made_up_v_x_variance():
    from skidsteer.calibration.logs import load_gyro_csv
    from skidsteer.calibration.gyro import gyro_windows

    w = gyro_windows(load_gyro_csv(DATA / "borealtc_asphalt_00_wheels.csv"))
    rep = calibrate(w, track=0.555, models=("equivalent",))
    d = rep.covariance().ros2_diagonals()["twist_covariance_diagonal"]
    assert d[0] == d[1] == 1e6 and 0 < d[5] < 0.01     # v_x, v_y unmeasured


def test_robot_localization_snippet():
    from ruamel.yaml import YAML

    w = load_steady_csv(DATA / SETS[0])
    fit = fit_equivalent(w)
    text = robot_localization_yaml(twist_covariance(w, fit))
    doc = YAML(typ="safe").load(text)["ekf_filter_node"]["ros__parameters"]
    assert doc["two_d_mode"] is True and len(doc["odom0_config"]) == 15
    # vx, vy, vyaw from the odometry; vyaw from the gyro (REP 103 order of the 15 entries)
    assert [i for i, x in enumerate(doc["odom0_config"]) if x] == [6, 7, 11]
    assert [i for i, x in enumerate(doc["imu0_config"]) if x] == [11]


def test_departure_names_what_moved():
    # a Warthog asphalt fit judged on Warthog sand: b_eq +10 %, forward gain -7 % (DRIVE
    # sets, pose columns); the side slip's 1-sigma is 1.9 times the fit's, under VY_RATIO
    asphalt = load_steady_csv(DATA / SETS[1])
    sand = load_steady_csv(DATA / SETS[2])
    rep = calibrate(asphalt, track=1.13642, models=("equivalent",))
    doc = rep.to_dict("equivalent")
    dep = judge_departure(doc, doc, sand)
    assert dep.changes["b_eq"]["moved"] and dep.changes["forward_gain"]["moved"]
    assert not dep.changes["v_y"]["moved"] and 1.5 < dep.changes["v_y"]["rms"] / \
        dep.changes["v_y"]["fit_sigma"] < 2.0
    assert len(dep.warnings) == 2 and "v_x (forward gain) moved" in dep.warnings[1]
    assert "yaw rate (b_eq, chi) moved" in dep.warnings[0]
    same = judge_departure(doc, doc, asphalt)
    assert not same.warnings
    assert 0.5 < same.coverage["yaw_rate"] < 0.85
