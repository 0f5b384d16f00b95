"""Robot files version 2: wheel and track lists, equal-stiffness loads, optional keys,
templates (doc/robots.md; MODEL.md notes on the load distribution)."""

import numpy as np
import pytest

from skidsteer import Robot
from skidsteer.base.errors import InputError
from skidsteer.kinematic.qkmap import SteadyStateMap
from skidsteer.model.loads import equal_stiffness_loads, equilibrium_residual
from skidsteer.model.robot import robot_template
from skidsteer.model.robotfile import TEMPLATE_KINDS

EIGHT_KEYS = """\
name = "U.T.A.R."
mass = 60.0
yaw_inertia = 2.0
track = 0.5
wheelbase = 0.4
cog_position = 0.54
friction = 0.61
slip_stiffness = 5000.0
"""


def wheel_list_file(rob: Robot, *, loads: bool) -> str:
    """The eight-key robot written as a [[wheel]] list: the same floats (repr) for the
    contact points, in the paper's wheel order 1 FL, 2 FR, 3 RR, 4 RL."""
    head = "\n".join(l for l in EIGHT_KEYS.splitlines()
                     if not l.startswith(("track", "wheelbase", "cog_position")))
    rows = []
    for (x, y), side, w in zip(rob.contact_positions(), ("left", "right", "right", "left"),
                               rob.wheel_loads()):
        rows.append(f"\n[[wheel]]\nx = {float(x)!r}\ny = {float(y)!r}\nside = \"{side}\"\n"
                    + (f"load = {float(w)!r}\n" if loads else ""))
    return head + "\n" + "".join(rows)


def test_wheel_list_gives_bit_identical_maps(tmp_path):
    p1, p2 = tmp_path / "eight.toml", tmp_path / "wheels.toml"
    p1.write_text(EIGHT_KEYS)
    eight = Robot.from_toml(p1)
    p2.write_text(wheel_list_file(eight, loads=True))
    listed = Robot.from_toml(p2)
    assert listed.has_layout and not eight.has_layout
    a = SteadyStateMap.build(eight, np.linspace(-0.5, 0.5, 11), np.linspace(-0.5, 0.5, 11))
    b = SteadyStateMap.build(listed, np.linspace(-0.5, 0.5, 11), np.linspace(-0.5, 0.5, 11))
    for q in ("V_F", "V_S", "yaw_rate"):
        assert np.array_equal(getattr(a, q), getattr(b, q)), q       # bit for bit
    # the derived geometry of the list is the paper's (MODEL.md, "The robot")
    assert listed.track == pytest.approx(0.5, abs=1e-15)
    assert listed.wheelbase == pytest.approx(0.4, abs=1e-15)
    assert listed.cog_position == pytest.approx(0.54, abs=1e-14)


def test_computed_loads_are_the_papers(tmp_path, utar):
    p = tmp_path / "w.toml"
    p.write_text(wheel_list_file(utar, loads=False))
    rob = Robot.from_toml(p)
    # MODEL.md: front wheels M g (1-p)/2, rear wheels M g p/2 (two axles: statically
    # determinate, so the equal-stiffness distribution gives exactly these)
    np.testing.assert_allclose(rob.wheel_loads(), utar.wheel_loads(), rtol=1e-14)
    a = SteadyStateMap.build(utar, np.linspace(-0.5, 0.5, 11), np.linspace(-0.5, 0.5, 11))
    b = SteadyStateMap.build(rob, np.linspace(-0.5, 0.5, 11), np.linspace(-0.5, 0.5, 11))
    np.testing.assert_allclose(b.yaw_rate, a.yaw_rate, rtol=0, atol=1e-12)


def test_equal_stiffness_loads_balance_random_layouts():
    rng = np.random.default_rng(13)
    for _ in range(200):
        n = int(rng.integers(3, 12))
        x, y = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
        x -= x.mean()          # COG inside the support
        y -= y.mean()
        k = rng.uniform(0.2, 2.0, n)
        weight = float(rng.uniform(10, 1e4))
        w = equal_stiffness_loads(x, y, weight, k)
        f, mx, my = equilibrium_residual(x, y, w, weight)
        scale = weight * np.abs(np.r_[x, y]).max()
        assert abs(f) <= 1e-12 * weight and abs(mx) <= 1e-12 * scale and abs(my) <= 1e-12 * scale
        # linear in x and y (the equal-stiffness plane): w / k = a + b x + c y exactly
        A = np.stack([np.ones(n), x, y], axis=1)
        coef, *_ = np.linalg.lstsq(A, w / k, rcond=None)
        np.testing.assert_allclose(A @ coef, w / k, rtol=1e-10, atol=1e-10 * weight)


def test_six_wheel_symmetric_loads_are_equal():
    # fore-aft and left-right symmetric, three axles: the plane is flat, W = M g / 6
    rob = Robot(name="six", mass=60.0, yaw_inertia=2.0, friction=0.61, slip_stiffness=5000.0,
                wheels=[dict(x=x, y=y, side="left" if y > 0 else "right")
                        for x in (0.2, 0.0, -0.2) for y in (0.25, -0.25)])
    np.testing.assert_allclose(rob.wheel_loads(), 60 * 9.81 / 6, rtol=1e-14)


def test_round_trip_of_every_kind(tmp_path):
    for kind in TEMPLATE_KINDS:
        p = tmp_path / f"{kind}.toml"
        p.write_text(robot_template(kind))
        rob = Robot.from_toml(p)
        q = tmp_path / f"{kind}-back.toml"
        q.write_text(rob.to_toml())
        assert Robot.from_toml(q) == rob
        assert Robot.from_dict(rob.to_dict()) == rob
    assert robot_template("six-wheel").count("\n[[wheel]]") == 6
    assert robot_template("tracked").count("\n[[track]]") == 2


def test_optional_keys(tmp_path, utar):
    text = EIGHT_KEYS + ('tyre_law = "anisotropic"\nfriction_lateral = 0.9\n'
                         'slip_stiffness_lateral = 8000.0\nload_transfer = true\n'
                         'cog_height = 0.2\nwheel_radius = 0.1\nmax_wheel_speed = 1.5\n'
                         'left_joints = ["fl", "rl"]\nright_joints = ["fr", "rr"]\n')
    p = tmp_path / "r.toml"
    p.write_text(text)
    rob = Robot.from_toml(p)
    assert rob.left_joints == ("fl", "rl") and rob.wheel_radius == 0.1
    ch = rob.chassis()
    assert ch.tyre_law == "anisotropic" and ch.has_load_transfer
    assert np.all(ch.friction_lateral == 0.9) and np.all(ch.slip_stiffness_lateral == 8000.0)
    # the eight keys alone: the paper's chassis, no transfer
    assert utar.chassis().is_coulomb
    assert Robot.from_toml(p).replace(load_transfer=False).chassis().has_load_transfer is False


def test_track_points_and_stiffness_spread():
    rob = Robot.preset("bunker")
    ch = rob.chassis()
    assert ch.n_points == 24
    # C per track, spread over its 12 points; loads sum to M g
    assert ch.slip_stiffness.sum() == pytest.approx(2 * rob.slip_stiffness)
    assert ch.load.sum() == pytest.approx(rob.mass * rob.gravity)
    # midpoints of 12 equal pieces of the ground run
    t = rob.tracks[0]
    assert ch.x[0] == pytest.approx(t.x_rear + t.length / 24)


@pytest.mark.parametrize("extra, field, rule", [
    ('[[wheel]]\nx = 0.2\ny = 0.25\nside = "left"\n[[wheel]]\nx = 0.2\ny = 0.25\n'
     'side = "right"\n[[wheel]]\nx = -0.2\ny = -0.25\nside = "right"\n', "wheel[1]",
     "overlaps wheel[0]"),
    ('[[wheel]]\nx = 0.2\ny = 0.25\nside = "left"\n[[wheel]]\nx = -0.2\ny = 0.25\n'
     'side = "left"\n', "wheel", "the right side has no wheel"),
    ('[[wheel]]\nx = 0.2\ny = 0.25\nside = "left"\nload = 100.0\n[[wheel]]\nx = 0.2\n'
     'y = -0.25\nside = "right"\nload = 100.0\n[[wheel]]\nx = -0.2\ny = 0.25\n'
     'side = "left"\nload = 100.0\n[[wheel]]\nx = -0.2\ny = -0.25\nside = "right"\n'
     'load = 100.0\n', "load", "must balance the weight"),
    ('[[track]]\nside = "left"\nx_front = -0.3\nx_rear = 0.3\ny = 0.3\n[[track]]\n'
     'side = "right"\nx_front = 0.3\nx_rear = -0.3\ny = -0.3\n', "track[0].x_front",
     "must be greater than x_rear"),
    ('[[wheel]]\nx = 0.2\ny = 0.25\nside = "middle"\n', "wheel[0].side", "'left' or 'right'"),
    ('[[wheel]]\nx = 0.2\ny = 0.25\nside = "left"\nsize = 3\n', "wheel[0].size",
     "is not a wheel key"),
])
def test_bad_v2_files_name_the_field(tmp_path, extra, field, rule):
    head = "\n".join(l for l in EIGHT_KEYS.splitlines()
                     if not l.startswith(("track", "wheelbase", "cog_position")))
    p = tmp_path / "r.toml"
    p.write_text(head + "\n" + extra)
    with pytest.raises(InputError) as exc:
        Robot.from_toml(p)
    assert exc.value.field == f"{p}: {field}" and rule in str(exc.value)
    assert "\n" not in str(exc.value)


def test_geometry_keys_and_lists_do_not_mix(utar):
    with pytest.raises(InputError, match="track: must not be given with"):
        Robot.from_dict({**utar.to_dict(), "wheel": [dict(x=0.2, y=0.25, side="left")]})
    rob = Robot.preset("osr")
    assert rob.replace(friction=0.5).friction == 0.5
    # the derived geometry of a list moves its points (what a dynamic fit frees)
    moved = rob.replace(wheelbase=1.0, cog_position=0.5, track=0.6)
    assert moved.wheelbase == pytest.approx(1.0) and moved.cog_position == pytest.approx(0.5)
    assert moved.track == pytest.approx(0.6)
    p0, p1 = rob.contact_positions(), moved.contact_positions()
    np.testing.assert_allclose(np.diff(p1[:, 0]), np.diff(p0[:, 0]) / rob.wheelbase,
                               atol=1e-12)                  # x scaled by a1 / a0
    assert p1[:, 0].max() == pytest.approx(0.5)             # foremost at p a
    assert moved.wheel_loads().sum() == pytest.approx(rob.mass * rob.gravity)


def test_unknown_tyre_law_and_transfer_without_height(utar):
    with pytest.raises(InputError, match="tyre_law: must be one of"):
        utar.replace(tyre_law="pacejka")
    with pytest.raises(InputError, match="cog_height: is missing"):
        utar.replace(load_transfer=True)
    with pytest.raises(InputError, match="friction_lateral: needs tyre_law"):
        utar.replace(friction_lateral=0.8)


def test_cog_outside_the_wheels_is_refused():
    with pytest.raises(InputError, match="outside the contact points' support"):
        Robot(name="tip", mass=60.0, yaw_inertia=2.0, friction=0.61, slip_stiffness=5000.0,
              wheels=[dict(x=x, y=y, side="left" if y > 0 else "right")
                      for x in (0.6, 0.2) for y in (0.25, -0.25)])


def test_linear_time_constant_sums_the_contact_stiffnesses():
    # M / sum(C_i) (MODEL.md section 2, unsaturated law P = C u): M/(4C) for U.T.A.R.
    # (60 kg, 5000 N s/m: 3 ms); a track's C is spread over its points, so the tracked
    # bunker has M/(2C), not M/(24C)
    utar, bunker = Robot.preset("utar"), Robot.preset("bunker")
    assert utar.linear_time_constant() == 60.0 / (4 * 5000.0)
    assert bunker.linear_time_constant() == pytest.approx(bunker.mass / (2 * bunker.slip_stiffness),
                                                          rel=1e-12)


# ----- limits before work (issue 21): each hostile layout beside a control that builds ----
_BASE = dict(name="r", mass=60.0, yaw_inertia=2.0, friction=0.61, slip_stiffness=5000.0)


def _four(x=0.2, y=0.25, loads=None):
    rows = [(x, y, "left"), (x, -y, "right"), (-x, y, "left"), (-x, -y, "right")]
    return [dict(x=a, y=b, side=s, **({} if loads is None else {"load": loads[i]}))
            for i, (a, b, s) in enumerate(rows)]


def _tracks(y_left, y_right, x=0.3, **kw):
    return [dict(side="left", x_front=x, x_rear=-x, y=y_left, **kw),
            dict(side="right", x_front=x, x_rear=-x, y=y_right, **kw)]


_W = 60.0 * 9.81


def _row(n):
    """n wheels in two rows 0.3 m either side, 0.011 m apart (just beyond the overlap
    distance 0.01 m), centred on the COG."""
    return [dict(x=0.011 * (i // 2 - (n // 2 - 1) / 2), y=0.3 if i % 2 == 0 else -0.3,
                 side="left" if i % 2 == 0 else "right") for i in range(n)]


LAYOUT_CASES = [
    # (id, layout kwargs, refusal regex or None for a control)
    ("wheel-x-1e308", {"wheels": _four(x=1e308)}, r"wheel\[0\]\.x: must be within \+-500 m"),
    ("wheel-x-1e200", {"wheels": _four(x=1e200)}, r"wheel\[0\]\.x: must be within \+-500 m"),
    ("wheels-10-km-apart", {"wheels": _four(x=5000.0)}, r"must be within \+-500 m"),
    ("wheels-500-m-control", {"wheels": _four(x=499.0)}, None),
    ("track-length-2e20", {"tracks": _tracks(0.3, -0.3, x=1e20)},
     r"track\[0\]\.x_front: must be within \+-500 m"),
    ("tracks-same-y", {"tracks": _tracks(0.0, 0.0)}, r"at least 0\.001 m apart"),
    ("tracks-2e-5-apart", {"tracks": _tracks(1e-5, -1e-5)}, r"at least 0\.001 m apart"),
    ("tracks-control", {"tracks": _tracks(0.3, -0.3)}, None),
    # 2 tracks x 11 L / B = 2 x 11 x 600 m / 0.0012 m = 11,000,000 points
    ("tracks-narrow-long", {"tracks": _tracks(0.0006, -0.0006, x=300.0)},
     r"needs 11000000 contact points .* at most 10000"),
    ("loads-5e-324", {"wheels": _four(loads=[5e-324, _W / 2, _W / 2, 5e-324])},
     r"load: must be at least 1e-06 of the mean load"),
    ("loads-control", {"wheels": _four(loads=[_W / 4] * 4)}, None),
    ("wheels-8000", {"wheels": _row(8000)}, None),          # the overlap check is linear
    ("wheels-12000", {"wheels": _row(12000)}, r"12000 contact points; at most 10000"),
    ("wheels-overlap", {"wheels": _four() + [dict(x=0.205, y=0.25, side="left")]},
     r"wheel\[4\]: overlaps wheel\[0\]"),
]


@pytest.mark.parametrize("cid, layout, match", LAYOUT_CASES, ids=[c[0] for c in LAYOUT_CASES])
def test_layout_limits_before_work(cid, layout, match):
    if match is None:
        r = Robot(**_BASE, **layout)
        loads = r.wheel_loads()
        # eq. of the loads: they carry the weight M g
        assert loads.sum() == pytest.approx(_W, rel=1e-9) and np.all(loads > 0)
        return
    with pytest.raises(InputError, match=match):
        Robot(**_BASE, **layout)


def test_cog_outside_support_is_a_support_error():
    """A distinct type (an InputError) that a fit catches for its trial steps."""
    from skidsteer.base.errors import SupportError

    with pytest.raises(SupportError, match="outside the contact points' support"):
        Robot(**_BASE, wheels=[dict(x=x + 1.0, y=y, side=s) for x, y, s in
                                ((0.2, 0.25, "left"), (0.2, -0.25, "right"),
                                 (-0.2, 0.25, "left"), (-0.2, -0.25, "right"))])


def test_dynamic_fit_treats_a_trial_outside_the_support_as_infeasible():
    """The bunker preset's fit: a trial step at cog_position = 0.99 moves the COG off its
    tracks' support; the model returns that trial as not converged (penalised) instead
    of raising bad input (issue 21)."""
    from skidsteer.calibration.dynamic import _DynamicModel
    from skidsteer.calibration.windows import SteadyWindows

    rob = Robot.preset("bunker")
    v = np.array([0.2, -0.3, 0.4])
    w = SteadyWindows(v, -v, 0 * v, 0 * v, v, source="three spins")
    m = _DynamicModel(rob, w, ["cog_position"])
    with pytest.raises(InputError):
        rob.replace(cog_position=0.99)          # the robot itself: refused
    _pred, ok = m.solve(m.to_theta([0.99])[None])
    assert ok.shape == (1, 3) and not ok.any()
    _pred, ok = m.solve(m.to_theta([rob.cog_position])[None])
    assert ok.all()                              # control: the preset's own p


def test_free_lateral_parameters_of_an_anisotropic_robot_are_accepted(monkeypatch):
    """doc/robots.md's example --free ...,friction_lateral,slip_stiffness_lateral: accepted
    for an anisotropic robot whose lateral values are unset (they start at friction and
    slip_stiffness); refused for the paper's coulomb law. The fit itself is stopped where
    it would start (its model is built), to keep this test fast."""
    import skidsteer.calibration.dynamic as dyn
    from skidsteer.calibration.windows import SteadyWindows

    class Started(Exception):
        pass

    def start(robot, w, names):
        raise Started(robot, list(names))

    monkeypatch.setattr(dyn, "_DynamicModel", start)
    v = np.array([0.2, -0.3, 0.4, -0.5, 0.6, -0.7])
    w = SteadyWindows(v, -v, 0 * v, 0 * v, 0 * v, source="six spins")
    free = ("wheelbase", "cog_position", "friction", "friction_lateral",
            "slip_stiffness_lateral")
    aniso = Robot.preset("husky").replace(tyre_law="anisotropic")
    with pytest.raises(Started) as exc:
        dyn.fit_dynamic(w, aniso, free=free)
    rob, names = exc.value.args
    assert names == list(free)
    assert rob.friction_lateral == aniso.friction                  # doc/robots.md default
    assert rob.slip_stiffness_lateral == aniso.slip_stiffness
    with pytest.raises(InputError, match="the robot's tyre_law is 'coulomb'"):
        dyn.fit_dynamic(w, Robot.preset("husky"), free=free)
