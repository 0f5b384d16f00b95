"""The calibration protocol (skidsteer.calibration.protocol): limits, CSV, the Twist bag,
and calibrating a simulated recording of it."""

from __future__ import annotations

import numpy as np
import pytest

from skidsteer.base.errors import InputError
from skidsteer.calibration.protocol import PRESET_SPEED_LIMITS, make_protocol


def test_sweep_within_limits_and_about_three_minutes():
    p = make_protocol("husky")
    assert p.total == pytest.approx(180.0)
    assert np.all(p.duration[(p.v_left != 0) | (p.v_right != 0)] == 6.0)   # DRIVE's steps
    lim = PRESET_SPEED_LIMITS["husky"]                  # Clearpath: 1.0 m/s
    assert np.max(np.abs(np.r_[p.v_left, p.v_right])) <= lim + 1e-12
    # eq. 1.1 with the robot's track: v = (v_l + v_r)/2, omega = (v_r - v_l)/b
    np.testing.assert_allclose(p.v, (p.v_left + p.v_right) / 2)
    np.testing.assert_allclose(p.omega, (p.v_right - p.v_left) / p.track)
    # standstills at the start, middle and end for the gyro bias
    rest = (p.v_left == 0) & (p.v_right == 0)
    assert rest[0] and rest[-1] and rest.sum() == 3
    # both turning directions, spins and straight runs inside the first 30 s of motion
    first = (p.t_start < 36.0) & ~rest
    dv = (p.v_right - p.v_left)[first]
    assert (dv > 0).any() and (dv < 0).any() and (dv == 0).any()
    spins = np.isclose(p.v_left, -p.v_right) & ~rest
    assert spins.any()


def test_limits_are_refused():
    with pytest.raises(InputError, match="beyond the robot's limit"):
        make_protocol("husky", v_max=1.5)
    with pytest.raises(InputError, match="step"):
        make_protocol("husky", step=1.0)
    with pytest.raises(InputError, match="duration"):
        make_protocol("husky", duration=10.0)


def test_csv_and_twist_bag(tmp_path):
    from rosbags.highlevel import AnyReader

    p = make_protocol("husky", duration=60)
    p.save_csv(tmp_path / "p.csv")
    rows = [ln for ln in (tmp_path / "p.csv").read_text().splitlines()
            if not ln.startswith("#")]
    assert rows[0] == "t_start,duration,v_x,omega,v_left,v_right" and len(rows) == len(p.v) + 1
    p.save_bag(tmp_path / "bag", rate=10.0)
    with AnyReader([tmp_path / "bag"]) as r:
        (con,) = r.connections
        assert con.topic == "/cmd_vel" and con.msgtype == "geometry_msgs/msg/Twist"
        msgs = [(t, r.deserialize(raw, con.msgtype)) for con, t, raw in r.messages()]
    assert len(msgs) == int(p.total * 10) + 1
    t, m = msgs[125]                                         # 12.5 s: the third step
    k = np.searchsorted(p.t_start, 12.5, side="right") - 1
    assert t == 12_500_000_000 and m.linear.x == pytest.approx(p.v[k])
    assert m.angular.z == pytest.approx(p.omega[k])
    assert msgs[-1][1].linear.x == 0.0                       # ends stopped
    with pytest.raises(InputError, match="exists"):
        p.save_bag(tmp_path / "bag")


def test_cli_writes_csv(run_cli, tmp_path):
    status, out, err = run_cli("protocol", "--robot", "husky", "--csv", tmp_path / "p.csv")
    assert status == 0 and (tmp_path / "p.csv").is_file()
    assert "ros2 bag record /joint_states /imu/data" in err
