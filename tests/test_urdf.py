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


def test_husky_xacro_warns_of_its_off_centre_cog():
    # the fixture keeps the real file's inertial origin y = -0.085 m (no compensation)
    with pytest.warns(UserWarning, match=r"0\.069 m right of the wheels' centreline"):
        r = robot_from_urdf(DATA / "husky.urdf.xacro")
    h = Robot.preset("husky")
    # presets.py "husky": M = 46.034 + 4 x 2.637
    assert r.mass == pytest.approx(46.034 + 4 * 2.637, abs=1e-12)
    assert r.mass == pytest.approx(h.mass, abs=0.005)
    assert r.track == pytest.approx(h.track, abs=1e-12)           # 0.5708 m
    assert r.wheelbase == pytest.approx(h.wheelbase, abs=1e-12)   # 0.512 m
    assert r.cog_position == pytest.approx(h.cog_position, abs=5e-4)   # p rounded to 0.501
    assert r.wheel_radius == pytest.approx(0.1651, abs=1e-12)     # the cylinder
    assert r.left_joints == ("front_left_wheel_joint", "rear_left_wheel_joint")
    assert r.right_joints == ("front_right_wheel_joint", "rear_right_wheel_joint")
    # COG 46.034 x 0.085 / 56.582 = 0.06915 m right of base_link's centreline
    off = 46.034 * 0.085 / r.mass
    y = r.contact_positions()[:, 1]
    assert (y.max() + y.min()) / 2 == pytest.approx(off, abs=1e-12)
    # the right wheels carry more than the left: the import keeps what the file says
    loads = r.wheel_loads()
    right = np.array([w.side == "right" for w in r.wheels])
    assert loads[right].sum() / loads.sum() > 0.55
    # moved to the centreline (the preset's assumption), the steady state is the preset's:
    # b_eq to 1e-5 relative (p rounded to 0.501)
    centred = r.replace(wheels=[{"x": w.x, "y": w.y - off, "side": w.side}
                                for w in r.wheels])
    assert equivalent_drive(centred).b_eq == pytest.approx(equivalent_drive(h).b_eq,
                                                           rel=1e-5)
    assert equivalent_drive(r).chi > equivalent_drive(h).chi * 1.05


REAL = DATA / "real"
#: (description, --package folders, preset or None); the files are the upstream ones
#: (tests/data/urdf/real/NOTICE.md).
REAL_CASES = {
    "husky": ("husky_description/urdf/husky.urdf.xacro",
              {"husky_description": "husky_description", "husky_control": "husky_control"},
              "husky"),
    "jackal": ("jackal_description/urdf/jackal.urdf.xacro",
               {"jackal_description": "jackal_description"}, "jackal"),
    "scout": ("scout_description/urdf/scout_v2.xacro",
              {"scout_description": "scout_description"}, None),
}


def _real(key, **kw):
    f, pk, _preset = REAL_CASES[key]
    return robot_from_urdf(REAL / f, packages={k: REAL / v for k, v in pk.items()}, **kw)


def test_real_husky_imports_as_it_is():
    with pytest.warns(UserWarning, match=r"0\.069 m right"):
        r = _real("husky")
    h = Robot.preset("husky")
    # husky_macro.urdf.xacro: 46.034 kg body + 4 wheels of 2.637 kg (wheel.urdf.xacro)
    assert r.mass == pytest.approx(46.034 + 4 * 2.637, abs=1e-12)
    assert r.track == pytest.approx(0.5708, abs=1e-12) and r.wheelbase == pytest.approx(
        0.512, abs=1e-12)
    assert r.wheel_radius == pytest.approx(0.1651, abs=1e-12)
    assert r.left_joints == ("front_left_wheel_joint", "rear_left_wheel_joint")
    assert r.right_joints == ("front_right_wheel_joint", "rear_right_wheel_joint")
    assert h.mass == pytest.approx(r.mass, abs=0.005)
    # the same robot as the fixture, except the wheels' own izz (0.02467 kg m^2 each),
    # which the fixture leaves out
    with pytest.warns(UserWarning, match="centreline"):
        fixture = robot_from_urdf(DATA / "husky.urdf.xacro")
    assert r.yaw_inertia == pytest.approx(fixture.yaw_inertia + 4 * 0.02467, abs=1e-9)
    np.testing.assert_allclose(r.contact_positions(), fixture.contact_positions(),
                               atol=1e-12)


def test_real_jackal_imports_as_the_preset():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")          # centred COG (y = 0.002 m): no warning
        r = _real("jackal")
    j = Robot.preset("jackal")
    # jackal.urdf.xacro: chassis 16.523 kg + 4 x 0.477 kg + imu 0.001 kg
    assert r.mass == pytest.approx(16.523 + 4 * 0.477 + 0.001, abs=1e-12)
    assert r.mass == pytest.approx(j.mass, abs=0.005)
    assert r.track == pytest.approx(j.track, abs=1e-12)
    assert r.wheelbase == pytest.approx(j.wheelbase, abs=1e-12)
    assert r.wheel_radius == pytest.approx(0.098, abs=1e-12)
    assert r.yaw_inertia == pytest.approx(j.yaw_inertia, abs=0.01)
    assert equivalent_drive(r).chi == pytest.approx(equivalent_drive(j).chi, rel=1e-3)


def test_real_scout_imports_with_its_packages():
    r = _real("scout")
    # scout_v2.xacro: inertial_link 50 kg + 4 wheels of 8 kg; track 0.58306, wheelbase 0.498
    assert r.mass == pytest.approx(50 + 4 * 8, abs=1e-12)
    assert r.track == pytest.approx(0.58306, abs=1e-12)
    assert r.wheelbase == pytest.approx(0.498, abs=1e-12)
    assert r.wheel_radius == pytest.approx(0.16459, abs=1e-12)
    # wheel joints are named "*_wheel" and turned by rpy = 3.14 on the right: sides by y
    assert r.left_joints == ("front_left_wheel", "rear_left_wheel")
    assert r.right_joints == ("front_right_wheel", "rear_right_wheel")
    # izz 3.431465 + 4 x (0.1171 + 8 (0.249^2 + 0.29153^2)) (parallel axes); the right
    # wheels' joints roll by 3.14 rad, which turns (R I R^T) (iyy - izz) sin^2(3.14) of
    # their iyy = 0.1361 into the vertical
    jz = 3.431465 + 4 * (0.1171 + 8 * (0.249 ** 2 + 0.29153 ** 2)) \
        + 2 * (0.1361 - 0.1171) * np.sin(3.14) ** 2
    assert r.yaw_inertia == pytest.approx(jz, rel=1e-9)


def test_real_descriptions_need_their_packages():
    f = REAL / "scout_description/urdf/scout_v2.xacro"
    with pytest.raises(InputError, match=r"pass --package scout_description=DIR"):
        robot_from_urdf(f)
    with pytest.raises(InputError, match=r"--package: scout_description: is not a folder"):
        robot_from_urdf(f, packages={"scout_description": REAL / "nosuch"})
    # an argument with no default (the Husky's control.yaml is only named, never read)
    f, pk, _p = REAL_CASES["husky"]
    with pytest.raises(InputError, match=r"pass --package husky_control=DIR"):
        robot_from_urdf(REAL / f, packages={"husky_description": REAL / pk[
            "husky_description"]})
    with pytest.warns(UserWarning):
        r = robot_from_urdf(REAL / f, packages={"husky_description": REAL / pk[
            "husky_description"]}, args={"gazebo_controllers": "none", "is_sim": "true"})
    assert len(r.wheels) == 4


def test_cli_imports_the_real_husky(tmp_path, run_cli):
    out = tmp_path / "husky.toml"
    status, _o, err = run_cli(
        "robot", "from-urdf", REAL / "husky_description/urdf/husky.urdf.xacro",
        "--package", f"husky_description={REAL / 'husky_description'}",
        "--arg", "gazebo_controllers=none", "-o", out)
    assert status == 0, err
    warns = [l for l in err.splitlines() if l.startswith("skidsteer: warning:")]
    assert len(warns) == 1 and "0.069 m right" in warns[0]
    assert Robot.from_toml(out).mass == pytest.approx(56.582, abs=1e-12)
    status, _o, err = run_cli("robot", "from-urdf", REAL / "husky_description/urdf/"
                              "husky.urdf.xacro", "--package", "husky_description")
    assert status == 2 and "--package: must be NAME=VALUE" in err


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


@pytest.mark.filterwarnings("ignore:.*centreline")
def test_plain_urdf_and_base_link_choice(tmp_path):
    from skidsteer.model.xacro_safe import expand_xacro

    urdf = tmp_path / "husky.urdf"
    urdf.write_text(expand_xacro(DATA / "husky.urdf.xacro")[0])
    a = robot_from_urdf(urdf)
    b = robot_from_urdf(DATA / "husky.urdf.xacro")
    assert a == b
    # base_footprint is parallel to base_link: the same robot
    c = robot_from_urdf(urdf, base_link="base_footprint")
    assert c.replace(cog_height=a.cog_height) == a
    assert c.cog_height == pytest.approx(a.cog_height, abs=1e-15)


@pytest.mark.filterwarnings("ignore:.*centreline")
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


@pytest.mark.filterwarnings("ignore:.*centreline")
def test_cli_from_urdf_writes_a_robot_file(tmp_path, run_cli):
    out = tmp_path / "husky.toml"
    status, _o, err = run_cli("robot", "from-urdf", DATA / "husky.urdf.xacro", "-o", out)
    assert status == 0, err
    rob = Robot.from_toml(out)
    assert rob == robot_from_urdf(DATA / "husky.urdf.xacro").replace(source=str(out))
    status, text, _e = run_cli("robot", "template", "--kind", "tracked")
    assert status == 0 and "[[track]]" in text


def _urdf(body_mass="20", radius="0.1", izz="1", extra="", child="fl"):
    wheels = "".join(
        f'<link name="{n}"><collision><geometry><cylinder radius="{radius}" length="0.05"/>'
        f'</geometry></collision><inertial><mass value="1"/></inertial></link>'
        f'<joint name="{n}_wheel_joint" type="continuous"><parent link="base_link"/>'
        f'<child link="{child if n == "fl" else n}"/><origin xyz="{x} {y} 0"/>'
        f'<axis xyz="0 1 0"/></joint>'
        for n, x, y in (("fl", 0.2, 0.25), ("fr", 0.2, -0.25), ("rl", -0.2, 0.25),
                        ("rr", -0.2, -0.25)))
    return (f'<robot name="r"><link name="base_link"><inertial><mass value="{body_mass}"/>'
            f'<inertia izz="{izz}"/></inertial></link>{wheels}{extra}</robot>')


def _chain(n):
    """A chain of n massless links hanging from base_link (a long description)."""
    return "".join(f'<link name="c{i}"/><joint name="j{i}" type="fixed"><parent link='
                   f'"{"base_link" if i == 0 else f"c{i - 1}"}"/><child link="c{i}"/>'
                   f'<origin xyz="0 0 0.001"/></joint>' for i in range(n))


# (id, URDF text, expected refusal or None for a control that must import)
URDF_CASES = [
    ("mass-not-a-number", _urdf(body_mass="heavy"), r"inertial mass: must be a number"),
    ("mass-control", _urdf(body_mass="20.0"), None),
    ("radius-not-a-number", _urdf(radius="big"), r"cylinder radius: must be a number"),
    ("radius-negative", _urdf(radius="-0.1"), r"cylinder radius: must be > 0"),
    ("inertia-nan", _urdf(izz="nan"), r"inertia izz: must be finite"),
    ("inertia-text", _urdf(izz="x"), r"inertia izz: must be a number"),
    ("chain-5000", _urdf(extra=_chain(5000)), None),      # no RecursionError: imports
    ("chain-too-long", _urdf(extra=_chain(10_000)), r"has more than 20000 links and joints"),
    ("duplicate-joint", _urdf(extra='<link name="x"/><joint name="fl_wheel_joint" '
                              'type="fixed"><parent link="base_link"/><child link="x"/>'
                              '</joint>'), r"joint fl_wheel_joint: is defined twice"),
    ("duplicate-link", _urdf(extra='<link name="fl"/>'), r"link fl: is defined twice"),
    ("unknown-child", _urdf(child="nosuch"), r"has an unknown child link"),
    ("two-parents", _urdf(extra='<joint name="again" type="fixed"><parent link="base_link"'
                          '/><child link="fr"/></joint>'), r"is the child of two joints"),
    ("doctype", '<!DOCTYPE r [<!ENTITY a "aa">]>' + _urdf(), r"DOCTYPE"),
]


@pytest.mark.parametrize("cid, text, match", URDF_CASES, ids=[c[0] for c in URDF_CASES])
def test_urdf_values_and_structure(cid, text, match, tmp_path):
    p = tmp_path / "r.urdf"
    p.write_text(text)
    if match is None:
        r = robot_from_urdf(p)
        # 20 kg body + 4 x 1 kg wheels (the chain's links have no inertial)
        assert r.mass == pytest.approx(24.0, abs=1e-12) and len(r.wheels) == 4
        return
    with pytest.raises(InputError, match=match) as exc:
        robot_from_urdf(p)
    assert "\n" not in str(exc.value)
