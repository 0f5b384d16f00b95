"""Sanity checks (skidsteer.calibration.checks): data that cannot be right are refused with
one line naming the likely cause, exit status 2; and the one rule for a parameter at a bound."""

import numpy as np
import pytest

from skidsteer.base.errors import InputError
from skidsteer.calibration.calibrate import calibrate
from skidsteer.calibration.checks import check_windows_sane, robust_slopes
from skidsteer.calibration.dynamic import fit_dynamic
from skidsteer.calibration.windows import SteadyWindows
from skidsteer.solve.steady import solve_steady_state

TRACK = 0.5        # U.T.A.R. (MODEL.md, "The reference robot")


def equivalent_windows(seed=0, n=120, b_eq=0.8, gain=1.0):
    """Windows of an equivalent drive (eq. 3.2) with noise and 5 % gross outliers."""
    rng = np.random.default_rng(seed)
    vl, vr = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    vx = gain * (vl + vr) / 2 + rng.normal(0, 0.01, n)
    r = (vr - vl) / b_eq + rng.normal(0, 0.02, n)
    bad = rng.random(n) < 0.05
    r[bad] += 1.0
    return SteadyWindows(vl, vr, vx, rng.normal(0, 0.01, n), r, source="synthetic")


def test_good_data_pass_and_slopes_are_robust():
    w = equivalent_windows()
    k, g = robust_slopes(w)
    # truth: k = 1/b_eq = 1.25 1/m, gain 1 (the 5 % outliers do not move a weighted median)
    assert k == pytest.approx(1.25, rel=0.02) and g == pytest.approx(1.0, abs=0.02)
    assert check_windows_sane(w, TRACK)["chi"] == pytest.approx(1.6, rel=0.02)


@pytest.mark.parametrize("change, cause", [
    # one side's joints reversed: v_left -> -v_left, forward motion reads as turning
    (lambda w: SteadyWindows(-w.v_left, w.v_right, w.v_x, w.v_y, w.yaw_rate),
     "one side's wheel joints reversed"),
    # sides swapped: the yaw rate turns against the side-speed difference
    (lambda w: SteadyWindows(w.v_right, w.v_left, w.v_x, w.v_y, w.yaw_rate), "swapped"),
    # both sides reversed: v_x runs against the side speeds
    (lambda w: SteadyWindows(-w.v_left, -w.v_right, w.v_x, w.v_y, w.yaw_rate),
     "both sides' wheel joints reversed"),
    # wheel radius 4 times too small: side speeds / 4, forward gain 4
    (lambda w: SteadyWindows(w.v_left / 4, w.v_right / 4, w.v_x, w.v_y, w.yaw_rate),
     "wrong wheel radius"),
    # one wheel of two on the left reversed: the left side's mean speed cancels
    (lambda w: SteadyWindows(0.01 * w.v_left, w.v_right, w.v_x, w.v_y, w.yaw_rate),
     "reversed wheel joint on the left side"),
])
def test_wrong_data_are_refused_with_the_likely_cause(change, cause):
    w = change(equivalent_windows())
    with pytest.raises(InputError, match=cause):
        check_windows_sane(w, TRACK)
    with pytest.raises(InputError, match=cause):
        calibrate(w, track=TRACK, models=("equivalent",))


def test_effective_track_outside_the_plausible_range():
    # chi = 0.4 / 0.5 = 0.8 is plausible; the same data with a track 5 times too large is not
    w = equivalent_windows(b_eq=0.4)
    check_windows_sane(w, TRACK)
    with pytest.raises(InputError, match="wrong track"):
        check_windows_sane(w, 2.5)


def test_low_friction_is_not_refused():
    # forward gain 0.56 (Warthog on ice, issue 14) is a finding, for the adequacy check
    check_windows_sane(equivalent_windows(gain=0.56), TRACK)


def test_cli_refuses_reversed_data_with_one_line(run_cli, tmp_path):
    w = equivalent_windows()
    csv = tmp_path / "w.csv"
    SteadyWindows(-w.v_left, w.v_right, w.v_x, w.v_y, w.yaw_rate).to_csv(csv)
    status, out, err = run_cli("calibrate", csv, "--track", "0.5", "--model", "equivalent")
    assert status == 2 and out == "" and err.count("\n") == 1
    assert err.startswith("skidsteer: error:") and "reversed" in err
    status, _, err = run_cli("calibrate", csv, "--track", "0.5", "--no-check",
                             "--model", "equivalent")
    assert status == 0, err


def test_bag_with_a_reversed_joint_is_refused(run_cli, tmp_path):
    pytest.importorskip("rosbags")
    from skidsteer.kinematic.models import simulate_model
    from skidsteer.model.inputs import Schedule
    from test_bags import TIMES, V1, V2, write_bag

    tr = simulate_model("husky", Schedule(TIMES, V1, V2), 15.0, sample_dt=0.02)
    # rear_left_wheel_joint recorded with the wrong sign: the left side's mean reads ~0
    bag = write_bag(tmp_path / "rev", tr, signs=[1, -1, 1, 1])
    status, _, err = run_cli("calibrate", bag, "--robot", "husky", "--model", "equivalent",
                             "--settle", "1")
    assert status == 2 and err.count("\n") == 1
    assert "left side reads almost no speed" in err and "reversed wheel joint" in err
    # the same bag with the joint negated as the message says is accepted
    out = tmp_path / "fit.json"
    status, _, err = run_cli("calibrate", bag, "--robot", "husky", "--model", "equivalent",
                             "--settle", "1", "--left-joints",
                             "front_left_wheel_joint,-rear_left_wheel_joint", "-o", out)
    assert status == 0, err
    # the fit JSON keeps how the bag was read: joints (with the sign), radius, format
    import json

    d = json.loads(out.read_text())
    assert d["data"]["left_joints"] == ["front_left_wheel_joint", "-rear_left_wheel_joint"]
    assert d["data"]["format"] == "rosbag2" and d["wheel_radius"] == 0.1651   # Husky preset
    assert len(d["data"]["sha256"]) == 64



# ----- one rule for a parameter at a bound ---------------------------------------------
def test_parameter_at_a_bound_is_held_there_without_uncertainty(utar):
    # steady states of a robot with mu0 = 3, beyond the search bound 2: the fit runs to the
    # bound, the data bound friction from one side only; it is held at 2
    # (doc/calibration.md), also when it is the last free parameter, and never reported as
    # fitted with a sigma
    truth = utar.replace(friction=3.0)
    rng = np.random.default_rng(4)
    vl, vr = rng.uniform(-1.5, 1.5, 80), rng.uniform(-1.5, 1.5, 80)
    st = solve_steady_state(truth, vl, vr).check()
    w = SteadyWindows(vl, vr, st.V_F + rng.normal(0, 0.01, 80), st.V_S + rng.normal(0, 0.01, 80),
                      st.yaw_rate + rng.normal(0, 0.02, 80))
    for free in (("friction",), ("cog_position", "friction")):
        f = fit_dynamic(w, utar, free=free)
        assert "friction" not in f.uncertainty, free
        assert f.fixed["friction"] == pytest.approx(2.0) and f.parameters["friction"] == \
            pytest.approx(2.0)
        assert f.at_bound["friction"]["bound"] == "upper"
        assert "upper bound" in f.reasons["friction"]
    assert abs(f.parameters["cog_position"] - 0.54) < 3 * f.uncertainty["cog_position"]
