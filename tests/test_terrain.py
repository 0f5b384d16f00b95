"""Issue 19: the friction-ellipse law, rolling resistance, the terrain library, prediction
from dimensions and terrain, and the first-order lag's window mean."""

from __future__ import annotations

import math

import numpy as np
import pytest

import skidsteer as ss
from skidsteer.base.errors import InputError
from skidsteer.calibration.logs import DATASET_CONTEXT, load_steady_csv
from skidsteer.calibration.prediction import score_physics
from skidsteer.model.inputs import lagged_window_mean
from skidsteer.model.robot import Robot
from skidsteer.model.terrain import (TERRAIN_FIELDS, apply_terrain, get_terrain,
                                     read_terrain, terrain_names)
from skidsteer.model.tyres import ROLLING_EPS
from skidsteer.solve.equations import steady_jacobian

FITTED = ("asphalt", "sand", "tile", "grass")


def test_every_terrain_number_has_its_provenance():
    assert {"asphalt", "concrete", "tile", "grass", "gravel", "sand", "snow", "ice"} <= \
        set(terrain_names())
    for name in terrain_names():
        t = get_terrain(name)
        for k in TERRAIN_FIELDS:
            assert t.source.get(k), (name, k)
        kind = "fitted" if name in FITTED else ("the paper" if name == "paper" else "literature")
        assert t.source["friction"].startswith(kind), (name, t.source["friction"])
    # the literature values quoted: Wong, Theory of Ground Vehicles, Table 1.3 (sliding
    # adhesion: concrete 0.75, ice 0.07) and Table 1.1 (car tyres on concrete c_rr 0.015)
    assert get_terrain("concrete").friction == 0.75
    assert get_terrain("ice").friction == 0.07
    assert get_terrain("concrete").rolling_resistance == 0.015


def test_terrain_file_errors_name_field_and_rule(tmp_path):
    p = tmp_path / "t.toml"
    p.write_text('name = "x"\nfriction = 0.5\nfriction_lateral = 0.6\n'
                 'slip_stiffness_per_load = 30.0\n')
    with pytest.raises(InputError, match="rolling_resistance: is missing"):
        read_terrain(p)
    p.write_text(p.read_text() + "rolling_resistance = 0.7\n")
    with pytest.raises(InputError, match=r"rolling_resistance: must be a number in \[0, 0.5\]"):
        read_terrain(p)
    p.write_text(p.read_text().replace("0.7", "0.02"))
    t = read_terrain(p)
    assert get_terrain(p) == t and Robot.preset("husky").replace(terrain=None)
    with pytest.raises(InputError, match="known terrains: asphalt"):
        get_terrain("asfalt")


def test_apply_terrain_and_robot_file_key(tmp_path):
    war = Robot.preset("warthog")
    t = get_terrain("asphalt")
    r = apply_terrain(war, "asphalt")
    # C = slip_stiffness_per_load x M g / 4 wheels (model/terrain.py)
    assert r.slip_stiffness == pytest.approx(t.slip_stiffness_per_load * 260.0 * 9.81 / 4)
    assert (r.tyre_law, r.friction, r.friction_lateral, r.rolling_resistance, r.terrain) == \
        ("friction-ellipse", t.friction, t.friction_lateral, t.rolling_resistance, "asphalt")
    d = war.to_dict()
    for k in ("friction", "slip_stiffness"):
        d.pop(k)
    d["terrain"] = "asphalt"
    assert Robot.from_dict(d) == r
    assert Robot.from_dict(r.to_dict()) == r             # round trip
    d["friction"] = 0.9                                   # an explicit key wins
    assert Robot.from_dict(d).friction == 0.9


def test_friction_ellipse_equals_anisotropic_with_equal_stiffness_and_slides_along_slip():
    base = Robot.preset("utar")
    kw = dict(friction=0.6, friction_lateral=1.2, slip_stiffness_lateral=5000.0)
    ell = base.replace(tyre_law="friction-ellipse", **kw).chassis()
    ani = base.replace(tyre_law="anisotropic", **kw).chassis()
    rng = np.random.default_rng(3)
    q = rng.normal(0, 0.3, (3, 50))
    v = rng.normal(0, 0.5, (2, 50))
    a = ss.contact_state(ell, *q, *v)
    b = ss.contact_state(ani, *q, *v)
    np.testing.assert_allclose(a.F, b.F, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(a.S, b.S, rtol=1e-12, atol=1e-9)
    # unequal stiffness: inside the ellipse always; fully sliding -> antiparallel to slip
    ell2 = base.replace(tyre_law="friction-ellipse", friction=0.6, friction_lateral=1.2,
                        slip_stiffness_lateral=20000.0).chassis()
    c = ss.contact_state(ell2, *q, *v)
    w = ell2.load
    assert np.all((c.F / (0.6 * w)) ** 2 + (c.S / (1.2 * w)) ** 2 <= 1 + 1e-12)
    cross = c.F * c.lateral + c.S * c.slip          # (F, S) x (s, -v^S) = 0 when parallel
    big = np.hypot(c.slip, c.lateral) > 0.05        # both components saturated there
    np.testing.assert_allclose(cross[big], 0, atol=1e-9)
    assert np.all(c.F * c.slip - c.S * c.lateral >= 0)      # dissipative


@pytest.mark.parametrize("law", ["friction-ellipse", "anisotropic", "coulomb"])
def test_jacobian_is_exact_with_rolling_resistance(law):
    kw = {} if law == "coulomb" else dict(friction_lateral=1.1,
                                          slip_stiffness_lateral=9000.0)
    ch = Robot.preset("utar").replace(tyre_law=law, rolling_resistance=0.05, **kw).chassis()
    rng = np.random.default_rng(5)
    for _ in range(20):
        q = rng.normal(0, 0.2, 3)
        v = rng.normal(0, 0.3, 2)
        R, J = steady_jacobian(ch, *q, *v)
        num = np.empty((3, 3))
        for j in range(3):
            dq = np.zeros(3)
            dq[j] = 1e-7
            num[:, j] = (steady_jacobian(ch, *(q + dq), *v)[0]
                         - steady_jacobian(ch, *(q - dq), *v)[0]) / 2e-7
        np.testing.assert_allclose(J, num, rtol=2e-5, atol=1e-3)


def test_rolling_resistance_gives_drive_slip_in_straight_running():
    # straight at v: sum F = 0 -> 4 C s = c_rr M g vF / sqrt(vF^2 + eps^2) (tyres.py)
    rob = Robot.preset("utar").replace(rolling_resistance=0.05)
    v = 0.5
    st = ss.solve_steady_state(rob, v, v, backend="numba")   # the engine (issue 23)
    vf = float(st.V_F)
    s = 0.05 * 60 * 9.81 * vf / np.hypot(vf, ROLLING_EPS) / (4 * 5000.0)
    assert vf == pytest.approx(v - s, rel=1e-9) and vf < v
    assert rob.chassis().compiled and st.backend == "numba"


def test_lagged_window_mean_matches_integration():
    t = np.linspace(0, 2.0, 200001)
    tau, d, v0, v1 = 0.4, 0.3, -0.2, 0.8
    te = np.clip(t - d, 0, None)
    v = np.where(t < d, v0, v1 - (v1 - v0) * np.exp(-te / tau))
    assert lagged_window_mean(v0, v1, 2.0, tau, d) == pytest.approx(np.trapezoid(v, t) / 2,
                                                                    abs=1e-8)
    assert lagged_window_mean(v0, v1, 2.0, 0.0) == v1


@pytest.mark.parametrize("name", ["warthog_asphalt", "warthog_sand", "husky_deflated_tile",
                                  "husky_wetgrass"])
def test_map_beats_its_own_constant(name):
    # issue 19, goal 4: on every shipped set the map's yaw RMSE from the robot's dimensions
    # and the set's terrain is at most that of its own equivalent drive (b_eq at spin)
    preset, terrain = DATASET_CONTEXT[name]
    sc = score_physics(preset, load_steady_csv(name), terrain=terrain)
    names = [p.name for p in sc.predictions]
    mp = sc.rmse[names[-2]]["yaw_rate"]
    eq = sc.rmse[names[-1]]["yaw_rate"]
    assert names[-2].startswith("map") and names[-1].startswith("its equivalent")
    assert mp <= eq, (name, mp, eq)
    assert sc.rmse[names[-2]]["n"] == sc.n_windows        # every window converged


def test_predict_command_scores_the_physics(run_cli):
    status, text, err = run_cli("predict", "--robot", "warthog", "--terrain", "asphalt",
                                "warthog_asphalt")
    assert status == 0, err
    assert "nothing fitted" in text and "vendor odometry (1.5 m x 1.125)" in text
    assert "its equivalent drive (b_eq = " in text and "predicting v_y = 0" in text


@pytest.mark.parametrize("ratio, offset", [(1.0, 0.15), (2.0, 0.15), (1.0, 0.0)])
def test_default_track_points_within_their_stated_error(ratio, offset):
    # model/layout.py: the default point count keeps b_eq at spin within 0.1 % of the
    # converged value for a ground run centred on the COG, 0.2 % off centre (issue 19
    # restated it: 0.16 % measured at L/B = 1, offset 0.15 L); converged: 600 points
    def b_eq(n):
        B, L = 0.5, 0.5 * ratio
        off = offset * L
        tr = [dict(side=s, x_front=off + L / 2, x_rear=off - L / 2, y=y, contact_points=n)
              for s, y in (("left", B / 2), ("right", -B / 2))]
        r = Robot(name="t", mass=50, yaw_inertia=5, friction=0.61, slip_stiffness=4000,
                  tracks=tr)
        return 0.5 / float(ss.solve_steady_state(r, -0.25, 0.25).yaw_rate)

    from skidsteer.model.layout import default_track_points
    err = abs(b_eq(default_track_points(0.5 * ratio, 0.5)) / b_eq(600) - 1)
    assert err < (0.001 if offset == 0 else 0.002)
    if offset:
        assert err > 0.001 or ratio != 1.0      # the off-centre case the old text missed


def test_extended_dynamic_fit_on_real_data():
    # issue 19: the extended model (friction-ellipse + rolling resistance) fitted to a real
    # log ends inside its bounds with every parameter determined (DRIVE husky_deflated_tile)
    from skidsteer.calibration.dynamic import fit_dynamic

    w = load_steady_csv("husky_deflated_tile").moving()
    f = fit_dynamic(w, apply_terrain(Robot.preset("husky"), "tile"))
    assert f.success, f.message
    assert f.at_bound == {}
    # every parameter is fitted with a finite uncertainty; friction is determined here, but
    # the Husky's data fix the ratio of rolling resistance to friction rather than both
    # (the terrain file's provenance; its halves end at friction 0.069 and 0.635): a
    # parameter the profile over friction shows to move between minima is declared not
    # identifiable, with the reason and the wider (jackknife or valley) uncertainty
    assert f.identifiable["friction"], f.reasons.get("friction")
    for k in ("friction", "friction_lateral", "rolling_resistance"):
        assert k in f.uncertainty and math.isfinite(f.uncertainty[k]), k
        assert f.identifiable[k] or "minima" in f.reasons[k], (k, f.reasons.get(k))
    # it fits at least as well as the terrain it started from (in-terrain table of
    # doc/fidelity.md: yaw RMSE 0.0136 rad/s)
    assert f.rmse["yaw_rate"] <= 0.0137


def test_load_transfer_follows_the_actual_acceleration():
    # issue 19: in a transient the loads follow a = (sum F, sum S) / M, not the
    # steady-motion -phi' V_S, phi' V_F. From rest with both sides at 0.5 m/s the
    # steady-motion acceleration is 0 (no transfer) but the robot accelerates forward,
    # which loads the rear: sum x dW = -h M a_x (model/loads.py)
    from skidsteer.model.dynamics import body_accelerations, transient_accelerations
    from skidsteer.model.tyres import effective_loads

    rob = Robot.preset("utar").replace(load_transfer=True, cog_height=0.1)
    ch = rob.chassis()
    ax, ay, ok = transient_accelerations(ch, 0.0, 0.0, 0.0, 0.5, 0.5)
    assert ok and float(ax) > 1.0 and abs(float(ay)) < 1e-12
    w, _ = effective_loads(ch, 0.0, 0.0, 0.0, (ax, ay))
    c = ss.contact_state(ch, 0.0, 0.0, 0.0, 0.5, 0.5, accel=(ax, ay))
    assert float(c.F.sum()) / 60.0 == pytest.approx(float(ax), rel=1e-12)   # a = sum F / M
    assert float((ch.x * (w - ch.load)).sum()) == pytest.approx(-0.1 * 60.0 * float(ax),
                                                                rel=1e-10)
    assert w[2:].sum() > w[:2].sum()                    # rear (wheels 3, 4) loaded
    # the equations of motion use it: V_F' = sum F / M at rest
    a_f, _, _ = body_accelerations(ch, 0.0, 0.0, 0.0, 0.5, 0.5)
    assert float(a_f) == pytest.approx(float(ax), rel=1e-12)
    # in a steady state the two agree (the steady solver's loads)
    st = ss.solve_steady_state(rob, 0.5, 0.3)
    ax, ay, ok = transient_accelerations(ch, st.V_F, st.V_S, st.yaw_rate, 0.5, 0.3)
    assert float(ax) == pytest.approx(float(-st.yaw_rate * st.V_S), abs=1e-9)
    assert float(ay) == pytest.approx(float(st.yaw_rate * st.V_F), abs=1e-9)


def test_actuator_lag_in_time_simulation():
    # issue 19: side speeds follow the commands as tau v' = v_cmd - v (model/inputs.py);
    # the exact response of a step from rest is v (1 - exp(-t / tau))
    from skidsteer.model.inputs import Schedule, lagged_inputs

    lag = lagged_inputs(Schedule([0.0, 1.0], [0.4, -0.2], [0.4, 0.2]), 0.3)
    v1, v2 = lag(0.5)
    assert v1 == pytest.approx(0.4 * (1 - np.exp(-0.5 / 0.3)), rel=1e-12)
    w1 = 0.4 * (1 - np.exp(-1 / 0.3))
    assert lag(1.6)[0] == pytest.approx(-0.2 + (w1 + 0.2) * np.exp(-0.6 / 0.3), rel=1e-12)
    # the simulated robot lags behind the robot without the lag, and meets it later
    rob = Robot.preset("utar")
    slow = ss.simulate(rob.replace(actuator_lag=0.3), (0.3, 0.3), 3.0)
    fast = ss.simulate(rob, (0.3, 0.3), 3.0)
    i = np.searchsorted(fast.t, 0.3)
    assert slow.V_F[i] < 0.75 * fast.V_F[i]
    assert slow.V_F[-1] == pytest.approx(fast.V_F[-1], rel=1e-3)
    with pytest.raises(InputError, match="actuator lag needs constant or Schedule"):
        lagged_inputs(lambda t: (0.1, 0.1), 0.3)
