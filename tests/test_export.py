"""Export to ROS 2: diff_drive_controller YAML (parsed back) and the ICR JSON."""

import json

import numpy as np
import pytest

from skidsteer.kinematic.equivalent import equivalent_drive
from skidsteer.base.errors import InputError
from skidsteer.export.icr import icr_model
from skidsteer.export.ros2 import drive_mapping, ros2_control_params, ros2_control_yaml, to_yaml
from skidsteer.solve.steady import solve_steady_state


@pytest.fixture
def yaml():
    """PyYAML, a second YAML implementation to parse the written files back with (the
    export writes with ruamel.yaml); only the tests that parse need it."""
    return pytest.importorskip("yaml")


def direct_chi(robot, spin_speed=0.25):
    """chi = b_eq / b at spin in place from a direct steady solve: b_eq = (v2 - v1) / phi'
    (eq. 3.2) with v1 = -v2 = -spin_speed (MODEL.md section 3), not equivalent_drive."""
    from skidsteer import Robot

    rob = Robot.load(robot)
    st = solve_steady_state(rob, -spin_speed, spin_speed)
    assert bool(st.converged)
    return float(2 * spin_speed / st.yaw_rate) / rob.track


def _controller(doc, name="diff_drive_controller"):
    assert list(doc[name]) == ["ros__parameters"]
    return doc[name]["ros__parameters"]


def test_cli_husky_yaml_every_value(tmp_path, run_cli, yaml):
    out = tmp_path / "husky.yaml"
    status, _, err = run_cli("export", "ros2-control", "--robot", "husky", "-o", out)
    assert status == 0 and f"wrote {out}" in err
    doc = yaml.safe_load(out.read_text())
    assert list(doc) == ["diff_drive_controller"]
    p = _controller(doc)
    e = equivalent_drive("husky")                        # b_eq for the comment below
    chi = direct_chi("husky")                            # chi at spin in place (eq. 3.2)
    assert p["wheel_separation_multiplier"] == pytest.approx(chi, rel=1e-12)
    p = {**p, "wheel_separation_multiplier": chi}
    assert p == {
        "left_wheel_names": ["front_left_wheel_joint", "rear_left_wheel_joint"],
        "right_wheel_names": ["front_right_wheel_joint", "rear_right_wheel_joint"],
        "wheel_separation": 0.5708,                       # husky.urdf.xacro track
        "wheel_radius": 0.1651,                           # husky.urdf.xacro wheel_radius
        "wheel_separation_multiplier": chi,
        "left_wheel_radius_multiplier": 1.0,
        "right_wheel_radius_multiplier": 1.0,
        "publish_rate": 50.0,
        "odom_frame_id": "odom",
        "base_frame_id": "base_link",
        "open_loop": False,
        "enable_odom_tf": True,
    }
    assert isinstance(p["wheel_separation_multiplier"], float)
    # the physics' prediction for the Husky, recorded from equivalent_drive("husky"); the
    # vendor ships 1.875 (husky_control/config/control.yaml)
    assert p["wheel_separation_multiplier"] == pytest.approx(1.8046, abs=1e-4)
    text = out.read_text()
    assert "# controller type: diff_drive_controller/DiffDriveController" in text
    assert "b_eq = 1.0300 m" in text
    assert f"b_eq = {e.b_eq:.4f} m" in text


def test_options_names_radius_manager(run_cli, tmp_path, yaml):
    out = tmp_path / "c.yaml"
    status, _, _ = run_cli("export", "ros2-control", "--robot", "utar", "--wheel-radius", "0.12",
                           "--left-wheels", "wl", "--right-wheels", "wr1,wr2",
                           "--controller-name", "base_controller", "--publish-rate", "20",
                           "--base-frame", "base_footprint", "--odom-frame", "odom2",
                           "--with-manager", "-o", out)
    assert status == 0
    doc = yaml.safe_load(out.read_text())
    assert doc["controller_manager"] == {"ros__parameters": {
        "update_rate": 50, "base_controller": {"type": "diff_drive_controller/DiffDriveController"}}}
    p = _controller(doc, "base_controller")
    assert p["left_wheel_names"] == ["wl"] and p["right_wheel_names"] == ["wr1", "wr2"]
    assert p["wheel_radius"] == 0.12 and p["wheel_separation"] == 0.5      # U.T.A.R. track
    assert p["publish_rate"] == 20.0
    assert (p["base_frame_id"], p["odom_frame_id"]) == ("base_footprint", "odom2")
    assert p["wheel_separation_multiplier"] == pytest.approx(direct_chi("utar"), rel=1e-12)


@pytest.mark.parametrize("preset, radius, left0", [
    ("jackal", 0.098, "front_left_wheel_joint"),            # jackal.urdf.xacro
    ("warthog", 0.3, "front_left_wheel_joint"),             # w200.urdf.xacro
    ("pioneer3at", 0.1075, "p3at_front_left_wheel_joint"),  # pioneer3at.urdf.xacro
])
def test_every_preset_exports(preset, radius, left0):
    from skidsteer.model.robot import get_preset

    p = _controller(ros2_control_params(preset))
    assert p["wheel_radius"] == radius and p["left_wheel_names"][0] == left0
    assert p["wheel_separation"] == get_preset(preset).track
    assert p["wheel_separation_multiplier"] == pytest.approx(direct_chi(preset), rel=1e-12)


def _equivalent_fit(tmp_path, **params):
    doc = {"model": "equivalent", "parameters": params}
    path = tmp_path / "fit.json"
    path.write_text(json.dumps(doc))
    return path


def test_equivalent_fit_maps_exactly(tmp_path, run_cli, yaml):
    # fit: v_x = g (vl + vr)/2, yaw = (vr - vl)/b_eq. Controller: v_x = (gl vl + gr vr)/2,
    # yaw = (gr vr - gl vl)/(chi b) -> gl = gr = g, chi = g b_eq / b (export.py docstring)
    fit = _equivalent_fit(tmp_path, b_eq=1.76, forward_gain=1.02, track=1.136)
    out = tmp_path / "w.yaml"
    status, _, _ = run_cli("export", "ros2-control", "--fit", fit, "--wheel-radius", "0.3",
                           "-o", out)
    assert status == 0
    p = _controller(yaml.safe_load(out.read_text()))
    assert p["wheel_separation"] == 1.136
    assert p["wheel_separation_multiplier"] == pytest.approx(1.02 * 1.76 / 1.136, rel=1e-15)
    assert p["left_wheel_radius_multiplier"] == p["right_wheel_radius_multiplier"] == 1.02
    # the controller's odometry reproduces the fitted model at any side speeds
    rng = np.random.default_rng(0)
    vl, vr = rng.uniform(-1, 1, (2, 50))
    gl, gr = p["left_wheel_radius_multiplier"], p["right_wheel_radius_multiplier"]
    sep = p["wheel_separation"] * p["wheel_separation_multiplier"]
    np.testing.assert_allclose((gl * vl + gr * vr) / 2, 1.02 * (vl + vr) / 2, rtol=1e-14)
    np.testing.assert_allclose((gr * vr - gl * vl) / sep, (vr - vl) / 1.76, rtol=1e-14)


def test_minimal_fits_chi_or_b_eq_without_track(tmp_path):
    m = drive_mapping(fit={"parameters": {"chi": 1.5, "track": 0.4}})
    assert (m.wheel_separation, m.separation_multiplier) == (0.4, pytest.approx(1.5))
    m = drive_mapping(fit={"parameters": {"b_eq": 0.9}})
    assert (m.wheel_separation, m.separation_multiplier) == (0.9, 1.0)
    assert any("no track" in n for n in m.notes)
    with pytest.raises(InputError, match="needs parameters.b_eq"):
        drive_mapping(fit={"parameters": {"chi": 1.5}})


def test_icr_and_linear_fits(tmp_path):
    # icr: v_x = (yl vr - yr vl)/(yl - yr), yaw = (vr - vl)/(yl - yr)
    # -> gl = -2 yr/(yl - yr), gr = 2 yl/(yl - yr), S = yl - yr
    icr = {"model": "icr", "parameters": {"y_icr_left": 0.9, "y_icr_right": -0.8,
                                          "x_icr": 0.05, "track": 1.0}}
    m = drive_mapping(fit=icr)
    assert m.left_radius_multiplier == pytest.approx(1.6 / 1.7)
    assert m.right_radius_multiplier == pytest.approx(1.8 / 1.7)
    assert m.effective_separation == pytest.approx(1.7) and m.separation_multiplier == \
        pytest.approx(1.7)
    assert any("no lateral velocity" in n for n in m.notes)
    # linear: v_x = a vl + c vr, yaw = d vl + e vr -> gl = 2a, gr = 2c, S = 2(a + c)/(e - d)
    lin = {"model": "linear", "parameters": {"vx_left": 0.51, "vx_right": 0.49, "vy_left": 0.0,
                                             "vy_right": 0.0, "yaw_left": -0.6,
                                             "yaw_right": 0.5}, "track": 1.2}
    m = drive_mapping(fit=lin)
    assert (m.left_radius_multiplier, m.right_radius_multiplier) == \
        (pytest.approx(1.02), pytest.approx(0.98))
    assert m.effective_separation == pytest.approx(2.0 / 1.1)
    assert m.wheel_separation == 1.2
    # v_x is exact at any side speeds, the yaw rate at spin in place (vl, vr) = (-1, 1)
    for vl, vr in ((1.0, 1.0), (-1.0, 1.0), (0.3, -0.7)):
        assert (m.left_radius_multiplier * vl + m.right_radius_multiplier * vr) / 2 == \
            pytest.approx(0.51 * vl + 0.49 * vr)
    assert (m.right_radius_multiplier + m.left_radius_multiplier) / m.effective_separation == \
        pytest.approx(0.6 + 0.5)
    bad = {"model": "linear", "parameters": {**lin["parameters"], "yaw_right": -0.7}}
    with pytest.raises(InputError, match="does not describe a differential drive"):
        drive_mapping(fit=bad)


def test_multi_fit_document_and_dynamic_fit(tmp_path, run_cli):
    from skidsteer.model.robot import get_preset

    husky = get_preset("husky")
    doc = {"model": "all", "robot": husky.to_dict(), "track": husky.track, "fits": {
        "equivalent": {"model": "equivalent", "parameters": {"b_eq": 1.1, "forward_gain": 1.0}},
        "icr": {"model": "icr", "parameters": {"y_icr_left": 0.6, "y_icr_right": -0.6,
                                               "x_icr": 0.0}},
        "dynamic": {"model": "dynamic", "parameters": {"friction": 0.5}}}}
    path = tmp_path / "all.json"
    path.write_text(json.dumps(doc))
    p = _controller(ros2_control_params(fit=path))          # the equivalent fit first
    assert p["wheel_separation_multiplier"] == pytest.approx(1.1 / husky.track)
    assert p["wheel_radius"] == 0.1651          # the fit's robot is the Husky preset
    p = _controller(ros2_control_params(fit=path, model="icr"))
    assert p["wheel_separation_multiplier"] == pytest.approx(1.2 / husky.track)
    p = _controller(ros2_control_params(fit=path, model="dynamic"))
    assert p["wheel_separation_multiplier"] == pytest.approx(
        direct_chi(husky.replace(friction=0.5)), rel=1e-12)
    status, _, err = run_cli("export", "ros2-control", "--fit", path, "--model", "linear")
    assert status == 2 and "linear" in err and "fits: equivalent, icr, dynamic" in err
    j = icr_model(fit=path)                                  # the icr fit first
    assert j["parameters"]["y_icr_left"] == 0.6 and j["parameters"]["b_icr"] == 1.2
    assert j["parameters"]["alpha_left"] == pytest.approx(husky.track / 2 / 0.6)


def test_icr_json_from_physics(tmp_path, run_cli):
    out = tmp_path / "icr.json"
    status, _, _ = run_cli("export", "icr", "--robot", "husky", "-o", out)
    assert status == 0
    j = json.loads(out.read_text())
    e = equivalent_drive("husky")
    par = j["parameters"]
    # y_l - y_r = (v2 - v1)/phi' = b_eq at the same spin in place (module equivalent)
    assert par["b_icr"] == pytest.approx(e.b_eq, rel=1e-12)
    assert (par["y_icr_left"], par["y_icr_right"]) == (pytest.approx(e.icr_left),
                                                       pytest.approx(e.icr_right))
    assert par["alpha_left"] == pytest.approx(0.5708 / 2 / par["y_icr_left"])
    assert j["units"]["x_icr"] == "m" and "v_y" in j["equations"]
    lo, hi = j["range_over_map"]["y_icr_left"]
    assert lo <= par["y_icr_left"] <= hi
    # equivalent fit evaluated at spin in place: ICRs at +-b_eq/2, x 0
    k = icr_model(fit={"parameters": {"b_eq": 1.5, "forward_gain": 1.1}})["parameters"]
    assert (k["y_icr_left"], k["y_icr_right"], k["x_icr"]) == (pytest.approx(0.75),
                                                               pytest.approx(-0.75), 0.0)


def test_cli_errors(tmp_path, run_cli):
    for args, msg in [
        (("--robot", "husky", "--fit", "f.json"), "mutually exclusive"),
        ((), "give --robot ROBOT or --fit FIT.json"),
        (("--robot", "utar"), "wheel_radius: is needed: preset 'utar' has no wheel radius"),
        (("--robot", "huskyy"), "did you mean 'husky'"),
        (("--fit", tmp_path / "none.json", "--wheel-radius", "0.1"), "file not found"),
        (("--robot", "husky", "-o", tmp_path / "no" / "x.yaml"), "does not exist"),
        (("--robot", "husky", "--wheel-radius", "-1"), "wheel_radius: must be > 0"),
        (("--robot", "husky", "--left-wheels", "a", "--right-wheels", "a"), "shares joints"),
    ]:
        status, out, err = run_cli("export", "ros2-control", *args)
        assert status == 2 and msg in err and out == "", (args, err)
    (tmp_path / "bad.json").write_text("{not json")
    status, _, err = run_cli("export", "icr", "--fit", tmp_path / "bad.json")
    assert status == 2 and "is not a readable JSON file" in err
    (tmp_path / "nop.json").write_text('{"model": "equivalent"}')
    status, _, err = run_cli("export", "icr", "--fit", tmp_path / "nop.json")
    assert status == 2 and "no 'parameters' object" in err


def test_yaml_writer_types_parse_back(yaml):
    doc = {"a": {"ros__parameters": {"small": 1e-05, "big": 1e20, "int": 3, "neg": -0.5,
                                     "flag": False, "name": 'say "hi": yes', "xs": [1.0, 2.5],
                                     "names": ["a b", "c"]}}}
    text = to_yaml(doc, ["a comment"])
    assert text.startswith("# a comment\n")
    back = yaml.safe_load(text)
    assert back == doc
    assert isinstance(back["a"]["ros__parameters"]["small"], float)    # not the string '1e-05'
    with pytest.raises(InputError, match="non-finite"):
        to_yaml({"x": float("nan")})


def test_yaml_text_has_sources_and_notes():
    text = ros2_control_yaml(fit={"model": "icr", "parameters": {
        "y_icr_left": 0.9, "y_icr_right": -0.8, "x_icr": 0.05}}, wheel_radius=0.2)
    assert "# note: diff_drive_controller has no lateral velocity" in text
    assert "# effective separation S = wheel_separation * wheel_separation_multiplier = " \
        "1.7000 m" in text
    with pytest.raises(InputError, match="exactly one"):
        ros2_control_params()


def test_robot_file_wheels_reach_the_export(tmp_path):
    # issue 13: a robot file's own wheel_radius and joints are used, so no --wheel-radius
    # is needed for a robot that is not a preset
    from skidsteer import Robot
    from skidsteer.export.ros2 import ros2_control_params

    rob = Robot.preset("utar").replace(name="my rover", wheel_radius=0.12,
                                       left_joints=("l1", "l2"), right_joints=("r1", "r2"))
    path = tmp_path / "my.toml"
    path.write_text(rob.to_toml())
    p = ros2_control_params(path)["diff_drive_controller"]["ros__parameters"]
    assert p["wheel_radius"] == 0.12
    assert p["left_wheel_names"] == ["l1", "l2"] and p["right_wheel_names"] == ["r1", "r2"]


def test_fit_json_is_self_contained_for_export(tmp_path):
    # issue 14 item 6: the fit records the wheel radius and the joints of its log (a
    # negated joint with a leading '-'); export --fit needs nothing more
    import json

    from skidsteer.export.ros2 import ros2_control_params

    fit = {"model": "equivalent", "parameters": {"b_eq": 0.8, "forward_gain": 1.0},
           "track": 0.5, "wheel_radius": 0.165,
           "data": {"left_joints": ["-fl", "rl"], "right_joints": ["fr", "rr"]}}
    (tmp_path / "f.json").write_text(json.dumps(fit))
    p = ros2_control_params(fit=tmp_path / "f.json")["diff_drive_controller"]["ros__parameters"]
    assert p["wheel_radius"] == 0.165
    assert p["left_wheel_names"] == ["fl", "rl"] and p["right_wheel_names"] == ["fr", "rr"]
    assert p["wheel_separation_multiplier"] == pytest.approx(0.8 / 0.5)    # eq. 3.2, chi
    fit["wheel_radius"] = "0.165"                            # a string is not a number
    (tmp_path / "f.json").write_text(json.dumps(fit))
    with pytest.raises(InputError) as e:
        ros2_control_params(fit=tmp_path / "f.json")
    assert "wheel_radius" in str(e.value)


def _multiplier_line(text):
    """(value, end-of-line comment) of the wheel_separation_multiplier line."""
    line = next(x for x in text.splitlines() if "wheel_separation_multiplier:" in x)
    value, _, comment = line.partition("#")
    return float(value.split(":")[1]), comment.strip()


@pytest.mark.parametrize("fit, formula", [
    # equivalent: chi = g b_eq / b (module docstring), icr: S = y_l - y_r, linear:
    # S = 2 (a + c) / (e - d); the comment shows the numbers, which give the multiplier
    ({"model": "equivalent", "parameters": {"b_eq": 1.76, "forward_gain": 1.02},
      "track": 1.136}, "= forward_gain * b_eq / b = 1.02 * 1.76 / 1.136"),
    ({"model": "icr", "parameters": {"y_icr_left": 0.9, "y_icr_right": -0.8, "x_icr": 0.05},
      "track": 1.0}, "= (y_icr_left - y_icr_right) / b = 1.7 / 1"),
    ({"model": "linear", "parameters": {"vx_left": 0.5, "vx_right": 0.5, "yaw_left": -0.5,
                                        "yaw_right": 0.5}, "track": 1.25},
     "= 2 (vx_left + vx_right) / ((yaw_right - yaw_left) b) = 2 / 1.25"),
])
def test_yaml_multiplier_comment_is_its_formula(fit, formula):
    value, comment = _multiplier_line(ros2_control_yaml(fit=fit, wheel_radius=0.2))
    assert comment == formula
    nums = [float(x) for x in formula.split("=")[-1].replace("*", "/").split("/")]
    expect = nums[0] * nums[1] / nums[2] if len(nums) == 3 else nums[0] / nums[1]
    assert value == pytest.approx(expect, rel=1e-12)


def test_yaml_multiplier_comment_of_the_physics():
    value, comment = _multiplier_line(ros2_control_yaml("husky"))
    b_eq = direct_chi("husky") * 0.5708                  # eq. 3.2; husky.urdf.xacro track
    assert comment == (f"= b_eq / b = {b_eq:.6g} / 0.5708 (physics at spin in place, "
                       "eq. 3.2)")
    assert value == pytest.approx(b_eq / 0.5708, rel=1e-12)


@pytest.mark.parametrize("fit", [
    {"model": "icr", "parameters": {"y_icr_left": 0.9, "y_icr_right": -0.8, "x_icr": 0.05}},
    {"model": "linear", "parameters": {"vx_left": 0.51, "vx_right": 0.49, "vy_left": 0.02,
                                       "vy_right": -0.03, "yaw_left": -0.6,
                                       "yaw_right": 0.5}},
    {"model": "equivalent", "parameters": {"b_eq": 1.3, "forward_gain": 0.97}},
])
def test_linear_coefficients_reproduce_the_fitted_model(fit):
    # fitdoc.linear_coefficients (v_x = a vl + c vr, yaw = d vl + e vr, v_y = f vl + g vr)
    # against the fitted model's own twist (calibration.fits.model_twist; the ICR model of
    # Mandow et al. 2007, the linear matrix, the equivalent drive eq. 3.2)
    from skidsteer.calibration.fits import model_twist
    from skidsteer.export.fitdoc import linear_coefficients

    doc = {**fit, "_where": "fit"}
    a, c, d, e, f, g, sep = linear_coefficients(doc)
    rng = np.random.default_rng(6)
    vl, vr = rng.uniform(-1, 1, (2, 50))
    want = model_twist(fit["model"], fit["parameters"], vl, vr)
    np.testing.assert_allclose(a * vl + c * vr, want.v_x, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(f * vl + g * vr, want.v_y, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(d * vl + e * vr, want.yaw_rate, rtol=1e-12, atol=1e-15)
    assert sep == pytest.approx(2 * (a + c) / (e - d), rel=1e-12)
