"""calibration/fits.py against closed forms and an independent solver (issue 24).

Plain least squares (``robust=False``) of the equivalent drive and of the linear model has
closed forms (eq. 3.2 is linear in 1/b_eq; the linear model is ordinary regression:
``numpy.linalg.lstsq``); the constant-ICR fit (Mandow et al. 2007) is checked against
``scipy.optimize.least_squares`` on the model's equations written out here. The data are
tests/test_calibrate.py's seeded synthetic windows; through the public results only
(parameters, uncertainty, fixed, to_dict, predict).
"""

import json
import math
import os

import numpy as np
import pytest
from scipy.optimize import least_squares

from skidsteer import Robot
from skidsteer.base.errors import InputError
from skidsteer.base.kinds import ModelKind
from skidsteer.calibration.fits import (fit_equivalent, fit_icr, fit_linear, fit_result,
                                        model_twist)
from skidsteer.calibration.robust import RobustFit
from skidsteer.calibration.windows import SteadyWindows
from test_calibrate import XI, YL, YR, icr_windows


def test_plain_equivalent_fit_is_the_closed_form():
    # yaw = d / b_eq with d = v_r - v_l: least squares in k = 1/b_eq gives k = d.y / d.d,
    # and b_eq = 1/k is the least-squares b_eq (the same residuals); v_x = g (v_l + v_r)/2
    w = icr_windows(3, n=150)
    f = fit_equivalent(w, robust=False)
    d, s = w.v_right - w.v_left, (w.v_left + w.v_right) / 2
    k = (d @ w.yaw_rate) / (d @ d)
    assert f.parameters["b_eq"] == pytest.approx(1 / k, rel=1e-7)
    assert f.parameters["forward_gain"] == pytest.approx((s @ w.v_x) / (s @ s), rel=1e-7)
    assert set(f.parameters) == {"b_eq", "forward_gain"}
    assert f.units == {"b_eq": "m", "forward_gain": "1"} and f.fixed == {}
    assert f.model == "equivalent" and not f.robust and f.success and f.n_windows == 150
    # the fit's own prediction: eq. 3.2 and eq. 1.1 with the gain
    p = f.prediction
    np.testing.assert_allclose(p.yaw_rate, d / f.parameters["b_eq"], rtol=1e-14)
    np.testing.assert_allclose(p.v_x, f.parameters["forward_gain"] * s, rtol=1e-14)
    assert np.all(p.v_y == 0)
    rms = math.sqrt(np.mean((w.yaw_rate - d / f.parameters["b_eq"]) ** 2))
    assert f.rmse["yaw_rate"] == pytest.approx(rms, rel=1e-12)


def test_equivalent_fit_with_a_track():
    w = icr_windows(4, n=150)
    f = fit_equivalent(w, track=0.5)
    p, u = f.parameters, f.uncertainty
    assert p["chi"] == pytest.approx(p["b_eq"] / 0.5, rel=1e-14)
    assert u["chi"] == pytest.approx(u["b_eq"] / 0.5, rel=1e-14)
    assert p["track"] == 0.5 and f.fixed == {"track": 0.5} and "track" not in u
    assert f.units == {"b_eq": "m", "forward_gain": "1", "chi": "1", "track": "m"}
    # the truth of the synthetic robot: b_eq = y_l - y_r = 0.85 m (within 3 sigma)
    assert abs(p["b_eq"] - (YL - YR)) < 3 * u["b_eq"]
    assert 0 < u["forward_gain"] < 0.01 and 0 < u["b_eq"] < 0.05
    assert f.robust and f.message.startswith("robust (Huber then Cauchy)")


def test_a_parameter_at_a_bound_is_held():
    # windows of a robot whose two side ICRs are both on the right (y_l = -0.2 m, y_r =
    # -0.6 m): the fit keeps y_icr_left >= 1e-3 m (its search bound), so it ends there and
    # reports it held, without an uncertainty (skidsteer.calibration.robust, "Bounds")
    rng = np.random.default_rng(5)
    n = 60
    vl, vr = rng.uniform(-1, 1, (2, n))
    yl, yr = -0.2, -0.6
    noise = 0.01 * rng.normal(size=(3, n))
    w = SteadyWindows(vl, vr, (yl * vr - yr * vl) / (yl - yr) + noise[0], noise[1],
                      (vr - vl) / (yl - yr) + noise[2])
    f = fit_icr(w, robust=False)
    assert f.parameters["y_icr_left"] == pytest.approx(1e-3, rel=1e-6)
    assert "y_icr_left" not in f.uncertainty and "y_icr_right" in f.uncertainty
    assert f.fixed == {"y_icr_left": f.parameters["y_icr_left"]}
    assert f.message.endswith("; at a bound of the search (held): y_icr_left")
    assert f.at_bound == {"y_icr_left": {"value": f.parameters["y_icr_left"]}}
    assert f.info == {}


def test_plain_linear_fit_is_ordinary_regression():
    w = icr_windows(6, n=120)
    f = fit_linear(w, robust=False)
    X = np.stack([w.v_left, w.v_right], axis=-1)
    for row, c in (("vx", "v_x"), ("vy", "v_y"), ("yaw", "yaw_rate")):
        coef = np.linalg.lstsq(X, getattr(w, c), rcond=None)[0]
        assert f.parameters[f"{row}_left"] == pytest.approx(coef[0], rel=1e-7, abs=1e-10)
        assert f.parameters[f"{row}_right"] == pytest.approx(coef[1], rel=1e-7, abs=1e-10)
    A = np.array(f.info["matrix"])
    assert A.shape == (3, 2)
    assert A[2].tolist() == [f.parameters["yaw_left"], f.parameters["yaw_right"]]
    assert A[1].tolist() == [f.parameters["vy_left"], f.parameters["vy_right"]]
    assert f.units == {"vx_left": "1", "vx_right": "1", "vy_left": "1", "vy_right": "1",
                       "yaw_left": "1/m", "yaw_right": "1/m"}
    assert set(f.uncertainty) == set(f.units)
    assert all(0 < v < 0.05 for v in f.uncertainty.values())
    # the prediction is A [v_l, v_r]
    p = f.predict([0.3, -0.2], [0.5, 0.4])
    np.testing.assert_allclose(p.yaw_rate, A[2] @ np.array([[0.3, -0.2], [0.5, 0.4]]),
                               rtol=1e-14)
    np.testing.assert_allclose(p.v_y, A[1] @ np.array([[0.3, -0.2], [0.5, 0.4]]), rtol=1e-14)


def test_plain_icr_fit_matches_scipy():
    # the constant-ICR equations (Mandow et al. 2007; module docstring), each channel
    # weighted by its residual scale at the optimum, solved by scipy directly
    w = icr_windows(8, n=150)
    f = fit_icr(w, track=0.5, robust=False)
    vl, vr = w.v_left, w.v_right

    def res(p, sig=(1.0, 1.0, 1.0)):
        yl, yr, x = p
        den = yl - yr
        return np.concatenate([(w.v_x - (yl * vr - yr * vl) / den) / sig[0],
                               (w.v_y + x * (vr - vl) / den) / sig[1],
                               (w.yaw_rate - (vr - vl) / den) / sig[2]])

    p0 = least_squares(res, [0.4, -0.4, 0.0]).x
    r = res(p0).reshape(3, -1)
    sig = np.sqrt(np.mean(r ** 2, axis=1))
    ref = least_squares(res, p0, args=(sig,), xtol=1e-14, ftol=1e-14, gtol=1e-14).x
    got = [f.parameters[k] for k in ("y_icr_left", "y_icr_right", "x_icr")]
    np.testing.assert_allclose(got, ref, rtol=0, atol=2e-4)
    np.testing.assert_allclose(got, [YL, YR, XI], atol=0.03)     # the truth
    p, u = f.parameters, f.uncertainty
    assert p["b_icr"] == pytest.approx(p["y_icr_left"] - p["y_icr_right"], rel=1e-14)
    assert p["alpha_left"] == pytest.approx(0.25 / p["y_icr_left"], rel=1e-14)
    assert p["alpha_right"] == pytest.approx(0.25 / -p["y_icr_right"], rel=1e-14)
    assert p["track"] == 0.5 and f.fixed == {"track": 0.5}
    assert set(u) == {"y_icr_left", "y_icr_right", "x_icr", "b_icr", "alpha_left",
                      "alpha_right"}
    assert f.units == {"y_icr_left": "m", "y_icr_right": "m", "x_icr": "m", "b_icr": "m",
                       "alpha_left": "1", "alpha_right": "1", "track": "m"}
    # b_icr's sigma lies between |s_l - s_r| and s_l + s_r (any correlation of the two)
    sl, sr = u["y_icr_left"], u["y_icr_right"]
    assert abs(sl - sr) <= u["b_icr"] <= sl + sr
    # var(y_l - y_r) = var_l + var_r - 2 cov(l, r); the two centres are positively
    # correlated on this design (tests/test_fit_uncertainty.py, over 80 repeats: > 0.2), so
    # the sigma is below the uncorrelated sqrt(var_l + var_r) (measured 0.83 of it here)
    assert u["b_icr"] < 0.95 * math.hypot(sl, sr)
    # the fit's prediction is the model's twist
    pr = model_twist("icr", p, vl, vr)
    np.testing.assert_allclose(f.prediction.v_y, pr.v_y, rtol=1e-14)


def test_icr_fit_without_a_track_has_no_alphas():
    f = fit_icr(icr_windows(9, n=100))
    assert set(f.parameters) == {"y_icr_left", "y_icr_right", "x_icr", "b_icr"}
    assert f.fixed == {} and "alpha_left" not in f.units


def test_model_twist_closed_forms():
    vl, vr = np.array([0.3, -0.5, 1.0]), np.array([0.8, 0.4, -0.2])
    e = model_twist("equivalent", {"b_eq": 0.8, "forward_gain": 0.9}, vl, vr)
    np.testing.assert_allclose(e.v_x, 0.9 * (vl + vr) / 2, rtol=1e-15)
    np.testing.assert_allclose(e.yaw_rate, (vr - vl) / 0.8, rtol=1e-15)
    assert np.all(e.v_y == 0) and e.converged.all() and e.name == "equivalent"
    i = model_twist("icr", {"y_icr_left": 0.5, "y_icr_right": -0.3, "x_icr": 0.1}, vl, vr)
    np.testing.assert_allclose(i.yaw_rate, (vr - vl) / 0.8, rtol=1e-15)
    np.testing.assert_allclose(i.v_x, (0.5 * vr + 0.3 * vl) / 0.8, rtol=1e-15)
    np.testing.assert_allclose(i.v_y, -0.1 * (vr - vl) / 0.8, rtol=1e-15)
    lin = dict(vx_left=0.5, vx_right=0.4, vy_left=0.01, vy_right=-0.02, yaw_left=-1.2,
               yaw_right=1.3)
    m = model_twist("linear", lin, vl, vr)
    np.testing.assert_allclose(m.v_x, 0.5 * vl + 0.4 * vr, rtol=1e-15)
    np.testing.assert_allclose(m.v_y, 0.01 * vl - 0.02 * vr, rtol=1e-15)
    np.testing.assert_allclose(m.yaw_rate, -1.2 * vl + 1.3 * vr, rtol=1e-15)
    with pytest.raises(InputError) as err:
        model_twist("dynamic", {}, vl, vr)
    assert str(err.value) == "robot: is needed to evaluate the dynamic model"
    with pytest.raises(InputError) as err:
        model_twist("spline", {}, vl, vr)
    assert str(err.value).startswith("model: is not a calibration model (got 'spline')")


def test_model_twist_of_a_robot_is_its_fitted_steady_state():
    # the dynamic model's twist: the steady state of the robot with the fitted parameters
    from skidsteer.solve.steady import solve_steady_state

    rob = Robot.preset("utar")
    vl, vr = np.array([-0.2, 0.3]), np.array([0.2, 0.1])
    p = model_twist("dynamic", {"friction": 0.4, "mass": 1.0}, vl, vr, rob)
    st = solve_steady_state(rob.replace(friction=0.4), vl, vr)     # mass is not free
    np.testing.assert_allclose(p.yaw_rate, st.yaw_rate, atol=1e-12)
    np.testing.assert_allclose(p.v_y, st.V_S, atol=1e-12)


def test_bad_windows_exactly():
    with pytest.raises(InputError) as e:
        fit_equivalent({"v_left": [1.0]})
    assert str(e.value) == "windows: must be a SteadyWindows table (got 'dict')"
    few = SteadyWindows(np.array([0.1, 0.0, 0.2]), np.array([0.2, 0.0, 0.1]),
                        np.zeros(3), np.zeros(3), np.zeros(3))
    with pytest.raises(InputError) as e:
        fit_icr(few)          # one window at rest: two moving windows, three needed
    assert str(e.value) == "windows: needs at least 3 moving windows to fit (got 2)"
    with pytest.raises(InputError) as e:
        fit_linear(few)
    assert str(e.value) == "windows: needs at least 3 moving windows to fit (got 2)"
    straight = SteadyWindows(np.array([0.1, 0.2, 0.3]), np.array([0.1, 0.2, 0.3005]),
                             np.array([0.1, 0.2, 0.3]), np.zeros(3), np.zeros(3))
    with pytest.raises(InputError) as e:
        fit_equivalent(straight)
    assert str(e.value) == ("windows: have no turning (|v_right - v_left| < 1e-3 m/s): b_eq "
                            "cannot be fitted")
    with pytest.raises(InputError) as e:
        fit_equivalent(icr_windows(1, n=20), track=-0.5)
    assert str(e.value) == "track: must be > 0 (got -0.5)"
    with pytest.raises(InputError) as e:
        fit_icr(icr_windows(1, n=20), track=0.0)
    assert str(e.value) == "track: must be > 0 (got 0.0)"


def test_only_moving_windows_are_fitted():
    w = icr_windows(10, n=60)
    rest = SteadyWindows(np.r_[w.v_left, np.zeros(5)], np.r_[w.v_right, np.zeros(5)],
                         np.r_[w.v_x, np.full(5, 0.3)], np.r_[w.v_y, np.zeros(5)],
                         np.r_[w.yaw_rate, np.full(5, 0.2)])
    for fit in (fit_equivalent, fit_icr, fit_linear):
        a, b = fit(w), fit(rest)
        assert b.n_windows == 60
        assert a.parameters == pytest.approx(b.parameters, rel=1e-12)


def test_robust_counts():
    # 20 % gross errors (yaw at 30 %, v_x + 0.5 m/s): each one is an outlier (|z| > 3)
    # and down-weighted; plain least squares weights every window 1
    w = icr_windows(11, n=100, outliers=0.2)
    r = fit_linear(w)
    assert 20 <= r.n_outliers <= r.n_downweighted <= 35
    plain = fit_linear(w, robust=False)
    assert plain.n_downweighted == 0 and not plain.robust
    assert plain.message.startswith("least squares: ")


def test_to_dict_is_plain_json():
    f = fit_icr(icr_windows(12, n=80), track=0.5)
    d = f.to_dict()
    back = json.loads(json.dumps(d))
    assert back == d
    assert d["model"] == "icr" and d["parameters"] == pytest.approx(f.parameters)
    assert d["uncertainty"] == pytest.approx(f.uncertainty)
    assert d["units"] == f.units and d["fixed"] == {"track": 0.5}
    assert d["robust"] == {"robust": True, "n_windows": 80,
                           "n_downweighted": f.n_downweighted, "n_outliers": f.n_outliers,
                           "success": True, "message": f.message}
    assert "info" not in d
    assert all(type(v) is float for v in d["parameters"].values())
    lin = fit_linear(icr_windows(12, n=80)).to_dict()
    assert lin["info"]["matrix"] == fit_linear(icr_windows(12, n=80)).info["matrix"]


def test_to_dict_writes_non_finite_as_null_and_numpy_as_plain():
    from skidsteer.calibration.fits import FitResult
    from skidsteer.calibration.prediction import Prediction

    z = np.zeros(1)
    f = FitResult("equivalent", {"b_eq": np.float64(0.8)}, {"b_eq": math.inf},
                  {"b_eq": "m"}, {}, Prediction("equivalent", z, z, z, np.ones(1, bool)),
                  {}, 1, 0, 0, True, True, "ok",
                  info={"n": np.int64(3), "flag": np.bool_(True), "a": np.array([1.0, np.nan]),
                        "t": (1, 2.5), "robot": Robot.preset("utar"), "s": "x"})
    d = f.to_dict()
    assert d["uncertainty"] == {"b_eq": None}
    assert d["info"] == {"n": 3, "flag": True, "a": [1.0, None], "t": [1, 2.5], "s": "x"}
    assert type(d["info"]["n"]) is int and type(d["info"]["flag"]) is bool
    assert type(d["parameters"]["b_eq"]) is float
    json.dumps(d, allow_nan=False)


def test_b_eq_below_the_search_bound_is_held_at_it():
    # a yaw rate (v_r - v_l) / 5e-4 m wants b_eq = 5e-4 m, below the search's lower bound
    # 1e-3 m: the fit stops there and reports it held (no uncertainty); side speeds of
    # +-0.1 m/s keep the yaw rate within the input limit (1e4 rad/s)
    rng = np.random.default_rng(13)
    vl, vr = rng.uniform(-0.1, 0.1, (2, 40))
    w = SteadyWindows(vl, vr, (vl + vr) / 2, 0 * vl, (vr - vl) / 5e-4)
    f = fit_equivalent(w, robust=False)
    assert f.parameters["b_eq"] == pytest.approx(1e-3, rel=1e-6)
    assert "b_eq" not in f.uncertainty and f.fixed == {"b_eq": f.parameters["b_eq"]}
    assert f.message.endswith("; at a bound of the search (held): b_eq")
    assert f.parameters["forward_gain"] == pytest.approx(1.0, rel=1e-9)


def test_linear_fit_succeeds_and_a_robot_result_predicts_with_its_robot():
    from skidsteer.calibration.fits import FitResult
    from skidsteer.calibration.prediction import Prediction
    from skidsteer.solve.steady import solve_steady_state

    assert fit_linear(icr_windows(14, n=60)).success
    rob = Robot.preset("utar")
    z = np.zeros(1)
    f = FitResult("dynamic", {"friction": 0.4}, {}, {}, {},
                  Prediction("dynamic", z, z, z, np.ones(1, bool)), {}, 1, 0, 0, True, True,
                  "ok", info={"robot": rob})
    p = f.predict([-0.2, 0.3], [0.2, 0.1])
    st = solve_steady_state(rob.replace(friction=0.4), [-0.2, 0.3], [0.2, 0.1])
    np.testing.assert_allclose(p.yaw_rate, st.yaw_rate, atol=1e-12)
    one = f.predict(-0.2, 0.2)                    # scalars: one window
    assert one.yaw_rate.shape == (1,)


def test_exactly_the_needed_number_of_moving_windows_is_enough():
    # fit_icr and fit_linear need 3 moving windows, fit_equivalent 2: that many suffice
    vl, vr = np.array([0.2, -0.3, 0.5]), np.array([0.4, 0.3, -0.1])
    w = SteadyWindows(vl, vr, (vl + vr) / 2, 0 * vl, (vr - vl) / 0.8)
    assert fit_linear(w, robust=False).n_windows == 3
    assert fit_icr(w, robust=False).n_windows == 3
    assert fit_equivalent(w.subset(np.array([0, 1])), robust=False).n_windows == 2


#: the frame mutmut (tools/mutation.py) puts between a test and a mutated function
TRAMPOLINE = os.path.join("mutmut", "mutation", "trampoline.py")


def _robust_fit(at_bound):
    """A RobustFit of the equivalent drive's two parameters (b_eq 0.8 m, gain 1.0) with
    variances 1e-4 and 4e-4, the way robust_least_squares returns one."""
    n = 5
    return RobustFit(x=np.array([0.8, 1.0]), x_ls=np.array([0.8, 1.0]),
                     cov=np.diag([1e-4, 4e-4]), sigma=np.ones(2), z=np.zeros((2, n)),
                     weight=np.ones(n), outlier=np.zeros(n, bool), jac=np.zeros((2 * n, 2)),
                     success=True, message="ok", nfev=1, at_bound=at_bound)


def _windows():
    vl = np.array([0.1, 0.2, -0.3, 0.4, 0.5])
    vr = np.array([0.3, -0.1, 0.2, 0.4, 0.1])
    return SteadyWindows(vl, vr, (vl + vr) / 2, np.zeros(5), (vr - vl) / 0.8)


def test_fit_result_merges_a_callers_held_parameters_with_the_fits_own():
    # a caller (calibration/dynamic.py) passes the parameters it held at a bound in
    # info["at_bound"]; the fit's own at_bound adds b_eq (at its search bound): both are
    # reported, b_eq without an uncertainty, and "at_bound" is no longer an info key
    caller = {"wheelbase": {"value": 0.4, "bound": "upper", "estimate": 0.41}}
    f = fit_result(ModelKind.EQUIVALENT, _robust_fit(np.array([True, False])),
                   ["b_eq", "forward_gain"], {"b_eq": "m", "forward_gain": "1"}, _windows(),
                   info={"at_bound": caller, "note": 1})
    assert f.at_bound == {"wheelbase": caller["wheelbase"], "b_eq": {"value": 0.8}}
    assert dict(f.info) == {"note": 1}
    assert f.uncertainty == {"forward_gain": pytest.approx(0.02, rel=1e-12)}   # sqrt(4e-4)
    assert f.fixed == {"b_eq": 0.8}
    assert f.message == "ok; at a bound of the search (held): b_eq"


def test_fit_result_with_nothing_at_a_bound_says_nothing_of_bounds():
    f = fit_result(ModelKind.EQUIVALENT, _robust_fit(np.array([False, False])),
                   ["b_eq", "forward_gain"], {"b_eq": "m", "forward_gain": "1"}, _windows())
    assert f.message == "ok" and f.at_bound == {} and f.fixed == {}
    # sqrt of the covariance's diagonal: 0.01 m and 0.02
    assert f.uncertainty == pytest.approx({"b_eq": 0.01, "forward_gain": 0.02}, rel=1e-12)


def test_info_view_keys_warnings_and_defaults():
    f = fit_result(ModelKind.EQUIVALENT, _robust_fit(None), ["b_eq", "forward_gain"],
                   {"b_eq": "m", "forward_gain": "1"}, _windows(),
                   info={"note": 7, "identifiable": {"b_eq": True}})
    assert f.identifiable == {"b_eq": True}           # moved from info to the field
    assert f.info.get("note") == 7 and f.info["note"] == 7
    with pytest.raises(KeyError) as e:
        f.info["no such key"]
    assert e.value.args == ("no such key",)
    # the moved keys still answer, with a DeprecationWarning that points at the caller
    for read in (lambda: f.info["identifiable"], lambda: f.info.get("identifiable", "D")):
        with pytest.warns(DeprecationWarning) as rec:
            assert read() == {"b_eq": True}
        # (under mutation testing, mutmut's trampoline is the frame between)
        assert rec[0].filename in (__file__, TRAMPOLINE) or \
            rec[0].filename.endswith(TRAMPOLINE), rec[0].filename
    assert f.info.get("absent", "D") == "D"
