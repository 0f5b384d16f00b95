"""Property-based tests (Hypothesis, derandomized: the same examples on every run).

Robots are drawn from the box of issue 5: mass 1..5000 kg (log-uniform), cog_position
0.05..0.95, friction 0.05..1.5, slip stiffness 1e2..1e6 N s/m (log-uniform); geometry and
yaw inertia scale with mass (tests/test_robustness.py:box_robot). Side speeds -3..3 m/s.

Two properties compare against a second computation and need the steady state to be
unique: with soft tyres on a heavy, fast robot the steady-state equations (eq. 3.1) have
several solutions (measured: 5000 kg, C = 100 N s/m, v1 = 2.3, v2 = 3.0 m/s has one at
V_F = 0.068 m/s, which the robot reaches from rest, and another at V_F = 2.51 m/s). They
draw robots with the centripetal number ``M U / (C b) <= 1`` (U the largest side speed,
b the track), where no such case was found; see doc/guarantees.md.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from skidsteer.model.dynamics import friction_power
from skidsteer.kinematic.qkmap import SteadyStateMap
from skidsteer.solve.steady import solve_steady_state
from skidsteer.solve.by_simulation import steady_state_by_simulation
from helpers import reference_map_error, reference_twist
from test_robustness import box_robot

SETTINGS = dict(derandomize=True, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

speeds = st.floats(-3.0, 3.0, allow_nan=False)
masses = st.floats(0.0, np.log10(5000.0)).map(lambda e: 10.0 ** e)
stiffnesses = st.floats(2.0, 6.0).map(lambda e: 10.0 ** e)
robots = st.builds(box_robot, masses, st.floats(0.05, 0.95), st.floats(0.05, 1.5), stiffnesses)

N_MIRROR, N_EQUAL, N_POWER, N_SIM = 200, 300, 3000, 10
N_TOTAL = N_MIRROR + N_EQUAL + N_POWER + N_SIM              # 3510 hypothesis examples
#: Random points per robot of the map-error test (besides every cell centre and edge
#: midpoint), drawn seeded and solved in one batch.
N_MAP = 150
pairs = st.lists(st.tuples(speeds, speeds), min_size=4, max_size=4)   # 4 speed pairs


def _arrays(pairs_):
    return np.array([p[0] for p in pairs_]), np.array([p[1] for p in pairs_])


def _close(a, b, scale, rel=1e-6):
    return abs(float(a) - float(b)) <= rel * max(scale, 1e-3)


@settings(max_examples=N_MIRROR, **SETTINGS)
@given(robots, pairs)
def test_mirror_symmetry(rob, pairs_):
    """Swapping the sides mirrors the motion: V_F stays, V_S and the yaw rate change sign
    (the robot is symmetric about its longitudinal axis, MODEL.md "The robot")."""
    v1, v2 = _arrays(pairs_)
    a = solve_steady_state(rob, v1, v2)
    b = solve_steady_state(rob, v2, v1)
    assert a.success and b.success, (a.message, b.message)
    u = np.maximum(np.maximum(np.abs(v1), np.abs(v2)), 1e-3)
    np.testing.assert_array_less(np.abs(a.V_F - b.V_F), 1e-6 * u)
    np.testing.assert_array_less(np.abs(a.V_S + b.V_S), 1e-6 * u)
    np.testing.assert_array_less(np.abs(a.yaw_rate + b.yaw_rate), 1e-6 * u / rob.track)


@settings(max_examples=N_EQUAL, **SETTINGS)
@given(robots, speeds)
def test_equal_side_speeds_drive_straight(rob, v):
    """v1 = v2 gives zero yaw rate and zero side slip, V_F = v (eq. 1.1 holds exactly:
    every wheel rolls without slip, so every force vanishes)."""
    s = solve_steady_state(rob, v, v)
    assert s.success
    assert abs(float(s.yaw_rate)) <= 1e-9 * max(abs(v), 1e-3) / rob.track
    assert abs(float(s.V_S)) <= 1e-9 * max(abs(v), 1e-3)
    assert _close(s.V_F, v, abs(v), rel=1e-9)


@settings(max_examples=N_POWER, **SETTINGS)
@given(robots, speeds, speeds, st.floats(-5, 5), st.floats(-5, 5), st.floats(-20, 20))
def test_friction_power_never_positive(rob, v1, v2, vf, vs, r):
    """Power of the contact forces on the slipping wheels is -sum(P_i u_i) <= 0 for any
    state, not only steady ones (eqs. 2.3-2.5)."""
    ch = rob.chassis()
    p = float(friction_power(ch, vf, vs, r, v1, v2))
    assert np.isfinite(p)
    assert p <= 0.0


def _unique_regime(rob, v1, v2) -> bool:
    u = max(float(np.max(np.abs(v1))), float(np.max(np.abs(v2))), 1e-3)
    return rob.mass * u / (rob.slip_stiffness * rob.track) <= 1.0


# fast enough to simulate: at most ~300 1/s (RK4 step >= 3 ms) and settled within 60 s
sim_robots = st.builds(
    lambda m, p, mu, k: box_robot(m, p, mu, min(1e6, max(1e2, k * m))),
    st.floats(1.0, np.log10(5000.0)).map(lambda e: 10.0 ** e), st.floats(0.05, 0.95),
    st.floats(0.05, 1.5), st.floats(2.0, 20.0))


@settings(max_examples=N_SIM, **SETTINGS)
@given(sim_robots, st.lists(st.tuples(st.floats(-1, 1), st.floats(-1, 1)), min_size=4,
                            max_size=4))
def test_direct_and_simulated_steady_states_agree(rob, pairs_):
    """Newton on eq. 3.1 and the paper's method (simulate from rest until settled) give the
    same steady state. Side speeds -1..1 m/s keep the simulations short; a point that does
    not settle within t_max (slippery pivot turns settle slowly) must be flagged."""
    v1, v2 = _arrays(pairs_)
    if not _unique_regime(rob, v1, v2):
        v1, v2 = v1 / 10, v2 / 10          # keep the example, in the unique regime
    assume(_unique_regime(rob, v1, v2))
    d = solve_steady_state(rob, v1, v2)
    s = steady_state_by_simulation(rob, v1, v2, method="batch", tol=1e-10, t_max=30.0)
    assert d.success, d.message
    assert np.all(np.isnan(s.V_F[~s.converged]))          # flagged, not hidden
    both = s.converged
    assert both.any(), s.message           # something to compare: at least one settled
    u = np.maximum(np.maximum(np.abs(v1), np.abs(v2)), 1e-3)[both]
    np.testing.assert_array_less(np.abs(d.V_F - s.V_F)[both], 1e-5 * u + 1e-9)
    np.testing.assert_array_less(np.abs(d.V_S - s.V_S)[both], 1e-5 * u + 1e-9)
    np.testing.assert_array_less(np.abs(d.yaw_rate - s.yaw_rate)[both],
                                 1e-5 * u / rob.track + 1e-9)


MAP_ROBOTS = {
    "utar": dict(mass=60.0, cog=0.54, friction=0.61, stiffness=5000.0),
    "light-stiff": dict(mass=1.0, cog=0.05, friction=1.5, stiffness=1e5),
    "heavy-slippery": dict(mass=5000.0, cog=0.95, friction=0.05, stiffness=1e6),
    "mid": dict(mass=200.0, cog=0.3, friction=0.8, stiffness=2e4),
}
_MAPS: dict = {}
_BOUNDS: dict = {}


def _map(name):
    if name not in _MAPS:
        p = MAP_ROBOTS[name]
        rob = box_robot(p["mass"], p["cog"], p["friction"], p["stiffness"])
        ax = np.linspace(-3.0, 3.0, 13)       # step 0.5 m/s
        _MAPS[name] = SteadyStateMap.build(rob, ax, ax, estimate_error=True)
    return _MAPS[name]


def _bound(name):
    """The map's error at cell centres and edge midpoints, measured with scipy's bilinear
    interpolator (tests/helpers.py), not with the map's own twist."""
    if name not in _BOUNDS:
        _BOUNDS[name] = reference_map_error(_map(name), _map(name).robot)
    return _BOUNDS[name]


#: The stated bound: a query anywhere inside the grid is within this factor of the
#: measured interpolation_error (doc/guarantees.md).
MAP_ERROR_FACTOR = 2.0


@pytest.mark.parametrize("name", sorted(MAP_ROBOTS))
def test_quasi_kinematic_map_within_stated_error(name):
    """Between grid points the bilinear map matches the direct solver within
    MAP_ERROR_FACTOR x its measured interpolation_error: at every cell centre and edge
    midpoint of the grid, and at N_MAP seeded random points of [-3, 3]^2 m/s, solved in
    one batch (one call: the solver's cost per call, not per point, dominated when they
    were drawn four at a time); and it is the bilinear interpolation of its nodes."""
    m = _map(name)
    assert m.success
    ax, mid = m.v1, 0.5 * (m.v1[1:] + m.v1[:-1])
    rng = np.random.default_rng(sorted(MAP_ROBOTS).index(name))
    grids = [np.meshgrid(a, b, indexing="ij") for a, b in ((mid, mid), (mid, ax), (ax, mid))]
    v1 = np.concatenate([g[0].ravel() for g in grids] + [rng.uniform(-3, 3, N_MAP)])
    v2 = np.concatenate([g[1].ravel() for g in grids] + [rng.uniform(-3, 3, N_MAP)])
    direct = solve_steady_state(m.robot, v1, v2)
    ok = direct.converged        # a point that did not converge is flagged, not hidden
    assert np.all(np.isnan(direct.V_F[~ok]))
    assert ok.any(), direct.message
    got = m.twist(v1, v2)
    for k, g, ref in zip(("V_F", "V_S", "yaw_rate"), got, reference_twist(m, v1, v2)):
        np.testing.assert_allclose(g, ref, rtol=0, atol=1e-12 * max(1.0, np.abs(ref).max()))
        err = np.abs(g - getattr(direct, k))[ok]
        assert np.all(err <= MAP_ERROR_FACTOR * _bound(name)[k] + 1e-9), (k, err)


@pytest.mark.parametrize("name", sorted(MAP_ROBOTS))
def test_map_robots_are_in_the_unique_regime(name):
    m = _map(name)
    assert _unique_regime(m.robot, 3.0, 3.0)


@pytest.mark.parametrize("name", sorted(MAP_ROBOTS))
def test_stated_interpolation_error_is_the_independent_measure(name):
    m = _map(name)
    for k in ("V_F", "V_S", "yaw_rate"):
        assert m.interpolation_error[k] == pytest.approx(_bound(name)[k], rel=1e-9, abs=1e-15)
