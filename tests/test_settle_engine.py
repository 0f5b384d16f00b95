"""Issue 23: the paper's method (``steady_state_by_simulation``, fixed-step RK4 from rest
until the accelerations are below ``tol``, then the settling time) on the compiled engine
(solve/_settle.py) against its numpy reference (solve/by_simulation.py ``_settle_batch``).

Both run the same steps with the same stage arithmetic and the same settle test, so the
final velocities agree to rounding (1e-12 relative: the laws' forces are evaluated in a
different order of operations, ``sqrt`` for ``hypot``), the step counts are equal, and
the settling times equal to one RK4 step (a velocity can cross its band's edge a step
earlier or later by rounding). With load transfer the loads follow the actual body
accelerations (model/dynamics.py ``transient_accelerations``, a Newton loop that the
numpy path iterates until every point of the batch is converged, the compiled one per
point, both to 1e-12 g): the same tolerance holds there (measured 6e-14)."""

import importlib.util

import numpy as np
import pytest

import skidsteer as ss
from skidsteer.solve.by_simulation import steady_state_by_simulation
from skidsteer.model.robot import as_chassis
from skidsteer.solve.simulate import default_step

pytestmark = pytest.mark.skipif(importlib.util.find_spec("numba") is None,
                                reason="numba not installed")

#: U.T.A.R. (MODEL.md Table 2) with each tyre law of issue 19 (values as
#: tests/test_tyres.py's LAWS and tests/test_engine_laws.py's CASES)
LAWS = {
    "coulomb": {},
    "anisotropic": dict(tyre_law="anisotropic", friction_lateral=0.9,
                        slip_stiffness_lateral=10000.0),
    "janosi-hanamoto": dict(tyre_law="janosi-hanamoto"),
    "ellipse+rolling": dict(tyre_law="friction-ellipse", friction=0.6, friction_lateral=1.0,
                            slip_stiffness_lateral=6000.0, rolling_resistance=0.03),
    "coulomb+transfer": dict(load_transfer=True, cog_height=0.25),
    "janosi+rolling+transfer": dict(tyre_law="janosi-hanamoto", rolling_resistance=0.02,
                                    load_transfer=True, cog_height=0.25),
}

#: the paper's experiments 1 and 2 (v1, v2 = -0.12, 0.12 and 0.12, 0 m/s) and a turn
V1 = np.array([-0.12, 0.12, 0.3])
V2 = np.array([0.12, 0.0, 0.5])


def both(rob, v1, v2, **kw):
    """Both paths, with twice the default step (RK4 is stable to 2.78 / max_rate,
    simulate.default_step) and tol 1e-9: fewer steps for the numpy reference."""
    kw = dict(tol=1e-9, dt=2 * default_step(as_chassis(rob)), **kw)
    a = steady_state_by_simulation(rob, v1, v2, backend="numpy", **kw)
    b = steady_state_by_simulation(rob, v1, v2, backend="numba", **kw)
    return a, b, kw["dt"]


def check_same(a, b, h, rtol=1e-12):
    np.testing.assert_array_equal(b.converged, a.converged)
    np.testing.assert_array_equal(b.iterations, a.iterations)          # settle steps
    for q in ("V_F", "V_S", "yaw_rate"):
        x, y = getattr(a, q), getattr(b, q)
        np.testing.assert_array_equal(np.isnan(y), np.isnan(x))
        np.testing.assert_allclose(y, x, rtol=rtol, atol=rtol * 1e-3)
    ta, tb = a.settling_time, b.settling_time
    np.testing.assert_array_equal(np.isnan(tb), np.isnan(ta))
    ok = ~np.isnan(ta)
    assert np.all(np.abs(tb[ok] - ta[ok]) <= h * (1 + 1e-9))         # to one step


def test_paper_grid_agrees():
    rob = ss.Robot.preset("utar")
    ax = np.linspace(-0.6, 0.6, 3)                  # a coarse piece of the paper's grid
    G1, G2 = np.meshgrid(ax, ax, indexing="ij")
    a, b, h = both(rob, G1, G2)
    assert a.success and b.success
    check_same(a, b, h)
    # and the answers are the steady states (MODEL.md section 3: to 1e-6)
    d = ss.solve_steady_state(rob, G1, G2)
    np.testing.assert_allclose(b.V_F, d.V_F, atol=1e-6)
    np.testing.assert_allclose(b.yaw_rate, d.yaw_rate, atol=1e-6)


@pytest.mark.parametrize("law", list(LAWS))
def test_each_law_agrees(law):
    rob = ss.Robot.preset("utar").replace(**LAWS[law])
    # the numpy loop of the load transfer is slow: experiment 2 alone there
    pts = slice(1, 2) if law.endswith("transfer") else slice(None)
    a, b, h = both(rob, V1[pts], V2[pts])
    assert a.success and b.success
    check_same(a, b, h)


def test_fleet_agrees():
    rob = ss.Robot.preset("utar")
    fleet = ss.Chassis.stack([rob.chassis(), rob.replace(friction=0.4).chassis(),
                              rob.replace(mass=20.0).chassis()])
    a, b, h = both(fleet, 0.3, -0.1)
    assert a.success and b.success
    # the robots differ: friction moves the steady state, mass the transient
    assert np.ptp(b.yaw_rate) > 5e-4 and len(set(b.iterations.tolist())) == 3
    check_same(a, b, h)


def test_unsettled_point_is_reported_in_both():
    rob = ss.Robot.preset("utar")
    # 0.05 s is far shorter than the turn's transient (settling time about 0.1 s above)
    a, b, h = both(rob, [0.0, 0.3], [0.0, 0.5], t_max=0.05)
    np.testing.assert_array_equal(a.converged, [True, False])   # at rest it is settled
    check_same(a, b, h)
    assert not b.success and "did not settle" in b.message
    assert np.isnan(b.V_F[1]) and np.isnan(b.settling_time[1])


def test_backend_is_checked():
    with pytest.raises(ss.InputError, match="backend"):
        steady_state_by_simulation("utar", 0.1, 0.2, backend="fortran")
