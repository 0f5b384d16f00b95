"""Issue 23: the friction-ellipse law and rolling resistance in the compiled engine
(solve/_laws.py), against their numpy reference (model/tyres.py): steady states, RK4 and
RODAS4 batches, a fleet; and ``backend="auto"`` taking the compiled path for them.

The references are the numpy paths of the same algorithms (same starts, same steps), so
the tolerances are those of tests/test_tyres.py's ``test_compiled_kernels_match_numpy``:
steady states and RK4 to 1e-12 (rounding: ``sqrt`` for ``hypot``), RODAS4 to 1e-8
(doc/performance.md: rounding amplified in the stiff transients). The CI runs this file
with NUMBA_DISABLE_JIT=1 too (the kernels' Python)."""

import importlib.util

import numpy as np
import pytest

import skidsteer as ss
from skidsteer.model import tyres
from skidsteer.solve.steady import solve_steady_state

pytestmark = pytest.mark.skipif(importlib.util.find_spec("numba") is None,
                                reason="numba not installed")

#: U.T.A.R. (MODEL.md Table 2) with the extended physics of issue 19; values chosen so
#: that both ellipse components saturate in the grid below (mu_y > mu_x, C_y < C_x) and
#: the rolling resistance (Wong, Table 1.1: 0.01-0.05 on firm ground) moves the answers by
#: far more than the tolerance.
CASES = {
    "ellipse+rolling": dict(tyre_law="friction-ellipse", friction=0.6, friction_lateral=1.0,
                            slip_stiffness_lateral=6000.0, rolling_resistance=0.03),
    "ellipse": dict(tyre_law="friction-ellipse", friction=0.8, friction_lateral=0.5,
                    slip_stiffness_lateral=12000.0),
    "coulomb+rolling": dict(rolling_resistance=0.05),
    "janosi+rolling+transfer": dict(tyre_law="janosi-hanamoto", rolling_resistance=0.02,
                                    load_transfer=True, cog_height=0.25),
}


def robot(name):
    return ss.Robot.preset("utar").replace(**CASES[name])


def grid(n=13, v=0.8):
    ax = np.linspace(-v, v, n)
    return np.meshgrid(ax, ax, indexing="ij")


def test_engine_constant_is_the_model_s():
    from skidsteer.solve import _laws

    assert _laws.ROLLING_EPS == tyres.ROLLING_EPS
    assert _laws.COLUMNS[_laws.P_ROLLING] == "rolling_resistance"
    assert set(tyres.COMPILED_LAWS) == set(tyres.TYRE_LAWS)


@pytest.mark.parametrize("name", list(CASES))
def test_steady_states_match_numpy(name):
    rob = robot(name)
    V1, V2 = grid()
    a = solve_steady_state(rob, V1, V2, backend="numpy")
    b = solve_steady_state(rob, V1, V2, backend="numba")
    assert a.success and b.success and b.backend == "numba"
    assert b.numpy_fallback_points == 0
    for q in ("V_F", "V_S", "yaw_rate"):
        np.testing.assert_allclose(getattr(b, q), getattr(a, q), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(b.stable, a.stable)
    # same starts, same Newton steps: the same iteration counts
    np.testing.assert_array_equal(b.iterations, a.iterations)


def test_straight_running_drive_slip():
    # rolling resistance needs a drive slip in straight running (model/tyres.py docstring):
    # at v1 = v2 = v, r = V_S = 0, every point has the slip s = v - V_F, and in the linear
    # range (C s far below mu W) the forward forces sum to zero:
    # sum(C) s = c_rr sum(W) V_F / sqrt(V_F^2 + eps^2), solved here by fixed-point iteration
    rob = robot("ellipse+rolling")
    ch = rob.chassis()
    v = 0.5
    st = solve_steady_state(rob, np.full(3, v), np.full(3, v), backend="numba")
    k = 0.03 * ch.load.sum() / ch.slip_stiffness.sum()
    vf = v
    for _ in range(50):
        vf = v - k * vf / np.sqrt(vf * vf + tyres.ROLLING_EPS ** 2)
    assert v - vf > 5e-4                          # far above the tolerance
    np.testing.assert_allclose(st.V_F, vf, rtol=0, atol=1e-12)
    np.testing.assert_allclose(st.yaw_rate, 0.0, atol=1e-12)


def test_auto_backend_takes_the_engine():
    # AUTO_MIN["steady_points"] = 1000: 32 x 32 points take the compiled path
    V1, V2 = grid(32, 0.6)
    st = solve_steady_state(robot("ellipse+rolling"), V1, V2)
    assert st.backend == "numba" and st.success
    ref = solve_steady_state(robot("ellipse+rolling"), V1, V2, backend="numpy")
    # warm-started along the rows there: within 1e-10 (doc/performance.md)
    np.testing.assert_allclose(st.yaw_rate, ref.yaw_rate, rtol=0, atol=1e-10)


@pytest.mark.parametrize("name", ["ellipse+rolling", "coulomb+rolling"])
def test_fleet_matches_numpy(name):
    rob = robot(name)
    fleet = ss.Chassis.stack([rob.chassis(), rob.replace(friction=0.4).chassis()])
    a = solve_steady_state(fleet, 0.3, -0.1, backend="numpy")
    b = solve_steady_state(fleet, 0.3, -0.1, backend="numba")
    np.testing.assert_allclose(b.yaw_rate, a.yaw_rate, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.V_F, a.V_F, rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["ellipse+rolling", "coulomb+rolling"])
def test_rk4_and_rodas4_match_numpy(name):
    rob = robot(name)
    V1, V2 = grid(4)
    for method, tol in (("rk4", 1e-12), ("rodas4", 1e-8)):
        ta = ss.simulate_batch(rob, (V1, V2), 0.5, backend="numpy", method=method)
        tb = ss.simulate_batch(rob, (V1, V2), 0.5, backend="numba", method=method)
        for q in ("x", "y", "yaw", "V_F", "V_S", "yaw_rate"):
            np.testing.assert_allclose(getattr(tb, q), getattr(ta, q), rtol=0, atol=tol,
                                       err_msg=f"{method} {q}")
