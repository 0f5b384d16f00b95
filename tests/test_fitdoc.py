"""Fit documents for export (skidsteer.export.fitdoc): every error message exactly (field,
rule, value: doc/develop.md), and what each reader returns (precedence, defaults)."""

import math

import pytest

from helpers import raises_exactly

from skidsteer.base.errors import InputError
from skidsteer.export.fitdoc import (CheckedFit, _limited, fit_param, fit_robot, fit_track,
                                     fit_wheels, linear_coefficients, read_fit_document,
                                     select_fit)

def f_json(doc):
    """A fit document read from ``f.json`` (its messages name the file)."""
    return CheckedFit(doc, "f.json")


ICR = {"parameters": {"y_icr_left": 0.3, "y_icr_right": 0.4}}
TWO = {"model": "all", "fits": {"icr": {"parameters": {}}, "linear": {"parameters": {}}}}

CASES = {
    "all-no-fits": (lambda: read_fit_document({"model": "all", "fits": {}}),
                    "fit: has model 'all' but no fits"),
    "all-fits-not-object": (lambda: read_fit_document({"model": "all", "fits": [1]}),
                            "fit: has model 'all' but no fits"),
    "no-params": (lambda: read_fit_document({"model": "icr", "b": 1, "a": 2}),
                  "fit: is not a fit: it has no 'parameters' object (got ['a', 'b', 'model'])"),
    "many-keys": (lambda: read_fit_document({k: 0 for k in "abcdefghij"}),
                  "fit: is not a fit: it has no 'parameters' object (got ['a', 'b', 'c', 'd', "
                  "'e', 'f', 'g', 'h'])"),
    "bad-schema": (lambda: read_fit_document({"model": "icr", "parameters": {"b_eq": "x"}}),
                   "fit: parameters.b_eq: must be a finite real number (got 'x')"),
    "bad-all-schema": (lambda: read_fit_document(
        {"model": "all", "fits": {"icr": {"parameters": {"y_icr_left": True}}}}),
        "fit: fits.icr.parameters.y_icr_left: must be a finite real number (got True)"),
    "wrong-model": (lambda: select_fit(read_fit_document({"model": "icr", "parameters": {}}),
                                       "linear", "ros2-control"),
                    "model: is not the model of fit (got 'linear'); it holds the 'icr' fit"),
    "not-in-all": (lambda: select_fit(read_fit_document(TWO), "dynamic", "ros2-control"),
                   "model: is not a fit in fit (got 'dynamic'); fits: icr, linear"),
    "none-usable": (lambda: select_fit(f_json({"model": "all", "fits": {"other": {}}}), None,
                                      "icr"),
                    "f.json: has no fit usable here (got ['other'])"),
    "missing-param": (lambda: fit_param(f_json({"parameters": {}}), "b_eq"),
                      "f.json: parameters.b_eq: is missing"),
    "fit-limit": (lambda: fit_param(f_json({"parameters": {"b_eq": 1e-300}}),
                                    "b_eq"),
                  "f.json: parameters.b_eq: must be between 0.001 and 1000 m (got 1e-300)"),
    "fit-limit-magnitude": (lambda: fit_param(f_json({"parameters": {"x_icr": -5e3}}), "x_icr"),
                            "f.json: parameters.x_icr: must be 0 or of magnitude 0.001 to "
                            "1000 m (got -5000.0)"),
    "robot-limit": (lambda: _limited("f: parameters.mass", "mass", -1.0),
                    "f: parameters.mass: must be between 0.001 and 1e+06 (SI units) "
                    "(got -1.0)"),
    "other-limit": (lambda: _limited("f: parameters.q", "q", -2e6),
                    "f: parameters.q: must be between -1e+06 and 1e+06 (got -2000000.0)"),
    "track-limit": (lambda: fit_track(f_json({"robot": {"track": 1e9}})),
                    "f.json: track: must be between 0.001 and 1000 m (got 1000000000.0)"),
    "fixed-track-limit": (lambda: fit_track(f_json({"fixed": {"track": 0.0}})),
                          "f.json: track: must be between 0.001 and 1000 m (got 0.0)"),
    "wheel-radius": (lambda: fit_wheels({"wheel_radius": 50.0}),
                     "wheel_radius: must be between 0.001 and 10 m (got 50.0)"),
    "robot-not-object": (lambda: fit_robot(f_json({"robot": [1]})),
                         "f.json: robot: must be a JSON object (got 'list')"),
    "robot-bad": (lambda: fit_robot(f_json({"robot": {"name": "r", "mass": -1}})),
                  "f.json: robot.yaw_inertia: is missing (required robot key)"),
    "icr-not-turning": (lambda: linear_coefficients(f_json({"model": "icr", **ICR})),
                        "f.json: has y_icr_left <= y_icr_right: not a turning robot "
                        "(got [0.3, 0.4])"),
    "icr-equal": (lambda: linear_coefficients(
        f_json({"model": "icr",
         "parameters": {"y_icr_left": 0.4, "y_icr_right": 0.4}})),
        "f.json: has y_icr_left <= y_icr_right: not a turning robot (got [0.4, 0.4])"),
    "no-beq": (lambda: linear_coefficients(f_json({"model": "equivalent",
                                            "parameters": {"chi": 1.5}})),
               "f.json: needs parameters.b_eq, or parameters.chi with a track"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_error_message_exactly(case):
    raises_exactly(*CASES[case])


def test_a_file_that_is_not_an_object(tmp_path):
    path = tmp_path / "list.json"
    path.write_text("[1, 2]")
    with pytest.raises(InputError) as e:
        read_fit_document(path)
    assert str(e.value) == f"{path}: is not a fit (a JSON object is expected) (got 'list')"
    path.write_text('{"model": "icr", "parameters": {"y_icr_left": 0.5}}')
    doc = read_fit_document(path)
    assert doc.where == str(path) and doc["parameters"] == {"y_icr_left": 0.5}
    assert read_fit_document(dict(ICR)).where == "fit"
    with pytest.warns(DeprecationWarning, match=r"\['_where'\] is deprecated: read \.where"):
        assert doc["_where"] == str(path)                  # the key it replaces
    assert "_where" not in doc and "_where" not in read_fit_document(dict(ICR))


def test_select_fit_fills_the_documents_robot_track_and_data():
    doc = read_fit_document({"model": "all", "track": 0.5, "data": {"left_joints": ["l"]},
                             "robot": None, "fits": {
                                 "linear": {"parameters": {}},
                                 "icr": {"parameters": {}, "track": 0.7}}})
    sub = select_fit(doc, None, "ros2-control")       # equivalent, icr, linear, dynamic
    assert sub["model"] == "icr" and sub.where == "fit (icr fit)"
    assert sub["track"] == 0.7 and sub["data"] == {"left_joints": ["l"]}
    assert "robot" in sub and sub["robot"] is None
    lin = select_fit(doc, "linear", "ros2-control")
    assert lin["model"] == "linear" and lin["track"] == 0.5
    one = read_fit_document({"model": "icr", "parameters": {}})
    assert select_fit(one, "icr", "icr") is one and select_fit(one, None, "icr") is one
    assert select_fit(read_fit_document({"parameters": {}}), "linear", "icr")["parameters"] \
        == {}                                          # a document without a model is any


def test_fit_track_precedence_and_fit_param_defaults():
    doc = {"parameters": {"track": 0.4}, "fixed": {"track": 0.5},
           "track": 0.6, "robot": {"track": 0.7}}
    assert fit_track(doc) == 0.4
    for key, want in (("parameters", 0.5), ("fixed", 0.6), ("track", 0.7), ("robot", None)):
        doc.pop(key)
        assert fit_track(doc) == want
    assert fit_param({"parameters": {}}, "b_eq", required=False) is None
    assert fit_param({}, "chi", required=False) is None
    assert fit_param({"parameters": {"mass": 60}}, "mass") == 60.0
    assert fit_param({"parameters": {"x_icr": 0}}, "x_icr") == 0.0


def test_fit_wheels_strips_the_negation_mark():
    r, left, right = fit_wheels({"wheel_radius": 0.165,
                                 "data": {"left_joints": ["-fl", "rl"], "right_joints": []}})
    assert (r, left, right) == (0.165, ["fl", "rl"], None)
    assert fit_wheels({}) == (None, None, None)


def test_linear_coefficients_defaults():
    # an ICR fit without x_icr has no lateral terms; a linear fit without v_y rows neither;
    # an equivalent fit without forward_gain has gain 1 (doc/export.md)
    a, c, d, e, f, g, sep = linear_coefficients(
        {"model": "icr", "parameters": {"y_icr_left": 0.6, "y_icr_right": -0.4}})
    assert (f, g, sep) == (0.0, 0.0, pytest.approx(1.0))
    assert (a, c, d, e) == (pytest.approx(0.4), pytest.approx(0.6), pytest.approx(-1.0),
                            pytest.approx(1.0))
    narrow = linear_coefficients({"model": "icr", "parameters": {
        "y_icr_left": 0.3, "y_icr_right": -0.2}})
    assert narrow[-1] == pytest.approx(0.5)            # a turning robot narrower than 1 m
    lin = linear_coefficients({"model": "linear", "parameters": {
        "vx_left": 0.5, "vx_right": 0.5, "yaw_left": -1.0, "yaw_right": 1.0}})
    assert lin == (0.5, 0.5, -1.0, 1.0, 0.0, 0.0, 1.0)
    flat = linear_coefficients({"model": "linear", "parameters": {
        "vx_left": 0.5, "vx_right": 0.5, "yaw_left": 1.0, "yaw_right": 1.0}})
    assert math.isnan(flat[-1])                        # no turning: no separation
    eq = linear_coefficients({"model": "equivalent",
                              "parameters": {"b_eq": 0.8}})
    assert eq == (0.5, 0.5, -1.25, 1.25, 0.0, 0.0, 0.8)
    chi = linear_coefficients({"model": "equivalent", "track": 0.5,
                               "parameters": {"chi": 1.6, "forward_gain": 0.9}})
    assert chi[:4] == (0.45, 0.45, pytest.approx(-1.25), pytest.approx(1.25))
    assert chi[-1] == pytest.approx(0.72)


def test_more_messages_and_what_they_carry(tmp_path):
    # a folder given as the fit file names what was expected
    with pytest.raises(InputError) as e:
        read_fit_document(tmp_path)
    assert str(e.value) == f"{tmp_path}: is a folder, not a fit JSON file"
    # the robot of a fit is checked as a robot file: the value is in the message, and the
    # robot remembers the fit it came from
    from skidsteer import Robot

    good = Robot.preset("utar").to_dict()
    assert fit_robot(f_json({"robot": good})).source == "f.json"
    with pytest.raises(InputError) as e:
        fit_robot(f_json({"robot": {**good, "mass": -1}}))
    assert str(e.value) == "f.json: robot.mass: must be > 0 (got -1)"
    # neither b_eq nor chi: the rule that says what is needed, not "chi is missing"
    with pytest.raises(InputError) as e:
        linear_coefficients(f_json({"model": "equivalent", "parameters": {}}))
    assert str(e.value) == "f.json: needs parameters.b_eq, or parameters.chi with a track"
    # a parameter without limits of its own is within +-1e6 exactly
    assert _limited("f", "q", 1e6) == 1e6 and _limited("f", "q", -1e6) == -1e6
    for x in (1e6 + 0.5, -1e6 - 0.5):
        with pytest.raises(InputError):
            _limited("f", "q", x)


def test_separation_of_a_linear_fit_and_joint_names():
    # S = 2 (a + c) / (e - d) with a + c != 1 (doc/export.md)
    lin = linear_coefficients({"model": "linear", "parameters": {
        "vx_left": 0.6, "vx_right": 0.5, "yaw_left": -1.0, "yaw_right": 1.2}})
    assert lin[-1] == pytest.approx(2 * 1.1 / 2.2)
    # only the leading '-' of a negated joint is dropped: 'X' is a name's letter
    assert fit_wheels({"data": {"left_joints": ["-Xfl", "X-rl"]}})[1] == ["Xfl", "X-rl"]
