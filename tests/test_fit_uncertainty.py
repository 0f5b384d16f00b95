"""The calibration fits' standard errors and robust weights (skidsteer.calibration.fits)
held against seeded simulation: the spread of each estimate over repeated synthetic data
sets of the constant-ICR model (Mandow et al. 2007; tests/test_calibrate.py:icr_windows)."""

import numpy as np
import pytest

from skidsteer.calibration.fits import fit_equivalent, fit_icr
from test_calibrate import icr_windows

N_REPEATS = 80          # standard deviation of a sample std over 80 repeats: ~8 %


@pytest.fixture
def repeats():
    """Estimates and reported one-sigma errors of 80 seeded data sets (120 windows each).
    Function-scoped on purpose: each test calls the fits itself, so mutation testing
    (tools/mutation.py) sees which tests exercise them."""
    est, sig = {}, {}
    for seed in range(N_REPEATS):
        w = icr_windows(100 + seed, n=120)
        f, e = fit_icr(w, track=0.5), fit_equivalent(w, track=0.5)
        for k in ("alpha_left", "alpha_right", "b_icr", "y_icr_left", "y_icr_right"):
            est.setdefault(k, []).append(f.parameters[k])
            sig.setdefault(k, []).append(f.uncertainty[k])
        for k in ("b_eq", "chi"):
            est.setdefault(k, []).append(e.parameters[k])
            sig.setdefault(k, []).append(e.uncertainty[k])
    return {k: np.array(v) for k, v in est.items()}, {k: np.array(v) for k, v in sig.items()}


def test_derived_sigma_is_the_spread_over_repeats(repeats):
    # the reported sigma of a derived parameter (delta method on the fit's covariance) is
    # the standard deviation of the estimate over seeded repeats, within 20 %
    # (measured ratios 0.93-1.06)
    est, sig = repeats
    for name in ("alpha_left", "alpha_right", "b_icr", "b_eq", "chi"):
        ratio = np.std(est[name], ddof=1) / np.mean(sig[name])
        assert 0.8 <= ratio <= 1.25, (name, ratio)


def test_b_icr_sigma_uses_the_covariance_of_the_two_centres(repeats):
    # b_icr = y_l - y_r: var = var_l + var_r - 2 cov(l, r). On this design the two
    # estimates are positively correlated over the repeats, so the sigma is well below the
    # uncorrelated sqrt(var_l + var_r), as the spread of the estimates shows
    est, sig = repeats
    corr = np.corrcoef(est["y_icr_left"], est["y_icr_right"])[0, 1]
    assert corr > 0.2, corr
    uncorrelated = np.sqrt(np.mean(sig["y_icr_left"]) ** 2 + np.mean(sig["y_icr_right"]) ** 2)
    assert np.mean(sig["b_icr"]) < 0.85 * uncorrelated
    assert np.std(est["y_icr_left"] - est["y_icr_right"], ddof=1) < 0.85 * uncorrelated


def test_alpha_sigma_is_the_delta_method_of_the_centre():
    # alpha_left = (b/2)/y_l, so sigma(alpha_left) = (b/2)/y_l^2 sigma(y_l) (first order);
    # alpha_right = (b/2)/|y_r| likewise (Pentzer et al. 2014's efficiency factors)
    f = fit_icr(icr_windows(7), track=0.5)
    p, u = f.parameters, f.uncertainty
    assert u["alpha_left"] == pytest.approx(0.25 / p["y_icr_left"] ** 2 * u["y_icr_left"],
                                            rel=1e-12)
    assert u["alpha_right"] == pytest.approx(0.25 / p["y_icr_right"] ** 2 * u["y_icr_right"],
                                             rel=1e-12)


def test_down_weighted_windows_are_the_gross_errors_and_few_others():
    # 30 of 200 windows carry gross errors (icr_windows: yaw rate at 30 %, v_x + 0.5 m/s);
    # their Cauchy weight is ~0. A window counts as down-weighted below weight 0.5, i.e.
    # |z| > 2.385 on some channel: of the 170 clean windows about 1.7 % per channel
    # (Gaussian tail), so ~9 more. Every outlier (|z| > 3) is also down-weighted.
    for fit in (fit_icr, fit_equivalent):
        r = fit(icr_windows(2, outliers=0.15))
        assert 30 <= r.n_outliers <= r.n_downweighted <= 30 + 20, (r.n_outliers,
                                                                   r.n_downweighted)
    clean = fit_icr(icr_windows(5))
    assert clean.n_downweighted <= 20 and clean.n_downweighted < clean.n_windows // 4
