"""ROS 2 export (skidsteer.export.ros2): every error message exactly, and the YAML text to
the byte (diff_drive_controller's parameter names, ros2_controllers; floats that every YAML
reader takes as floats)."""

import numpy as np
import pytest

from skidsteer import __version__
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
    call, message = CASES[case]
    with pytest.raises(InputError) as e:
        call()
    assert str(e.value) == message


def test_yaml_of_a_fit_byte_for_byte():
    text = ros2_control_yaml(fit=EQ, wheel_radius=0.1, with_manager=True, update_rate=100.0)
    assert text == (
        f"# diff_drive_controller parameters written by skidsteer {__version__}\n"
        "# controller type: diff_drive_controller/DiffDriveController (ros2_controllers)\n"
        "# source: equivalent fit fit\n"
        "# effective separation wheel_separation * wheel_separation_multiplier = 0.8000 m\n"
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
