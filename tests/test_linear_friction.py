"""Six-wheel and tracked robots as printed (issue 25, items 5 and 7): the linear-friction
limit of b_eq from the contact points, axle loads per axle, the b_eq heat map's colour
scale, and the robot-file templates."""

import re

import numpy as np
import pytest
import tomllib

import skidsteer as ss
from skidsteer.kinematic.equivalent import linear_friction_b_eq
from skidsteer.model.robot import robot_template


def _six(d=0.2, b=0.5, mass=80.0):
    """Six equal wheels at x = d, 0, -d, y = +-b/2 (doc/robots.md, "A six-wheel robot with
    its middle axle at the COG")."""
    wheels = [{"x": x, "y": s * b / 2, "side": "left" if s > 0 else "right"}
              for x in (d, 0.0, -d) for s in (1, -1)]
    return ss.Robot.from_dict({"name": "six", "mass": mass, "yaw_inertia": 2.0,
                               "friction": 0.61, "slip_stiffness": 5000.0, "wheel": wheels})


def test_four_wheel_limit_is_b_plus_a2_over_b():
    # MODEL.md "Notes": b + a^2/b (0.820 m for U.T.A.R.), for any p
    for p in (0.3, 0.54, 0.7):
        rob = ss.Robot.preset("utar").replace(cog_position=p)
        assert linear_friction_b_eq(rob) == pytest.approx(rob.track + rob.wheelbase ** 2
                                                          / rob.track, rel=1e-12)


def test_six_wheel_limit_is_b_plus_8d2_over_3b():
    # doc/robots.md: b + 8 d^2/(3b) = 0.7133 m for d = 0.2, b = 0.5 m (not b + a^2/b)
    d, b = 0.2, 0.5
    rob = _six(d, b)
    want = b + 8 * d * d / (3 * b)
    assert linear_friction_b_eq(rob) == pytest.approx(want, rel=1e-12)
    assert abs(want - (b + (2 * d) ** 2 / b)) > 0.1          # the four-wheel formula is off
    st = ss.solve_steady_state(rob, -1e-5, 1e-5)              # the solver at a tiny spin
    assert 2e-5 / float(st.yaw_rate) == pytest.approx(want, rel=1e-4)


@pytest.mark.parametrize("preset", ["osr", "bunker"])
def test_limit_matches_solver_for_presets(preset):
    """From the contact points, as the solver sees them (eq. 3.1 at v = 1e-5 m/s)."""
    st = ss.solve_steady_state(preset, -1e-5, 1e-5)
    assert linear_friction_b_eq(preset) == pytest.approx(2e-5 / float(st.yaw_rate),
                                                          rel=1e-4)


def test_robot_show_prints_each_axle(run_cli, tmp_path):
    """A symmetric six-wheel robot: three axles of M g / 3 each (the equal-stiffness loads
    of equal wheels symmetric about the COG), the middle one not counted as rear."""
    rob = _six()
    f = tmp_path / "six.toml"
    from skidsteer.model.robotfile import robot_toml

    f.write_text(robot_toml(rob))
    status, out, err = run_cli("robot", "show", f)
    assert status == 0, err
    third = rob.mass * rob.gravity / 3
    rows = re.findall(r"x ([+-][\d.]+) m: ([\d.]+) N", out)
    assert [float(x) for x, _ in rows] == pytest.approx([0.2, 0.0, -0.2], abs=1e-4)
    assert [float(w) for _, w in rows] == pytest.approx([third] * 3, abs=0.01)
    assert "front axle load" not in out and "rear axle load" not in out
    axles = rob.describe()["axles"]
    assert [a["wheels"] for a in axles] == [["1", "2"], ["3", "4"], ["5", "6"]]
    status, out, _ = run_cli("robot", "show", "utar")        # four wheels: unchanged
    assert "front axle load" in out and "rear axle load" in out


def test_report_numbers_use_contact_points():
    """The number the report and map_equivalent_track.png state is linear_friction_b_eq."""
    from skidsteer.report import figures

    rob = ss.Robot.preset("osr")
    assert linear_friction_b_eq(rob) < rob.track + rob.wheelbase ** 2 / rob.track - 0.1
    from pathlib import Path

    src = Path(figures.__file__).read_text()
    assert "linear_friction_b_eq(robot)" in src and "a * a / track" not in src


def test_robust_colour_limits_ignore_the_diagonal_band():
    """A b_eq map whose band beside v1 = v2 is far above the rest: the colour limits are
    set by the rest (seeded noise), so the map is not one colour."""
    from skidsteer.report.figures import robust_limits

    rng = np.random.default_rng(5)
    ax = np.linspace(-0.5, 0.5, 41)
    V1, V2 = np.meshgrid(ax, ax, indexing="ij")
    beq = 0.76 + 0.002 * rng.random(V1.shape)
    near = np.abs(V2 - V1) < 0.06
    beq[near] = 0.98
    beq[np.abs(V2 - V1) < 1e-9] = np.nan
    lo, hi = robust_limits(beq, ax, ax)
    assert 0.76 <= lo < hi <= 0.762


@pytest.mark.parametrize("kind", ["four-wheel", "six-wheel", "tracked"])
def test_templates_units_once_each(kind, tmp_path):
    """Every numeric key line carries a comment with its unit or meaning; no key is listed
    twice (set or commented out; gravity was); the four-wheel header does not call optional
    keys required; each template loads."""
    text = robot_template(kind)
    head = text.split("\n[[")[0]
    keys, numeric = [], []
    for line in head.splitlines():
        m = re.match(r"(?:# )?([a-z_]+) = (\S+)", line)
        if m:
            keys.append(m.group(1))
            if not line.startswith("#") and re.match(r"-?[\d.]", m.group(2)):
                numeric.append(line)
    assert len(keys) == len(set(keys)), sorted(k for k in keys if keys.count(k) > 1)
    assert "gravity" in keys and numeric
    for line in numeric + [ln for ln in text.splitlines() if re.match(r"(x|y|x_front) = ", ln)]:
        assert "#" in line, line
    assert "Every key is required" not in text
    p = tmp_path / "r.toml"
    p.write_text(text)
    ss.Robot.load(str(p))
    tomllib.loads(text)
