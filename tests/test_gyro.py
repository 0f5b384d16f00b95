"""Gyro-only calibration (skidsteer.calibration.gyro): real DRIVE and BorealTC logs and
simulated protocol runs of the dynamic model."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from skidsteer.base.errors import InputError
from skidsteer.calibration.calibrate import calibrate
from skidsteer.calibration.fits import fit_equivalent
from skidsteer.calibration.gyro import (DEG_PER_RAD, GainSource, GyroLog, check_gyro_log,
                                        gyro_windows, sign_and_offset, standstill_bias)
from skidsteer.calibration.logs import load_gyro_csv, load_log, load_steady_csv

DATA = Path(__file__).parent / "data" / "drive"
#: DRIVE window tables with both a gyro and the lidar pose (tests/data/drive/README.md):
#: (file, URDF track m)
DRIVE_SETS = [("warthog_asphalt_2024_8_7_11h30s30_steady.csv", 1.13642),
              ("warthog_sand_2024_9_25_14h32s32_steady.csv", 1.13642),
              ("husky_deflated_tile_2023_12_12_16h16_steady.csv", 0.555)]


@pytest.mark.parametrize("name,track", DRIVE_SETS, ids=[s[0][:14] for s in DRIVE_SETS])
def test_gyro_b_eq_within_2_percent_of_lidar(name, track):
    # issue 20's goal: gyro-only b_eq within 2 % of the fit on the pose-differentiated lidar
    # yaw rate (yaw_rate_pose; the data sets' own window means are biased high)
    gyro = calibrate(load_steady_csv(DATA / name, yaw_source="imu"), track=track,
                     models=("equivalent",))
    lidar = calibrate(load_steady_csv(DATA / name, yaw_source="pose"), track=track,
                      models=("equivalent",))
    bg = gyro.fits["equivalent"].parameters["b_eq"]
    bl = lidar.fits["equivalent"].parameters["b_eq"]
    assert abs(bg / bl - 1) < 0.02, (bg, bl)
    assert gyro.windows.gyro.sign == 1        # the README's imu_sign is +1
    assert lidar.windows.info["columns"] == ["v_x_pose", "v_y_pose", "yaw_rate_pose"]


def test_window_gyro_sign_is_detected_and_reversed(tmp_path):
    # a gyro mounted upside down reads -r: the sign is found and the same b_eq results
    src = (DATA / DRIVE_SETS[2][0]).read_text().splitlines()
    head = src[0].split(",")
    j = head.index("yaw_rate_imu")
    rows = []
    for line in src[1:]:
        c = line.split(",")
        c[j] = repr(-float(c[j]))
        rows.append(",".join(c))
    p = tmp_path / "flipped.csv"
    p.write_text("\n".join([src[0]] + rows) + "\n")
    a = load_steady_csv(DATA / DRIVE_SETS[2][0], yaw_source="imu")
    b = load_steady_csv(p, yaw_source="imu")
    assert b.gyro.sign == -1
    np.testing.assert_allclose(b.yaw_rate, a.yaw_rate, rtol=0, atol=1e-12)


def _borealtc(terrain):
    return load_gyro_csv(DATA / f"borealtc_{terrain}_wheels.csv")


@pytest.mark.parametrize("terrain", ["asphalt_00", "ice_02"])
def test_borealtc_sign_offset_and_b_eq(terrain):
    log = _borealtc(terrain)               # x_imu.csv found beside x_wheels.csv
    assert log.info["imu_file"].endswith(f"borealtc_{terrain}_imu.csv")
    sign, offset, corr = sign_and_offset(log)
    # BorealTC's wz is counter-clockwise positive (REP 103): correlation with v_r - v_l > 0
    assert sign == 1 and corr > 0.9
    assert -0.3 < offset < 0.4             # a fraction of the 0.154-s encoder interval
    w = gyro_windows(log, track=0.555)
    assert w.gyro.forward_gain is GainSource.HELD
    rep = calibrate(w, track=0.555, models=("equivalent",))
    eq = rep.fits["equivalent"]
    assert "forward_gain" in eq.fixed and "forward_gain" not in eq.uncertainty
    # a Husky's equivalent track on hard ground: chi 1.4-1.6 (DRIVE Husky sets: b_eq
    # 0.8-1.0 m over track 0.555 m; BorealTC per-sample fit 0.84 m)
    assert 1.3 < eq.parameters["chi"] < 1.7
    assert "HELD AT 1" in rep.text()
    # the fit JSON's gyro record (GyroInfo.to_dict): what the stream gave, None left out
    rec = rep.to_dict("equivalent")["gyro"]
    assert rec["forward_gain"] == "held at 1" and type(rec["forward_gain"]) is str
    assert rec["sign"] == rec["sign_detected"] == 1 and rec["offset_s"] == offset
    assert not {"distance_m", "standstill_windows", "offset_note"} & set(rec)


def test_simulated_protocol_recovers_sign_bias_offset_and_b_eq():
    from skidsteer.calibration.protocol import make_protocol, simulate_protocol

    p = make_protocol("husky", duration=90)
    log = simulate_protocol("husky", p, seed=4, gyro_bias=0.01, gyro_sign=-1,
                            gyro_delay=0.03)
    sign, offset, _ = sign_and_offset(log)
    assert sign == -1
    # the delay 0.03 s plus the body's response to the wheels (motor lag 0.15 s in both)
    assert 0.03 <= offset <= 0.12
    bias, se, seconds = standstill_bias(log, offset)
    assert seconds > 5
    assert abs(bias - (-0.01)) < 4 * se + 1e-4            # raw gyro = -(r + 0.01)
    w = gyro_windows(log)
    rep = calibrate(w, "husky", models=("equivalent",))
    # the truth: the equivalent track of the dynamic model's steady states at these
    # side speeds (eq. 3.2 over the prediction from dimensions)
    b_true = rep.predicted_b_eq()
    assert abs(rep.fits["equivalent"].parameters["b_eq"] / b_true - 1) < 0.02


def test_bag_of_joint_states_and_imu(tmp_path):
    from skidsteer.calibration.protocol import make_protocol, simulate_protocol, \
        write_recording_bag

    p = make_protocol("husky", duration=60)
    log = simulate_protocol("husky", p, seed=2, gyro_sign=-1)
    bag = tmp_path / "rec"
    write_recording_bag(log, bag, wheel_radius=0.1651)
    w = load_log(bag, wheel_radius=0.1651, left_joints="left_wheel_joint",
                 right_joints="right_wheel_joint")         # no pose: the gyro is used
    direct = gyro_windows(log)
    assert w.gyro.sign == -1 and w.info["imu_topic"] == "/imu/data"
    b_bag = fit_equivalent(w).parameters["b_eq"]
    b_direct = fit_equivalent(direct).parameters["b_eq"]
    assert abs(b_bag / b_direct - 1) < 1e-3


def _log(**kw):
    t = np.arange(0, 20, 0.02)
    dv = np.where((t // 2) % 2 == 0, 0.4, -0.4)
    d = dict(t_wheel=t, v_left=0.5 - dv / 2, v_right=0.5 + dv / 2, t_gyro=t, gyro_z=dv / 0.8)
    d.update(kw)
    return GyroLog(**d)


def test_bad_gyro_logs_are_refused():
    good = _log()
    check_gyro_log(good, 0.55)
    with pytest.raises(InputError, match="more than 50 rad/s"):
        check_gyro_log(_log(gyro_z=good.gyro_z * 180))
    # deg/s of a slow turn stays below 50 but is 57.3 times the expected gain
    with pytest.raises(InputError, match="57.3"):
        check_gyro_log(_log(gyro_z=good.gyro_z * DEG_PER_RAD * 0.5), 0.55)
    with pytest.raises(InputError, match="span"):
        check_gyro_log(_log(t_gyro=good.t_gyro * 10))
    t = good.t_wheel.copy()
    t[500:] -= 3.0
    with pytest.raises(InputError, match="clock jumps back"):
        check_gyro_log(_log(t_wheel=t))
    t = good.t_gyro.copy()
    t[500:] += 30.0
    with pytest.raises(InputError, match="clock jumps forward"):
        check_gyro_log(_log(t_gyro=t))


def test_distance_gives_the_forward_gain():
    log = _log()
    w = gyro_windows(log, distance=0.9 * 0.5 * 20.0 * (1 - 1e-3))
    g = w.gyro.distance_gain
    # integral of (v_l + v_r)/2 = 0.5 m/s over 19.98 s; 0.9 of it measured
    assert abs(g - 0.9 * 20.0 * (1 - 1e-3) / 19.98) < 1e-9
    rep = calibrate(w, track=0.55, models=("equivalent",))
    assert rep.fits["equivalent"].parameters["forward_gain"] == pytest.approx(g)


def test_pose_lag_behind_the_gyro_is_reported():
    # a lidar that lags (issue 20: 0.18-0.65 s in the DRIVE runs): 0.4 s here
    import dataclasses

    from skidsteer.calibration.protocol import make_protocol, simulate_protocol

    log = simulate_protocol("husky", make_protocol("husky", duration=60), seed=1)
    tr = log.info["truth"]
    tp = np.arange(0.0, tr["t"][-1], 0.1)                      # 10-Hz pose
    lagged = dataclasses.replace(
        log, t_pose=tp, v_x_pose=np.interp(tp - 0.4, tr["t"], tr["V_F"]),
        v_y_pose=0 * tp, yaw_rate_pose=np.interp(tp - 0.4, tr["t"], tr["yaw_rate"]))
    w = gyro_windows(lagged)
    assert w.gyro.forward_gain is GainSource.POSE
    assert abs(w.gyro.pose_lag_s - 0.4) < 0.03
