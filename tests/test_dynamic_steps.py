"""fit_dynamic's split-out steps (calibration/dynamic.py) that the fits on real data reach
only on some sets: widening to the profile's jackknife and valley, the drift term, the
hold at a bound. Each on a small fit whose numbers are known."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skidsteer import Robot
from skidsteer.calibration.dynamic import (JACKKNIFE_RATIO, _hold_at_bound, _widen_to_jackknife,
                                           _widen_to_valley, _with_drift)
from skidsteer.calibration.fits import fit_equivalent
from skidsteer.calibration.windows import SteadyWindows


def _fit():
    """An equivalent-drive fit (eq. 3.2, b_eq 0.8 m) of seeded windows: two parameters."""
    rng = np.random.default_rng(3)
    vl, vr = rng.uniform(-1, 1, 60), rng.uniform(-1, 1, 60)
    w = SteadyWindows(vl, vr, (vl + vr) / 2 + rng.normal(0, 0.01, 60),
                      rng.normal(0, 0.01, 60), (vr - vl) / 0.8 + rng.normal(0, 0.02, 60))
    return fit_equivalent(w)


def test_jackknife_beyond_its_ratio_replaces_and_declares_not_identifiable():
    f = _fit()
    se_b, se_g = f.uncertainty["b_eq"], f.uncertainty["forward_gain"]
    assert JACKKNIFE_RATIO == 2.0
    # b_eq: 1.5 x its sigma (below JACKKNIFE_RATIO: the local error stands, identifiable);
    # forward_gain: 3 x (beyond it: the data prefer different minima, the jackknife's
    # error reported); one not fitted is not added
    g = _widen_to_jackknife(f, {"b_eq": 1.5 * se_b, "forward_gain": 3 * se_g, "chi": 0.0})
    assert g.uncertainty["b_eq"] == se_b and g.uncertainty["forward_gain"] == 3 * se_g
    assert g.identifiable.get("b_eq", True) and g.identifiable["forward_gain"] is False
    assert g.reasons["forward_gain"].startswith("parts of the data prefer different minima")
    assert f"{3 * se_g:.3g}" in g.reasons["forward_gain"] and "b_eq" not in g.reasons
    assert "chi" not in g.uncertainty                  # not a parameter of this fit


def test_valley_sets_half_its_span_and_says_which_bound_it_reaches():
    f = _fit()
    se_b = f.uncertainty["b_eq"]
    valley = {"interval": (0.2, 0.9), "reaches_bound": ["upper"],
              "half_span": {"b_eq": 4 * se_b, "forward_gain": 0.0}}
    g = _widen_to_valley(f, valley)
    assert g.uncertainty["b_eq"] == 4 * se_b and g.identifiable["b_eq"] is False
    assert "friction 0.2-0.9 (it reaches the upper bound of the search)" in g.reasons["b_eq"]
    assert g.uncertainty["forward_gain"] == f.uncertainty["forward_gain"]
    assert "forward_gain" not in g.reasons


def test_drift_adds_in_quadrature():
    f = _fit()
    g = _with_drift(f, {"b_eq": {"added": 0.01}})
    assert g.uncertainty["b_eq"] == pytest.approx(math.hypot(f.uncertainty["b_eq"], 0.01),
                                                  rel=1e-15)
    assert g.uncertainty["forward_gain"] == f.uncertainty["forward_gain"]
    assert _with_drift(f, {}) is f


def test_hold_at_bound_takes_the_nearer_bound_in_natural_units():
    # friction searched in log coordinates over [log 0.05, log 2] (dynamic.py _dyn_bounds,
    # the paper's law); an estimate at the upper end is held at exp(log 2) = 2
    rob = Robot.preset("utar")
    lo, hi = np.log([0.5, 0.05]), np.log([0.9, 2.0])

    class Fit:
        x = np.array([np.log(0.6), np.log(2.0) - 1e-9])

    nm, rs, atb = ["cog_position", "friction"], {}, {}
    base = _hold_at_bound(rob, nm, 1, Fit(), np.exp(Fit.x), lo, hi, rs, atb)
    assert nm == ["cog_position"] and base.friction == pytest.approx(2.0, rel=1e-15)
    assert atb["friction"]["bound"] == "upper" and atb["friction"]["value"] == \
        pytest.approx(2.0, rel=1e-15)
    assert rs["friction"].startswith("ran to the upper bound 2 of the search")
