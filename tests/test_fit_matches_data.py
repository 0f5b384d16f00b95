"""A fit and the data it is scored on (issue 25, item 6): `predict` flags in-sample data
(the fit's recorded SHA-256), refuses a fit of another robot on a shipped data set; the
fitted robot's map from `map --fit` and `skidsteer.fitted_robot`."""

import json

import numpy as np
import pytest

import skidsteer as ss
from skidsteer.base.errors import InputError
from skidsteer.calibration.fitmatch import check_fit_matches_data
from skidsteer.calibration.logs import dataset_path
from skidsteer.calibration.provenance import sha256_of


def _fit(robot="warthog", sha=None):
    rob = ss.Robot.preset(robot)
    return {"model": "equivalent", "parameters": {"b_eq": 1.76, "forward_gain": 1.0},
            "uncertainty": {}, "rmse": {}, "track": rob.track, "robot": rob.to_dict(),
            "wheel_radius": 0.3, "data": {"sha256": sha}}


def test_in_sample_flagged_by_checksum(tmp_path):
    data = tmp_path / "w.csv"
    data.write_text("v_left,v_right,v_x,v_y,yaw_rate\n0.1,0.2,0.15,0,0.1\n")
    m = check_fit_matches_data(_fit(sha=sha256_of(data)), str(data), where="f.json")
    assert m.in_sample and m.data_sha256 == sha256_of(data)
    assert any(n.startswith("in-sample:") for n in m.notes)
    data.write_text("v_left,v_right,v_x,v_y,yaw_rate\n0.1,0.2,0.15,0,0.11\n")   # edited
    m = check_fit_matches_data(_fit(sha=m.fit_sha256), str(data))
    assert not m.in_sample and not any(n.startswith("in-sample") for n in m.notes)


def test_other_robot_refused_on_a_shipped_data_set():
    # husky_deflated_tile was recorded on a Husky (calibration/logs.py DATASETS)
    with pytest.raises(InputError, match="is a fit of 'Clearpath Warthog W200'.*Husky"):
        check_fit_matches_data(_fit("warthog"), "husky_deflated_tile")
    m = check_fit_matches_data(_fit("warthog"), "husky_deflated_tile", other_robot=True)
    assert m.data_robot == ss.Robot.preset("husky").name and m.notes
    same = check_fit_matches_data(_fit("warthog"), "warthog_asphalt")
    assert same.data_robot == same.fit_robot and not same.in_sample


def test_other_robot_refused_when_the_caller_names_it(tmp_path):
    """A log file of unknown origin: the robot the caller names (predict --robot) decides."""
    data = tmp_path / "log.csv"
    data.write_text("v_left,v_right,v_x,v_y,yaw_rate\n0.1,0.2,0.15,0,0.1\n")
    with pytest.raises(InputError, match="recorded on 'Clearpath Husky A200'"):
        check_fit_matches_data(_fit("warthog"), str(data), robot="husky")
    m = check_fit_matches_data(_fit("warthog"), str(data), robot="warthog")
    assert m.data_robot == m.fit_robot and m.notes == []
    m = check_fit_matches_data(_fit("warthog"), str(data))       # unknown: no verdict
    assert m.data_robot is None and m.notes == []


def test_predict_cli_flags_in_sample(run_cli, tmp_path):
    f = tmp_path / "fit.json"
    f.write_text(json.dumps(_fit(sha=sha256_of(dataset_path("warthog_asphalt")))))
    status, out, err = run_cli("predict", "warthog_asphalt", "--fit", f, "--boot", "100",
                               "--format", "json")
    assert status == 0, err
    doc = json.loads(out)
    assert doc["fit_match"]["in_sample"] is True
    assert "in-sample" in err


def test_map_fit_is_the_fitted_robots_map(run_cli, tmp_path):
    rob = ss.Robot.preset("warthog")
    doc = {"model": "all", "robot": rob.to_dict(), "fits": {
        "equivalent": {"model": "equivalent", "parameters": {"b_eq": 1.7}},
        "dynamic": {"model": "dynamic", "parameters": {"wheelbase": 0.85, "friction": 0.9}}}}
    f = tmp_path / "fit.json"
    f.write_text(json.dumps(doc))
    fitted = ss.fitted_robot(str(f))
    assert fitted.wheelbase == 0.85 and fitted.friction == 0.9 and fitted.track == rob.track
    status, out, err = run_cli("map", "--fit", f, "--v1", "-1:1:1", "--v2", "-1:1:1",
                               "--format", "json")
    assert status == 0, err
    got = json.loads(out)
    want = ss.SteadyStateMap.build(fitted, np.array([-1.0, 0, 1]), np.array([-1.0, 0, 1]))
    assert np.allclose(np.array(got["yaw_rate"], dtype=float), want.yaw_rate, atol=1e-12)
    status, _, err = run_cli("map", "--fit", f, "--robot", "husky")
    assert status == 2 and "mutually exclusive" in err
