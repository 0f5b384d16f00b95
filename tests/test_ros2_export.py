"""ROS 2 export (skidsteer.export.ros2): every error message exactly, and the YAML text to
the byte (diff_drive_controller's parameter names, ros2_controllers; floats that every YAML
reader takes as floats)."""

import numpy as np
import pytest

from skidsteer import __version__
from helpers import raises_exactly

from skidsteer.base.errors import InputError
from skidsteer.export.ros2 import (_float_text, _names, _plain, drive_mapping,
                                   ros2_control_params, ros2_control_yaml, to_yaml)

EQ = {"model": "equivalent", "parameters": {"b_eq": 0.8, "forward_gain": 1.0}, "track": 0.5}
RULE = "must be a ROS 2 node name (letters, digits and underscores, not starting with a digit)"
RADIUS = "give --wheel-radius R (m), or wheel_radius in the robot file"


def params(**kw):
    return lambda: ros2_control_params(fit=EQ, wheel_radius=0.1, **kw)


CASES = {
    "neither": (lambda: drive_mapping(), "robot/fit: give exactly one of a robot and a fit"),
    "both": (lambda: drive_mapping("utar", EQ),
             "robot/fit: give exactly one of a robot and a fit"),
    "dynamic-no-robot": (lambda: drive_mapping(fit={"model": "dynamic",
                                                    "parameters": {"friction": 0.5}}),
                         "fit: is a dynamic fit without its robot"),
    "not-diff-drive": (lambda: drive_mapping(fit={"model": "linear", "parameters": {
        "vx_left": -0.5, "vx_right": 0.5, "yaw_left": -1.0, "yaw_right": 1.0}}),
        "fit: does not describe a differential drive (it needs yaw_rate rising with "
        "v_right - v_left and v_x rising with each side) (got {'g_left': -1.0, "
        "'g_right': 1.0, 'd_yaw': 2.0})"),
    "names-empty": (lambda: _names("a,,b", [], "left_wheels"),
                    "left_wheels: must be a comma-separated list of joint names (got 'a,,b')"),
    "names-empty-list": (lambda: _names([], [], "right_wheels"),
                         "right_wheels: must be a comma-separated list of joint names "
                         "(got [])"),
    "controller": (params(controller_name="9x"), f"controller_name: {RULE} (got '9x')"),
    "controller-type": (params(controller_name=3), f"controller_name: {RULE} (got 3)"),
    "frame": (params(base_frame_id="base link"),
              "base_frame_id: must be a non-empty name without spaces (got 'base link')"),
    "frame-empty": (params(odom_frame_id=" "),
                    "odom_frame_id: must be a non-empty name without spaces (got ' ')"),
    "frame-type": (params(odom_frame_id=None),
                   "odom_frame_id: must be a non-empty name without spaces"),
    "rate": (params(publish_rate=0), "publish_rate: must be > 0 (got 0)"),
    "update-rate": (params(update_rate=-1), "update_rate: must be > 0 (got -1)"),
    "no-radius-fit": (lambda: ros2_control_params(fit=EQ),
                      "wheel_radius: is needed: neither the robot file nor the fit gives one, "
                      f"and the robot is not a preset with a known wheel radius; {RADIUS}"),
    "no-radius-preset": (lambda: ros2_control_params("utar"),
                         f"wheel_radius: is needed: preset 'utar' has no wheel radius; {RADIUS}"),
    "shares": (params(left_wheels="a,b", right_wheels="b,c"),
               "right_wheels: shares joints with left_wheels (got ['b'])"),
    "unknown-option": (lambda: ros2_control_yaml(fit=EQ, wheel_radius=0.1, colour="red"),
                       "colour: is not an option of ros2_control_yaml"),
    "nan": (lambda: _plain({"a": {"b": float("nan")}}, "yaml"),
            "yaml.a.b: cannot write a non-finite number (got nan)"),
    "type": (lambda: _plain({"a": [object()]}, "yaml"),
             "yaml.a: cannot write a value of this type (got 'object')"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_error_message_exactly(case):
    raises_exactly(*CASES[case])


def test_yaml_of_a_fit_byte_for_byte():
    text = ros2_control_yaml(fit=EQ, wheel_radius=0.1, with_manager=True, update_rate=100.0)
    assert text == (
        f"# diff_drive_controller parameters written by skidsteer {__version__}\n"
        "# controller type: diff_drive_controller/DiffDriveController (ros2_controllers)\n"
        "# source: equivalent fit fit\n"
        "# effective separation S = wheel_separation * wheel_separation_multiplier = 0.8000 m"
        " = forward_gain * b_eq = 1.0000 * 0.8000 m (b_eq: the equivalent fit's, fitted to the"
        " measured yaw rates)\n"
        "controller_manager:\n"
        "  ros__parameters:\n"
        "    update_rate: 100\n"
        "    diff_drive_controller:\n"
        "      type: diff_drive_controller/DiffDriveController\n"
        "diff_drive_controller:\n"
        "  ros__parameters:\n"
        "    left_wheel_names: [front_left_wheel_joint, rear_left_wheel_joint]\n"
        "    right_wheel_names: [front_right_wheel_joint, rear_right_wheel_joint]\n"
        "    wheel_separation: 0.5\n"
        "    wheel_radius: 0.1\n"
        "    wheel_separation_multiplier: 1.6  # = forward_gain * b_eq / b = 1 * 0.8 / 0.5\n"
        "    left_wheel_radius_multiplier: 1.0\n"
        "    right_wheel_radius_multiplier: 1.0\n"
        "    publish_rate: 50.0\n"
        "    odom_frame_id: odom\n"
        "    base_frame_id: base_link\n"
        "    open_loop: false\n"
        "    enable_odom_tf: true\n")
    # a fractional update rate stays a float
    frac = ros2_control_params(fit=EQ, wheel_radius=0.1, with_manager=True, update_rate=12.5)
    assert frac["controller_manager"]["ros__parameters"]["update_rate"] == 12.5


def test_yaml_writer_scalars_comments_and_end_of_line_notes():
    text = to_yaml({"a": {"s": "x\ny", "n": np.float64(0.5), "i": np.int64(3),
                          "b": np.bool_(True), "t": (1, 2)}},
                   ["c1", "bad\nline"], {("a", "n"): "half"})
    assert text == ('# c1\n# bad\\nline\na:\n  s: "x\\ny"\n  n: 0.5  # half\n  i: 3\n'
                    "  b: true\n  t: [1, 2]\n")
    back = _plain({"k": np.int64(3), "f": np.float32(0.25), "l": [np.bool_(False)]}, "y")
    assert back == {"k": 3, "f": 0.25, "l": [False]}
    assert [type(v) for v in (back["k"], back["f"], back["l"][0])] == [int, float, bool]


@pytest.mark.parametrize("x, text", [
    (1e-5, "1.0e-05"), (1e20, "1.0e+20"), (2.0, "2.0"), (3.5, "3.5"), (1.5e-7, "1.5e-07"),
    (float(2 ** 60), "1.152921504606847e+18"), (-4.0, "-4.0"),
])
def test_float_text_is_a_yaml_float(x, text):
    # YAML 1.1 readers need a '.' in the mantissa and a signed exponent (PyYAML, rcl)
    assert _float_text(x) == text


def test_names_default_and_list():
    assert _names(None, ("l1", "l2"), "left_wheels") == ["l1", "l2"]
    assert _names(" a , b", (), "left_wheels") == ["a", "b"]
    assert _names(("x",), (), "left_wheels") == ["x"]


def direct_chi(robot, spin_speed=0.25):
    """chi = b_eq / b, b_eq = (v2 - v1) / phi' at spin in place (eq. 3.2), direct solve."""
    from skidsteer import Robot
    from skidsteer.solve.steady import solve_steady_state

    rob = Robot.load(robot)
    st = solve_steady_state(rob, -spin_speed, spin_speed)
    return float(2 * spin_speed / st.yaw_rate) / rob.track


def test_mapping_of_the_physics_names_the_robot_and_its_spin_speed():
    m = drive_mapping("Husky")                      # a preset name in any case
    assert (m.robot_name, m.preset) == ("Clearpath Husky A200", "husky")
    assert m.separation_multiplier == pytest.approx(direct_chi("husky"), rel=1e-12)
    assert (m.left_radius_multiplier, m.right_radius_multiplier, m.notes) == (1.0, 1.0, ())
    assert m.formula == (f"= b_eq / b = {m.effective_separation:.6g} / 0.5708 (physics at "
                         "spin in place, eq. 3.2)")
    fast = drive_mapping("husky", spin_speed=0.5)
    assert fast.separation_multiplier == pytest.approx(direct_chi("husky", 0.5), rel=1e-12)
    assert fast.separation_multiplier != m.separation_multiplier
    assert "v = +-0.5 m/s" in fast.source


def test_mapping_of_a_dynamic_fit_uses_the_fitted_robot():
    from skidsteer.model.robot import get_preset

    husky = get_preset("husky")
    fit = {"model": "dynamic", "robot": husky.to_dict(),
           "parameters": {"cog_position": 0.3, "slip_stiffness": 500.0}}
    m = drive_mapping(fit=fit, spin_speed=0.4)
    fitted = husky.replace(cog_position=0.3, slip_stiffness=500.0)
    assert m.separation_multiplier == pytest.approx(direct_chi(fitted, 0.4), rel=1e-12)
    assert (m.left_radius_multiplier, m.right_radius_multiplier) == (1.0, 1.0)
    assert (m.robot_name, m.preset) == ("Clearpath Husky A200", "husky")
    assert m.source == (f"dynamic fit fit: its robot's b_eq = {m.effective_separation:.4f} m "
                        "at spin in place")
    assert m.formula == (f"= b_eq / b = {m.effective_separation:.6g} / 0.5708 (the fitted "
                         "robot's physics at spin in place, eq. 3.2)")


@pytest.mark.parametrize("vx_left, vx_right, yaw_left, yaw_right, got", [
    (0.0, 0.5, -1.0, 1.0, "{'g_left': 0.0, 'g_right': 1.0, 'd_yaw': 2.0}"),
    (0.5, 0.0, -1.0, 1.0, "{'g_left': 1.0, 'g_right': 0.0, 'd_yaw': 2.0}"),
    (0.5, 0.5, 1.0, 1.0, "{'g_left': 1.0, 'g_right': 1.0, 'd_yaw': 0.0}"),
])
def test_a_fit_at_the_edge_is_not_a_differential_drive(vx_left, vx_right, yaw_left,
                                                        yaw_right, got):
    fit = {"model": "linear", "parameters": {"vx_left": vx_left, "vx_right": vx_right,
                                             "yaw_left": yaw_left, "yaw_right": yaw_right}}
    with pytest.raises(InputError) as e:
        drive_mapping(fit=fit)
    assert str(e.value).endswith(f"(got {got})")


def test_notes_and_source_of_a_fit():
    lin = {"model": "linear", "track": 1.0, "parameters": {
        "vx_left": 0.5, "vx_right": 0.51, "yaw_left": -1.0, "yaw_right": 1.0}}
    assert drive_mapping(fit=lin).notes == (
        "the sides differ (g_left 1.0000, g_right 1.0200): v_x is exact, the yaw rate exact "
        "at spin in place and approximate otherwise",)
    same = {**lin, "parameters": {**lin["parameters"], "vx_right": 0.5000004}}
    assert drive_mapping(fit=same).notes == ()          # within 1e-6: the same gain
    m = drive_mapping(fit={"parameters": {"b_eq": 0.9, "forward_gain": 1.1}})
    assert m.source == "equivalent fit fit" and m.robot_name is None and m.preset is None
    assert m.notes == ("the fit has no track: wheel_separation is the effective separation",)
    assert m.formula == "= forward_gain * b_eq / b = 1.1 * 0.9 / 0.99"
    from skidsteer.model.robot import get_preset

    named = drive_mapping(fit={"model": "equivalent", "robot": get_preset("husky").to_dict(),
                               "parameters": {"b_eq": 0.9}})
    assert (named.robot_name, named.preset) == ("Clearpath Husky A200", "husky")


def test_output_limits_name_the_field():
    with pytest.raises(InputError) as e:
        drive_mapping(fit={"model": "equivalent", "parameters": {"b_eq": 900.0},
                           "track": 0.001})
    assert str(e.value) == "separation_multiplier: must be between 0.001 and 1000 (got 900000.0)"


def test_parameter_defaults():
    doc = ros2_control_params(fit=EQ, wheel_radius=0.1)
    assert list(doc) == ["diff_drive_controller"]
    p = doc["diff_drive_controller"]["ros__parameters"]
    assert (p["publish_rate"], p["base_frame_id"], p["odom_frame_id"]) == (50.0, "base_link",
                                                                          "odom")
    mgr = ros2_control_params(fit=EQ, wheel_radius=0.1, with_manager=True)
    assert mgr["controller_manager"]["ros__parameters"]["update_rate"] == 50
    assert not ros2_control_yaml(fit=EQ, wheel_radius=0.1).count("controller_manager")


def test_wheels_of_a_multi_fit_document():
    # the fits of an "all" document carry the wheels of their log; the one exported is used
    doc = {"model": "all", "track": 0.5, "fits": {
        "equivalent": {"parameters": {"b_eq": 0.8}, "wheel_radius": 0.2,
                       "data": {"left_joints": ["a"], "right_joints": ["b"]}},
        "icr": {"parameters": {"y_icr_left": 0.4, "y_icr_right": -0.4}, "wheel_radius": 0.3,
                "data": {"left_joints": ["c"], "right_joints": ["d"]}}}}
    p = ros2_control_params(fit=doc)["diff_drive_controller"]["ros__parameters"]
    assert (p["wheel_radius"], p["left_wheel_names"], p["right_wheel_names"]) == (0.2, ["a"],
                                                                                  ["b"])
    q = ros2_control_params(fit=doc, model="icr")["diff_drive_controller"]["ros__parameters"]
    assert (q["wheel_radius"], q["left_wheel_names"]) == (0.3, ["c"])
    top = {**doc, "wheel_radius": 0.25}              # the document's own radius wins
    assert ros2_control_params(fit=top)["diff_drive_controller"]["ros__parameters"][
        "wheel_radius"] == 0.25
    # one side's joints alone are not used: the preset's or the default names are
    one = {"model": "equivalent", "parameters": {"b_eq": 0.8}, "track": 0.5,
           "wheel_radius": 0.2, "data": {"left_joints": ["a"]}}
    r = ros2_control_params(fit=one)["diff_drive_controller"]["ros__parameters"]
    assert r["left_wheel_names"] == ["front_left_wheel_joint", "rear_left_wheel_joint"]


def test_yaml_writer_text_of_floats_strings_and_long_lines():
    assert to_yaml({"a": 1e-05, "b": 1e20}) == "a: 1.0e-05\nb: 1.0e+20\n"
    text = to_yaml({"a": "café", "e": "x\x1by", "u": "a\u2028b", "l": "word " * 30})
    assert text == ('a: café\ne: "x\\ey"\nu: "a\\Lb"\nl: \'' + "word " * 30 + "'\n")
    with pytest.raises(InputError) as e:
        to_yaml({"a": {"b": float("nan")}})
    assert str(e.value) == "yaml.a.b: cannot write a non-finite number (got nan)"


def test_missing_ruamel_is_one_line(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "ruamel.yaml", None)
    with pytest.raises(InputError) as e:
        to_yaml({"a": 1})
    assert str(e.value) == ("ruamel.yaml: is needed to write ros2_control YAML and is not "
                            "installed; pip install 'skidsteer[ros]'")
