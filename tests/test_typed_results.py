"""Results as typed objects (issue 24): FitResult's former ``info`` keys are fields (read
from ``info`` still, with a DeprecationWarning), RobustFit is built by keyword, model names
are str enums."""

import dataclasses
import json
import warnings

import numpy as np
import pytest

from skidsteer.base.kinds import FIT_KINDS, ModelKind, SimModel
from skidsteer.calibration.calibrate import MODELS, calibrate
from skidsteer.calibration.fits import fit_equivalent, fit_linear
from skidsteer.calibration.robust import RobustFit
from skidsteer.calibration.windows import SteadyWindows

TRACK = 0.5


def _windows(seed=3, n=120, b_eq=0.8):
    """Windows of an equivalent drive of track b_eq (eq. 3.2), noise 0.01 m/s, 0.02 rad/s."""
    rng = np.random.default_rng(seed)
    vl, vr = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    return SteadyWindows(vl, vr, (vl + vr) / 2 + rng.normal(0, 0.01, n),
                         rng.normal(0, 0.01, n), (vr - vl) / b_eq + rng.normal(0, 0.02, n))


def test_fit_fields_replace_info_keys():
    f = fit_equivalent(_windows(), TRACK)
    assert f.robot is None and f.at_bound == {} and f.identifiable == {} and f.reasons == {}
    assert "identifiable" not in f.info and "robot" not in f.info
    # b_eq from 120 windows with 0.02 rad/s noise: within 1 % of the 0.8 m it was made with
    assert f.parameters["b_eq"] == pytest.approx(0.8, rel=0.01)
    lin = fit_linear(_windows())
    # eq. 3.2 as a matrix: yaw_rate = (v_r - v_l)/0.8, rows v_x, v_y, yaw_rate
    np.testing.assert_allclose(lin.info["matrix"], [[0.5, 0.5], [0, 0], [-1.25, 1.25]],
                               atol=0.03)


def test_reading_a_moved_info_key_warns_and_gives_the_field():
    f = fit_equivalent(_windows(), TRACK)
    g = dataclasses.replace(f, reasons={"b_eq": "test"})
    with pytest.warns(DeprecationWarning, match=r"FitResult\.info\['reasons'\].*FitResult\.reasons"):
        assert g.info["reasons"] == {"b_eq": "test"}
    with pytest.warns(DeprecationWarning):
        assert g.info.get("robot", "none") == "none"            # the field is None
    with pytest.raises(KeyError):
        g.info["no such key"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert g.info.get("no such key", 7) == 7                # not a moved key: no warning


def test_an_older_caller_passing_info_keys_fills_the_fields():
    f = fit_equivalent(_windows(), TRACK)
    old = dataclasses.replace(f, info={"identifiable": {"b_eq": True}, "singular_values": [1.0]})
    assert old.identifiable == {"b_eq": True} and dict(old.info) == {"singular_values": [1.0]}
    # the fit file keeps one "info" object holding both (doc/calibration.md)
    d = json.loads(json.dumps(old.to_dict()))
    assert d["info"] == {"identifiable": {"b_eq": True}, "singular_values": [1.0]}


def test_uncertainty_parts_are_a_field():
    rep = calibrate(_windows(), track=TRACK, models=("equivalent",))
    f = rep.fits["equivalent"]
    parts = f.uncertainty_parts["b_eq"]
    # issue 20: sigma = sqrt(sampling^2 + max(drift, model_form / 2)^2)
    assert parts["added"] == max(parts["drift"], 0.5 * parts["model_form"])
    assert f.uncertainty["b_eq"] == pytest.approx(np.hypot(parts["sampling"], parts["added"]))
    assert rep.to_dict("equivalent")["info"]["uncertainty_parts"]["b_eq"]["sampling"] == \
        pytest.approx(parts["sampling"])


def test_robust_fit_is_built_by_keyword():
    z = np.zeros(0)
    with pytest.raises(TypeError):
        RobustFit(z, z, z, z, z, z, z, z, True, "", 0)          # the old positional form
    r = RobustFit(x=z, x_ls=z, cov=z, sigma=z, z=z, weight=z, outlier=z, jac=z, success=True,
                  message="ok", nfev=0)
    assert r.cov_iid is None and r.at_bound is None


def test_model_kinds_are_their_text():
    assert MODELS == FIT_KINDS == ("equivalent", "icr", "linear", "dynamic")
    assert ModelKind("icr") is ModelKind.ICR and f"{ModelKind.ICR}" == "icr"
    assert json.dumps({ModelKind.DYNAMIC: SimModel.QUASI}) == '{"dynamic": "quasi"}'
    assert [str(k) for k in SimModel] == ["dynamic", "quasi", "diff"]
    assert repr(ModelKind.ALL) == "ModelKind.ALL"


def test_steady_state_reads_its_record_as_attributes():
    from skidsteer.solve.steady import solve_steady_state

    st = solve_steady_state("utar", [0.2, 0.5], [0.4, -0.5], backend="numpy")
    assert st.success and st.backend == "numpy"
    assert st.tol == 1e-12 and st.residual_floor.shape == (2,)      # default tol (steady.py)
    # guarantees.md: a converged point has residual <= max(tol, floor)
    assert np.all(st.residual <= np.maximum(st.tol, st.residual_floor))
    # the rest of the record: fields, no dict (issue 24); the paper's utar grid point is
    # stable and converges from the first start (measured), so nothing was repaired
    assert (st.fallback_points, st.numpy_fallback_points) == (0, 0)
    assert (st.unstable_repaired, st.unstable, st.growth_rate) == (0, 0, None)
    assert st.integrator is None and not hasattr(st, "info")


def test_steady_state_by_simulation_records_its_integrator():
    from skidsteer.solve.by_simulation import steady_state_by_simulation
    from skidsteer.solve.steady import solve_steady_state

    sim = steady_state_by_simulation("utar", 0.2, 0.4)
    assert sim.success and sim.method == "simulate" and sim.integrator == "batch"
    assert sim.tol is None and sim.residual_floor is None and sim.backend == "numpy"
    # MODEL.md section 3: the two methods agree to 1e-6 (solve/steady.py module docstring)
    ref = solve_steady_state("utar", 0.2, 0.4, backend="numpy")
    np.testing.assert_allclose(sim.yaw_rate, ref.yaw_rate, atol=1e-6)


def test_odometry_names_are_one_enum():
    # the three odometry models / control ways (kinematic/odometry.py, control/tracking.py,
    # report/plots.py) share base.kinds.OdometryKind, equal to the names users type
    from skidsteer.base.kinds import OdometryKind
    from skidsteer.control.tracking import WAYS
    from skidsteer.report.plots import ODOMETRY_LABELS

    assert list(WAYS) == list(ODOMETRY_LABELS) == list(OdometryKind) == \
        ["diff", "multiplier", "quasi"]
    assert all(type(k) is OdometryKind for k in WAYS) and WAYS["quasi"] == WAYS[
        OdometryKind.QUASI]
    assert f"{OdometryKind.MULTIPLIER:<12}|" == "multiplier  |"
    assert json.dumps({OdometryKind.DIFF: 1}) == '{"diff": 1}'
