"""Closed loop, path tracking and the track/deadreckon commands."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from skidsteer.control.closedloop import simulate_closed_loop
from skidsteer.base.errors import InputError
from skidsteer.kinematic.diffdrive import DiffDrive
from skidsteer.kinematic.odometry import odometry
from skidsteer.solve.simulate import default_step, simulate_batch
from skidsteer.control.tracking import (ReferencePath, cross_track_error, load_path_csv, make_path,
                                track_path)

ROOT = Path(__file__).resolve().parents[1]


def heading_hold(t, m):
    """A small feedback controller: 0.3 m/s forward, steer towards yaw = 0.5 rad."""
    w = 2.0 * (0.5 - m.yaw)
    return 0.3 - 0.4 * w, 0.3 + 0.4 * w


def test_closed_loop_is_deterministic(utar):
    kw = dict(control_rate=25.0, wheel_speed_limit=0.5, motor_time_constant=0.05,
              odometry_model=DiffDrive(0.5))
    a = simulate_closed_loop(utar, heading_hold, 2.0, **kw)
    b = simulate_closed_loop(utar, heading_hold, 2.0, **kw)
    for name in ("x", "y", "yaw", "V_F", "est_x", "est_yaw", "v1_cmd", "v1", "v2_measured",
                 "saturated"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.success and a.feedback == "odometry"
    assert a.t.size == 51 and a.v1_cmd.size == 50


def test_batch_of_loops_equals_single_loops(utar):
    from skidsteer.control.closedloop import simulate_closed_loops

    def turn(t, m):
        return 0.2, 0.4 - 0.1 * m.yaw

    kw = dict(control_rate=20.0, motor_time_constant=0.03, wheel_speed_limit=0.35)
    runs = simulate_closed_loops(utar, [heading_hold, turn], 1.0,
                                 odometry_models=[DiffDrive(0.5), None], **kw)
    one = simulate_closed_loop(utar, heading_hold, 1.0, odometry_model=DiffDrive(0.5), **kw)
    two = simulate_closed_loop(utar, turn, 1.0, **kw)
    for a, b in ((runs[0], one), (runs[1], two)):
        np.testing.assert_allclose(a.x, b.x, rtol=0, atol=1e-12)
        np.testing.assert_allclose(a.yaw, b.yaw, rtol=0, atol=1e-12)
        assert np.array_equal(a.saturated, b.saturated)
    assert runs[1].est_x is None and runs[0].est_x is not None


def test_constant_command_equals_open_loop_simulation(utar):
    # without lag or limit, a constant controller is the open-loop plant: the same RK4
    # steps as simulate_batch (steps of 0.02 s / ceil(0.02 / dt))
    run = simulate_closed_loop(utar, lambda t, m: (0.1, 0.3), 1.0)
    tr = simulate_batch(utar, (0.1, 0.3), 1.0, sample_dt=0.02, method="rk4")
    assert np.allclose(run.x, tr.x, rtol=0, atol=1e-12)
    assert np.allclose(run.yaw, tr.yaw, rtol=0, atol=1e-12)
    np.testing.assert_allclose(run.v1_measured, 0.1, rtol=1e-14)
    assert run.dt_max == default_step(utar.chassis())


def test_motor_lag_first_order_step_response(utar):
    # tau v' = v_cmd - v from rest: v(t) = v_cmd (1 - exp(-t/tau)), and the encoder mean
    # over [t_k, t_k+1] is v_cmd (1 - tau/T (exp(-t_k/tau) - exp(-t_k+1/tau)))
    tau, T = 0.08, 0.02
    run = simulate_closed_loop(utar, lambda t, m: (0.2, -0.3), 0.5, control_rate=1 / T,
                               motor_time_constant=tau)
    t = run.t
    np.testing.assert_allclose(run.v1, 0.2 * (1 - np.exp(-t / tau)), rtol=0, atol=1e-13)
    np.testing.assert_allclose(run.v2, -0.3 * (1 - np.exp(-t / tau)), rtol=0, atol=1e-13)
    mean = 0.2 * (1 - tau / T * (np.exp(-t[:-1] / tau) - np.exp(-t[1:] / tau)))
    np.testing.assert_allclose(run.v1_measured, mean, rtol=0, atol=1e-13)


def test_saturation_is_recorded(utar):
    def ctrl(t, m):
        return (0.9, 0.9) if t < 0.2 else (0.3, -0.2)

    run = simulate_closed_loop(utar, ctrl, 0.4, control_rate=50.0, wheel_speed_limit=0.5)
    assert run.n_saturated == 10
    assert run.saturated[:10].all() and not run.saturated[10:].any()
    assert np.all(run.v1_cmd[:10] == 0.9) and np.all(run.v1_applied[:10] == 0.5)
    assert np.all(run.v2_applied[10:] == -0.2)


def test_odometry_feedback_is_the_estimate(utar):
    seen = []

    def ctrl(t, m):
        seen.append((m.source, m.x, m.yaw))
        return 0.2, 0.4

    model = DiffDrive(0.5)
    run = simulate_closed_loop(utar, ctrl, 1.0, odometry_model=model,
                               motor_time_constant=0.05)
    od = odometry(model, run.t, np.append(run.v1_measured, 0.0),
                  np.append(run.v2_measured, 0.0))
    np.testing.assert_allclose(run.est_x, od.x, rtol=0, atol=1e-12)
    np.testing.assert_allclose(run.est_yaw, od.yaw, rtol=0, atol=1e-12)
    assert seen[-1] == ("odometry", run.est_x[-2], run.est_yaw[-2])
    # the ideal model overestimates the turn of the skidding robot (chi > 1, eq. 3.2)
    assert run.est_yaw[-1] > 1.3 * run.yaw[-1]


def test_bad_controller_output(utar):
    with pytest.raises(InputError, match="controller"):
        simulate_closed_loop(utar, lambda t, m: (math.nan, 0.0), 0.1)
    with pytest.raises(InputError, match="controller"):
        simulate_closed_loop(utar, lambda t, m: 0.3, 0.1)
    with pytest.raises(InputError, match="control_rate"):
        simulate_closed_loop(utar, heading_hold, 0.1, control_rate=0)


def test_paths_and_cross_track_error():
    c = make_path("circle", radius=1.0)
    assert c.length == pytest.approx(2 * math.pi, rel=1e-4)      # chord polyline
    assert c.start_pose == pytest.approx((0.0, 0.0, 0.0), abs=1e-2)
    f8 = make_path("figure8", radius=1.0)
    assert f8.length == pytest.approx(4 * math.pi, rel=1e-4)
    sq = make_path("square", radius=1.0)
    assert sq.length == pytest.approx(8.0, abs=1e-12)
    # distance of points to the circle of radius 1 around (0, 1): | |p - c| - 1 |
    pts = np.array([[0.0, 1.0], [0.0, -0.5], [2.5, 1.0]])
    np.testing.assert_allclose(cross_track_error(c, pts[:, 0], pts[:, 1]), [1.0, 0.5, 1.5],
                               atol=2e-5)
    with pytest.raises(InputError, match="path"):
        make_path("circel")


def test_path_csv_validation(tmp_path):
    good = tmp_path / "p.csv"
    good.write_text("x,y,comment\n0,0,a\n1,0,b\n1,1,c\n")
    p = load_path_csv(good)
    assert p.length == pytest.approx(2.0) and p.name == "p"
    cases = {"nocol.csv": "a,b\n0,0\n1,1\n", "text.csv": "x,y\n0,0\n1,zz\n",
             "short.csv": "x,y\n0,0\n", "repeat.csv": "x,y\n0,0\n1,0\n1,0\n",
             "inf.csv": "x,y\n0,0\ninf,0\n"}
    for name, text in cases.items():
        f = tmp_path / name
        f.write_text(text)
        with pytest.raises(InputError, match=name):
            load_path_csv(f)
    with pytest.raises(InputError, match="not found"):
        load_path_csv(tmp_path / "missing.csv")
    with pytest.raises(InputError):
        ReferencePath("bad", [[0.0, 0.0]])


def test_quasi_kinematic_tracks_a_circle_better_than_the_ideal_drive(utar):
    # physics: the ideal differential drive asks for too little yaw rate (the robot turns
    # like a drive of track b_eq = 1.61 b, eq. 3.2) and its odometry believes the turn
    # happened: it circles far off the path. The quasi-kinematic inverse and odometry
    # are exact in steady state. Measured: RMS 0.76 m (diff) vs 0.0036 m (quasi).
    rep = track_path(utar, "circle", radius=1.0, speed=0.4, ways=("diff", "quasi"),
                     duration=12.0)
    d, q = rep.results["diff"], rep.results["quasi"]
    assert q.rms_cross_track < 0.02
    assert d.rms_cross_track > 0.3
    assert q.rms_cross_track < d.rms_cross_track / 10
    assert q.drift_per_metre < 0.01 < d.drift_per_metre
    assert rep.success and q.n_fallback == 0


def test_track_command_json(run_cli, tmp_path):
    path = tmp_path / "line.csv"
    path.write_text("x,y\n0,0\n1.0,0\n")
    status, out, err = run_cli("track", "--path", path, "--speed", 0.5, "--duration", 3.0,
                               "--format", "json", "--plot", tmp_path / "t.png")
    assert status == 0, err
    d = json.loads(out)
    assert set(d["results"]) == {"diff", "multiplier", "quasi"}
    for r in d["results"].values():
        # a straight line is driven exactly by all three (v1 = v2, eq. 3.1 at r = 0)
        assert r["max_cross_track"] < 1e-6
        assert r["reached_end"] is True
        assert r["final_position_error"] < 0.03          # stop tolerance
    assert (tmp_path / "t.png").stat().st_size > 10_000


def test_track_command_bad_input(run_cli, tmp_path):
    status, out, err = run_cli("track", "--path", "eight")
    assert status == 2 and err.startswith("skidsteer: error: path") and err.count("\n") == 1
    status, out, err = run_cli("track", "--speed", -1)
    assert status == 2 and "--speed" in err
    status, out, err = run_cli("track", "--path", tmp_path / "none.csv")
    assert status == 2 and "not found" in err


def test_deadreckon_command(run_cli):
    status, out, err = run_cli("deadreckon", "--duration", 3, "--format", "json")
    assert status == 0, err
    d = json.loads(out)
    assert {r["model"] for r in d["errors"]} == {"diff", "multiplier", "quasi"}
    assert d["errors"][0]["t"] == pytest.approx(3.0)


def test_tutorial_example_runs(tmp_path):
    png = tmp_path / "tutorial.png"
    proc = subprocess.run([sys.executable, str(ROOT / "examples" / "control_tutorial.py"),
                           "--quick", str(png)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "inverse" in proc.stdout and "cross-track" in proc.stdout
    assert png.stat().st_size > 10_000
