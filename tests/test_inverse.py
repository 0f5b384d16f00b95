"""Inverse quasi-kinematic model: cmd_vel -> side speeds (skidsteer.kinematic.inverse)."""

import numpy as np
import pytest

from skidsteer.base.errors import InputError
from skidsteer.kinematic.inverse import inverse_steady_state, map_inverse, spin_multiplier
from skidsteer.kinematic.qkmap import SteadyStateMap
from skidsteer.solve.steady import solve_steady_state

V_MAX = 0.8


@pytest.fixture(scope="module")
def grid():
    V_F, r = np.meshgrid(np.linspace(-0.45, 0.45, 19), np.linspace(-1.2, 1.2, 25),
                         indexing="ij")
    return V_F, r


@pytest.fixture(scope="module")
def fine_map():
    axis = np.round(np.linspace(-1.0, 1.0, 41), 12)
    return SteadyStateMap.build("utar", axis, axis)


def test_round_trip_against_forward_model(utar, grid):
    # the inverse solves eq. 3.1 for (v1, v2, V_S); the forward solver (eq. 3.1 for
    # (V_F, V_S, r)) at the returned side speeds must give back the request
    V_F, r = grid
    inv = inverse_steady_state(utar, V_F, r, v_max=V_MAX)
    assert inv.v1.shape == V_F.shape
    assert inv.converged.all()
    ok = inv.feasible
    assert ok.mean() > 0.8            # most of this grid is within 0.8 m/s
    fwd = solve_steady_state(utar, inv.v1[ok], inv.v2[ok])
    assert fwd.success
    np.testing.assert_allclose(fwd.V_F, V_F[ok], rtol=0, atol=1e-8)
    np.testing.assert_allclose(fwd.yaw_rate, r[ok], rtol=0, atol=1e-8)
    np.testing.assert_allclose(fwd.V_S, inv.V_S[ok], rtol=0, atol=1e-8)


def test_straight_line_closed_form(utar):
    # eq. 3.1 with yaw rate 0: sum F = 0 and no lateral slip, so every slip is 0 and
    # v1 = v2 = V_F exactly (the regularised law is linear near zero slip, eq. 2.4)
    inv = inverse_steady_state(utar, [0.1, -0.3, 0.45], 0.0)
    np.testing.assert_allclose(inv.v1, [0.1, -0.3, 0.45], atol=1e-12)
    np.testing.assert_allclose(inv.v2, [0.1, -0.3, 0.45], atol=1e-12)
    np.testing.assert_allclose(inv.V_S, 0.0, atol=1e-12)


def test_spin_in_place_matches_the_forward_point(utar):
    # inverting the forward spin point v1 = -v2 = -0.25 m/s must return it (eq. 3.2)
    st = solve_steady_state(utar, -0.25, 0.25)
    inv = inverse_steady_state(utar, st.V_F, st.yaw_rate)
    assert inv.v1 == pytest.approx(-0.25, abs=1e-9)
    assert inv.v2 == pytest.approx(0.25, abs=1e-9)
    # chi = b_eq / b with b_eq = (v2 - v1) / f3 at spin in place (eq. 3.2): the same
    # figure as skidsteer.kinematic.equivalent computes
    from skidsteer.kinematic.equivalent import equivalent_drive
    assert spin_multiplier(utar) == pytest.approx(equivalent_drive(utar).chi, rel=1e-12)


def test_infeasible_requests_are_flagged_not_clipped(utar):
    # 1.5 rad/s needs |v2 - v1| ~ b_eq * 1.5 = 1.2 m/s (b_eq = 0.806 m, eq. 3.2): beyond 0.5
    inv = inverse_steady_state(utar, [0.2, 0.2], [0.1, 1.5], v_max=0.5)
    assert inv.converged.all()
    assert inv.feasible.tolist() == [True, False]
    assert not inv.success and inv.status == 1
    assert abs(inv.v2[1]) > 0.5                 # the true answer, not clipped
    assert "v_max = 0.5" in inv.message and "yaw_rate=1.5" in inv.message
    sat = inverse_steady_state(utar, [0.2, 0.2], [0.1, 1.5], v_max=0.5, saturate=True)
    assert sat.saturated.tolist() == [False, True]
    assert sat.feasible.tolist() == [True, False]
    assert max(abs(sat.v1[1]), abs(sat.v2[1])) == pytest.approx(0.5, rel=1e-12)
    # scaled uniformly: the ratio v1/v2 is kept
    assert sat.v1[1] / sat.v2[1] == pytest.approx(inv.v1[1] / inv.v2[1], rel=1e-12)
    assert sat.v1[0] == inv.v1[0]


def test_map_inverse_round_trip(fine_map, grid):
    # the map inverse solves the bilinear interpolant exactly: interpolating at the
    # returned speeds must give back the request
    V_F, r = grid
    inv = map_inverse(fine_map, V_F, r, v_max=V_MAX)
    ok = inv.feasible
    assert inv.converged.all() and ok.mean() > 0.8
    f1, f2, f3 = fine_map.twist(inv.v1[ok], inv.v2[ok])
    np.testing.assert_allclose(f1, V_F[ok], rtol=0, atol=1e-8)
    np.testing.assert_allclose(f3, r[ok], rtol=0, atol=1e-8)
    np.testing.assert_allclose(f2, inv.V_S[ok], rtol=0, atol=1e-12)


def test_map_method_and_saturation(fine_map):
    inv = fine_map.inverse([0.0, 0.2], [0.0, 1.5], v_max=0.3, saturate=True)
    assert inv.method == "map"
    assert inv.v1[0] == 0.0 and inv.v2[0] == 0.0 and inv.iterations[0] == 0   # at rest
    assert inv.saturated.tolist() == [False, True] and inv.feasible.tolist() == [True, False]
    assert max(abs(inv.v1[1]), abs(inv.v2[1])) == pytest.approx(0.3, rel=1e-12)
    # V_S of a saturated point is the map's at the scaled-down speeds
    assert inv.V_S[1] == pytest.approx(float(fine_map.twist(inv.v1[1], inv.v2[1])[1]),
                                       abs=1e-15)


PROVEN = ("proven infeasible (the centripetal force M |yaw_rate V_F| exceeds the friction "
          "limit sum mu0 W_i: no steady state has this twist)")
NOT_FOUND = "not solved (no steady state with this twist found; not proven infeasible)"


def test_no_steady_state_is_reported(utar):
    # 5 m/s at 3 rad/s needs a centripetal force M r V_F = 900 N, more than friction can
    # give (mu0 M g = 359 N, eq. 2.4): eq. 3.1 has no solution, and that is proven
    inv = inverse_steady_state(utar, [5.0, 0.1], [3.0, 0.2])
    assert inv.converged.tolist() == [False, True]
    assert inv.infeasible.tolist() == [True, False]
    assert np.isnan(inv.v1[0])
    assert inv.message == ("1 of 2 requests infeasible: 1 " + PROVEN
                           + "; first at V_F=5 m/s, yaw_rate=3 rad/s")


def test_infeasibility_proof_threshold_is_the_friction_limit(utar):
    # the proof: M |r V_F| <= sum mu0 W_i in steady state (eq. 3.1 with eq. 2.4's bound);
    # at V_F = 1 m/s the limit is r = 0.61 * 9.81 = 5.984 rad/s (U.T.A.R., MODEL.md). Just
    # above it is proven; just below it is not proven (and not solvable either: the whole
    # friction would have to push sideways), so it is reported as not found
    limit = 0.61 * 9.81 * 60.0 / 60.0
    above = inverse_steady_state(utar, 1.0, 1.001 * limit)
    assert bool(above.infeasible) and PROVEN in above.message
    below = inverse_steady_state(utar, 1.0, 0.999 * limit)
    assert not bool(below.converged) and not bool(below.infeasible)
    assert NOT_FOUND in below.message and "proven infeasible (" not in below.message


def test_default_start_is_the_equivalent_drive(utar, grid):
    # the first start is the equivalent differential drive at spin (eq. 3.2): v1, v2 =
    # V_F -+ chi b r / 2. It lies in Newton's basin over this grid: at most 4 iterations
    # measured (the mirrored start, v1 and v2 swapped, needs up to 42), 6 allowed
    V_F, r = grid
    inv = inverse_steady_state(utar, V_F, r)
    assert inv.converged.all()
    assert inv.iterations.max() <= 6
    assert np.all(inv.iterations[r == 0] <= 2)      # straight: the start is the answer
    few = inverse_steady_state(utar, [0.3, 0.0, 0.1], [0.2, 0.5, -0.3])
    assert few.iterations.max() <= 4                # measured 3 each (mirrored: 9-10)


def test_map_inverse_close_to_direct_inverse(utar, fine_map, grid):
    # the two inverses differ by the map's interpolation error only; with a 0.05 m/s grid
    # it is below 1e-3 m/s (measured 1.3e-4 m/s on this grid)
    V_F, r = grid
    a = inverse_steady_state(utar, V_F, r)
    b = map_inverse(fine_map, V_F, r)
    assert np.max(np.abs(a.v1 - b.v1)) < 1e-3
    assert np.max(np.abs(a.v2 - b.v2)) < 1e-3


def test_map_inverse_outside_the_map(fine_map):
    inv = map_inverse(fine_map, [0.1, 0.9], [0.0, 2.0])
    assert inv.converged.tolist() == [True, False]
    assert np.isnan(inv.v1[1]) and np.isnan(inv.v2[1])
    assert "outside the map" in inv.message


def test_bad_requests_raise(utar, fine_map):
    with pytest.raises(InputError, match="V_F"):
        inverse_steady_state(utar, np.nan, 0.1)
    with pytest.raises(InputError, match="v_max"):
        inverse_steady_state(utar, 0.1, 0.1, v_max=-1)
    with pytest.raises(InputError, match="yaw_rate"):
        map_inverse(fine_map, [0.1, 0.2], [0.1, 0.2, 0.3])
    with pytest.raises(InputError, match="saturate"):
        inverse_steady_state(utar, 0.1, 0.1, saturate=True)
