"""The dynamic fit's statistics and its Jacobian (issue 20 item 5, issue 19 item 5).

- Its one-sigma intervals cover: on simulated logs (skidsteer.calibration.synthetic: robots
  with known parameters, heavy-tailed noise, outliers, transients at window edges, slip
  stiffness held at a wrong value) against the simulation's true parameters and half
  against half; on the shipped DRIVE sets half against half.
- Its uncertainty is the sampling error plus the larger of the drift and
  MODEL_FORM_SHARE (1) times the model-form term (skidsteer.calibration.dynamic.
  _drift_parts). The full study over seeds, and of the extended physics, is
  benchmarks/calibration.py --dynamic (doc/calibration.md, "Coverage of the dynamic fit
  over seeds").
- The Jacobian by the implicit function theorem equals central differences of solved
  steady states (eq. 3.1).
"""

import math

import numpy as np
import pytest

from skidsteer.calibration.dynamic import MODEL_FORM_SHARE, _DynamicModel, fit_dynamic
from skidsteer.calibration.logs import DATASET_CONTEXT, load_steady_csv
from skidsteer.calibration.synthetic import draw_robots, dynamic_coverage, simulate_windows
from skidsteer.model.robot import Robot


def _halves(w):
    idx = np.arange(len(w))
    h = len(w) // 2
    return w.subset(idx[:h]), w.subset(idx[h:])


@pytest.fixture(scope="module")
def simulated():
    """20 robots around U.T.A.R. (draw_robots), 160 windows each, fitted by halves from
    the U.T.A.R. preset (synthetic.dynamic_coverage): z against the truth and half against
    half. Three z of one robot are correlated, so a fraction over 20 robots varies by about
    +-0.07 from seed to seed: over seeds 1-7 of 30 robots (benchmarks/calibration.py
    --dynamic) the halves covered 59-78 %, 68 % pooled, and the truth 64-71 %, 68 % pooled."""
    res = dynamic_coverage(draw_robots(20, seed=7), "utar", n_windows=160, seed=8)
    return (np.abs(np.concatenate(list(res["z_truth"].values()))),
            np.abs(np.concatenate(list(res["z_half"].values()))), res["fits"])


def test_simulated_intervals_cover_the_true_parameters(simulated):
    z_truth, _, _ = simulated
    # reference: a one-sigma interval holds the truth 68 % of the time (issue 20: 58-78 %);
    # median |z| of a normal is 0.674
    assert z_truth.size >= 100
    assert 0.58 <= np.mean(z_truth < 1) <= 0.78
    assert 0.5 <= np.median(z_truth) <= 0.85
    assert np.mean(z_truth < 2) >= 0.9


def test_simulated_halves_agree_within_their_uncertainty(simulated):
    _, z_half, _ = simulated
    # reference: the difference of two independent estimates over its standard error is
    # standard normal: 68 % within 1, median |z| 0.674 (issue 20: 58-78 %)
    assert z_half.size >= 50
    assert 0.58 <= np.mean(z_half < 1) <= 0.78
    assert 0.45 <= np.median(z_half) <= 0.95
    assert np.max(z_half) < 4.0


def test_uncertainty_is_sampling_plus_drift_or_model_form(simulated):
    _, _, fits = simulated
    widened = 0
    for f in fits:
        parts = f.uncertainty_parts
        assert set(parts) == set(f.uncertainty)
        for k, p in parts.items():
            assert p["drift"] >= 0 and p["model_form"] >= 0
            assert p["added"] == pytest.approx(max(p["drift"], MODEL_FORM_SHARE *
                                                   p["model_form"]))
            assert f.uncertainty[k] == pytest.approx(math.hypot(p["sampling"], p["added"]))
            widened += p["added"] > 0
    # the terms apply where the groups differ beyond chance, not everywhere
    n = sum(len(f.uncertainty) for f in fits)
    assert 0 < widened < n


def test_shipped_sets_halves_agree_within_their_uncertainty():
    # the four shipped DRIVE sets, each half fitted from its preset (wheelbase, COG,
    # friction free) and from the preset with the set's terrain (the extended physics:
    # friction, lateral friction, rolling resistance free): differences of the halves
    # over their combined sigma
    from skidsteer.model.terrain import apply_terrain

    z = []
    for name in ("warthog_asphalt", "warthog_sand", "husky_deflated_tile", "husky_wetgrass"):
        preset, terrain = DATASET_CONTEXT[name]
        halves = _halves(load_steady_csv(name).moving())
        for robot in (Robot.preset(preset), apply_terrain(Robot.preset(preset), terrain)):
            a, b = (fit_dynamic(h, robot) for h in halves)
            assert a.success and b.success
            z += [abs(a.parameters[k] - b.parameters[k]) /
                  math.hypot(a.uncertainty[k], b.uncertainty[k])
                  for k in set(a.uncertainty) & set(b.uncertainty)]
    z = np.array(z)
    # reference: standard normal differences (68 % within 1, median 0.674; issue 20:
    # 58-78 %); without the drift and model-form terms 7 of 18 were within 1, median 1.47;
    # with them 12 of 20, median 0.79 (13 before the extended fit's jackknife threshold,
    # dynamic.JACKKNIFE_RATIO)
    assert z.size >= 16
    assert 0.58 <= np.mean(z < 1) <= 0.78
    assert 0.45 <= np.median(z) < 1.0
    assert np.max(z) < 2.5


def test_implicit_jacobian_equals_differences_of_solved_steady_states():
    robot = Robot.preset("utar")
    w = simulate_windows(robot, 40, seed=3, v_max=1.0, outlier_fraction=0.0).windows[0]
    model = _DynamicModel(robot, w.moving(), ["wheelbase", "cog_position", "friction"])
    theta = model.to_theta([0.42, 0.55, 0.7])
    jac = model.jac(theta)                                         # (3, N, p)
    h = 1e-5
    for i in range(theta.size):
        e = np.zeros(theta.size)
        e[i] = h
        fd = (model.resid((theta + e)[None])[0] - model.resid((theta - e)[None])[0]) / (2 * h)
        # reference: central differences of the steady states (eq. 3.1) themselves
        np.testing.assert_allclose(jac[..., i], fd, rtol=1e-3, atol=1e-7)
