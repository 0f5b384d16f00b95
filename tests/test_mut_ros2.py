"""export/ros2.py: the cases mutation testing found unpinned (issue 24).

References: the multiplier from a direct steady solve at spin in place (eq. 3.2:
``chi = b_eq / b``, ``b_eq = 2 v / phi'(-v, v)``, tests/test_ros2_export.py ``direct_chi``),
the error messages written out (field, rule, value; doc/develop.md).
"""

import pytest

from skidsteer import Robot
from skidsteer.base.errors import InputError
from skidsteer.export.ros2 import DriveMapping, drive_mapping, ros2_control_params
from test_ros2_export import direct_chi


def test_parameter_file_uses_the_spin_speed():
    slow = ros2_control_params("utar", wheel_radius=0.1, spin_speed=0.1)
    p = slow["diff_drive_controller"]["ros__parameters"]
    assert p["wheel_separation_multiplier"] == pytest.approx(direct_chi("utar", 0.1),
                                                             rel=1e-12)
    assert direct_chi("utar", 0.1) != pytest.approx(direct_chi("utar", 0.25), rel=1e-6)


@pytest.mark.parametrize("side", ["left", "right"])
def test_bad_joint_list_names_its_side(side):
    with pytest.raises(InputError) as e:
        ros2_control_params("utar", wheel_radius=0.1, **{f"{side}_wheels": "a,,b"})
    assert str(e.value) == (f"{side}_wheels: must be a comma-separated list of joint names "
                            "(got 'a,,b')")


def test_preset_of_a_robot_object_and_of_a_robot_file(tmp_path):
    # a Robot object of a preset is that preset; a robot file of another robot is none
    assert drive_mapping(Robot.preset("utar")).preset == "utar"
    own = Robot.preset("utar").replace(name="Yard cart", mass=75.0)
    path = tmp_path / "cart.toml"
    path.write_text(own.to_toml())
    m = drive_mapping(str(path))
    assert (m.robot_name, m.preset) == ("Yard cart", None)
    assert m.separation_multiplier == pytest.approx(direct_chi(own), rel=1e-12)


def test_output_limit_message_has_the_unit():
    with pytest.raises(InputError) as e:
        DriveMapping(2000.0, 1.0, 1.0, 1.0, 2000.0, "test")
    assert str(e.value) == "wheel_separation: must be between 0.001 and 1000 m (got 2000.0)"


def test_side_gain_difference_is_relative():
    # g = 2 vx: sides of gain 10 and 10 (1 - 5e-7) differ by 5e-6, below 1e-6 of 10
    def lin(vr):
        return {"model": "linear", "track": 1.0, "parameters": {
            "vx_left": 5.0, "vx_right": vr, "yaw_left": -1.0, "yaw_right": 1.0}}
    assert drive_mapping(fit=lin(5.0 * (1 - 5e-7))).notes == ()
    assert len(drive_mapping(fit=lin(5.0 * (1 - 5e-6))).notes) == 1


def test_dynamic_fit_of_the_mass():
    # the mass enters the steady state through C/M (a contact's slip before it saturates,
    # eq. 2.4): at a slow spin (0.05 m/s) the Husky's contacts are partly unsaturated, so
    # a fitted mass of 120 kg (preset 56.58 kg) moves chi (by 9e-6 relative)
    husky = Robot.preset("husky")
    fit = {"model": "dynamic", "robot": husky.to_dict(), "parameters": {"mass": 120.0}}
    m = drive_mapping(fit=fit, spin_speed=0.05)
    want = direct_chi(husky.replace(mass=120.0), 0.05)
    assert m.separation_multiplier == pytest.approx(want, rel=1e-12)
    assert direct_chi(husky, 0.05) != pytest.approx(want, rel=1e-7)
