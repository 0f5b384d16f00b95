"""Robot presets: cited geometry, stated assumptions, and what the physics predicts."""

import json

import numpy as np
import pytest

from skidsteer.kinematic.equivalent import equivalent_drive
from skidsteer.model.presets import (PRESET_WHEEL_JOINTS, PRESET_WHEEL_RADIUS, PRESETS, VENDOR_ODOMETRY, preset_names, preset_wheel_radius)
from skidsteer.model.robot import Robot, get_preset

ROBOTS = ["husky", "jackal", "warthog", "pioneer3at"]


def test_names():
    assert preset_names() == sorted(ROBOTS + ["utar", "osr", "bunker"])


@pytest.mark.parametrize("name, track, wheelbase, radius, mass", [
    ("husky", 0.5708, 0.512, 0.1651, 46.034 + 4 * 2.637),     # husky.urdf.xacro, wheel.urdf.xacro
    ("jackal", 0.37559, 0.262, 0.098, 16.523 + 4 * 0.477),    # jackal.urdf.xacro
    ("warthog", 2 * 0.56821, 2 * 0.457367, 0.3, 100 + 2 * 50 + 4 * 15),   # w200.urdf.xacro
    ("pioneer3at", 2 * (0.156 + 0.041), 0.135 + 0.134, 0.215 / 2, 18.6 + 3 * 2.4),  # p3at xacro
])
def test_geometry_from_the_cited_descriptions(name, track, wheelbase, radius, mass):
    r = get_preset(name)
    assert r.track == pytest.approx(track, abs=1e-9)
    assert r.wheelbase == pytest.approx(wheelbase, abs=1e-9)
    assert r.mass == pytest.approx(mass, abs=0.005)
    assert PRESET_WHEEL_RADIUS[name] == pytest.approx(radius, abs=1e-12)
    assert preset_wheel_radius(name.upper()) == PRESET_WHEEL_RADIUS[name]
    assert len(PRESET_WHEEL_JOINTS[name][0]) == len(PRESET_WHEEL_JOINTS[name][1]) == 2
    assert "github.com" in r.source and "not a vendor number" in r.source


@pytest.mark.parametrize("name", ROBOTS)
def test_friction_and_stiffness_assumption(name):
    r = get_preset(name)
    utar = get_preset("utar")
    assert r.friction == utar.friction == 0.61           # MODEL.md, the paper's measured mu0
    # C / (M g) that of U.T.A.R. (5000 N s/m, 60 kg), to the rounding of C to 0.1 N s/m
    assert r.slip_stiffness / r.mass == pytest.approx(utar.slip_stiffness / utar.mass, abs=0.01)


@pytest.mark.parametrize("name", ROBOTS)
def test_steady_state_does_not_depend_on_mass_when_c_scales_with_it(name):
    # the claim in presets.py: with C proportional to M g, eq. 3.1 scales out M
    r = get_preset(name)
    e = equivalent_drive(r)
    heavy = equivalent_drive(r.replace(mass=3 * r.mass, slip_stiffness=3 * r.slip_stiffness))
    for k in ("chi", "chi_min", "chi_max"):
        assert getattr(heavy, k) == pytest.approx(getattr(e, k), rel=1e-9)


@pytest.mark.parametrize("name", ROBOTS)
def test_spin_in_place_chi_is_geometry(name):
    # the claim in presets.py: at spin in place (0.25 m/s) every wheel slides at full
    # friction (its slip exceeds mu0 W / C) and the COG barely moves, so chi there hardly
    # depends on the assumed mu0 and C (a stiffer C only saturates the wheels sooner)
    r = get_preset(name)
    chi = equivalent_drive(r).chi
    for change in ({"friction": 0.3}, {"friction": 1.0},
                   {"slip_stiffness": r.slip_stiffness * 10}):
        assert equivalent_drive(r.replace(**change)).chi == pytest.approx(chi, abs=1e-3)
    # ... while away from spin in place mu0 matters: the map's spread moves
    assert equivalent_drive(r.replace(friction=0.3)).chi_min < equivalent_drive(r).chi_min - 1e-3


def test_predicted_multipliers_against_the_vendors(run_cli):
    # predictions of this model (equivalent_drive at spin in place), recorded when the
    # presets were added; the vendors' hand-tuned values are in VENDOR_ODOMETRY
    expect = {"husky": 1.8046, "jackal": 1.4553, "warthog": 1.6479, "pioneer3at": 1.4661}
    for name, chi in expect.items():
        status, out, _ = run_cli("equivalent", "--robot", name, "--format", "json")
        assert status == 0
        e = json.loads(out)
        assert e["chi"] == pytest.approx(chi, abs=1e-4)
        assert e["b_eq"] == pytest.approx(chi * get_preset(name).track, abs=1e-3)
    # Husky: vendor effective separation 0.555 m x 1.875 = 1.041 m (clearpath_common
    # a200/control.yaml); the physics gives 1.030 m, within 1.1 %
    sep, mult, _ = VENDOR_ODOMETRY["husky"]
    assert sep * mult == pytest.approx(expect["husky"] * 0.5708, rel=0.011)
    status, out, _ = run_cli("equivalent", "--robot", "husky")
    # printed as every command prints b_eq at spin in place (kinematic.equivalent.format_b_eq)
    assert "b_eq = 1.030 m (chi = 1.805) at spin in place, v1 = -0.25, v2 = +0.25 m/s" in out
    assert "wheel_separation_multiplier" in out


def test_every_preset_cites_a_source():
    for name, (params, source) in PRESETS.items():
        assert len(source) > 80, name
        assert get_preset(name).name == params["name"]


def _cited():
    # skidsteer/model/preset_sources.toml: the public numbers with their sources
    import tomllib
    from pathlib import Path

    import skidsteer.model.presets as presets

    path = Path(presets.__file__).with_name("preset_sources.toml")
    data = tomllib.loads(path.read_text())
    for rob in data.values():
        for entry in rob.values():
            assert entry["source"]                      # every number carries its source
    return {r: {k: v["value"] for k, v in d.items()} for r, d in data.items()}


def test_osr_is_its_public_specification():
    # issue 19: 12.7 kg (open-source-rover README) and the wheel positions of
    # osr-rover-code physical_properties.yaml (d1..d4), not the Gazebo placeholders (42 kg)
    c = _cited()["osr"]
    r = Robot.preset("osr")
    assert r.mass == c["mass"] == 12.7
    pos = r.contact_positions()
    ref = [(c["d3"], c["d1"]), (c["d3"], -c["d1"]), (0.0, c["d4"]), (0.0, -c["d4"]),
           (-c["d2"], c["d1"]), (-c["d2"], -c["d1"])]
    np.testing.assert_allclose(pos, ref, atol=1e-12)
    assert r.wheel_radius == c["wheel_radius"]
    # J: a uniform plate of the published footprint, M (L^2 + W^2) / 12
    assert r.yaw_inertia == pytest.approx(
        c["mass"] * (c["footprint_length"] ** 2 + c["footprint_width"] ** 2) / 12, abs=1e-4)


def test_bunker_tracks_under_the_road_wheels():
    # qcr bunker.xacro: road wheels' mid-planes 0.072 m inboard of the joints at +-0.3495 m;
    # AgileX's driver (bunker_params.hpp) says track 0.58306 m
    c = _cited()["bunker"]
    r = Robot.preset("bunker")
    ys = [t.y for t in r.tracks]
    assert ys[0] - ys[1] == pytest.approx(2 * (c["road_wheel_joint_y"]
                                               - c["road_wheel_midplane_offset"]), abs=1e-9)
    assert ys[0] - ys[1] == pytest.approx(c["driver_track"], rel=0.05)


def test_husky_and_warthog_have_cited_cog_heights():
    c = _cited()
    assert Robot.preset("husky").cog_height == c["husky"]["cog_height"]
    assert Robot.preset("warthog").cog_height == c["warthog"]["cog_height"]
    # by hand from the URDF inertials (preset_sources.toml): husky
    # (46.034 (0.13228 + 0.062) + 4 x 2.637 x 0.1651) / 56.582
    assert c["husky"]["cog_height"] == pytest.approx(
        (46.034 * (0.1651 - 0.03282 + 0.062) + 4 * 2.637 * 0.1651) / 56.582, abs=1e-4)
    # warthog: (100 (h + 0.025) + 100 (h + 0.222) + 60 x 0.3) / 260, h = 0.3 - 0.012023
    h = 0.3 - (0.025 - 0.012977)
    assert c["warthog"]["cog_height"] == pytest.approx(
        (100 * (h + 0.025) + 100 * (h + 0.222) + 60 * 0.3) / 260, abs=1e-4)
