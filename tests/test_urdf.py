"""URDF and xacro import (skidsteer.model.urdf, `skidsteer robot from-urdf`), on
descriptions written in the shapes of real ones (tests/data/urdf/) from the presets'
cited dimensions: imported, they give the presets' numbers."""

from pathlib import Path

import numpy as np
import pytest

from skidsteer import Robot
from skidsteer.base.errors import InputError
from skidsteer.kinematic.equivalent import equivalent_drive
from skidsteer.model.urdf import robot_from_urdf

DATA = Path(__file__).parent / "data" / "urdf"


def test_husky_xacro_gives_the_husky_preset():
    r = robot_from_urdf(DATA / "husky.urdf.xacro")
    h = Robot.preset("husky")
    # presets.py "husky": M = 46.034 + 4 x 2.637, J = izz + wheels as point masses
    assert r.mass == pytest.approx(46.034 + 4 * 2.637, abs=1e-12)
    assert r.mass == pytest.approx(h.mass, abs=0.005)
    assert r.yaw_inertia == pytest.approx(h.yaw_inertia, abs=0.005)
    assert r.track == pytest.approx(h.track, abs=1e-12)           # 0.5708 m
    assert r.wheelbase == pytest.approx(h.wheelbase, abs=1e-12)   # 0.512 m
    assert r.cog_position == pytest.approx(h.cog_position, abs=5e-4)   # p rounded to 0.501
    assert r.wheel_radius == pytest.approx(0.1651, abs=1e-12)     # the cylinder
    assert r.left_joints == ("front_left_wheel_joint", "rear_left_wheel_joint")
    assert r.right_joints == ("front_right_wheel_joint", "rear_right_wheel_joint")
    # same steady state to the rounding of p: b_eq to 1e-5 relative
    assert equivalent_drive(r).b_eq == pytest.approx(equivalent_drive(h).b_eq, rel=1e-5)
    # the COG 0.00053 m behind the axle midpoint (46.034 kg at x = -0.00065 m)
    x = r.contact_positions()[:, 0]
    assert (x.max() + x.min()) / 2 == pytest.approx(46.034 * 0.00065 / r.mass, abs=1e-12)


#: What osr.urdf.xacro (the rover's Gazebo description, placeholder masses) imports to; the
#: ``osr`` preset was these numbers until issue 19 moved it to the rover's published
#: specification (12.7 kg, physical_properties.yaml), which this description does not match
OSR_URDF = dict(yaw_inertia=10.8912, cog_height=0.2393,
                xy=[(0.270400, 0.200345), (0.270400, -0.200963), (-0.000709, 0.281571),
                    (-0.000709, -0.281519), (-0.317528, 0.189267), (-0.317528, -0.189215)])


def test_osr_rocker_bogie_gives_the_six_wheel_description():
    # mesh wheels: the radius has to be given (the description's 0.085491 m)
    with pytest.raises(InputError, match="--wheel-radius: is needed"):
        robot_from_urdf(DATA / "osr.urdf.xacro")
    r = robot_from_urdf(DATA / "osr.urdf.xacro", wheel_radius=0.085491)
    p = Robot.preset("osr")
    assert len(r.wheels) == 6 and r.mass == pytest.approx(42.0, abs=1e-12)   # 25 inertials
    assert r.yaw_inertia == pytest.approx(OSR_URDF["yaw_inertia"], abs=1e-4)
    np.testing.assert_allclose(r.contact_positions(), OSR_URDF["xy"], atol=1e-6)
    assert [w.side for w in r.wheels] == [w.side for w in p.wheels]
    assert r.left_joints == p.left_joints and r.right_joints == p.right_joints
    assert r.cog_height == pytest.approx(OSR_URDF["cog_height"], abs=1e-4)
    # by hand, osr.urdf.xacro: front wheel x in base_link = -0.071275 + 0.071558
    # + 0.016004 + 0.099618 + 0.170113 + 0.006231 = 0.292249 m; COG 0.0218 m ahead
    assert r.wheels[0].x + 0.0218 == pytest.approx(0.292249, abs=1e-4)


def test_plain_urdf_and_base_link_choice(tmp_path):
    import xacro

    urdf = tmp_path / "husky.urdf"
    urdf.write_text(xacro.process_file(str(DATA / "husky.urdf.xacro")).toxml())
    a = robot_from_urdf(urdf)
    b = robot_from_urdf(DATA / "husky.urdf.xacro")
    assert a == b
    # base_footprint is parallel to base_link: the same robot
    c = robot_from_urdf(urdf, base_link="base_footprint")
    assert c.replace(cog_height=a.cog_height) == a
    assert c.cog_height == pytest.approx(a.cog_height, abs=1e-15)


def test_joint_names_override_the_guess():
    left = ["rear_left_wheel_joint", "front_left_wheel_joint"]
    right = ["front_right_wheel_joint", "rear_right_wheel_joint"]
    r = robot_from_urdf(DATA / "husky.urdf.xacro", left_joints=left, right_joints=right)
    assert r == robot_from_urdf(DATA / "husky.urdf.xacro")
    # sides as named: the left list on the right side is refused
    with pytest.raises(InputError, match="wheel: the left side must lie to the left"):
        robot_from_urdf(DATA / "husky.urdf.xacro", left_joints=right, right_joints=left)
    with pytest.raises(InputError, match="--right-joints: names no joint"):
        robot_from_urdf(DATA / "husky.urdf.xacro", left_joints=left, right_joints=["x"])


@pytest.mark.parametrize("text, field", [
    ('<robot name="r"><link name="base_link"/></robot>', "--left-joints"),
    ('<robot name="r"><link name="base_link"/>'
     '<link name="w1"><collision><geometry><cylinder radius="0.1" length="0.05"/></geometry>'
     '</collision></link><link name="w2"/>'
     '<joint name="w1_wheel" type="continuous"><parent link="base_link"/><child link="w1"/>'
     '<origin xyz="0 0.2 0"/><axis xyz="0 1 0"/></joint>'
     '<joint name="w2_wheel" type="continuous"><parent link="base_link"/><child link="w2"/>'
     '<origin xyz="0 -0.2 0"/><axis xyz="0 1 0"/></joint></robot>', "inertial"),
    ('<robot name="r"/>', "link"),
    ('<robt/>', "is not a URDF"),
    ('<robot name="r"', "is not valid XML"),
])
def test_unreadable_descriptions_name_what_is_missing(tmp_path, text, field):
    p = tmp_path / "r.urdf"
    p.write_text(text)
    with pytest.raises(InputError) as exc:
        robot_from_urdf(p)
    assert field in str(exc.value) and "\n" not in str(exc.value)


def test_xacro_find_is_refused(tmp_path):
    p = tmp_path / "r.urdf.xacro"
    p.write_text('<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="r">'
                 '<xacro:include filename="$(find pkg)/x.xacro"/></robot>')
    with pytest.raises(InputError, match=r"\$\(find"):
        robot_from_urdf(p)


def test_cli_from_urdf_writes_a_robot_file(tmp_path, run_cli):
    out = tmp_path / "husky.toml"
    status, _o, err = run_cli("robot", "from-urdf", DATA / "husky.urdf.xacro", "-o", out)
    assert status == 0, err
    rob = Robot.from_toml(out)
    assert rob == robot_from_urdf(DATA / "husky.urdf.xacro").replace(source=str(out))
    status, text, _e = run_cli("robot", "template", "--kind", "tracked")
    assert status == 0 and "[[track]]" in text
