"""Bad input, table-driven: every case must give one line on stderr and exit status 2.

To add a case for a new command, append a ``Case`` to ``CLI_CASES``: the arguments (``{tmp}``
is replaced by the test's temporary folder), any files to create there first, and a piece
of the expected message that names the field or argument and the rule. Library-level cases
go in ``LIB_CASES`` (a function that must raise InputError, and a regex its message must
match).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np
import pytest
from pathlib import Path

from helpers import GOOD_ROBOT
from skidsteer.base.errors import InputError



def robot_with(old: str, new: str) -> str:
    """The good robot file with one line replaced (``new=""`` deletes it)."""
    assert old in GOOD_ROBOT, old          # a broken test table, not an input check
    return GOOD_ROBOT.replace(old, new)


@dataclass(frozen=True)
class Case:
    id: str
    args: tuple
    expect: str                      # substring of the one-line message (case-insensitive)
    files: dict = field(default_factory=dict)   # name -> text (str) or bytes


_V2_HEAD = "".join(l + "\n" for l in GOOD_ROBOT.splitlines()
                   if not l.startswith(("track", "wheelbase", "cog_position")))
_URDF = Path(__file__).parent / "data" / "urdf"
_XACRO = '<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="{name}">{body}</robot>'


def _wheels(*rows) -> str:
    """[[wheel]] tables of (x, y, side[, load])."""
    out = ""
    for r in rows:
        out += f'[[wheel]]\nx = {r[0]}\ny = {r[1]}\nside = "{r[2]}"\n'
        if len(r) > 3:
            out += f"load = {r[3]}\n"
    return out


def _robot_case(cid, old, new, expect):
    return Case(cid, ("robot", "show", "{tmp}/r.toml"), expect,
                {"r.toml": robot_with(old, new)})


def _reversed_windows() -> str:
    """A steady-window CSV of an equivalent drive (b_eq 0.8 m, eq. 3.2) recorded with the
    left side's joints reversed (v_left negated)."""
    rows = ["v_left,v_right,v_x,v_y,yaw_rate"]
    for i in range(40):
        vl, vr = 0.9 * ((i * 7) % 11 - 5) / 5, 0.9 * ((i * 5) % 13 - 6) / 6
        rows.append(f"{-vl:.6f},{vr:.6f},{(vl + vr) / 2:.6f},0,{(vr - vl) / 0.8:.6f}")
    return "\n".join(rows) + "\n"


_REVERSED = _reversed_windows()
#: A minimal equivalent fit of a robot with track 0.5 m (doc/calibration.md, the fit JSON).
_FIT = ('{"model": "equivalent", "parameters": {"b_eq": 0.8, "forward_gain": 1.0}, '
        '"uncertainty": {}, "rmse": {}, "robot": null, "data": {}, "track": 0.5}')


def _gyro_log(scale: float = 1.0, jump: bool = False, gyro: bool = True) -> str:
    """A time-series CSV of side speeds (m/s) and gyro z (rad/s): 20 s at 50 Hz, turning
    with v_r - v_l = 0.4 m/s, yaw rate (v_r - v_l)/0.8 times ``scale`` (57.3: deg/s)."""
    lines = ["t,v_left,v_right" + (",gyro_z" if gyro else "")]
    for i in range(1000):
        t = i * 0.02 - (5.0 if jump and i >= 500 else 0.0)
        vl, vr = (0.3, 0.7) if (i // 100) % 2 else (0.7, 0.3)
        row = f"{t:.4f},{vl},{vr}"
        if gyro:
            row += f",{scale * (vr - vl) / 0.8:.6f}"
        lines.append(row)
    return "\n".join(lines) + "\n"


def _imu_file(time_scale: float) -> str:
    lines = ["t,gyro_z"]
    for i in range(2000):
        t = i * 0.01
        lines.append(f"{t * time_scale:.4f},{(0.5 if (i // 200) % 2 else -0.5):.3f}")
    return "\n".join(lines) + "\n"


CLI_CASES = [
    # --- robot files: missing, extra, misspelled, mistyped keys --------------------------
    _robot_case("missing-mass", "mass = 60.0\n", "", "mass: is missing"),
    _robot_case("missing-name", 'name = "test robot"\n', "", "name: is missing"),
    _robot_case("extra-key", "mass = 60.0\n", "mass = 60.0\ncolour = 'red'\n",
                "colour: is not a robot key"),
    _robot_case("misspelled-key", "friction = 0.61", "frcition = 0.61",
                "did you mean 'friction'"),
    _robot_case("misspelled-cog", "cog_position = 0.54", "cog_postion = 0.54",
                "did you mean 'cog_position'"),
    _robot_case("case-of-key", "mass = 60.0", "Mass = 60.0", "did you mean 'mass'"),
    _robot_case("mass-string", "mass = 60.0", 'mass = "60"', "mass: must be a real number"),
    _robot_case("mass-bool", "mass = 60.0", "mass = true", "mass: must be a real number"),
    _robot_case("mass-array", "mass = 60.0", "mass = [60.0]", "mass: must be a real number"),
    _robot_case("mass-date", "mass = 60.0", "mass = 1979-05-27",
                "mass: must be a real number"),
    _robot_case("mass-table", "mass = 60.0\n", "mass = {value = 60}\n",
                "mass: must be a real number"),
    _robot_case("name-number", 'name = "test robot"', "name = 5",
                "name: must be a non-empty string"),
    _robot_case("name-empty", 'name = "test robot"', 'name = "  "',
                "name: must be a non-empty string"),
    _robot_case("mass-zero", "mass = 60.0", "mass = 0.0", "mass: must be > 0"),
    _robot_case("mass-negative", "mass = 60.0", "mass = -60.0", "mass: must be > 0"),
    _robot_case("mass-nan", "mass = 60.0", "mass = nan", "mass: must be finite"),
    _robot_case("friction-inf", "friction = 0.61", "friction = inf",
                "friction: must be finite"),
    _robot_case("stiffness-neg-inf", "slip_stiffness = 5000.0", "slip_stiffness = -inf",
                "slip_stiffness: must be finite"),
    _robot_case("track-zero", "track = 0.5", "track = 0", "track: must be > 0"),
    _robot_case("inertia-negative", "yaw_inertia = 2.0", "yaw_inertia = -2.0",
                "yaw_inertia: must be > 0"),
    _robot_case("cog-zero", "cog_position = 0.54", "cog_position = 0.0",
                "cog_position: must be > 0"),
    _robot_case("cog-one", "cog_position = 0.54", "cog_position = 1.0",
                "cog_position: must be strictly between 0 and 1"),
    _robot_case("cog-above", "cog_position = 0.54", "cog_position = 1.5",
                "cog_position: must be strictly between 0 and 1"),
    _robot_case("cog-negative", "cog_position = 0.54", "cog_position = -0.2",
                "cog_position: must be > 0"),
    _robot_case("mass-absurd", "mass = 60.0", "mass = 1e308", "mass: must be between"),
    _robot_case("mass-grams", "mass = 60.0", "mass = 1e-7", "mass: must be between"),
    _robot_case("mass-huge-int", "mass = 60.0", "mass = " + "9" * 400,
                "mass: must be finite"),
    _robot_case("gravity-zero", "slip_stiffness = 5000.0",
                "slip_stiffness = 5000.0\ngravity = 0", "gravity: must be > 0"),
    Case("toml-malformed", ("robot", "show", "{tmp}/r.toml"), "is not valid TOML",
         {"r.toml": "mass = = 60\n"}),
    Case("toml-duplicate", ("robot", "show", "{tmp}/r.toml"), "is not valid TOML",
         {"r.toml": GOOD_ROBOT + "mass = 3.0\n"}),
    Case("toml-unclosed-string", ("robot", "show", "{tmp}/r.toml"), "is not valid TOML",
         {"r.toml": 'name = "oops\n'}),
    Case("toml-empty", ("robot", "show", "{tmp}/r.toml"), "name: is missing",
         {"r.toml": ""}),
    Case("toml-nested-table", ("robot", "show", "{tmp}/r.toml"), "robot: is not a robot key",
         {"r.toml": "[robot]\n" + GOOD_ROBOT}),
    Case("toml-binary", ("robot", "show", "{tmp}/r.toml"), "is not UTF-8",
         {"r.toml": b"\xff\xfe\x00\x01mass"}),
    Case("robot-file-missing", ("robot", "show", "{tmp}/nothing.toml"), "file not found"),
    Case("robot-is-folder", ("robot", "show", "{tmp}"), "is a folder"),
    Case("robot-unknown-preset", ("robot", "show", "utarr"), "did you mean 'utar'"),
    Case("map-robot-bad", ("map", "--robot", "{tmp}/r.toml"), "mass: must be finite",
         {"r.toml": robot_with("mass = 60.0", "mass = nan")}),
    Case("simulate-robot-missing", ("simulate", "--robot", "{tmp}/no.toml", "--v1", "0.1",
                                    "--v2", "0"), "file not found"),
    # --- grid specs ----------------------------------------------------------------------
    Case("grid-step-zero", ("map", "--v1", "0:1:0"), "--v1: STEP must be > 0"),
    Case("grid-step-negative", ("map", "--v2", "0:1:-0.1"), "--v2: STEP must be > 0"),
    Case("grid-start-beyond-stop", ("map", "--v1", "1:0:0.1"), "START must not exceed STOP"),
    Case("grid-not-numbers", ("map", "--v1", "a:b:c"), "must be numbers"),
    Case("grid-two-parts", ("map", "--v1", "0:1"), "START:STOP:STEP"),
    Case("grid-four-parts", ("map", "--v1", "0:1:0.1:2"), "START:STOP:STEP"),
    Case("grid-empty", ("map", "--v1", ""), "must be numbers"),
    Case("grid-nan", ("map", "--v1", "nan"), "must be finite"),
    Case("grid-inf-step", ("map", "--v1", "0:1:inf"), "must be finite"),
    Case("grid-overflow", ("map", "--v1", "1e400"), "must be finite"),
    Case("grid-too-fast", ("map", "--v1", "-5000:5000:1"), "within +-1000 m/s"),
    Case("grid-axis-too-long", ("map", "--v1", "0:1:1e-9"), "points"),
    Case("grid-too-many-points", ("map", "--v1", "-1:1:1e-4", "--v2", "-1:1:1e-4"),
         "points is more than the limit"),
    # --- unknown formats, methods, options, commands -------------------------------------
    Case("map-format", ("map", "--format", "xml"), "--format"),
    Case("map-method", ("map", "--method", "magic"), "--method"),
    Case("map-quantity", ("map", "--quantity", "speed"), "--quantity"),
    Case("show-format", ("robot", "show", "--format", "yaml"), "--format"),
    Case("simulate-model", ("simulate", "--v1", "0.1", "--v2", "0", "--model", "exact"),
         "--model"),
    Case("equivalent-format", ("equivalent", "--format", "csv"), "--format"),
    Case("verify-format", ("verify", "--format", "csv", "--out", "{tmp}/v"), "--format"),
    Case("unknown-command", ("mapp",), "did you mean 'map'"),
    Case("unknown-option", ("map", "--v3", "0"), "no such option"),
    Case("plot-not-png", ("simulate", "--v1", "0.1", "--v2", "0", "--duration", "0.1",
                          "--plot", "{tmp}/fig.pdf"), "--plot: must be a .png"),
    # --- numbers on the command line -----------------------------------------------------
    Case("simulate-missing-v2", ("simulate", "--v1", "0.1"), "missing option '--v2'"),
    Case("simulate-v1-text", ("simulate", "--v1", "fast", "--v2", "0"), "--v1"),
    Case("simulate-v1-nan", ("simulate", "--v1", "nan", "--v2", "0"), "--v1: must be finite"),
    Case("simulate-v2-inf", ("simulate", "--v1", "0", "--v2", "inf"), "--v2: must be finite"),
    Case("simulate-v1-absurd", ("simulate", "--v1", "1e300", "--v2", "0"), "within +-1000"),
    Case("simulate-duration-zero", ("simulate", "--v1", "0.1", "--v2", "0", "--duration",
                                    "0"), "--duration: must be > 0"),
    Case("simulate-duration-negative", ("simulate", "--v1", "0.1", "--v2", "0",
                                        "--duration", "-3"), "--duration: must be > 0"),
    Case("simulate-dt-nan", ("simulate", "--v1", "0.1", "--v2", "0", "--dt", "nan"),
         "--dt: must be finite"),
    Case("simulate-too-many-samples", ("simulate", "--v1", "0.1", "--v2", "0", "--duration",
                                       "1e9"), "samples"),
    Case("equivalent-spin-zero", ("equivalent", "--spin-speed", "0"), "spin_speed: must be > 0"),
    Case("equivalent-spin-nan", ("equivalent", "--spin-speed", "nan"), "must be finite"),
    Case("equivalent-spin-absurd", ("equivalent", "--spin-speed", "1e300"), "at most 1000"),
    # --- unwritable outputs --------------------------------------------------------------
    Case("output-folder-missing", ("map", "-o", "{tmp}/no/such/folder/m.csv"),
         "does not exist"),
    Case("output-under-a-file", ("robot", "template", "-o", "{tmp}/f.txt/r.toml"),
         "does not exist", {"f.txt": "a file\n"}),
    Case("output-is-folder", ("map", "-o", "{tmp}"), "is a directory"),
    Case("simulate-output-missing-folder", ("simulate", "--v1", "0.1", "--v2", "0",
                                            "-o", "{tmp}/no/t.csv"), "does not exist"),
    Case("plot-missing-folder", ("simulate", "--v1", "0.1", "--v2", "0", "--plot",
                                 "{tmp}/no/p.png"), "does not exist"),
    # --- the commands of issues 3, 6 and 7 -------------------------------------------
    Case("report-grid-small", ("report", "--grid", "1", "--out", "{tmp}/r"),
         "grid: must be a whole number >= 3"),
    Case("report-grid-text", ("report", "--grid", "abc", "--out", "{tmp}/r"), "--grid"),
    Case("report-robot-bad", ("report", "--robot", "{tmp}/r.toml", "--out", "{tmp}/o"),
         "mass: must be > 0", {"r.toml": robot_with("mass = 60.0", "mass = -60.0")}),
    Case("calibrate-missing-data", ("calibrate", "{tmp}/nosuch.csv"), "file not found"),
    Case("calibrate-model", ("calibrate", "warthog_asphalt", "--model", "magic"), "--model"),
    Case("calibrate-radius", ("calibrate", "warthog_asphalt", "--wheel-radius", "-1"),
         "--wheel-radius: must be > 0"),
    Case("calibrate-bad-csv", ("calibrate", "{tmp}/d.csv"), "needs the columns",
         {"d.csv": "a,b\n1,2\n"}),
    Case("calibrate-window", ("calibrate", "warthog_asphalt", "--window", "0"),
         "--window: must be > 0"),
    Case("calibrate-log-format", ("calibrate", "warthog_asphalt", "--log-format", "xls"),
         "--log-format"),
    # --- issue 14: calibrate --cv, predict, equivalent --vary ------------------------------
    Case("calibrate-cv", ("calibrate", "warthog_asphalt", "--cv", "1"), "--cv"),
    Case("calibrate-reversed-side", ("calibrate", "{tmp}/rev.csv", "--track", "0.5",
                                     "--model", "equivalent"), "reversed", {"rev.csv": _REVERSED}),
    Case("predict-no-fit", ("predict", "warthog_asphalt"), "--fit"),
    Case("predict-fit-missing", ("predict", "--fit", "{tmp}/nosuch.json", "warthog_asphalt"),
         "file not found"),
    Case("predict-not-a-fit", ("predict", "--fit", "{tmp}/f.json", "warthog_asphalt"),
         "not a skidsteer fit", {"f.json": '{"a": 1}'}),
    Case("predict-boot", ("predict", "--fit", "{tmp}/f.json", "warthog_asphalt", "--boot",
                          "5"), "--boot", {"f.json": _FIT}),
    Case("predict-reversed-data", ("predict", "--fit", "{tmp}/f.json", "{tmp}/rev.csv"),
         "reversed", {"f.json": _FIT, "rev.csv": _REVERSED}),
    Case("equivalent-vary-form", ("equivalent", "--vary", "friction"), "NAME=LO:HI"),
    Case("equivalent-vary-name", ("equivalent", "--vary", "frction=0.4:0.9"),
         "not a robot parameter"),
    Case("equivalent-vary-order", ("equivalent", "--vary", "friction=0.9:0.4"), "LO < HI"),
    Case("equivalent-vary-range", ("equivalent", "--vary", "cog_position=0.5:1.2"),
         "between 0 and 1"),
    Case("equivalent-samples", ("equivalent", "--vary", "friction=0.4:0.9", "--samples", "1"),
         "samples"),
    Case("export-no-radius", ("export", "ros2-control", "--robot", "utar"),
         "wheel_radius: is needed"),
    Case("export-robot-and-fit", ("export", "ros2-control", "--robot", "husky", "--fit",
                                  "{tmp}/f.json"), "mutually exclusive", {"f.json": "{}"}),
    Case("export-fit-missing", ("export", "ros2-control", "--fit", "{tmp}/nosuch.json"),
         "file not found"),
    Case("export-radius-nan", ("export", "ros2-control", "--robot", "husky",
                               "--wheel-radius", "nan"), "wheel_radius: must be finite"),
    Case("export-icr-robot", ("export", "icr", "--robot", "nosuch"),
         "robot: is neither a preset nor a toml file"),
    Case("track-path", ("track", "--path", "spiral"), "did you mean 'circle'"),
    Case("track-speed", ("track", "--speed", "-1"), "--speed: must be > 0"),
    # --- robot files, version 2 (doc/robots.md), and the robot commands of issue 13 ----
    Case("v2-overlapping-wheels", ("robot", "show", "{tmp}/r.toml"),
         "wheel[1]: overlaps wheel[0]", {"r.toml": _V2_HEAD + _wheels(
             (0.2, 0.25, "left"), (0.2, 0.25, "right"), (-0.2, -0.25, "right"))}),
    Case("v2-one-side-empty", ("robot", "show", "{tmp}/r.toml"),
         "the right side has no wheel", {"r.toml": _V2_HEAD + _wheels(
             (0.2, 0.25, "left"), (-0.2, 0.25, "left"))}),
    Case("v2-loads-off-weight", ("robot", "show", "{tmp}/r.toml"),
         "load: must balance the weight", {"r.toml": _V2_HEAD + _wheels(
             (0.2, 0.25, "left", 100.0), (0.2, -0.25, "right", 100.0),
             (-0.2, 0.25, "left", 100.0), (-0.2, -0.25, "right", 100.0))}),
    Case("v2-track-backwards", ("robot", "show", "{tmp}/r.toml"),
         "track[0].x_front: must be greater than x_rear", {"r.toml": _V2_HEAD +
         '[[track]]\nside = "left"\nx_front = -0.3\nx_rear = 0.3\ny = 0.3\n'
         '[[track]]\nside = "right"\nx_front = 0.3\nx_rear = -0.3\ny = -0.3\n'}),
    _robot_case("v2-unknown-tyre-law", "friction = 0.61", 'friction = 0.61\ntyre_law = "pacejka"',
                "tyre_law: must be one of"),
    _robot_case("v2-transfer-no-height", "friction = 0.61",
                "friction = 0.61\nload_transfer = true", "cog_height: is missing"),
    Case("v2-wheel-side", ("robot", "show", "{tmp}/r.toml"), "wheel[0].side",
         {"r.toml": _V2_HEAD + _wheels((0.2, 0.25, "middle"))}),
    Case("template-kind", ("robot", "template", "--kind", "eight-wheel"), "--kind"),
    Case("from-urdf-missing", ("robot", "from-urdf", "{tmp}/nosuch.urdf"), "is not a file"),
    Case("from-urdf-mesh", ("robot", "from-urdf", str(_URDF / "osr.urdf.xacro")),
         "--wheel-radius: is needed"),
    Case("from-urdf-joint", ("robot", "from-urdf", str(_URDF / "husky.urdf.xacro"),
                             "--left-joints", "nosuch", "--right-joints",
                             "front_right_wheel_joint"), "--left-joints: names no joint"),
    Case("from-urdf-base", ("robot", "from-urdf", str(_URDF / "husky.urdf.xacro"),
                            "--base-link", "chassis"), "--base-link: names no link"),
    Case("from-urdf-output", ("robot", "from-urdf", str(_URDF / "husky.urdf.xacro"), "-o",
                              "{tmp}"), "is a directory"),
    Case("track-path-file", ("track", "--path", "{tmp}/nosuch.csv"), "file not found"),
    Case("deadreckon-duration", ("deadreckon", "--duration", "0"), "--duration: must be > 0"),
    Case("deadreckon-seed", ("deadreckon", "--seed", "x"), "--seed"),
    # --- issue 15: report --range, deadreckon --plot/-o ------------------------------
    Case("report-range-zero", ("report", "--range", "0", "--out", "{tmp}/r"),
         "--range: must be > 0"),
    Case("report-range-nan", ("report", "--range", "nan", "--out", "{tmp}/r"),
         "--range: must be finite"),
    Case("report-range-absurd", ("report", "--range", "1e300", "--out", "{tmp}/r"),
         "at most 1000"),
    Case("deadreckon-plot-not-png", ("deadreckon", "--plot", "{tmp}/p.txt"),
         "--plot: must be a .png file name"),
    Case("deadreckon-output-missing-folder", ("deadreckon", "-o", "{tmp}/no/d.csv"),
         "does not exist"),
    Case("track-plot-not-png", ("track", "--plot", "{tmp}/p.jpg"),
         "--plot: must be a .png file name"),
    # --- issue 11: outputs, values, schemas (more in test_trust.py) ------------------
    Case("output-trailing-slash", ("map", "-o", "{tmp}/new/"), "ends in '/'"),
    Case("output-is-robot-input", ("map", "--robot", "{tmp}/r.toml", "-o", "{tmp}/r.toml"),
         "is also an input", {"r.toml": GOOD_ROBOT}),
    Case("calibrate-output-is-data", ("calibrate", "{tmp}/d.csv", "-o", "{tmp}/d.csv"),
         "is also an input", {"d.csv": "v_left,v_right,v_x,v_y,yaw_rate\n0.1,0.2,0.1,0,0.2\n"}),
    Case("export-output-is-fit", ("export", "icr", "--fit", "{tmp}/f.json", "-o",
                                  "{tmp}/f.json"), "is also an input",
         {"f.json": '{"parameters": {"b_eq": 0.8}}'}),
    Case("verify-bad-robot-no-folder", ("verify", "--robot", "{tmp}/r.toml", "--out",
                                        "{tmp}/DIR"), "mass: must be > 0",
         {"r.toml": robot_with("mass = 60.0", "mass = -60.0")}),
    Case("calibrate-log-speed-huge", ("calibrate", "{tmp}/d.csv"), "v_left: must be within",
         {"d.csv": "v_left,v_right,v_x,v_y,yaw_rate\n1e300,0.2,0.1,0,0.2\n"}),
    Case("export-fit-b-eq-tiny", ("export", "ros2-control", "--fit", "{tmp}/f.json",
                                  "--wheel-radius", "0.1"), "b_eq: must be between",
         {"f.json": '{"parameters": {"b_eq": 1e-300}}'}),
    Case("export-fit-value-bool", ("export", "icr", "--fit", "{tmp}/f.json"),
         "b_eq: must be a finite real number", {"f.json": '{"parameters": {"b_eq": true}}'}),
    Case("export-fit-nested", ("export", "icr", "--fit", "{tmp}/f.json"),
         "nested too deeply", {"f.json": "[" * 5000 + "]" * 5000}),
    Case("export-controller-name", ("export", "ros2-control", "--robot", "husky",
                                    "--controller-name", "a:b"), "ROS 2 node name"),
    Case("grid-not-representable", ("map", "--v1", "999.9999999999:1000:1e-13"),
         "the same double"),
    # --- issue 20: gyro calibration and the protocol ---------------------------------------
    Case("calibrate-no-gyro-no-pose", ("calibrate", "{tmp}/w.csv", "-o", "{tmp}/f.json"),
         "no yaw ground truth", {"w.csv": _gyro_log(gyro=False)}),
    Case("calibrate-gyro-degrees", ("calibrate", "{tmp}/g.csv", "-o", "{tmp}/f.json"),
         "more than 50 rad/s", {"g.csv": _gyro_log(scale=180.0)}),
    Case("calibrate-gyro-degrees-ratio", ("calibrate", "{tmp}/g.csv", "--track", "0.55",
                                          "-o", "{tmp}/f.json"),
         "57.3 would be deg/s", {"g.csv": _gyro_log(scale=57.29578 * 0.55 / 0.8 * 1.2)}),
    Case("calibrate-gyro-wrong-rate", ("calibrate", "{tmp}/w.csv", "--imu", "{tmp}/i.csv",
                                       "-o", "{tmp}/f.json"),
         "gyro stamps: span", {"w.csv": _gyro_log(gyro=False), "i.csv": _imu_file(10.0)}),
    Case("calibrate-clock-jump", ("calibrate", "{tmp}/g.csv", "-o", "{tmp}/f.json"),
         "clock jumps back", {"g.csv": _gyro_log(jump=True)}),
    Case("calibrate-yaw-source-imu-no-gyro", ("calibrate", "{tmp}/w.csv", "--yaw-source",
                                              "imu"), "has no gyro",
         {"w.csv": _gyro_log(gyro=False)}),
    Case("calibrate-distance", ("calibrate", "{tmp}/g.csv", "--distance", "-3"),
         "--distance: must be > 0", {"g.csv": _gyro_log()}),
    Case("protocol-beyond-limits", ("protocol", "--robot", "husky", "--v-max", "5",
                                    "--csv", "{tmp}/p.csv"), "beyond the robot's limit"),
    Case("protocol-duration", ("protocol", "--robot", "husky", "--duration", "5",
                               "--csv", "{tmp}/p.csv"), "duration: must be between"),
    Case("protocol-robot", ("protocol", "--robot", "nosuch", "--csv", "{tmp}/p.csv"),
         "nosuch"),
    # --- issue 21: a description is data; limits before work (more in test_trust.py) ---
    Case("from-urdf-exec", ("robot", "from-urdf", "{tmp}/r.urdf.xacro"), "does not run",
         {"r.urdf.xacro": _XACRO.format(name="${[c for c in ().__class__.__bases__]}",
                                        body="")}),
    Case("from-urdf-load-yaml", ("robot", "from-urdf", "{tmp}/r.urdf.xacro"),
         "does not run", {"r.urdf.xacro": _XACRO.format(
             name="${xacro.load_yaml('s.txt')}", body=""), "s.txt": "secret"}),
    Case("from-urdf-env", ("robot", "from-urdf", "{tmp}/r.urdf.xacro"),
         "$(env HOME) is not run", {"r.urdf.xacro": _XACRO.format(name="$(env HOME)",
                                                                  body="")}),
    Case("from-urdf-include-outside", ("robot", "from-urdf", "{tmp}/r.urdf.xacro"),
         "reads outside the description's folder", {"r.urdf.xacro": _XACRO.format(
             name="r", body='<xacro:include filename="/etc/hostname"/>')}),
    Case("from-urdf-find", ("robot", "from-urdf", "{tmp}/r.urdf.xacro"),
         "pass --package pkg=DIR", {"r.urdf.xacro": _XACRO.format(
             name="r", body='<xacro:include filename="$(find pkg)/x.xacro"/>')}),
    Case("from-urdf-package-form", ("robot", "from-urdf", "{tmp}/r.urdf.xacro",
                                    "--package", "pkg"), "--package: must be NAME=VALUE",
         {"r.urdf.xacro": _XACRO.format(name="r", body="")}),
    Case("from-urdf-package-folder", ("robot", "from-urdf", "{tmp}/r.urdf.xacro",
                                      "--package", "pkg={tmp}/nosuch"),
         "--package: pkg: is not a folder", {"r.urdf.xacro": _XACRO.format(name="r",
                                                                          body="")}),
    Case("from-urdf-arg-form", ("robot", "from-urdf", "{tmp}/r.urdf.xacro", "--arg",
                                "=1"), "--arg: must be NAME=VALUE",
         {"r.urdf.xacro": _XACRO.format(name="r", body="")}),
    Case("from-urdf-arg-on-urdf", ("robot", "from-urdf", "{tmp}/r.urdf", "--arg", "a=1"),
         "applies to xacro files only", {"r.urdf": '<robot name="r"><link name="b"/>'
                                                   '</robot>'}),
    Case("from-urdf-mass-text", ("robot", "from-urdf", "{tmp}/r.urdf"),
         "mass: must be a number", {"r.urdf": '<robot name="r"><link name="b"><inertial>'
                                              '<mass value="ten"/></inertial></link></robot>'}),
    Case("from-urdf-duplicate-link", ("robot", "from-urdf", "{tmp}/r.urdf"),
         "link b: is defined twice", {"r.urdf": '<robot name="r"><link name="b"/>'
                                                '<link name="b"/></robot>'}),
    Case("from-urdf-unknown-child", ("robot", "from-urdf", "{tmp}/r.urdf"),
         "has an unknown child link", {"r.urdf": '<robot name="r"><link name="b"/><joint '
                                                 'name="j" type="fixed"><parent link="b"/>'
                                                 '<child link="c"/></joint></robot>'}),
    Case("v2-wheel-1e308", ("robot", "show", "{tmp}/r.toml"), "must be within +-500 m",
         {"r.toml": _V2_HEAD + _wheels((1e308, 0.25, "left"), (0.2, -0.25, "right"),
                                       (-0.2, 0.25, "left"), (-0.2, -0.25, "right"))}),
    Case("v2-tracks-same-y", ("robot", "show", "{tmp}/r.toml"), "at least 0.001 m apart",
         {"r.toml": _V2_HEAD + '[[track]]\nside = "left"\nx_front = 0.3\nx_rear = -0.3\n'
          'y = 0.0\n[[track]]\nside = "right"\nx_front = 0.3\nx_rear = -0.3\ny = 0.0\n'}),
    Case("v2-load-5e-324", ("robot", "show", "{tmp}/r.toml"), "must be at least 1e-06",
         {"r.toml": _V2_HEAD + _wheels((0.2, 0.25, "left", 5e-324),
                                       (0.2, -0.25, "right", 294.3),
                                       (-0.2, 0.25, "left", 294.3),
                                       (-0.2, -0.25, "right", 5e-324))}),
    Case("equivalent-samples-huge", ("equivalent", "--vary", "friction=0.4:0.9",
                                     "--samples", "1000000000"), "--samples: must be <="),
    Case("equivalent-seed-negative", ("equivalent", "--vary", "friction=0.4:0.9",
                                      "--seed", "-1"), "--seed: must be >= 0"),
    Case("deadreckon-duration-huge", ("deadreckon", "--duration", "1e9"),
         "--duration: asks for 5e+10 samples"),
    Case("deadreckon-seed-negative", ("deadreckon", "--seed", "-1"), "--seed: must be >= 0"),
    Case("simulate-duration-huge", ("simulate", "--v1", "0.1", "--v2", "0.2", "--duration",
                                    "1e9"), "at most 10,000,000"),
    Case("track-duration-huge", ("track", "--duration", "1e9"), "--duration: asks for"),
    Case("predict-seed-negative", ("predict", "husky_deflated_tile", "--fit", "{tmp}/f.json",
                                   "--seed", "-1"), "--seed: must be >= 0",
         {"f.json": '{"model": "equivalent", "parameters": {"b_eq": 0.9}, "uncertainty": '
                    '{}, "rmse": {}, "robot": null, "data": {}}'}),
    Case("predict-fit-b-eq-string", ("predict", "husky_deflated_tile", "--fit",
                                     "{tmp}/f.json"), "parameters.b_eq: must be a finite real",
         {"f.json": '{"model": "equivalent", "parameters": {"b_eq": "0.9"}, "uncertainty": '
                    '{}, "rmse": {}, "robot": null, "data": {}}'}),
    # issue 21: a C name whose generated identifiers collide with the runtime's (ss_map)
    Case("export-c-name-collides", ("export", "c", "--robot", "utar", "--name", "ss",
                                    "-o", "{tmp}/out"), "would collide with the runtime"),
    # --- issue 25: the first hour ----------------------------------------------------
    Case("export-c-fit-b-eq-tiny", ("export", "c", "--fit", "{tmp}/f.json", "-o",
                                    "{tmp}/c"), "parameters.b_eq: must be between",
         {"f.json": '{"model": "all", "fits": {"equivalent": {"parameters": '
                    '{"b_eq": 1e-300}}}}'}),
    Case("export-c-fit-b-eq-string", ("export", "c", "--fit", "{tmp}/f.json", "-o",
                                      "{tmp}/c"), "b_eq: must be a finite real number",
         {"f.json": '{"model": "equivalent", "parameters": {"b_eq": "0.9"}}'}),
    Case("export-c-model-not-in-fit", ("export", "c", "--fit", "{tmp}/f.json", "--model",
                                       "dynamic", "-o", "{tmp}/c"), "model: is not",
         {"f.json": '{"model": "equivalent", "parameters": {"b_eq": 0.9}}'}),
    Case("export-c-no-parent", ("export", "c", "--robot", "utar", "-o", "{tmp}/a/b/c"),
         "does not exist"),
    Case("calibrate-dataset-typo", ("calibrate", "warthog_asfalt"),
         "did you mean 'warthog_asphalt'"),
    Case("predict-dataset-typo", ("predict", "husky_deflated_tiles", "--fit", "{tmp}/f.json"),
         "did you mean 'husky_deflated_tile'", {"f.json": _FIT}),
    Case("calibrate-wheel-radius-flag", ("calibrate", "{tmp}/d.csv"),
         "--wheel-radius: is needed",
         {"d.csv": "wheel_left_rad_s,wheel_right_rad_s,v_x,v_y,yaw_rate\n1,2,0.1,0,0.2\n"}),
    Case("simulate-dt-flag", ("simulate", "--v1", "0.1", "--v2", "0.2", "--dt", "1e-7"),
         "use a longer --dt"),
    Case("verify-no-parent", ("verify", "--out", "{tmp}/a/b"), "folder"),
    Case("report-no-parent", ("report", "--out", "{tmp}/a/b"), "does not exist"),
    Case("map-fit-equivalent", ("map", "--fit", "{tmp}/f.json"),
         "only a dynamic fit has a robot to map", {"f.json": _FIT}),
    Case("predict-other-robot", ("predict", "husky_deflated_tile", "--fit", "{tmp}/f.json"),
         "is a fit of 'Clearpath Warthog W200'",
         {"f.json": '{"model": "equivalent", "parameters": {"b_eq": 1.76}, "track": 1.136, '
                    '"uncertainty": {}, "rmse": {}, "data": {}, "robot": {"name": "Clearpath Warthog W200", "mass": 260.0, '
                    '"yaw_inertia": 93.7, "track": 1.13642, "wheelbase": 0.914734, '
                    '"cog_position": 0.5, "friction": 0.61, "slip_stiffness": 21666.7}}'}),
    # --- issue 19: terrains --------------------------------------------------------------
    Case("terrain-unknown", ("equivalent", "--robot", "warthog", "--terrain", "asfalt"),
         "known terrains: asphalt"),
    Case("terrain-missing-field", ("equivalent", "--terrain", "{tmp}/t.toml"),
         "rolling_resistance: is missing", {"t.toml": 'name = "x"\nfriction = 0.5\n'
                                            'friction_lateral = 0.6\n'
                                            'slip_stiffness_per_load = 30.0\n'}),
    Case("terrain-out-of-range", ("predict", "--robot", "husky", "--terrain", "{tmp}/t.toml",
                                  "husky_deflated_tile"), "friction: must be a number in",
         {"t.toml": 'name = "x"\nfriction = -0.5\nfriction_lateral = 0.6\n'
                    'rolling_resistance = 0.01\nslip_stiffness_per_load = 30.0\n'}),
    Case("predict-robot-and-fit", ("predict", "--robot", "husky", "--fit", "{tmp}/f.json",
                                   "husky_deflated_tile"), "--robot", {"f.json": _FIT}),
]


def _prepare(case: Case, tmp_path) -> list[str]:
    for name, content in case.files.items():
        p = tmp_path / name
        if isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content, encoding="utf-8")
    return [str(a).replace("{tmp}", str(tmp_path)) for a in case.args]


@pytest.mark.parametrize("case", CLI_CASES, ids=[c.id for c in CLI_CASES])
def test_cli_bad_input(case, tmp_path, run_cli):
    args = _prepare(case, tmp_path)
    before = sorted(p.name for p in tmp_path.iterdir())
    status, out, err = run_cli(*args)
    lines = err.splitlines()
    assert status == 2, (status, err)
    assert len(lines) == 1, err
    assert lines[0].startswith("skidsteer: error: "), err
    assert "Traceback" not in err and "Traceback" not in out
    assert case.expect.lower() in lines[0].lower(), lines[0]
    # nothing was written (no output file, no temporary file left behind)
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_corpus_is_large_and_ids_unique():
    assert len(CLI_CASES) >= 40
    for ids in ([c.id for c in CLI_CASES], [c[0] for c in LIB_CASES]):
        assert len(ids) == len(set(ids))


@pytest.mark.skipif(os.geteuid() == 0, reason="root can read a file without permissions")
def test_cli_unreadable_robot_file(tmp_path, run_cli):
    p = tmp_path / "r.toml"
    p.write_text(GOOD_ROBOT)
    p.chmod(0)
    status, _, err = run_cli("robot", "show", str(p))
    assert status == 2 and "cannot be read" in err and len(err.splitlines()) == 1


# ----- library level --------------------------------------------------------------------
def _utar():
    from skidsteer import Robot

    return Robot.preset("utar")


def _lib_cases():
    from skidsteer import Robot, Schedule, simulate, simulate_batch
    from skidsteer.kinematic.equivalent import equivalent_drive
    from skidsteer.base.grid import check_grid_size, parse_range
    from skidsteer.base.io import atomic_open, read_toml
    from skidsteer.kinematic.diffdrive import DiffDrive, integrate_twist, kinematic_simulate
    from skidsteer.calibration.logs import load_steady_csv
    from skidsteer.kinematic.qkmap import SteadyStateMap, format_table
    from skidsteer.kinematic.models import simulate_model
    from skidsteer.solve.trajectory import time_grid
    from skidsteer.solve.steady import solve_steady_state
    from skidsteer.solve.by_simulation import steady_state_by_simulation

    good = dict(name="r", mass=60.0, yaw_inertia=2.0, track=0.5, wheelbase=0.4,
                cog_position=0.54, friction=0.61, slip_stiffness=5000.0)
    nan = float("nan")
    return [
        ("robot-from-dict-typo", lambda: Robot.from_dict({**good, "masss": 1}),
         r"masss: is not a robot key; did you mean 'mass'"),
        ("robot-from-dict-missing", lambda: Robot.from_dict({k: v for k, v in good.items()
                                                             if k != "track"}),
         r"track: is missing"),
        ("robot-from-dict-not-dict", lambda: Robot.from_dict([1, 2]), r"robot: must be a table"),
        ("robot-nan-friction", lambda: Robot(**{**good, "friction": nan}),
         r"friction: must be finite"),
        ("robot-numpy-bool", lambda: Robot(**{**good, "mass": np.bool_(True)}),
         r"mass: must be a real number"),
        ("robot-cog-outside", lambda: Robot(**{**good, "cog_position": 1.2}),
         r"cog_position: must be strictly between 0 and 1"),
        ("robot-replace-typo", lambda: _utar().replace(wheel_base=0.3),
         r"wheel_base: is not a robot key; did you mean 'wheelbase'"),
        ("robot-load-unknown", lambda: Robot.load("husky2"), r"robot: is neither a preset"),
        ("steady-nan-speed", lambda: solve_steady_state("utar", [0.1, nan], 0.1),
         r"v1: must be finite"),
        ("steady-inf-speed", lambda: solve_steady_state("utar", 0.1, np.inf),
         r"v2: must be finite"),
        ("steady-text-speed", lambda: solve_steady_state("utar", "fast", 0.1),
         r"v1: must be numbers"),
        ("steady-shapes", lambda: solve_steady_state("utar", np.zeros(3), np.zeros(4)),
         r"v2: must broadcast"),
        ("steady-max-iter-float", lambda: solve_steady_state("utar", 0.1, 0.1, max_iter=10.0),
         r"max_iter: must be a whole number"),
        ("steady-max-iter-zero", lambda: solve_steady_state("utar", 0.1, 0.1, max_iter=0),
         r"max_iter: must be >= 1"),
        ("steady-tol-negative", lambda: solve_steady_state("utar", 0.1, 0.1, tol=-1),
         r"tol: must be > 0"),
        ("steady-guess-nan", lambda: solve_steady_state("utar", 0.1, 0.1,
                                                        guess=(nan, 0.0, 0.0)),
         r"guess: must be finite"),
        ("steady-guess-pair", lambda: solve_steady_state("utar", 0.1, 0.1, guess=(0.0, 0.0)),
         r"guess: must be a tuple"),
        ("sim-steady-method", lambda: steady_state_by_simulation("utar", 0.1, 0.1,
                                                                 method="euler"),
         r"method: must be 'batch' or 'solve_ivp'"),
        ("sim-steady-band", lambda: steady_state_by_simulation("utar", 0.1, 0.1,
                                                               settle_band=2.0),
         r"settle_band: must be < 1"),
        ("simulate-method", lambda: simulate("utar", (0.1, 0.1), 1.0, method="RK44"),
         r"method: must be one of .*did you mean 'RK45'"),
        ("simulate-state0-shape", lambda: simulate("utar", (0.1, 0.1), 1.0, state0=[0, 0]),
         r"state0: must have 6 rows"),
        ("simulate-state0-nan", lambda: simulate_batch("utar", (0.1, 0.1), 0.1,
                                                       state0=[0, 0, 0, nan, 0, 0]),
         r"state0: must be finite"),
        ("simulate-rtol", lambda: simulate("utar", (0.1, 0.1), 1.0, rtol=0.0),
         r"rtol: must be > 0"),
        ("simulate-inputs-triple", lambda: simulate_batch("utar", (0.1, 0.1, 0.2), 1.0),
         r"inputs: must be a pair"),
        ("simulate-function-nan", lambda: simulate("utar", lambda t: (nan, 0.0), 0.1),
         r"inputs: function returned a bad v1"),
        ("simulate-model", lambda: simulate_model("utar", (0.1, 0.1), 1.0, model="magic"),
         r"model: must be 'dynamic', 'quasi' or 'diff'"),
        ("time-grid-samples", lambda: time_grid(1e9, 1e-3), r"duration / sample_dt"),
        ("schedule-times", lambda: Schedule([0, 2, 1], [0, 0, 0], [0, 0, 0]),
         r"times: must be finite and strictly increasing"),
        ("schedule-speed-nan", lambda: Schedule([0, 1], [0, nan], [0, 0]),
         r"v1: must be finite"),
        ("schedule-rows", lambda: Schedule([0, 1], [0, 0, 0], [0, 0, 0]),
         r"v1: must have one row per time"),
        ("diffdrive-track", lambda: DiffDrive(0.0), r"track: must be > 0"),
        ("diffdrive-nan", lambda: DiffDrive(0.5).twist([0.1, nan], 0.0), r"v1: must be finite"),
        ("integrate-twist-nan", lambda: integrate_twist((0, 0, 0), (nan, 0, 0), 0.1),
         r"twist\[0\]: must be finite"),
        ("kinematic-model", lambda: kinematic_simulate(object(), (0.1, 0.1), 1.0),
         r"model: must have a method twist"),
        ("grid-parse", lambda: parse_range("0:1:0", name="axis"), r"axis: STEP must be > 0"),
        ("grid-size", lambda: check_grid_size(10**5, 10**5), r"grid: .* points is more"),
        ("map-axis-uneven", lambda: SteadyStateMap.build("utar", [0, 0.1, 0.3], [0, 0.1]),
         r"v1: must be evenly spaced"),
        ("map-axis-decreasing", lambda: SteadyStateMap.build("utar", [0.2, 0.1], [0, 0.1]),
         r"v1: must be strictly increasing"),
        ("map-method", lambda: SteadyStateMap.build("utar", method="lsq"),
         r"method: must be 'solve' or 'simulate'"),
        ("map-outside", lambda: SteadyStateMap.build("utar").twist(0.7, 0.0),
         r"v1: is outside the map's grid"),
        ("map-query-nan", lambda: SteadyStateMap.build("utar").twist(0.1, nan),
         r"v2: must be finite"),
        ("map-render-format", lambda: SteadyStateMap.build("utar", [0.0], [0.0]).render("xls"),
         r"format: must be 'table', 'csv' or 'json'"),
        ("map-error-one-point", lambda: SteadyStateMap.build("utar", [0.0], [0.0],
                                                             estimate_error=True),
         r"grid: needs at least 2 x 2 points"),
        ("table-decimals", lambda: format_table([0], [0], [[0.0]], decimals=2.5),
         r"decimals: must be a whole number"),
        ("equivalent-n", lambda: equivalent_drive("utar", n=1), r"n: must be >= 2"),
        ("equivalent-n-bool", lambda: equivalent_drive("utar", n=True),
         r"n: must be a whole number"),
        ("atomic-mode", lambda: atomic_open("x.txt", "a").__enter__(), r"mode: must be"),
        ("read-toml-missing", lambda: read_toml("/nonexistent/dir/r.toml"), r"file not found"),
        ("logs-unknown-file", lambda: load_steady_csv("/nonexistent/windows.csv"),
         r"file not found"),
        ("steady-complex-speed", lambda: solve_steady_state("utar", 0.1 + 1j, 0.1),
         r"v1: must be numbers \(m/s\), not complex"),
        ("steady-bool-speed", lambda: solve_steady_state("utar", True, 0.1),
         r"v1: must be numbers \(m/s\), not booleans"),
        ("steady-string-number", lambda: solve_steady_state("utar", "0.1", 0.1),
         r"v1: must be numbers \(m/s\), not strings"),
        ("simulate-state0-speed", lambda: simulate("utar", (0.1, 0.1), 1.0,
                                                   state0=[0, 0, 0, 1e300, 0, 0]),
         r"state0: speeds V_F, V_S \(m/s\) must be within"),
        ("grid-not-representable", lambda: parse_range("999.9999999999:1000:1e-13"),
         r"range: cannot be honoured in double precision"),
        ("atomic-trailing-slash", lambda: atomic_open("out/").__enter__(), r"ends in '/'"),
        # issue 21: limits before work, in the library too
        ("deadreckon-duration-huge", lambda: _dead_reckoning("utar", duration=1e9),
         r"duration: asks for 5e\+10 samples"),
        ("deadreckon-seed-negative", lambda: _dead_reckoning("utar", seed=-1),
         r"seed: must be >= 0"),
        ("band-samples-huge", lambda: _equivalent_band("utar", {"friction": (0.4, 0.9)},
                                                       n=10**9), r"samples: must be <="),
        ("band-seed-negative", lambda: _equivalent_band("utar", {"friction": (0.4, 0.9)},
                                                        seed=-1), r"seed: must be >= 0"),
        ("urdf-package-name", lambda: _robot_from_urdf(_URDF / "husky.urdf.xacro",
                                                       packages={"a b": "."}),
         r"--package: must be NAME=DIR"),
        ("urdf-arg-name", lambda: _robot_from_urdf(_URDF / "husky.urdf.xacro",
                                                   args={"1x": "v"}),
         r"--arg: must be NAME=VALUE"),
    ]


def _dead_reckoning(*a, **kw):
    from skidsteer.kinematic.odometry import dead_reckoning

    return dead_reckoning(*a, **kw)


def _equivalent_band(*a, **kw):
    from skidsteer.kinematic.bands import equivalent_band

    return equivalent_band(*a, **kw)


def _robot_from_urdf(*a, **kw):
    from skidsteer.model.urdf import robot_from_urdf

    return robot_from_urdf(*a, **kw)


LIB_CASES = _lib_cases()


@pytest.mark.parametrize("cid,func,match", LIB_CASES, ids=[c[0] for c in LIB_CASES])
def test_library_bad_input(cid, func, match):
    with pytest.raises(InputError, match=match) as info:
        func()
    msg = str(info.value)
    assert "\n" not in msg
    assert info.value.field and info.value.rule


def test_map_file_errors(tmp_path):
    from skidsteer.kinematic.qkmap import SteadyStateMap

    bad = tmp_path / "m.json"
    bad.write_text("{not json")
    with pytest.raises(InputError, match="is not valid JSON"):
        SteadyStateMap.load(bad)
    bad.write_text('{"format": "other"}')
    with pytest.raises(InputError, match="is not a skidsteer map"):
        SteadyStateMap.load(bad)
    csv = tmp_path / "m.csv"
    csv.write_text("v1,v2,V_F,V_S,yaw_rate\n0,0,x,0,0\n")
    with pytest.raises(InputError, match="not a number"):
        SteadyStateMap.load(csv)
    with pytest.raises(InputError, match="must end in .json or .csv"):
        SteadyStateMap.load(tmp_path / "m.xlsx")


def test_check_finite_refuses_what_it_should():
    from skidsteer.base.errors import check_finite, check_int

    for bad in (float("nan"), math.inf, True, "1", None, [1.0], 10 ** 400):
        with pytest.raises(InputError):
            check_finite("x", bad)
    assert check_finite("x", np.float32(2.5)) == 2.5
    assert check_int("n", np.int64(3)) == 3
    for bad in (3.0, True, "3", None):
        with pytest.raises(InputError):
            check_int("n", bad)
