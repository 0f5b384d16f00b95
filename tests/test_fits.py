"""Calibration fits' plumbing (skidsteer.calibration.fits): error messages exactly, the JSON
form of a fit, the model twists against their equations (the module docstring)."""

import json

import numpy as np
import pytest

from helpers import raises_exactly

from skidsteer.calibration.fits import fit_equivalent, fit_icr, fit_linear, model_twist
from skidsteer.calibration.internal import clean_json
from skidsteer.calibration.windows import SteadyWindows
from test_calibrate import XI, YL, YR, icr_windows


def _w(vl, vr, vx=None, r=None):
    vl, vr = np.asarray(vl, float), np.asarray(vr, float)
    return SteadyWindows(vl, vr, vl if vx is None else np.asarray(vx, float), 0 * vl,
                         0 * vl if r is None else np.asarray(r, float))


CASES = {
    "not-windows": (lambda: fit_icr([1, 2]),
                    "windows: must be a SteadyWindows table (got 'list')"),
    "few-icr": (lambda: fit_icr(_w([0.1, 0.2], [0.3, 0.1])),
                "windows: needs at least 3 moving windows to fit (got 2)"),
    "few-linear": (lambda: fit_linear(_w([0.1, 0.2], [0.3, 0.1])),
                   "windows: needs at least 3 moving windows to fit (got 2)"),
    "few-equivalent": (lambda: fit_equivalent(_w([0.1], [0.3])),
                       "windows: needs at least 2 moving windows to fit (got 1)"),
    "straight": (lambda: fit_equivalent(_w(np.linspace(0.1, 1, 10), np.linspace(0.1, 1, 10))),
                 "windows: have no turning (|v_right - v_left| < 1e-3 m/s): b_eq cannot be "
                 "fitted"),
    "track": (lambda: fit_icr(icr_windows(1, n=40), track=-1), "track: must be > 0 (got -1)"),
    "track-equivalent": (lambda: fit_equivalent(icr_windows(1, n=40), track=0),
                         "track: must be > 0 (got 0)"),
    "model": (lambda: model_twist("quadratic", {}, np.zeros(2), np.zeros(2)),
              "model: is not a calibration model (got 'quadratic'); models: equivalent, icr, "
              "linear, dynamic"),
    "dynamic-without-robot": (lambda: model_twist("dynamic", {}, np.zeros(2), np.zeros(2)),
                              "robot: is needed to evaluate the dynamic model"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_error_message_exactly(case):
    raises_exactly(*CASES[case])


def test_model_twists_are_their_equations():
    vl, vr = np.array([0.3, -0.5, 1.0]), np.array([0.8, 0.4, -0.2])
    e = model_twist("equivalent", {"b_eq": 0.8, "forward_gain": 1.1}, vl, vr)
    np.testing.assert_allclose(e.v_x, 1.1 * (vl + vr) / 2)          # eq. 1.1 with a gain
    np.testing.assert_allclose(e.yaw_rate, (vr - vl) / 0.8)          # eq. 3.2
    assert np.all(e.v_y == 0)
    i = model_twist("icr", {"y_icr_left": YL, "y_icr_right": YR, "x_icr": XI}, vl, vr)
    np.testing.assert_allclose(i.v_x, (YL * vr - YR * vl) / (YL - YR))   # Mandow et al. 2007
    np.testing.assert_allclose(i.v_y, -XI * (vr - vl) / (YL - YR))
    p = {"vx_left": 0.5, "vx_right": 0.4, "vy_left": 0.01, "vy_right": -0.02,
         "yaw_left": -1.2, "yaw_right": 1.1}
    lin = model_twist("linear", p, vl, vr)
    np.testing.assert_allclose(lin.v_y, 0.01 * vl - 0.02 * vr)
    np.testing.assert_allclose(lin.yaw_rate, -1.2 * vl + 1.1 * vr)
    assert lin.converged.all() and lin.converged.shape == (3,) and lin.name == "linear"


def test_fit_result_predict_is_its_model_twist():
    f = fit_icr(icr_windows(4, n=60), track=0.5)
    vl, vr = np.array([0.2, -0.4]), np.array([0.6, 0.3])
    got = f.predict(vl, vr)
    want = model_twist("icr", f.parameters, vl, vr)
    for q in ("v_x", "v_y", "yaw_rate"):
        np.testing.assert_array_equal(getattr(got, q), getattr(want, q))
    one = f.predict(0.2, 0.6)                    # scalars are one window
    assert one.v_x.shape == (1,) and one.v_x[0] == got.v_x[0]


def test_json_form_of_a_fit():
    f = fit_equivalent(icr_windows(1, n=40), track=0.5)
    d = f.to_dict()
    assert sorted(d) == ["fixed", "model", "parameters", "robust", "uncertainty", "units"]
    assert d["model"] == "equivalent" and d["fixed"] == {"track": 0.5}
    assert d["units"] == {"b_eq": "m", "forward_gain": "1", "chi": "1", "track": "m"}
    assert d["robust"] == {"robust": True, "n_windows": 40, "n_downweighted": f.n_downweighted,
                           "n_outliers": f.n_outliers, "success": True,
                           "message": f.message}
    assert d["parameters"]["chi"] == pytest.approx(d["parameters"]["b_eq"] / 0.5)
    assert json.loads(json.dumps(d)) == d
    lin = fit_linear(icr_windows(3, n=60)).to_dict()
    assert np.array(lin["info"]["matrix"]).shape == (3, 2)       # info, without the robot


def test_clean_makes_json_safe_data():
    got = clean_json({"a": np.float32(0.5), 1: [np.int64(2), float("inf"), np.bool_(True)],
                  "t": (np.nan,), "arr": np.array([1.0, np.nan]), "s": "x", "n": None})
    assert got == {"a": 0.5, "1": [2, None, True], "t": [None], "arr": [1.0, None], "s": "x",
                   "n": None}
    assert [type(v) for v in got["1"]] == [int, type(None), bool]



def test_equivalent_fit_recovers_an_exact_equivalent_drive():
    # data made by the equivalent drive itself: v_x = g (vl + vr)/2, yaw = (vr - vl)/b_eq
    rng = np.random.default_rng(11)
    vl, vr = rng.uniform(-1, 1, (2, 40))
    w = SteadyWindows(vl, vr, 0.93 * (vl + vr) / 2, 0 * vl, (vr - vl) / 0.87)
    f = fit_equivalent(w, robust=False)
    assert f.parameters["b_eq"] == pytest.approx(0.87, rel=1e-9)
    assert f.parameters["forward_gain"] == pytest.approx(0.93, rel=1e-9)
    assert f.robust is False and f.to_dict()["robust"]["robust"] is False


def test_icr_fit_reports_its_units_fixed_track_and_b_icr():
    f = fit_icr(icr_windows(2, outliers=0.15), track=0.5)
    p = f.parameters
    assert p["b_icr"] == pytest.approx(p["y_icr_left"] - p["y_icr_right"], rel=1e-12)
    assert f.units == {"y_icr_left": "m", "y_icr_right": "m", "x_icr": "m", "b_icr": "m",
                       "alpha_left": "1", "alpha_right": "1", "track": "m"}
    assert f.fixed == {"track": 0.5} and f.robust is True
    plain = fit_icr(icr_windows(2), robust=False)
    assert plain.robust is False and plain.fixed == {}
    assert set(plain.units) == {"y_icr_left", "y_icr_right", "x_icr", "b_icr"}


def test_linear_fit_units_and_down_weighting():
    f = fit_linear(icr_windows(3, outliers=0.15))
    assert f.units == {"vx_left": "1", "vx_right": "1", "vy_left": "1", "vy_right": "1",
                       "yaw_left": "1/m", "yaw_right": "1/m"}
    # 30 of 200 windows are gross errors: they, and a few clean ones, are down-weighted
    assert 30 <= f.n_outliers <= f.n_downweighted <= 50
    assert fit_linear(icr_windows(3), robust=False).robust is False
