"""Calibration fits (skidsteer.calibration: fits, dynamic, calibrate) and the ``skidsteer calibrate`` command."""

import json

import numpy as np
import pytest

from skidsteer import Robot
from skidsteer.calibration.calibrate import CalibrationReport, calibrate, read_fit
from skidsteer.calibration.dynamic import fit_dynamic
from skidsteer.calibration.fits import fit_equivalent, fit_icr, fit_linear, model_twist
from skidsteer.calibration.prediction import dataset_robot, ideal_drive, predict
from skidsteer.base.errors import InputError
from skidsteer.calibration.logs import DATASETS, load_steady_csv
from skidsteer.calibration.windows import SteadyWindows
from skidsteer.solve.steady import solve_steady_state

# Truth of the synthetic ICR robot (m): left and right side ICR, body ICR x.
YL, YR, XI = 0.45, -0.40, -0.05


def icr_windows(seed, n=200, outliers=0.0):
    """Windows of the constant-ICR model (Mandow 2007, as derived in calibrate's docstring)
    with Gaussian noise and, on a fraction of the windows, one-sided gross errors: yaw rate
    read at 30 % and v_x read 0.5 m/s high."""
    rng = np.random.default_rng(seed)
    vl, vr = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    den = YL - YR
    vx = (YL * vr - YR * vl) / den + rng.normal(0, 0.02, n)
    vy = -XI * (vr - vl) / den + rng.normal(0, 0.01, n)
    r = (vr - vl) / den + rng.normal(0, 0.03, n)
    idx = rng.choice(n, int(outliers * n), replace=False)
    r[idx] *= 0.3
    vx[idx] += 0.5
    return SteadyWindows(vl, vr, vx, vy, r, source=f"synthetic seed {seed}")


def test_icr_model_matches_instantaneous_centres():
    # the ICR model's twist puts the ICRs where skidsteer.kinematic.equivalent.instantaneous_centres
    # finds them (same convention: y_l = (V_F - v1)/r, y_r = (V_F - v2)/r, x = -V_S/r)
    from skidsteer.kinematic.equivalent import instantaneous_centres

    vl, vr = np.array([0.3, -0.5, 1.0]), np.array([0.8, 0.4, -0.2])
    p = model_twist("icr", {"y_icr_left": YL, "y_icr_right": YR, "x_icr": XI}, vl, vr)
    icr = instantaneous_centres(p.v_x, p.v_y, p.yaw_rate, vl, vr)
    np.testing.assert_allclose(icr.y_left, YL)
    np.testing.assert_allclose(icr.y_right, YR)
    np.testing.assert_allclose(icr.x, XI)


def test_equivalent_robust_recovers_truth_and_least_squares_does_not():
    w = icr_windows(1, outliers=0.15)
    # truth: b_eq = y_l - y_r = 0.85 m (yaw rate of the ICR model); v_x gain 1 on average
    # over a symmetric input distribution is not exact, so test b_eq
    rob = fit_equivalent(w, track=0.5)
    ls = fit_equivalent(w, track=0.5, robust=False)
    b_true = YL - YR
    assert abs(rob.parameters["b_eq"] - b_true) < 3 * rob.uncertainty["b_eq"]
    assert abs(ls.parameters["b_eq"] - b_true) > 4 * ls.uncertainty["b_eq"]
    assert rob.parameters["chi"] == pytest.approx(rob.parameters["b_eq"] / 0.5)
    assert rob.uncertainty["chi"] == pytest.approx(rob.uncertainty["b_eq"] / 0.5)
    assert rob.parameters["track"] == 0.5 and "track" not in rob.uncertainty
    # the 30 windows with gross errors are the flagged outliers
    assert 25 <= rob.n_outliers <= 40


def test_icr_robust_recovers_truth_and_least_squares_does_not():
    w = icr_windows(2, outliers=0.15)
    rob = fit_icr(w, track=0.5)
    ls = fit_icr(w, track=0.5, robust=False)
    for k, true in (("y_icr_left", YL), ("y_icr_right", YR), ("x_icr", XI)):
        assert abs(rob.parameters[k] - true) < 3 * rob.uncertainty[k], k
    # least squares is pulled by the outliers far beyond the robust fit's precision (its own
    # block-sandwich sigma is honest about the outliers, so it is compared with the robust one)
    assert abs(ls.parameters["b_icr"] - (YL - YR)) > 4 * rob.uncertainty["b_icr"]
    # Pentzer et al. 2014 efficiency factors: alpha = (b/2)/|y_ICR|
    assert rob.parameters["alpha_left"] == pytest.approx(0.25 / rob.parameters["y_icr_left"])
    assert rob.parameters["alpha_right"] == pytest.approx(0.25 / -rob.parameters["y_icr_right"])


def test_linear_robust_recovers_matrix():
    w = icr_windows(3, outliers=0.15)
    den = YL - YR
    # the ICR model is linear: A = [[-y_r, y_l], [x, -x], [-1, 1]] / (y_l - y_r)
    truth = {"vx_left": -YR / den, "vx_right": YL / den, "vy_left": XI / den,
             "vy_right": -XI / den, "yaw_left": -1 / den, "yaw_right": 1 / den}
    rob = fit_linear(w)
    ls = fit_linear(w, robust=False)
    for k, true in truth.items():
        assert abs(rob.parameters[k] - true) < 3 * rob.uncertainty[k], k
    assert abs(ls.parameters["yaw_right"] - truth["yaw_right"]) > 4 * rob.uncertainty["yaw_right"]
    assert np.array(rob.info["matrix"]).shape == (3, 2)


def test_uncertainty_coverage():
    # one-sigma intervals of a correct error model hold the truth in ~68 % of seeded repeats
    n = 80
    hit_b, hit_icr = 0, np.zeros(3)
    for seed in range(n):
        w = icr_windows(100 + seed, n=120)
        e = fit_equivalent(w)
        hit_b += abs(e.parameters["b_eq"] - (YL - YR)) < e.uncertainty["b_eq"]
        f = fit_icr(w)
        hit_icr += [abs(f.parameters[k] - t) < f.uncertainty[k]
                    for k, t in (("y_icr_left", YL), ("y_icr_right", YR), ("x_icr", XI))]
    assert 0.55 <= hit_b / n <= 0.82
    assert np.all((hit_icr / n >= 0.55) & (hit_icr / n <= 0.82)), hit_icr / n


# ----- dynamic model ------------------------------------------------------------------
def test_steady_state_invariances_behind_identifiability(utar):
    # eq. 3.1: J does not appear; M enters only through C/M (loads scale with M)
    v1, v2 = np.array([0.4, -0.3, 1.2]), np.array([-0.2, 0.5, 0.9])
    a = solve_steady_state(utar, v1, v2)
    b = solve_steady_state(utar.replace(yaw_inertia=50.0), v1, v2)
    c = solve_steady_state(utar.replace(mass=3 * utar.mass,
                                        slip_stiffness=3 * utar.slip_stiffness), v1, v2)
    for other in (b, c):
        np.testing.assert_allclose(other.yaw_rate, a.yaw_rate, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(other.V_S, a.V_S, rtol=1e-9, atol=1e-12)


@pytest.fixture(scope="module")
def dyn_windows():
    """Steady states of a robot with known parameters (wheelbase 0.5 m, p = 0.6, mu0 = 0.45,
    the rest U.T.A.R.'s), seeded noise and 10 % of yaw rates read at 30 %."""
    truth = Robot.preset("utar").replace(wheelbase=0.5, cog_position=0.6, friction=0.45)
    rng = np.random.default_rng(3)
    n = 150
    vl, vr = rng.uniform(-1.5, 1.5, n), rng.uniform(-1.5, 1.5, n)
    st = solve_steady_state(truth, vl, vr).check()
    r = st.yaw_rate + rng.normal(0, 0.02, n)
    idx = rng.choice(n, 15, replace=False)
    r[idx] *= 0.3
    return truth, SteadyWindows(vl, vr, st.V_F + rng.normal(0, 0.01, n),
                                st.V_S + rng.normal(0, 0.01, n), r)


def test_dynamic_fit_recovers_truth(dyn_windows, utar):
    truth, w = dyn_windows
    rob = fit_dynamic(w, utar)
    ls = fit_dynamic(w, utar, robust=False)
    assert rob.success
    for k in ("wheelbase", "cog_position", "friction"):
        assert abs(rob.parameters[k] - getattr(truth, k)) < 3 * rob.uncertainty[k], k
    # slip stiffness is held by default (it barely changes the steady state; doc/calibration.md)
    assert "slip_stiffness" not in rob.uncertainty and "slip_stiffness" in rob.reasons
    # freed explicitly, it is fitted too (truth: U.T.A.R.'s 5000 N s/m)
    both = fit_dynamic(w, utar, free=("wheelbase", "cog_position", "friction", "slip_stiffness"))
    assert abs(both.parameters["slip_stiffness"] - 5000.0) < 3 * both.uncertainty["slip_stiffness"]
    assert abs(ls.parameters["wheelbase"] - 0.5) > 3 * rob.uncertainty["wheelbase"]
    ident = rob.identifiable
    assert not ident["yaw_inertia"] and not ident["mass"] and not ident["track"]
    assert ident["wheelbase"] and ident["friction"]
    assert rob.fixed["track"] == utar.track and rob.fixed["mass"] == utar.mass
    # the fitted model predicts the clean steady state far better than the start
    clean = solve_steady_state(truth, w.v_left, w.v_right)
    err = np.abs(rob.prediction.yaw_rate - clean.yaw_rate).max()
    assert err < 0.01


def test_dynamic_fit_declares_friction_not_identifiable_from_slow_spins(utar):
    # spinning in place at 0.2 to 0.4 m/s: every wheel slides far beyond the saturation slip
    # mu0 W / C = 0.018 m/s, so all forces are mu0 W_i times a direction, and the COG barely
    # moves (paper, experiment 1: V = 0.007 m/s at 0.12 m/s), so the centripetal terms
    # M r V are ~ 0.2 % of mu0 M g: the steady state (eq. 3.1) barely depends on mu0, and
    # with 0.01 noise the data cannot determine it
    rng = np.random.default_rng(5)
    s = rng.uniform(0.2, 0.4, 40) * rng.choice([-1, 1], 40)
    st = solve_steady_state(utar, -s, s).check()
    w = SteadyWindows(-s, s, st.V_F + rng.normal(0, 0.01, 40),
                      st.V_S + rng.normal(0, 0.01, 40), st.yaw_rate + rng.normal(0, 0.01, 40))
    f = fit_dynamic(w, utar.replace(friction=0.9), free=("cog_position", "friction"))
    assert f.identifiable["friction"] is False
    assert "relative standard error" in f.reasons["friction"]
    assert f.parameters["friction"] == 0.9 and "friction" not in f.uncertainty
    # the COG position is determined: truth 0.54 (MODEL.md, U.T.A.R.)
    assert abs(f.parameters["cog_position"] - 0.54) < 3 * f.uncertainty["cog_position"]


# ----- real data (DRIVE data sets, skidsteer/data/README.md) ----------------------------
@pytest.fixture(scope="module")
def warthog():
    return load_steady_csv("warthog_asphalt")


def test_warthog_reference_numbers(warthog):
    # issue 6 quoted, on DRIVE's biased window means (data/README.md), b_eq about 1.74 m and
    # a yaw-rate RMSE cut from 0.64 rad/s (ideal drive, the data set's nominal track 1.08 m)
    # to 0.16 rad/s. Issue 19 replaced those columns by the lidar-pose slopes: b_eq 1.81 m
    # (the issue: "1.82 m, not 1.73 m"), ideal drive 0.668 rad/s, fit 0.142 rad/s over all
    # 198 moving windows; the old gross outlier (v_y = -0.98 m/s) was an artefact of the
    # biased estimator and is gone
    w = warthog.moving()
    ls = fit_equivalent(w, track=DATASETS["warthog_asphalt"][2], robust=False)
    assert ls.parameters["b_eq"] == pytest.approx(1.808, abs=0.005)
    assert ideal_drive(w, 1.08).rmse(w)["yaw_rate"] == pytest.approx(0.668, abs=0.005)
    err = ls.prediction.yaw_rate - w.yaw_rate
    assert ls.rmse["yaw_rate"] == pytest.approx(0.142, abs=0.002)
    assert np.abs(err).max() < 1.0
    # the robust fit agrees with least squares within 2 %
    rob = fit_equivalent(w)
    assert rob.parameters["b_eq"] == pytest.approx(1.808, rel=0.02)


def geometry_robot(name):
    """The robot of a shipped data set from its vendor geometry and mass (DATASETS), with
    U.T.A.R.'s mu0 and C/M: the fallback of dataset_robot when there is no preset."""
    _, _, _, track, wheelbase, mass = DATASETS[name]
    return Robot(name=name, mass=mass, yaw_inertia=mass * (track ** 2 + wheelbase ** 2) / 12,
                 track=track, wheelbase=wheelbase, cog_position=0.5, friction=0.61,
                 slip_stiffness=5000.0 * mass / 60.0)


def test_dataset_robot_has_the_data_sets_dimensions():
    for name in DATASETS:      # every shipped set has a preset robot (DATASET_CONTEXT)
        rob = dataset_robot(name)
        assert rob.track == pytest.approx(DATASETS[name][3], rel=0.06)
        assert rob.mass == pytest.approx(DATASETS[name][5], rel=0.2)


def test_calibrate_report_on_husky():
    rep = calibrate(load_steady_csv("husky_deflated_tile"), geometry_robot("husky_deflated_tile"),
                    models=("equivalent", "icr", "linear"))
    rm = rep.rmse()
    assert list(rm) == ["ideal_diff_drive", "prediction", "equivalent", "icr", "linear"]
    # each fit beats the ideal drive on yaw rate by a factor > 4 (0.28 -> 0.05 rad/s)
    for k in ("equivalent", "icr", "linear"):
        assert rm[k]["yaw_rate"] < rm["ideal_diff_drive"]["yaw_rate"] / 4
    # the prediction from dimensions lies between (0.08 rad/s, doc/calibration.md)
    assert rm["equivalent"]["yaw_rate"] < rm["prediction"]["yaw_rate"] < \
        rm["ideal_diff_drive"]["yaw_rate"]
    # 1.05 m on the lidar-pose columns (issue 19; 0.89 m on DRIVE's biased window means)
    assert rep.fits["equivalent"].parameters["b_eq"] == pytest.approx(1.05, abs=0.02)
    text = rep.text()
    assert "ideal diff drive (b = 0.571 m)" in text and "b_eq" in text and "+-" in text
    # b_eq the dimensions predict, least squares over the predicted yaw rates (eq. 3.2)
    assert rep.predicted_b_eq() == pytest.approx(1.03, abs=0.01)
    assert (f"b_eq {rep.predicted_b_eq():.4f} m (chi" in text
            and "predicted from the dimensions at the data's side speeds" in text)


# ----- JSON ----------------------------------------------------------------------------
def test_json_round_trip(tmp_path):
    w = icr_windows(7)
    rep = calibrate(w, models=("equivalent", "icr", "linear"), track=0.5)
    path = tmp_path / "fit.json"
    rep.save(path, "equivalent")
    d = read_fit(path)
    assert set(d) >= {"model", "parameters", "uncertainty", "rmse", "robot", "data"}
    assert d["model"] == "equivalent" and d["robot"] is None
    assert d["parameters"]["b_eq"] == rep.fits["equivalent"].parameters["b_eq"]
    assert d["parameters"]["chi"] == pytest.approx(d["parameters"]["b_eq"] / 0.5)
    assert d["parameters"]["track"] == 0.5
    assert {k: d["data"][k] for k in ("source", "n_windows", "n_total")} == \
        {"source": "synthetic seed 7", "n_windows": 200, "n_total": 200}
    # in memory: no file to checksum, no wheel radius; the software is recorded
    assert d["data"]["sha256"] is None and d["wheel_radius"] is None
    assert d["software"]["name"] == "skidsteer"
    assert set(d["rmse"]) == {"ideal_diff_drive", "fit"}
    # the parameters in the file reproduce the fit's predictions
    for m in ("equivalent", "icr", "linear"):
        rep.save(path, m)
        p = model_twist(m, read_fit(path)["parameters"], w.v_left, w.v_right)
        np.testing.assert_allclose(p.yaw_rate, rep.fits[m].prediction.yaw_rate)
    rep.save(path)
    allfits = read_fit(path)
    assert allfits["model"] == "all" and set(allfits["fits"]) == {"equivalent", "icr", "linear"}
    assert allfits["fits"]["icr"]["model"] == "icr"


def test_read_fit_rejects_other_json(tmp_path):
    p = tmp_path / "x.json"
    p.write_text('{"model": "equivalent"}')
    with pytest.raises(InputError, match="missing"):
        read_fit(p)


def test_input_errors(utar):
    still = SteadyWindows(np.zeros(5), np.zeros(5), np.zeros(5), np.zeros(5), np.zeros(5))
    with pytest.raises(InputError, match="moving windows"):
        fit_equivalent(still)
    with pytest.raises(InputError, match="robot"):
        calibrate(icr_windows(1), models=("dynamic",))
    with pytest.raises(InputError, match="calibration model"):
        calibrate(icr_windows(1), models=("equivalnt",))
    with pytest.raises(InputError, match="free"):
        fit_dynamic(icr_windows(1), utar, free=("mass",))


def test_prediction_reports_points_it_could_not_solve(utar):
    w = icr_windows(1, n=10)
    p = predict(utar, w)
    assert p.converged.all() and p.rmse(w)["n"] == 10


# ----- CLI -----------------------------------------------------------------------------
def test_cli_text_and_files(run_cli, tmp_path):
    out, png = tmp_path / "fit.json", tmp_path / "fit.png"
    status, text, err = run_cli("calibrate", "husky_deflated_tile", "--model", "equivalent",
                                "-o", out, "--plot", png)
    assert status == 0, err
    assert "RMSE over the moving windows" in text
    assert "prediction from dimensions" in text and "equivalent fit" in text
    d = json.loads(out.read_text())
    assert d["model"] == "equivalent"
    assert d["parameters"]["b_eq"] == pytest.approx(1.05, abs=0.02)   # issue 19 columns
    assert d["robot"]["track"] == d["track"] == d["parameters"]["track"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_json_format(run_cli, tmp_path):
    csv = tmp_path / "w.csv"
    w = icr_windows(4, n=50)
    rows = ["v_left,v_right,v_x,v_y,yaw_rate"] + [
        ",".join(f"{x:.9g}" for x in r) for r in zip(w.v_left, w.v_right, w.v_x, w.v_y,
                                                     w.yaw_rate)]
    csv.write_text("\n".join(rows) + "\n")
    status, text, err = run_cli("calibrate", csv, "--model", "icr", "--track", "0.5",
                                "--format", "json")
    assert status == 0, err
    d = json.loads(text)
    assert d["model"] == "icr" and d["robot"] is None
    assert d["parameters"]["y_icr_left"] == pytest.approx(YL, abs=0.02)


def test_cli_exit_codes(run_cli, tmp_path):
    status, _, err = run_cli("calibrate", tmp_path / "missing.csv")
    assert status == 2 and err.startswith("skidsteer: error:") and err.count("\n") == 1
    status, _, err = run_cli("calibrate", "husky_deflated_tile", "--model", "nope")
    assert status == 2
    status, _, err = run_cli("calibrate", "husky_deflated_tile", "--wheel-radius", "-1")
    assert status == 2 and "--wheel-radius" in err
    status, _, err = run_cli("calibrate", "husky_deflated_tile", "-o", tmp_path / "no" / "f.json")
    assert status == 2 and "does not exist" in err


def test_report_type():
    rep = calibrate(icr_windows(9), models=("equivalent",))
    assert isinstance(rep, CalibrationReport) and rep.ideal is None and rep.success


def _failing_solver(monkeypatch, bad_v1):
    """Make the steady-state solver report 'not converged' (NaN and flagged, as it does)
    at inputs with v1 == bad_v1."""
    import dataclasses

    import skidsteer.solve.steady as steady

    real = steady.solve_steady_state

    def solve(robot, v1, v2, **kw):
        st = real(robot, v1, v2, **kw)
        bad = np.broadcast_to(np.asarray(v1) == bad_v1, st.converged.shape)
        nan = lambda a: np.where(bad, np.nan, a)  # noqa: E731
        return dataclasses.replace(st, V_F=nan(st.V_F), V_S=nan(st.V_S),
                                   yaw_rate=nan(st.yaw_rate), converged=st.converged & ~bad)

    monkeypatch.setattr(steady, "solve_steady_state", solve)


def test_dynamic_fit_reports_windows_that_did_not_converge(dyn_windows, utar, monkeypatch):
    _, w = dyn_windows
    _failing_solver(monkeypatch, w.v_left[0])
    f = fit_dynamic(w, utar, free=("wheelbase", "cog_position"))
    assert not f.success and "did not converge at 1 windows at the start" in f.message
    assert f.info["not_converged_at_start"] == 1
    assert not f.prediction.converged[0] and f.prediction.converged[1:].all()
    assert np.isnan(f.prediction.yaw_rate[0])
    assert f.rmse["n"] == len(w) - 1 and np.isfinite(f.rmse["yaw_rate"])


def test_cli_numerical_failure_exits_1(run_cli, monkeypatch):
    w = load_steady_csv("husky_deflated_tile")
    _failing_solver(monkeypatch, w.v_left[0])
    status, text, err = run_cli("calibrate", "husky_deflated_tile", "--model", "equivalent")
    assert status == 1 and "skidsteer: warning: prediction" in err
    assert "399" in text   # the prediction's RMSE is over the 399 windows that converged


def test_cli_free_option(run_cli, dyn_windows, tmp_path):
    _, w = dyn_windows
    csv = tmp_path / "d.csv"
    rows = ["v_left,v_right,v_x,v_y,yaw_rate"] + [
        ",".join(f"{x:.12g}" for x in r) for r in zip(w.v_left, w.v_right, w.v_x, w.v_y,
                                                      w.yaw_rate)]
    csv.write_text("\n".join(rows) + "\n")
    status, text, err = run_cli("calibrate", csv, "--robot", "utar", "--model", "dynamic",
                                "--free", "wheelbase, cog_position,friction", "--format", "json")
    assert status == 0, err
    d = json.loads(text)
    assert set(d["uncertainty"]) == {"wheelbase", "cog_position", "friction"}
    assert d["fixed"]["slip_stiffness"] == 5000.0
    # truth of dyn_windows: wheelbase 0.5 m, p = 0.6, mu0 = 0.45
    for k, true in (("wheelbase", 0.5), ("cog_position", 0.6), ("friction", 0.45)):
        assert abs(d["parameters"][k] - true) < 3 * d["uncertainty"][k], k
    status, _, err = run_cli("calibrate", csv, "--robot", "utar", "--model", "dynamic",
                             "--free", "mass")
    assert status == 2 and "free" in err


def test_collinear_inputs_give_infinite_uncertainty():
    # driving straight only (v_left = v_right): the two columns of A cannot be separated,
    # so their uncertainty is infinite, not small; their sum is still determined
    rng = np.random.default_rng(11)
    v = rng.uniform(-1, 1, 50)
    w = SteadyWindows(v, v.copy(), 0.97 * v + rng.normal(0, 0.01, 50),
                      rng.normal(0, 0.01, 50), rng.normal(0, 0.01, 50))
    f = fit_linear(w)
    assert all(np.isinf(f.uncertainty[k]) for k in ("vx_left", "vx_right"))
    assert f.parameters["vx_left"] + f.parameters["vx_right"] == pytest.approx(0.97, abs=0.01)
    assert f.to_dict()["uncertainty"]["vx_left"] is None      # JSON: null, never Infinity
    with pytest.raises(InputError, match="no turning"):
        fit_equivalent(w)
