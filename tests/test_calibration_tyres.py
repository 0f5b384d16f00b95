"""The dynamic fit with the anisotropic tyre law (issue 13: fit the laws to the data with
``calibrate --model dynamic``): its lateral parameters are candidates of the fit only for
that law, and a noise-free map of a known robot gives them back."""

import numpy as np
import pytest

import skidsteer as ss
from skidsteer.base.errors import InputError
from skidsteer.calibration.windows import SteadyWindows


def _windows(robot):
    # steady windows of the robot itself (eq. 3.1 solved directly): no noise, so the
    # fit must return the robot's parameters to the solver's precision
    v = np.linspace(-0.5, 0.5, 7)
    V1, V2 = (a.ravel() for a in np.meshgrid(v, v, indexing="ij"))
    keep = np.abs(V1 - V2) > 0.05
    V1, V2 = V1[keep], V2[keep]
    st = ss.solve_steady_state(robot, V1, V2)
    assert st.converged.all()
    return SteadyWindows(V1, V2, st.V_F, st.V_S, st.yaw_rate, source="synthetic")


def test_lateral_friction_is_recovered():
    truth = ss.Robot.preset("utar").replace(tyre_law="anisotropic", friction_lateral=0.40,
                                            slip_stiffness_lateral=5000.0)
    start = truth.replace(friction_lateral=0.61)
    fit = ss.fit_dynamic(_windows(truth), start, free=("friction_lateral",))
    assert fit.parameters["friction_lateral"] == pytest.approx(0.40, rel=1e-4)
    assert fit.units["friction_lateral"] == "1"


def test_lateral_parameters_need_the_anisotropic_law():
    utar = ss.Robot.preset("utar")
    with pytest.raises(InputError) as e:
        ss.fit_dynamic(_windows(utar), utar, free=("friction_lateral",))
    assert e.value.field == "free" and "anisotropic" in str(e.value)
    fit = ss.fit_dynamic(_windows(utar), utar)            # the paper's law: not candidates
    assert "friction_lateral" not in fit.parameters
    assert "tyre law" in fit.reasons["friction_lateral"]


def test_calibrate_takes_the_wheel_radius_from_the_robot_file(tmp_path, run_cli):
    # issue 13: a robot file's wheel_radius converts logged wheel rates (rad/s) to side
    # speeds, so calibrate needs no --wheel-radius; the windows are U.T.A.R.'s own steady
    # states (eq. 3.1), so the fitted b_eq is the model's at those speeds
    import json

    utar = ss.Robot.preset("utar")
    w = _windows(utar)
    r = 0.125                                              # m, wheel radius of the file
    lines = ["wheel_left_rad_s,wheel_right_rad_s,v_x,v_y,yaw_rate"]
    lines += [",".join(repr(float(x)) for x in (a / r, b / r, c, d, e))
              for a, b, c, d, e in zip(w.v_left, w.v_right, w.v_x, w.v_y, w.yaw_rate)]
    (tmp_path / "log.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "r.toml").write_text(utar.replace(name="wheels", wheel_radius=r).to_toml())
    status, out, err = run_cli("calibrate", tmp_path / "log.csv", "--robot",
                               tmp_path / "r.toml", "--model", "equivalent", "--format", "json",
                               "--no-check")
    assert status == 0, err
    fit = json.loads(out)
    assert fit["wheel_radius"] == r
    b_eq = fit["parameters"]["b_eq"]
    assert 0.79 < b_eq < 0.83        # U.T.A.R.'s b_eq over its map: 0.796 to 0.820 m (README)
    status, out, err = run_cli("calibrate", tmp_path / "log.csv", "--model", "equivalent")
    assert status == 2 and "wheel" in err.lower()           # no robot file: radius needed
