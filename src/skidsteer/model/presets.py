"""Built-in robots, each with the source of its numbers.

``utar`` is the paper's robot (MODEL.md, "The reference robot"). ``husky``, ``jackal``,
``warthog`` and ``pioneer3at`` take their geometry, masses and wheel radii from the vendors'
public robot descriptions (URDF/xacro files, cited in each ``source``); so do the six-wheel
``osr`` (NASA JPL Open Source Rover) and the tracked ``bunker`` (AgileX Bunker), written
as robot files of version 2 (``wheel``/``track`` lists).

Friction and slip stiffness are not vendor numbers. Every robot preset here uses the
paper's measured ``mu0 = 0.61`` and scales the paper's slip stiffness with the robot's
weight, ``C = (5000 N s/m / (60 kg g)) M g = 83.33 M`` N s/m, so that ``C / (M g)`` is that of
U.T.A.R. With ``C`` proportional to ``M g`` the steady state (and so ``b_eq`` and ``chi``)
does not depend on the mass at all: it depends on the geometry ``a/b``, ``p`` and on ``mu0``.
At spin in place every wheel slides at full friction and the centre of gravity barely moves,
so ``chi`` there is set by the geometry alone: ``mu0`` from 0.3 to 1.0, or a ten times stiffer
``C``, changes it by less than 0.001 (tests/test_presets.py); away from spin in place ``mu0``
matters. Calibrate on your own logs (``skidsteer calibrate``) to replace these assumptions.
"""

from __future__ import annotations

from typing import Any


__all__ = ["PRESETS", "PRESET_WHEEL_RADIUS", "PRESET_WHEEL_JOINTS", "VENDOR_ODOMETRY",
           "preset_names", "preset_wheel_radius", "preset_wheel_joints"]

#: Slip stiffness per kilogram, N s/m per kg: U.T.A.R.'s 5000 N s/m over its 60 kg.
_C_PER_KG = 5000.0 / 60.0
_MU0 = 0.61
_ASSUMED = ("mu0 = 0.61 is the paper's value measured for U.T.A.R. (not a vendor number); "
            "C = 83.33 N s/m per kg of mass, i.e. U.T.A.R.'s C/(M g), assumed (not a vendor "
            "number); with C proportional to M g the steady state does not depend on M.")

#: name -> (parameters, source of the numbers)
PRESETS: dict[str, tuple[dict[str, Any], str]] = {
    "utar": (
        dict(name="U.T.A.R.", mass=60.0, yaw_inertia=2.0, track=0.5, wheelbase=0.4,
             cog_position=0.54, friction=0.61, slip_stiffness=5000.0),
        "Solc, Neuzil, Hrabec, Sembera, 'Kinematic model of a wheeled skid-steered robot', "
        "Brno University of Technology (MODEL.md, 'The reference robot'); J and C estimated "
        "there, mu0 measured.",
    ),
    "husky": (
        dict(name="Clearpath Husky A200", mass=56.58, yaw_inertia=3.58, track=0.5708,
             wheelbase=0.512, cog_position=0.501, friction=_MU0,
             slip_stiffness=round(_C_PER_KG * 56.58, 1), cog_height=0.1888),
        "Geometry and masses from Clearpath's husky_description (github.com/husky/husky, "
        "husky_description/urdf/husky.urdf.xacro: track 0.5708 m, wheelbase 0.5120 m, wheel "
        "radius 0.1651 m, inertial_link 46.034 kg with izz 2.0296 kg m^2 and COG x -0.00065 "
        "m; wheel.urdf.xacro: 2.637 kg per wheel). M = 46.034 + 4 x 2.637 = 56.58 kg "
        "(Clearpath's spec sheet says about 50 kg). J = izz + wheels as point masses at "
        "(+-0.256, +-0.2854) m = 3.58 kg m^2. p = (0.256 + 0.00053)/0.512 = 0.501. cog_height "
        "0.1888 m: the same file's inertials above base_footprint (preset_sources.toml). "
        + _ASSUMED,
    ),
    "jackal": (
        dict(name="Clearpath Jackal J100", mass=18.43, yaw_inertia=0.549, track=0.37559,
             wheelbase=0.262, cog_position=0.459, friction=_MU0,
             slip_stiffness=round(_C_PER_KG * 18.43, 1)),
        "Geometry and masses from Clearpath's jackal_description (github.com/jackal/jackal, "
        "jackal_description/urdf/jackal.urdf.xacro: track 0.37559 m, wheelbase 0.262 m, "
        "wheel radius 0.098 m, chassis_link 16.523 kg with izz 0.4485 kg m^2 and COG x "
        "+0.012 m, wheels 0.477 kg each). M = 16.523 + 4 x 0.477 = 18.43 kg. J = izz + "
        "wheels as point masses at (+-0.131, +-0.1878) m = 0.549 kg m^2. The COG is 0.0108 m "
        "ahead of the axle midpoint: p = (0.131 - 0.0108)/0.262 = 0.459. " + _ASSUMED,
    ),
    "warthog": (
        dict(name="Clearpath Warthog W200", mass=260.0, yaw_inertia=93.7, track=1.13642,
             wheelbase=0.914734, cog_position=0.5, friction=_MU0,
             slip_stiffness=round(_C_PER_KG * 260.0, 1), cog_height=0.3858),
        "Geometry and masses from Clearpath's ROS 2 description (github.com/"
        "clearpathrobotics/clearpath_common, clearpath_platform_description/urdf/w200/"
        "w200.urdf.xacro: wheels at x = +-axle_x_offset 0.457367 m on diff units at y = "
        "+-0.56821 m, so track 1.13642 m and wheelbase 0.914734 m; wheel radius 0.3 m; "
        "chassis 100 kg (1.35 x 0.70 m box), two diff units 50 kg (1.34 x 0.28 m), four "
        "wheels 15 kg). M = 260 kg. J = chassis box 100 (1.35^2 + 0.70^2)/12 + diff units "
        "(box + 50 x 0.51821^2 each, their COG 0.05 m inboard) + wheels as point masses = "
        "93.7 kg m^2. Fore-aft symmetric: p = 0.5. cog_height 0.3858 m: the same inertials above "
        "the ground (preset_sources.toml). " + _ASSUMED,
    ),
    "pioneer3at": (
        dict(name="Adept MobileRobots Pioneer 3-AT", mass=25.8, yaw_inertia=0.607,
             track=0.394, wheelbase=0.269, cog_position=0.502, friction=_MU0,
             slip_stiffness=round(_C_PER_KG * 25.8, 1)),
        "Geometry from MobileRobots' description (github.com/MobileRobots/amr-ros-config, "
        "description/urdf/pioneer3at.urdf.xacro: axles at x = +0.135 and -0.134 m, so "
        "wheelbase 0.269 m; wheels at y = +-(0.156 + 0.041) m, so track 0.394 m; its "
        "skid-steer plugin's wheelDiameter 0.215 m, so wheel radius 0.1075 m). M = 25.8 kg: "
        "the file's own account, 18.6 kg robot plus three 2.4 kg batteries. J = base_link izz "
        "0.3338 kg m^2 + four 1.2 kg wheels as point masses = 0.607 kg m^2. COG at x = 0: "
        "p = 0.135/0.269 = 0.502. " + _ASSUMED,
    ),
    "osr": (
        dict(name="NASA JPL Open Source Rover", mass=12.7, yaw_inertia=0.4916,
             friction=_MU0, slip_stiffness=round(_C_PER_KG * 12.7, 1),
             wheel=[dict(x=0.267, y=0.184, side="left"),
                    dict(x=0.267, y=-0.184, side="right"),
                    dict(x=0.0, y=0.2556, side="left"),
                    dict(x=0.0, y=-0.2556, side="right"),
                    dict(x=-0.267, y=0.184, side="left"),
                    dict(x=-0.267, y=-0.184, side="right")],
             wheel_radius=0.075, cog_height=0.2393,
             left_joints=["front_wheel_joint_left", "middle_wheel_joint_left",
                          "rear_wheel_joint_left"],
             right_joints=["front_wheel_joint_right", "middle_wheel_joint_right",
                           "rear_wheel_joint_right"]),
        "Six wheels on a rocker-bogie, corner wheels held straight (skid-steered). Mass "
        "12.7 kg (28 lb) from the rover's own specification (github.com/nasa-jpl/"
        "open-source-rover, README.md). Wheel positions and radius from the rover's "
        "control code (github.com/nasa-jpl/osr-rover-code, ROS/osr_bringup/config/"
        "physical_properties.yaml: corner wheels d3 = 0.267 m ahead of and d2 = 0.267 m "
        "behind the centre at d1 = 0.184 m to each side, middle wheels at d4 = 0.2556 m to "
        "each side, wheel_radius 0.075 m), taken from the centre, where the COG is assumed "
        "(no COG is published). J = 0.4916 kg m^2: a uniform plate of the published "
        "footprint, 0.6096 x 0.3048 m (an estimate). Loads: the equal-stiffness "
        "distribution. cog_height 0.2393 m: from the Gazebo description "
        "(ROS/osr_gazebo/urdf/osr.urdf.xacro), whose stand-in link masses sum to 42 kg "
        "(an estimate). Numbers and sources: preset_sources.toml. " + _ASSUMED,
    ),
    "bunker": (
        dict(name="AgileX Bunker", mass=28.49, yaw_inertia=3.1265,
             friction=_MU0, slip_stiffness=round(_C_PER_KG * 28.49, 1),
             track=[dict(side="left", x_front=0.2917, x_rear=-0.2298, y=0.2738),
                    dict(side="right", x_front=0.2917, x_rear=-0.2298, y=-0.2812)],
             cog_height=0.1176),
        "Two rubber tracks. Geometry and masses from a public ROS description of the "
        "AgileX Bunker (github.com/qcr/bunker_ros, bunker_description/urdf/bunker.xacro, a "
        "SolidWorks export): the ground run from the rear to the front lower road wheel "
        "(base_link x -0.23111 to +0.29039 m, z -0.277 and -0.281 m), under the road wheels' "
        "mid-planes at y +-(0.3495 - 0.072) = +-0.2775 m (the joints sit at +-0.3495 m, each "
        "wheel's mass 0.072 m inboard along its axle), a 0.555 m track; AgileX's own driver "
        "(github.com/agilexrobotics/bunker_ros, bunker_params.hpp) uses track 0.58306 m, "
        "wheelbase 0.498 m, wheel radius 0.165 m. The file's inertials (base_link 22 kg at x +0.0212, y +0.0048 m, izz 1.842; 16 "
        "road wheels and sprockets, 6.49 kg) give M = 28.49 kg, the COG at base_link x "
        "-0.0013, y +0.0037 m (so the tracks sit at +0.2738 and -0.2812 m from it) and "
        "J = 3.127 kg m^2 (parallel axes). These are the description's masses; AgileX's "
        "product sheet lists a heavier robot. cog_height: COG above base_footprint. Each "
        "track is 12 contact points (the default). " + _ASSUMED,
    ),
}

#: Wheel radius (m) of the presets that have one, from the same sources as the geometry.
#: Used as the default ``wheel_radius`` by ``skidsteer export ros2-control`` and the log
#: loaders. U.T.A.R.'s wheel radius is not given by the paper.
PRESET_WHEEL_RADIUS: dict[str, float] = {
    "osr": 0.075,
    "husky": 0.1651,
    "jackal": 0.098,
    "warthog": 0.3,
    "pioneer3at": 0.1075,
}

#: ROS 2 wheel joint names (left, right) of the presets, from the vendors' ros2_control
#: descriptions (clearpath_common a200/j100/w200; amr-ros-config pioneer3at.urdf.xacro).
PRESET_WHEEL_JOINTS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "husky": (("front_left_wheel_joint", "rear_left_wheel_joint"),
              ("front_right_wheel_joint", "rear_right_wheel_joint")),
    "jackal": (("front_left_wheel_joint", "rear_left_wheel_joint"),
               ("front_right_wheel_joint", "rear_right_wheel_joint")),
    "warthog": (("front_left_wheel_joint", "rear_left_wheel_joint"),
                ("front_right_wheel_joint", "rear_right_wheel_joint")),
    "pioneer3at": (("p3at_front_left_wheel_joint", "p3at_back_left_wheel_joint"),
                   ("p3at_front_right_wheel_joint", "p3at_back_right_wheel_joint")),
    "osr": (("front_wheel_joint_left", "middle_wheel_joint_left", "rear_wheel_joint_left"),
            ("front_wheel_joint_right", "middle_wheel_joint_right", "rear_wheel_joint_right")),
}

#: What the vendors ship for odometry: name -> (wheel_separation m, wheel_separation_multiplier,
#: source). Their product is the effective track the vendor's controller uses.
VENDOR_ODOMETRY: dict[str, tuple[float, float, str]] = {
    "husky": (0.555, 1.875, "clearpath_common clearpath_control/config/a200/control.yaml "
              "(ROS 1 husky_control/config/control.yaml also ships 1.875)"),
    "jackal": (0.37559, 1.5, "jackal/jackal jackal_control/config/control.yaml (multiplier "
               "1.5; the separation is read from the URDF track)"),
    "warthog": (1.5, 1.125, "clearpath_common clearpath_control/config/w200/control.yaml "
                "(ROS 1 warthog_control used wheel_separation 1.08, multiplier 1.0)"),
}


def preset_names() -> list[str]:
    """Names of the built-in robots."""
    return sorted(PRESETS)


def preset_wheel_radius(name: str) -> float | None:
    """Wheel radius (m) of preset ``name``, or None if the preset has none (or is no preset)."""
    return PRESET_WHEEL_RADIUS.get(str(name).lower())


def preset_wheel_joints(name: str) -> tuple[tuple[str, ...], tuple[str, ...]] | None:
    """ROS 2 (left, right) wheel joint names of preset ``name``, or None."""
    return PRESET_WHEEL_JOINTS.get(str(name).lower())
