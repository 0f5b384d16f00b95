"""A fit on other data (skidsteer.calibration.evaluate, ``skidsteer predict``) and the
self-contained fit JSON (skidsteer.calibration.provenance)."""

import hashlib
import json

import numpy as np
import pytest

import skidsteer
from skidsteer.calibration.calibrate import calibrate, read_fit
from skidsteer.calibration.evaluate import evaluate_fit
from skidsteer.calibration.logs import dataset_path, load_steady_csv
from skidsteer.calibration.prediction import dataset_robot
from skidsteer.calibration.windows import SteadyWindows
from skidsteer.model.presets import VENDOR_ODOMETRY


def husky_like(seed, b_eq, n=150):
    """Windows of an equivalent drive of effective track b_eq (eq. 3.2), gain 1, noise."""
    rng = np.random.default_rng(seed)
    vl, vr = rng.uniform(-0.5, 0.5, n), rng.uniform(-0.5, 0.5, n)
    return SteadyWindows(vl, vr, (vl + vr) / 2 + rng.normal(0, 0.01, n),
                         rng.normal(0, 0.01, n), (vr - vl) / b_eq + rng.normal(0, 0.02, n),
                         source=f"synthetic b_eq {b_eq}")


@pytest.fixture(scope="module")
def husky_fit():
    rep = calibrate(husky_like(1, 0.80), "husky", models=("equivalent",))
    return rep.to_dict("equivalent")


def test_fit_beats_references_in_its_own_conditions(husky_fit):
    ev = evaluate_fit(husky_fit, husky_like(2, 0.80))
    # vendor odometry of the Husky: 0.555 m x 1.875 = 1.041 m (presets.VENDOR_ODOMETRY);
    # the ideal drive 0.5708 m: both far from the data's 0.80 m
    assert set(ev.rmse) == {"fit", "ideal_diff_drive", "vendor"}
    assert ev.verdicts == {"ideal_diff_drive": "better", "vendor": "better"}
    assert not ev.warnings
    d = ev.differences["vendor"]["yaw_rate"]
    assert d["low"] <= d["difference"] <= d["high"] < 0


def test_fit_loses_in_other_conditions(husky_fit):
    # other conditions: the robot now turns like the vendor's 1.04 m effective track
    sep, mult, _ = VENDOR_ODOMETRY["husky"]
    ev = evaluate_fit(husky_fit, husky_like(3, sep * mult))
    assert ev.verdicts["vendor"] == "worse"
    assert any("loses to the vendor odometry" in x for x in ev.warnings)
    d = ev.differences["vendor"]["yaw_rate"]
    assert 0 < d["low"] <= d["difference"] <= d["high"]


def test_bootstrap_is_seeded(husky_fit):
    w = husky_like(4, 0.9)
    a, b = evaluate_fit(husky_fit, w, seed=5), evaluate_fit(husky_fit, w, seed=5)
    assert a.differences == b.differences


def test_fit_json_is_self_contained(tmp_path, run_cli):
    out = tmp_path / "fit.json"
    status, _, err = run_cli("calibrate", "warthog_asphalt", "--model", "equivalent", "-o", out)
    assert status == 0, err
    d = read_fit(out)
    src = dataset_path("warthog_asphalt")
    assert d["data"]["source"] == str(src)
    assert d["data"]["sha256"] == hashlib.sha256(src.read_bytes()).hexdigest()
    assert d["wheel_radius"] == d["data"]["wheel_radius"] == 0.30   # DATASETS
    assert d["robot_preset"] == "warthog" and d["robot"]["track"] == 1.13642
    assert d["software"] == {"name": "skidsteer", "version": skidsteer.__version__}
    assert d["data"]["format"] == "steady-csv"
    # predict needs nothing but the file; a Warthog fit on the Husky's data set is refused
    # (issue 25) unless asked for with --other-robot
    status, _, err = run_cli("predict", "--fit", out, "husky_deflated_tile")
    assert status == 2 and "is a fit of 'Clearpath Warthog W200'" in err
    status, text, err = run_cli("predict", "--fit", out, "husky_deflated_tile", "--format",
                                "json", "--other-robot")
    assert status == 0
    ev = json.loads(text)
    assert set(ev["verdicts"]) == {"ideal_diff_drive", "vendor"}
    assert ev["n_windows"] == len(load_steady_csv("husky_deflated_tile").moving())


def test_cli_predict_warns_when_the_fit_loses(run_cli, tmp_path):
    fit = tmp_path / "h.json"
    calibrate(husky_like(1, 0.80), "husky", models=("equivalent", "icr")).save(fit)
    csv = tmp_path / "other.csv"
    sep, mult, _ = VENDOR_ODOMETRY["husky"]
    husky_like(3, sep * mult).to_csv(csv)
    status, text, err = run_cli("predict", "--fit", fit, csv)
    assert status == 0 and "fit minus vendor" in text
    assert "skidsteer: warning: the equivalent fit loses to the vendor odometry" in err
    status, text, err = run_cli("predict", "--fit", fit, csv, "--model", "icr")
    assert status == 0 and "icr fit on 150 moving windows" in text


def test_dataset_robot_is_its_preset():
    assert dataset_robot("husky_deflated_tile").name == "Clearpath Husky A200"
