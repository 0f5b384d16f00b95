"""Adequacy check of the equivalent model (skidsteer.calibration.adequacy): it must fire on
data a constant multiplier cannot describe, and must not on data it can."""

import json

import numpy as np
import pytest

from skidsteer.calibration.adequacy import CHI_SPREAD, adequacy, curvature_ratio
from skidsteer.calibration.calibrate import calibrate
from skidsteer.calibration.fits import fit_equivalent
from skidsteer.calibration.windows import SteadyWindows

TRACK = 0.5


def windows(seed, n=240, chi_of_k=lambda k: 1.6 + 0 * k, gain=1.0, outliers=0.05):
    """Synthetic windows whose effective track b_eq = chi(k) * TRACK depends on the
    curvature ratio k = |v_l + v_r| / |v_r - v_l| as given (eq. 3.2 per window), forward
    gain ``gain``; noise 0.01 m/s, 0.02 rad/s; a fraction of gross yaw-rate outliers."""
    rng = np.random.default_rng(seed)
    vl, vr = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    k = np.abs(vl + vr) / np.abs(vr - vl)
    r = (vr - vl) / (chi_of_k(k) * TRACK) + rng.normal(0, 0.02, n)
    bad = rng.random(n) < outliers
    r[bad] += rng.choice([-1, 1], bad.sum()) * 0.8
    vx = gain * (vl + vr) / 2 + rng.normal(0, 0.01, n)
    return SteadyWindows(vl, vr, vx, rng.normal(0, 0.01, n), r, source=f"synthetic {seed}")


def check(w):
    f = fit_equivalent(w, TRACK)
    return adequacy(w, f, TRACK)


@pytest.mark.parametrize("seed", range(5))
def test_does_not_fire_on_a_constant_multiplier(seed):
    a = check(windows(seed))
    assert a.adequate, a.message
    assert a.model_form_sigma < 0.01         # tau of b_eq between bins: nothing to add, m
    assert len(a.curvature_bins) >= 3 and len(a.speed_bins) == 3


@pytest.mark.parametrize("seed", range(3))
def test_fires_when_chi_grows_with_curvature(seed):
    # like the Warthog on ice (issue 14): chi 1.3 when spinning, 1.8 on wide arcs (k > 1)
    w = windows(seed, chi_of_k=lambda k: 1.3 + 0.5 * np.minimum(k, 1.0))
    a = check(w)
    assert not a.adequate and "curvature ratio k" in a.message
    assert "wrong model" in a.message
    s = a.spread["curvature ratio k"]
    assert s["relative"] > CHI_SPREAD and s["z"] > 2
    # the bins' intervals hold the chi of their k range
    for b in a.curvature_bins:
        lo, hi = b["range"]
        truth = 1.3 + 0.5 * np.minimum(np.array([lo, hi]), 1.0)
        assert truth.min() - 3 * b["sigma"] <= b["value"] <= truth.max() + 3 * b["sigma"]
    assert a.model_form_sigma > 0.02          # and b_eq's uncertainty gets a model-form term


def test_fires_on_a_low_forward_gain():
    a = check(windows(1, gain=0.6))
    assert not a.adequate and "forward gain 0.60" in a.message


def test_small_but_significant_variation_is_tolerated():
    # chi from 1.55 to 1.65 (6 %): significant with 240 windows, but within 10 %
    a = check(windows(2, chi_of_k=lambda k: 1.55 + 0.1 * np.minimum(k, 1.0)))
    assert a.adequate and "within the 10 % tolerance" in a.message


def test_curvature_ratio():
    w = SteadyWindows(np.array([-1.0, 0.0, 0.5]), np.array([1.0, 1.0, 0.5]), np.zeros(3),
                      np.zeros(3), np.zeros(3))
    # spin: k = 0; pivot about the left side: k = 1; straight: inf
    np.testing.assert_array_equal(curvature_ratio(w), [0.0, 1.0, np.inf])


def test_report_json_and_one_warning_line(run_cli, tmp_path):
    w = windows(0, chi_of_k=lambda k: 1.3 + 0.5 * np.minimum(k, 1.0))
    rep = calibrate(w, track=TRACK, models=("equivalent", "icr", "linear"))
    assert len(rep.warnings) == 1
    d = rep.to_dict("equivalent")
    assert d["adequacy"]["adequate"] is False and d["adequacy"]["warnings"]
    parts = d["info"]["uncertainty_parts"]["b_eq"]
    # issue 20: sampling (+) the larger of the drift term and half the model-form term
    assert parts["added"] == max(parts["drift"], 0.5 * parts["model_form"])
    assert d["uncertainty"]["b_eq"] == pytest.approx(np.hypot(parts["sampling"],
                                                             parts["added"]))
    csv = tmp_path / "w.csv"
    w.to_csv(csv)
    status, out, err = run_cli("calibrate", csv, "--track", "0.5", "--format", "json")
    assert status == 0
    lines = [ln for ln in err.splitlines() if "adequacy" in ln]
    assert len(lines) == 1 and lines[0].startswith("skidsteer: warning: adequacy:")
    assert json.loads(out)["fits"]["equivalent"]["adequacy"]["adequate"] is False


def test_shipped_sets_are_adequate():
    # DRIVE data sets (skidsteer/data/README.md), on the lidar-pose columns (issue 19): chi
    # varies by less than 10 % between bins on the Husky tile (2.5 %), Warthog sand (9.8 %)
    # and Husky wet grass (6.7 %) sets. The Warthog asphalt set, adequate on DRIVE's biased
    # window means (8.5 %), is not on the corrected ones: chi falls by 12 % at 3.4-4.1 m/s
    from skidsteer.calibration.logs import DATASETS, load_steady_csv

    for name in ("husky_deflated_tile", "warthog_sand", "husky_wetgrass", "warthog_asphalt"):
        w = load_steady_csv(name).moving()
        a = adequacy(w, fit_equivalent(w, DATASETS[name][3]), DATASETS[name][3])
        assert a.adequate == (name != "warthog_asphalt"), (name, a.message)
        assert max(v["relative"] for v in a.spread.values()) > 0.02
