"""kinematic/inverse.py against references outside it (issue 24, mutation testing).

References: the forward steady-state solver (eq. 3.1 for (V_F, V_S, r)), eq. 2.7's
right-hand side (:func:`skidsteer.model.dynamics.body_accelerations`) and its central
finite differences, the map's own ``twist`` (the interpolant being inverted) and MODEL.md's
U.T.A.R. (M = 60 kg, mu0 = 0.61, g = 9.81, b = 0.5 m). Maps are built in each test (the
paper's 11 x 11 grid, milliseconds), so nothing hides behind a module-scoped fixture.
"""

import numpy as np
import pytest

from skidsteer.base.errors import InputError
from skidsteer.kinematic.inverse import (_bilinear_with_gradient, _inverse_system,
                                         inverse_steady_state, map_inverse, spin_multiplier)
from skidsteer.kinematic.qkmap import SteadyStateMap
from skidsteer.model.dynamics import body_accelerations
from skidsteer.model.robot import Robot
from skidsteer.solve.steady import solve_steady_state


def rhs(ch, V_F, V_S, r, v1, v2):
    a = body_accelerations(ch, V_F, V_S, r, v1, v2)
    return np.stack([ch.mass * a[0], ch.mass * a[1], ch.yaw_inertia * a[2]], axis=-1)


def test_inverse_system_is_eq_2_7_and_its_finite_differences():
    # residuals: eq. 3.1 = eq. 2.7's right-hand side; Jacobian by (v1, v2, V_S): central
    # differences of that right-hand side (the slip s_i = v_i - (V_F - y_i r), eq. 2.3)
    ch = Robot.preset("utar").chassis()
    rng = np.random.default_rng(31)
    V_F, r = rng.uniform(-0.4, 0.4, (2, 200))
    q = rng.uniform(-0.6, 0.6, (200, 3))
    R, J = _inverse_system(ch, V_F, r, q)
    ref = rhs(ch, V_F, q[:, 2], r, q[:, 0], q[:, 1])
    np.testing.assert_allclose(R, ref, rtol=1e-12, atol=1e-9)
    h = 1e-7
    fd = np.empty((200, 3, 3))
    for j in range(3):
        dq = np.zeros(3)
        dq[j] = h
        qp, qm = q + dq, q - dq
        fd[..., j] = (rhs(ch, V_F, qp[:, 2], r, qp[:, 0], qp[:, 1])
                      - rhs(ch, V_F, qm[:, 2], r, qm[:, 0], qm[:, 1])) / (2 * h)
    # leave out points with a contact within 1e-4 m/s of the Coulomb kink (eq. 2.4)
    from skidsteer.model.dynamics import contact_state
    c = contact_state(ch, V_F, q[:, 2], r, q[:, 0], q[:, 1])
    smooth = np.all(np.abs(c.speed - ch.friction * ch.load / ch.slip_stiffness) > 1e-4, -1)
    assert smooth.sum() >= 180
    scale = np.abs(fd).max()
    assert np.all(np.abs(J - fd)[smooth] <= 1e-5 * scale), np.abs(J - fd)[smooth].max()


@pytest.mark.parametrize("v", [0.1, 0.25, 0.4])
def test_spin_multiplier_is_b_eq_over_the_track(v):
    # eq. 3.2: b_eq = 2 v / f3(-v, v) from the forward solver; U.T.A.R.'s track b = 0.5 m
    st = solve_steady_state("utar", -v, v)
    assert spin_multiplier("utar", v) == pytest.approx(2 * v / float(st.yaw_rate) / 0.5,
                                                       rel=1e-12)


def test_round_trip_of_a_small_batch():
    # the forward solver at the returned speeds gives back the request (eq. 3.1)
    V_F = np.array([0.3, -0.2, 0.0, 0.4, 0.1])
    r = np.array([0.2, 0.6, -0.8, -1.0, 0.0])
    inv = inverse_steady_state("utar", V_F, r)
    assert inv.converged.all() and inv.success and inv.status == 0
    assert np.all(inv.residual <= 1e-12)
    fwd = solve_steady_state("utar", inv.v1, inv.v2)
    np.testing.assert_allclose(fwd.V_F, V_F, atol=1e-9)
    np.testing.assert_allclose(fwd.yaw_rate, r, atol=1e-9)
    np.testing.assert_allclose(fwd.V_S, inv.V_S, atol=1e-9)
    assert inv.message == "all 5 requests feasible"
    assert inv.method == "solve" and inv.v_max is None
    assert not inv.saturated.any() and not inv.infeasible.any()


def test_newton_converges_in_few_iterations_from_the_default_start():
    # quadratic convergence from the equivalent drive's start (eq. 3.2): the scaled
    # residual falls below 1e-12 in a handful of iterations; a start far off (the
    # mirrored one, or a damped step) needs many more
    inv = inverse_steady_state("utar", [0.3, 0.1, -0.2], [0.2, -0.5, 0.4])
    assert inv.converged.all()
    assert np.all(inv.iterations >= 1) and inv.iterations.max() <= 4


def test_a_guess_that_is_the_answer_needs_no_iteration():
    ref = inverse_steady_state("utar", [0.3, -0.1], [0.2, 0.5])
    again = inverse_steady_state("utar", [0.3, -0.1], [0.2, 0.5],
                                 guess=(ref.v1, ref.v2, ref.V_S))
    assert again.converged.all() and np.all(again.iterations == 0)
    np.testing.assert_array_equal(again.v1, ref.v1)
    np.testing.assert_array_equal(again.v2, ref.v2)
    # a scalar guess broadcasts against the request
    one = inverse_steady_state("utar", 0.3, 0.2, guess=(float(ref.v1[0]), float(ref.v2[0]),
                                                        float(ref.V_S[0])))
    assert int(one.iterations) == 0 and float(one.v1) == ref.v1[0]


def test_tolerance_and_iteration_limit_are_used():
    # one Newton iteration from the default start is not enough for 1e-12, and a loose
    # tolerance is met in fewer iterations than a tight one
    one = inverse_steady_state("utar", 0.3, 0.6, max_iter=1)
    full = inverse_steady_state("utar", 0.3, 0.6)
    loose = inverse_steady_state("utar", 0.3, 0.6, tol=1e-3)
    assert bool(full.converged) and float(full.residual) <= 1e-12
    assert bool(loose.converged) and 1e-12 < float(loose.residual) <= 1e-3
    assert int(loose.iterations) < int(full.iterations)
    assert float(one.residual) > 1e-12


def test_feasible_message_names_the_limit():
    inv = inverse_steady_state("utar", [0.1, 0.2], [0.0, 0.1], v_max=0.8)
    assert inv.message == "all 2 requests feasible within |v| <= 0.8 m/s"
    assert inv.feasible.all() and inv.v_max == 0.8


def test_infeasible_message_exactly():
    # 1.5 rad/s at 0.2 m/s needs |v2 - v1| ~ 1.2 m/s (b_eq ~ 0.8 m, eq. 3.2): beyond 0.5
    inv = inverse_steady_state("utar", [0.2, 0.2], [0.1, 1.5], v_max=0.5)
    assert inv.message == ("1 of 2 requests infeasible: 1 need a side speed beyond "
                           "v_max = 0.5 m/s; first at V_F=0.2 m/s, yaw_rate=1.5 rad/s")
    sat = inverse_steady_state("utar", [0.2, 0.2], [0.1, 1.5], v_max=0.5, saturate=True)
    assert sat.message == ("1 of 2 requests infeasible: 1 need a side speed beyond "
                           "v_max = 0.5 m/s (scaled down: saturate=True); first at V_F=0.2 "
                           "m/s, yaw_rate=1.5 rad/s")
    # the saturated point's V_S is the forward model's at the scaled speeds
    st = solve_steady_state("utar", sat.v1[1], sat.v2[1])
    assert sat.V_S[1] == pytest.approx(float(st.V_S), abs=1e-12)
    assert sat.V_S[0] == inv.V_S[0]


def test_infeasibility_proof_at_the_friction_limit():
    # M |r V_F| <= sum mu0 W_i = mu0 M g (eq. 3.1, eq. 2.4): at V_F = 0.5 m/s the limit is
    # r = 0.61 * 9.81 / 0.5 = 11.968 rad/s (U.T.A.R., MODEL.md)
    limit = 0.61 * 9.81 / 0.5
    inv = inverse_steady_state("utar", [0.5, 0.1, -0.5], [1.0001 * limit, 0.2,
                                                          1.0001 * limit])
    assert inv.infeasible.tolist() == [True, False, True]
    assert inv.converged.tolist() == [False, True, False]
    # a proven request is not searched at all
    assert inv.iterations.dtype.kind == "i" and inv.iterations.tolist()[::2] == [0, 0]
    assert inv.iterations[1] >= 1
    assert inv.message == ("2 of 3 requests infeasible: 2 proven infeasible (the "
                           "centripetal force M |yaw_rate V_F| exceeds the friction limit "
                           "sum mu0 W_i: no steady state has this twist); first at V_F=0.5 "
                           "m/s, yaw_rate=11.97 rad/s")


def test_bad_parameters_exactly():
    cases = [
        (dict(tol=0.0), "tol: must be > 0 (got 0.0)"),
        (dict(max_iter=0), "max_iter: must be a whole number >= 1 (got 0)"),
        (dict(max_iter=2.5), "max_iter: must be a whole number >= 1 (got 2.5)"),
        (dict(max_iter=True), "max_iter: must be a whole number >= 1 (got True)"),
        (dict(guess=(0.1, 0.2, float("nan"))), "guess: must be finite"),
        (dict(guess=([0.1, 0.2], [0.1, 0.2, 0.3], 0.0)),
         "guess: must be three arrays (v1, v2, V_S) that broadcast against the request ()"),
    ]
    for kw, text in cases:
        with pytest.raises(InputError) as e:
            inverse_steady_state("utar", 0.1, 0.1, **kw)
        assert str(e.value) == text
    with pytest.raises(InputError) as e:
        inverse_steady_state("utar", 0.1, 2e4)
    assert str(e.value) == "yaw_rate: must be within +-10000 rad/s (got 20000.0)"
    with pytest.raises(InputError) as e:
        inverse_steady_state("utar", 0.1, [0.1, float("inf")])
    assert str(e.value) == "yaw_rate: must be finite (no NaN or inf)"
    with pytest.raises(InputError) as e:
        inverse_steady_state("utar", [0.1, 0.2], [0.1, 0.2, 0.3])
    assert str(e.value) == "yaw_rate: must broadcast against V_F (2,) (got (3,))"
    with pytest.raises(InputError) as e:
        inverse_steady_state("utar", 0.1, 0.1, saturate=True)
    assert str(e.value) == "saturate: needs v_max"


def paper_map():
    return SteadyStateMap.build("utar")         # 11 x 11, -0.5..0.5 m/s (the paper's)


def test_map_gradient_is_the_finite_difference_of_the_interpolant():
    m = paper_map()
    rng = np.random.default_rng(32)
    q = rng.uniform(-0.45, 0.45, (100, 2))
    # stay 1e-6 m/s away from grid lines, where the bilinear derivative jumps
    q = np.where(np.abs((q / 0.1) - np.round(q / 0.1)) < 1e-4, q + 3e-3, q)
    vals, grads = _bilinear_with_gradient(m, q)
    twist = m.twist(q[:, 0], q[:, 1])
    h = 1e-7
    for k in range(3):
        np.testing.assert_allclose(vals[k], twist[k], rtol=0, atol=1e-14)
        d1 = (m.twist(q[:, 0] + h, q[:, 1])[k] - m.twist(q[:, 0] - h, q[:, 1])[k]) / (2 * h)
        d2 = (m.twist(q[:, 0], q[:, 1] + h)[k] - m.twist(q[:, 0], q[:, 1] - h)[k]) / (2 * h)
        np.testing.assert_allclose(grads[k][0], d1, rtol=0, atol=1e-6)
        np.testing.assert_allclose(grads[k][1], d2, rtol=0, atol=1e-6)


def test_map_inverse_round_trip_small():
    m = paper_map()
    V_F = np.array([0.1, -0.2, 0.25, 0.0])
    r = np.array([0.3, -0.4, 0.0, 0.6])
    inv = map_inverse(m, V_F, r)
    assert inv.converged.all() and inv.method == "map"
    f1, f2, f3 = m.twist(inv.v1, inv.v2)
    np.testing.assert_allclose(f1, V_F, atol=1e-10)
    np.testing.assert_allclose(f3, r, atol=1e-10)
    np.testing.assert_allclose(f2, inv.V_S, atol=1e-14)
    assert np.all(inv.residual <= 1e-12)
    assert inv.message == "all 4 requests feasible"
    assert inv.iterations.max() <= 6 and np.all(inv.iterations[:2] >= 1)


def test_map_inverse_guess_and_tolerance():
    m = paper_map()
    ref = map_inverse(m, [0.1, -0.2], [0.3, -0.4])
    again = map_inverse(m, [0.1, -0.2], [0.3, -0.4], guess=(ref.v1, ref.v2))
    assert np.all(again.iterations == 0) and again.converged.all()
    loose = map_inverse(m, 0.1, 0.3, tol=1e-3)
    assert bool(loose.converged) and float(loose.residual) <= 1e-3
    assert int(loose.iterations) <= int(ref.iterations[0])
    # the default start is the map's equivalent drive at spin (v1 = -v2 = -0.5 m/s):
    # a pure spin request is met in one step on the spin diagonal
    st = m.twist(-0.3, 0.3)
    spin = map_inverse(m, float(st[0]), float(st[2]))
    assert float(spin.v1) == pytest.approx(-0.3, abs=1e-9)
    assert float(spin.v2) == pytest.approx(0.3, abs=1e-9)


def test_map_inverse_residual_is_scaled_by_half_the_track():
    # residual = max(|dV_F|, |d phi'| b/2) with b = 0.5 m (U.T.A.R.): a loose tolerance
    # stops the iteration with that measure below it
    m = paper_map()
    inv = map_inverse(m, 0.2, 0.7, tol=1e-2, max_iter=50)
    f = m.twist(float(inv.v1), float(inv.v2))
    meas = max(abs(f[0] - 0.2), abs(f[2] - 0.7) * 0.25)
    assert float(inv.residual) == pytest.approx(meas, rel=1e-9, abs=1e-15)


def test_map_inverse_outside_the_map_message():
    m = paper_map()
    inv = map_inverse(m, [0.1, 0.45], [0.0, 1.5])
    assert inv.converged.tolist() == [True, False]
    assert inv.message == ("1 of 2 requests infeasible: 1 not solved (outside the map); "
                           "first at V_F=0.45 m/s, yaw_rate=1.5 rad/s")


def test_map_inverse_needs_two_by_two_points():
    one = SteadyStateMap.build("utar", [0.0], [-0.1, 0.0, 0.1])
    with pytest.raises(InputError) as e:
        map_inverse(one, 0.0, 0.0)
    assert str(e.value) == "map: needs at least 2 x 2 grid points to be inverted (got (1, 3))"


def test_map_inverse_reaches_every_edge_of_the_grid():
    # requests made from the map's own twist at speeds 0.03 m/s inside each edge of the
    # paper's grid [-0.5, 0.5]^2: the inverse gives those speeds back (the search is kept
    # on the grid, not on a smaller box)
    m = paper_map()
    for want in ((-0.47, 0.1), (0.47, -0.1), (0.1, -0.47), (-0.1, 0.47)):
        f = m.twist(*want)
        inv = map_inverse(m, float(f[0]), float(f[2]))
        assert bool(inv.converged), want
        assert (float(inv.v1), float(inv.v2)) == pytest.approx(want, abs=1e-9)


def test_map_inverse_of_a_two_by_two_map():
    two = SteadyStateMap.build("utar", [-0.5, 0.5], [-0.5, 0.5])
    f = two.twist(0.2, 0.3)
    inv = map_inverse(two, float(f[0]), float(f[2]))
    assert bool(inv.converged)
    assert (float(inv.v1), float(inv.v2)) == pytest.approx((0.2, 0.3), abs=1e-9)
    for v1, v2 in (([-0.5, 0.5], [0.0]), ([0.0], [-0.5, 0.5])):
        thin = SteadyStateMap.build("utar", v1, v2)
        with pytest.raises(InputError) as e:
            map_inverse(thin, 0.0, 0.0)
        assert str(e.value) == ("map: needs at least 2 x 2 grid points to be inverted (got "
                                f"({len(v1)}, {len(v2)}))")


def test_map_inverse_spin_request_from_the_default_start():
    # the default start is the map's equivalent drive at its largest spin point (eq. 3.2:
    # v1, v2 = V_F -+ b_eq r / 2): a spin request is met within two iterations (measured
    # 2; a start with v1 = v2 needs more)
    m = paper_map()
    st = m.twist(-0.3, 0.3)
    inv = map_inverse(m, float(st[0]), float(st[2]))
    assert int(inv.iterations) <= 2
    assert (float(inv.v1), float(inv.v2)) == pytest.approx((-0.3, 0.3), abs=1e-9)


def test_map_inverse_guess_broadcasts_against_the_request():
    m = paper_map()
    V_F = np.array([[0.1, -0.2, 0.0], [0.2, 0.05, -0.1]])
    r = np.array([[0.3, -0.4, 0.2], [0.0, 0.1, -0.6]])
    ref = map_inverse(m, V_F, r)
    got = map_inverse(m, V_F, r, guess=(0.0, 0.0))           # one start for all
    assert got.v1.shape == (2, 3) and got.converged.all()
    np.testing.assert_allclose(got.v1, ref.v1, atol=1e-9)
    np.testing.assert_allclose(got.v2, ref.v2, atol=1e-9)
    with pytest.raises(InputError) as e:
        map_inverse(m, 0.1, 0.1, tol=0.0)
    assert str(e.value) == "tol: must be > 0 (got 0.0)"
    with pytest.raises(InputError) as e:
        map_inverse(m, 0.1, 0.1, v_max=0.0)
    assert str(e.value) == "v_max: must be > 0 (got 0.0)"


def test_map_inverse_of_a_flat_map_is_not_solved():
    # a map of zeros has a singular interpolant (J = 0): no Newton step, reported, no error
    m = paper_map()
    z = np.zeros((11, 11))
    flat = SteadyStateMap(m.v1, m.v2, z, z, z, np.ones((11, 11), bool))
    inv = map_inverse(flat, 0.1, 0.1)
    assert not bool(inv.converged) and np.isnan(inv.v1)
    assert inv.message == ("1 of 1 requests infeasible: 1 not solved (no steady state with "
                           "this twist found; not proven infeasible); first at V_F=0.1 m/s, "
                           "yaw_rate=0.1 rad/s")


def test_map_inverse_without_a_robot_scales_the_yaw_residual_by_half_a_metre():
    # a map without a robot uses b = 1 m: residual = max(|dV_F|, |d phi'| * 0.5)
    m = paper_map()
    bare = SteadyStateMap(m.v1, m.v2, m.V_F, m.V_S, m.yaw_rate, m.converged)
    inv = map_inverse(bare, 0.2, 0.7, tol=1e-2)
    f = bare.twist(float(inv.v1), float(inv.v2))
    meas = max(abs(f[0] - 0.2), abs(f[2] - 0.7) * 0.5)
    assert float(inv.residual) == pytest.approx(meas, rel=1e-9, abs=1e-15)
    sat = map_inverse(bare, [0.0, 0.1], [0.0, 0.6], v_max=0.3, saturate=True)
    assert sat.saturated.tolist() == [False, True]
    assert sat.V_S[1] == pytest.approx(float(bare.twist(sat.v1[1], sat.v2[1])[1]), abs=1e-15)


def test_a_fleet_is_inverted_robot_by_robot():
    # a stacked chassis (two robots, one request each): each answer is that robot's own
    # inverse, and the infeasibility proof uses each robot's own friction limit
    from skidsteer.model.chassis import Chassis

    a = Robot.preset("utar")
    b = a.replace(friction=0.3, track=0.6)
    fleet = Chassis.stack([a.chassis(), b.chassis()])
    inv = inverse_steady_state(fleet, [0.3, 0.3], [0.4, 0.4])
    for k, rob in enumerate((a, b)):
        one = inverse_steady_state(rob, 0.3, 0.4)
        assert inv.v1[k] == pytest.approx(float(one.v1), abs=1e-9)
        assert inv.v2[k] == pytest.approx(float(one.v2), abs=1e-9)
    # 0.3 * 9.81 / 0.5 = 5.886 rad/s is beyond robot b's limit, within robot a's
    # (0.61 * 9.81 / 0.5 = 11.97 rad/s): proven for b only
    lim = 0.3 * 9.81 / 0.5
    both = inverse_steady_state(fleet, [0.5, 0.5], [1.01 * lim, 1.01 * lim], max_iter=1)
    assert both.infeasible.tolist() == [False, True]


def test_request_messages_exactly():
    m = paper_map()
    cases = [(lambda: inverse_steady_state("utar", "x", 0.1),
              "V_F: must be numbers (m/s), not strings (got 'x')"),
             (lambda: inverse_steady_state("utar", 0.1, "0.1"),
              "yaw_rate: must be numbers (rad/s), not strings (got '0.1')"),
             (lambda: map_inverse(m, [0.1, 0.1], [0.1, -2e4]),
              "yaw_rate: must be within +-10000 rad/s (got -20000.0)"),
             (lambda: spin_multiplier("utar", 0.0), "spin_speed: must be > 0 (got 0.0)"),
             (lambda: spin_multiplier("utar", -0.1), "spin_speed: must be > 0 (got -0.1)")]
    for call, text in cases:
        with pytest.raises(InputError) as e:
            call()
        assert str(e.value) == text
    # the limit itself is accepted (MAX_YAW_RATE = 1e4 rad/s): outside the map, reported
    edge = map_inverse(m, 0.1, 1e4)
    assert not bool(edge.converged) and "outside the map" in edge.message


def test_not_found_and_proven_in_one_message():
    # one Newton iteration per start cannot solve 0.6 rad/s to 1e-12, and 12 rad/s at
    # 0.5 m/s is beyond friction (0.61 * 9.81 / 0.5 = 11.97 rad/s): both reasons, in order
    inv = inverse_steady_state("utar", [0.3, 0.5], [0.6, 12.0], max_iter=1)
    assert inv.converged.tolist() == [False, False]
    assert inv.infeasible.tolist() == [False, True]
    assert inv.infeasible.dtype == bool and inv.saturated.dtype == bool
    assert inv.message == (
        "2 of 2 requests infeasible: 1 proven infeasible (the centripetal force M |yaw_rate "
        "V_F| exceeds the friction limit sum mu0 W_i: no steady state has this twist), 1 not "
        "solved (no steady state with this twist found; not proven infeasible); first at "
        "V_F=0.3 m/s, yaw_rate=0.6 rad/s")


def test_result_carries_the_request_and_a_limit_met_exactly():
    V_F, r = np.array([0.3, -0.1]), np.array([0.2, 0.5])
    inv = inverse_steady_state("utar", V_F, r)
    np.testing.assert_array_equal(inv.V_F, V_F)
    np.testing.assert_array_equal(inv.yaw_rate, r)
    peak = float(np.max(np.maximum(np.abs(inv.v1), np.abs(inv.v2))))
    # a speed equal to v_max is within it; one a hair (1e-11) above is not
    at = inverse_steady_state("utar", V_F, r, v_max=peak)
    assert at.feasible.all()
    above = inverse_steady_state("utar", V_F, r, v_max=peak * (1 - 1e-11))
    assert not above.feasible.all() and above.converged.all()
    mi = map_inverse(paper_map(), V_F, r, v_max=0.3, saturate=True)
    assert mi.saturated.dtype == bool and mi.infeasible.dtype == bool
    assert not mi.infeasible.any()
    assert all(isinstance(float(x), float) for x in mi.V_S)
    np.testing.assert_array_equal(mi.V_F, V_F)


def test_map_inverse_leaving_through_each_edge_is_outside():
    # requests whose side speeds (about V_F -+ b_eq r / 2, b_eq ~ 0.8 m, eq. 3.2) pass one
    # edge of the paper's grid [-0.5, 0.5]^2 each: v2 high, v1 high, v1 low, v2 low
    m = paper_map()
    for V_F, r in ((0.45, 0.5), (0.45, -0.5), (-0.45, 0.5), (-0.45, -0.5)):
        inv = map_inverse(m, [0.0, V_F], [0.0, r])
        assert inv.converged.tolist() == [True, False], (V_F, r)
        assert "1 not solved (outside the map)" in inv.message, (V_F, r)


def test_fleet_with_one_request_and_a_request_batch_with_one_guess():
    from skidsteer.model.chassis import Chassis

    a = Robot.preset("utar")
    fleet = Chassis.stack([a.chassis(), a.replace(friction=0.3).chassis()])
    inv = inverse_steady_state(fleet, 0.3, 0.4)         # one request, two robots
    assert inv.v1.shape == (2,) and inv.converged.all()
    one = inverse_steady_state(a.replace(friction=0.3), 0.3, 0.4)
    assert inv.v2[1] == pytest.approx(float(one.v2), abs=1e-9)
    ref = inverse_steady_state("utar", [0.3, -0.1, 0.2], [0.2, 0.5, -0.3])
    g = inverse_steady_state("utar", [0.3, -0.1, 0.2], [0.2, 0.5, -0.3],
                             guess=(0.2, 0.3, 0.0))     # one start for the three requests
    assert g.converged.all()
    np.testing.assert_allclose(g.v1, ref.v1, atol=1e-9)
    np.testing.assert_allclose(g.v2, ref.v2, atol=1e-9)


def test_a_yaw_rate_whose_start_exceeds_the_speed_check_is_judged_not_refused():
    # yaw_rate 1e4 rad/s passes its own check (base.errors.MAX_YAW_RATE) but the
    # equivalent-drive start r chi b / 2 lies beyond the +-1000 m/s speed check: the request
    # is answered (here proven infeasible: M |r V_F| = 1000 M N > sum mu0 W_i, eq. 3.1 with
    # eq. 2.4's bound), not refused with an error about v1, a field the user never gave
    inv = inverse_steady_state("utar", 0.1, 1e4)
    assert not inv.converged and bool(inv.infeasible)
    assert "proven infeasible" in inv.message


def documented_map_start(m, V_F, r):
    # map_inverse's documented default start: the map's equivalent differential drive at
    # the largest spin point of its grid, s = the smallest of v2's top, -v1's bottom,
    # -v2's bottom and v1's top; b_eq = 2 s / f3(-s, s) (eq. 3.2); where that yaw rate is
    # not a number (an unconverged cell) or s <= 0: b_eq = the track (1 m without a robot)
    track = m.robot.track if m.robot is not None else 1.0
    s = min(m.v2[-1], -m.v1[0], -m.v2[0], m.v1[-1])
    b_eq = track
    if s > 0:
        f3 = m.twist(-s, s, strict=False)[2]
        if np.isfinite(f3) and f3 != 0:
            b_eq = float(2 * s / f3)
    return V_F - 0.5 * b_eq * r, V_F + 0.5 * b_eq * r


def same_first_step(m, V_F, r, guess):
    # one Newton iteration (max_iter=1) from the default start and from `guess`: the same
    # start gives the same bits; another start a different residual after the step
    a = map_inverse(m, V_F, r, max_iter=1)
    b = map_inverse(m, V_F, r, max_iter=1, guess=guess)
    assert not bool(a.converged)               # one step does not reach 1e-12 here
    assert int(a.iterations) == int(b.iterations) == 1
    assert float(a.residual) == float(b.residual)


@pytest.mark.parametrize("v1, v2", [((-0.5, 0.5), (-0.5, 0.3)),    # v2's top the smallest
                                    ((-0.3, 0.5), (-0.5, 0.5)),    # -v1's bottom
                                    ((-0.5, 0.5), (-0.3, 0.5)),    # -v2's bottom
                                    ((-0.5, 0.3), (-0.5, 0.5))])   # v1's top
def test_map_inverse_default_start_on_lopsided_grids(v1, v2):
    # each bound of the grid in turn limits the spin point s the start is taken from
    m = SteadyStateMap.build("utar", np.linspace(*v1, 9), np.linspace(*v2, 9))
    V_F, r = 0.1, 0.4
    same_first_step(m, V_F, r, documented_map_start(m, V_F, r))
    # and the spin point matters: the start of the widest symmetric spin point differs
    wide = SteadyStateMap.build("utar")
    other = documented_map_start(wide, V_F, r)
    assert other != documented_map_start(m, V_F, r)


def test_map_inverse_default_start_falls_back_to_the_track():
    # an unconverged cell at the spin corner (-s, s): no yaw rate there (strict=False
    # gives NaN, no error), so the start uses b_eq = the robot's track (U.T.A.R.:
    # b = 0.5 m, MODEL.md)
    m = paper_map()
    conv = m.converged.copy()
    conv[0, -1] = False                         # the grid point (-0.5, 0.5)
    holed = SteadyStateMap(m.v1, m.v2, m.V_F, m.V_S, m.yaw_rate, conv, robot=m.robot)
    V_F, r = 0.1, 0.4
    assert np.isnan(holed.twist(-0.5, 0.5, strict=False)[2])
    start = (V_F - 0.25 * r, V_F + 0.25 * r)    # b_eq = b = 0.5 m
    assert documented_map_start(holed, V_F, r) == start
    same_first_step(holed, V_F, r, start)
    # a grid without a spin point (v1 >= 0: s = 0): the track too
    half = SteadyStateMap.build("utar", np.linspace(0.0, 1.0, 11), m.v2)
    same_first_step(half, 0.3, 0.4, (0.3 - 0.25 * 0.4, 0.3 + 0.25 * 0.4))


def test_map_inverse_without_a_spin_point_ignores_the_yaw_at_rest():
    # a robot-less map (b = 1 m) whose grid starts at v1 = 0 (s = 0) and whose yaw rate
    # at rest is not zero: the start is still b_eq = 1 m, not 2 s / f3(0, 0) = 0
    m = SteadyStateMap.build("utar", np.linspace(0.0, 1.0, 11), np.linspace(-0.5, 0.5, 11))
    bare = SteadyStateMap(m.v1, m.v2, m.V_F, m.V_S, m.yaw_rate + 0.05, m.converged)
    V_F, r = 0.4, 0.3
    same_first_step(bare, V_F, r, (V_F - 0.5 * r, V_F + 0.5 * r))


def test_map_inverse_guess_of_a_two_dimensional_request():
    # a (2, 3) request with a (2, 3) guess: each point starts from its own guess, as the
    # same request flattened does (one Newton iteration each, same bits)
    m = paper_map()
    rng = np.random.default_rng(33)
    V_F = rng.uniform(-0.2, 0.2, (2, 3))
    r = rng.uniform(-0.4, 0.4, (2, 3))
    g1, g2 = V_F - 0.3 * r, V_F + 0.3 * r
    two = map_inverse(m, V_F, r, max_iter=1, guess=(g1, g2))
    flat = map_inverse(m, V_F.ravel(), r.ravel(), max_iter=1, guess=(g1.ravel(), g2.ravel()))
    assert two.residual.shape == (2, 3)
    np.testing.assert_array_equal(two.residual.ravel(), flat.residual)
    assert np.all(flat.residual > 1e-9)


def test_map_inverse_of_a_wide_linear_drive_is_exact():
    # a robot-less map of the ideal differential drive with a 2 m track (eq. 3.2 with
    # chi = 1): V_F = (v1 + v2) / 2, yaw_rate = (v2 - v1) / 2 is bilinear, so the
    # interpolant is exact and its Jacobian determinant is 1/2 (below 1): the inverse is
    # v1 = V_F - r, v2 = V_F + r (the default start is that already: started from rest)
    v = np.linspace(-1.0, 1.0, 11)
    V1, V2 = np.meshgrid(v, v, indexing="ij")
    lin = SteadyStateMap(v, v, (V1 + V2) / 2, np.zeros_like(V1), (V2 - V1) / 2,
                         np.ones(V1.shape, bool))
    V_F, r = np.array([0.1, -0.2, 0.3]), np.array([0.2, 0.3, -0.4])
    inv = map_inverse(lin, V_F, r, guess=(0.0, 0.0))
    assert inv.converged.all() and np.all(inv.iterations >= 1)
    np.testing.assert_allclose(inv.v1, V_F - r, atol=1e-12)
    np.testing.assert_allclose(inv.v2, V_F + r, atol=1e-12)


def test_infeasibility_proof_margin_is_relative_1e_12():
    # the proof M |r V_F| > sum mu0 W_i (eq. 3.1, eq. 2.4) allows a relative 1e-12 for
    # rounding: a request at the friction limit itself (U.T.A.R.: r V_F = mu0 g = 0.61 *
    # 9.81 m/s^2, MODEL.md) is not proven, one 1e-9 above it is. A fleet of two robots
    # (no forward-map starts: the unproven request is over in milliseconds)
    from skidsteer.model.chassis import Chassis

    ch = Robot.preset("utar").chassis()
    fleet = Chassis.stack([ch, ch])
    limit = 0.61 * 9.81
    at = inverse_steady_state(fleet, 1.0, [limit, limit * (1 + 1e-9)], max_iter=3)
    assert at.infeasible.tolist() == [False, True]
    assert not at.converged.any()
    # the bound is strict: M |r V_F| equal to the limit with its margin, to the last bit,
    # is not proven
    bound = float((ch.friction * ch.load).sum()) * (1 + 1e-12)
    r = bound / ch.mass
    for _ in range(8):
        if ch.mass * r == bound:
            break
        r = np.nextafter(r, np.inf if ch.mass * r < bound else -np.inf)
    assert ch.mass * abs(r * 1.0) == bound
    edge = inverse_steady_state(fleet, 1.0, r, max_iter=3)
    assert not edge.infeasible.any() and not edge.converged.any()
