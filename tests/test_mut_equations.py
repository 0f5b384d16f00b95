"""solve/equations.py checked against references outside it (issue 24, mutation testing).

Every reference here comes from another module or a closed form: the right-hand sides of
eq. 2.7 (:func:`skidsteer.model.dynamics.body_accelerations`, whose steady zeros are eq.
3.1), central finite differences of those, ``numpy.linalg.solve`` and MODEL.md's geometry
and loads. Small seeded batches: the file runs in about a second.
"""

import numpy as np
import pytest

from skidsteer.model.dynamics import body_accelerations, contact_state
from skidsteer.model.robot import Robot
from skidsteer.solve.equations import (contact_partials, dynamic_jacobian, steady_jacobian,
                                       steady_residual)
from skidsteer.solve.internal import scaled as _scaled, scales as _scales, solve3 as _solve3

#: a Coulomb robot, one of another tyre law, one with load transfer (as in test_tyres.py)
KINDS = {
    "coulomb": {},
    "anisotropic": dict(tyre_law="anisotropic", friction_lateral=0.9,
                        slip_stiffness_lateral=10000.0),
    "coulomb+transfer": dict(load_transfer=True, cog_height=0.25),
}


def chassis(kind):
    return Robot.preset("utar").replace(**KINDS[kind]).chassis()


def states(n, seed, spread=0.6):
    """Random (V_F, V_S, yaw_rate, v1, v2), m/s and rad/s, seeded."""
    rng = np.random.default_rng(seed)
    return rng.uniform(-spread, spread, (5, n))


def rhs(ch, q):
    """``D q'`` of eq. 2.7 from the dynamic model: (M V_F', M V_S', J phi'')."""
    a = body_accelerations(ch, *q)
    return np.stack([ch.mass * a[0], ch.mass * a[1], ch.yaw_inertia * a[2]], axis=-1)


def fd_jacobian(ch, q, h=1e-7):
    """Central differences of :func:`rhs` by (V_F, V_S, yaw_rate): shape (n, 3, 3)."""
    cols = []
    for j in range(3):
        dq = np.zeros((5, 1))
        dq[j] = h
        cols.append((rhs(ch, q + dq) - rhs(ch, q - dq)) / (2 * h))
    return np.stack(cols, axis=-1)


def smooth_points(ch, q, margin=1e-4):
    """Points whose every contact's slip speed is ``margin`` m/s away from the Coulomb
    law's kink ``u = mu W / C`` (eq. 2.4): there central differences are O(h^2) exact."""
    c = contact_state(ch, *q)
    load = ch.load if c.load is None else c.load
    kink = ch.friction * load / ch.slip_stiffness
    return np.all(np.abs(c.speed - kink) > margin, axis=-1)


@pytest.mark.parametrize("kind", ["coulomb", "anisotropic"])
def test_residual_is_the_dynamic_right_hand_side(kind):
    # eq. 3.1 is eq. 2.7 with the derivatives zero: residual = (M V_F', M V_S', J phi'')
    ch = chassis(kind)
    q = states(300, 11)
    ref = rhs(ch, q)
    got = np.stack(steady_residual(ch, *q), axis=-1)
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-9)
    R, _ = steady_jacobian(ch, *q)
    np.testing.assert_allclose(R, ref, rtol=1e-12, atol=1e-9)
    assert np.abs(ref).max() > 10.0          # forces of tens of N: a real comparison


@pytest.mark.parametrize("kind", ["coulomb", "anisotropic"])
def test_steady_jacobian_is_the_finite_difference_of_eq_2_7(kind):
    ch = chassis(kind)
    q = states(300, 12)
    ok = smooth_points(ch, q)
    assert ok.sum() >= 250, ok.sum()         # measured: all 300
    _, J = steady_jacobian(ch, *q)
    fd = fd_jacobian(ch, q)
    scale = np.abs(fd).max()
    assert scale > 100.0
    assert np.all(np.abs(J - fd)[ok] <= 1e-5 * scale), np.abs(J - fd)[ok].max() / scale


def test_steady_jacobian_of_one_state_and_scalar_inputs():
    # scalars in, shapes (3,) and (3, 3) out, equal to the batch's first entry
    ch = chassis("coulomb")
    q = states(4, 13)
    R, J = steady_jacobian(ch, *(float(a[0]) for a in q))
    Rb, Jb = steady_jacobian(ch, *q)
    assert R.shape == (3,) and J.shape == (3, 3)
    np.testing.assert_allclose(R, Rb[0], rtol=1e-14, atol=1e-12)
    np.testing.assert_allclose(J, Jb[0], rtol=1e-14, atol=1e-12)


def test_dynamic_jacobian_with_load_transfer_is_the_finite_difference():
    # with load transfer D q' follows the actual accelerations (body_accelerations)
    ch = chassis("coulomb+transfer")
    q = states(120, 14, spread=0.4)
    R, J = dynamic_jacobian(ch, *q)
    np.testing.assert_allclose(R, rhs(ch, q), rtol=1e-10, atol=1e-8)
    ok = smooth_points(ch, q, margin=1e-3)
    assert ok.sum() >= 80, ok.sum()
    fd = fd_jacobian(ch, q)
    scale = np.abs(fd).max()
    assert np.all(np.abs(J - fd)[ok] <= 1e-4 * scale), np.abs(J - fd)[ok].max() / scale


def test_dynamic_jacobian_without_load_transfer_is_the_steady_one():
    ch = chassis("coulomb")
    q = states(50, 15)
    R, J = dynamic_jacobian(ch, *q)
    np.testing.assert_allclose(R, rhs(ch, q), rtol=1e-12, atol=1e-9)
    ok = smooth_points(ch, q)
    fd = fd_jacobian(ch, q)
    assert np.all(np.abs(J - fd)[ok] <= 1e-5 * np.abs(fd).max())


@pytest.mark.parametrize("kind", ["coulomb", "anisotropic"])
def test_contact_partials_are_finite_differences_of_the_forces(kind):
    # dF/ds, dF/dv^S, dS/ds, dS/dv^S (eq. 2.5): the slip s_i = v_i - (V_F - y_i r) moves
    # one for one with V_F (ds = -dV_F) and v^S_i = V_S + x_i r with V_S (eqs. 2.2, 2.3)
    ch = chassis(kind)
    q = states(300, 16)
    ok = smooth_points(ch, q)
    assert ok.sum() >= 250
    c = contact_state(ch, *q)
    fs, fl, ss_, sl = contact_partials(ch, c)
    h = 1e-7
    dq = np.zeros((5, 1))
    dq[0] = h
    cp, cm = contact_state(ch, *(q - dq)), contact_state(ch, *(q + dq))   # s + h, s - h
    d_ds = ((cp.F - cm.F) / (2 * h), (cp.S - cm.S) / (2 * h))
    dq[:] = 0
    dq[1] = h
    cp, cm = contact_state(ch, *(q + dq)), contact_state(ch, *(q - dq))   # v^S +- h
    d_dl = ((cp.F - cm.F) / (2 * h), (cp.S - cm.S) / (2 * h))
    scale = ch.slip_stiffness * 2
    for got, ref in ((fs, d_ds[0]), (ss_, d_ds[1]), (fl, d_dl[0]), (sl, d_dl[1])):
        assert got.shape == c.F.shape
        assert np.all(np.abs(got - ref)[ok] <= 1e-5 * scale), np.abs(got - ref)[ok].max()
    # both regimes occur: unsaturated (dF/ds = C) and saturated contacts
    if kind == "coulomb":
        assert np.any(np.isclose(fs, ch.slip_stiffness, rtol=1e-12))
        assert np.any(np.abs(fs - ch.slip_stiffness) > 100.0)


def test_solve3_matches_numpy():
    rng = np.random.default_rng(17)
    A = rng.normal(size=(200, 3, 3)) * 10.0 ** rng.uniform(-3, 3, (200, 1, 1))
    b = rng.normal(size=(200, 3))
    x, ok = _solve3(A, b)
    assert ok.all()
    ref = np.linalg.solve(A, b[..., None])[..., 0]
    np.testing.assert_allclose(x, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())


@pytest.mark.parametrize("s", [1e-3, 1.0, 1e4])
def test_solve3_singularity_threshold_is_relative_1e_14(s):
    # det(s diag(1, 1, e)) = s^3 e against 1e-14 max|A|^3 = 1e-14 s^3: nonsingular iff
    # e > 1e-14, whatever the scale s
    A = s * np.array([np.diag([1.0, 1.0, 2e-14]), np.diag([1.0, 1.0, 0.5e-14]),
                      np.zeros((3, 3)), np.diag([1.0, 1.0, -2e-14])])
    b = np.ones((4, 3))
    x, ok = _solve3(A, b)
    assert ok.tolist() == [True, False, False, True]
    np.testing.assert_allclose(x[0], [1 / s, 1 / s, 1 / (s * 2e-14)], rtol=1e-12)
    np.testing.assert_allclose(x[3], [1 / s, 1 / s, -1 / (s * 2e-14)], rtol=1e-12)
    assert np.all(x[1:3] == 0.0)            # singular: 0, flagged, never NaN


def test_scales_are_weight_and_weight_times_mean_radius():
    # MODEL.md: loads sum to M g; contact points (p a, +-b/2), (-(1-p) a, +-b/2)
    rob = Robot.preset("utar")
    weight, moment = _scales(rob.chassis())
    p, a, b = rob.cog_position, rob.wheelbase, rob.track
    radius = np.sqrt((((p * a) ** 2 + ((1 - p) * a) ** 2) / 2) + (b / 2) ** 2)
    assert weight == pytest.approx(rob.mass * rob.gravity, rel=1e-12)
    assert moment == pytest.approx(rob.mass * rob.gravity * radius, rel=1e-12)


def test_scaled_residual_is_the_largest_scaled_component():
    # max(max(|R_F|, |R_S|) / force scale, |R_M| / moment scale), per point
    R = np.array([[3.0, -4.0, 0.1], [-5.0, 2.0, 0.0], [0.0, 0.0, -6.0], [1.0, 1.0, 1.0]])
    got = _scaled(R, 2.0, 0.5)
    np.testing.assert_array_equal(got, [2.0, 2.5, 12.0, 2.0])


def test_scales_of_a_fleet_are_per_robot():
    # a stacked chassis (batch of two robots) has one force and one moment scale each:
    # M g and M g L of each robot (MODEL.md's loads and contact points)
    from skidsteer.model.chassis import Chassis
    a = Robot.preset("utar")
    b = a.replace(mass=90.0, track=0.7)
    weight, moment = _scales(Chassis.stack([a.chassis(), b.chassis()]))
    assert weight.shape == (2,) and moment.shape == (2,)
    for k, rob in enumerate((a, b)):
        p, w, t = rob.cog_position, rob.wheelbase, rob.track
        radius = np.sqrt((((p * w) ** 2 + ((1 - p) * w) ** 2) / 2) + (t / 2) ** 2)
        assert weight[k] == pytest.approx(rob.mass * rob.gravity, rel=1e-12)
        assert moment[k] == pytest.approx(rob.mass * rob.gravity * radius, rel=1e-12)


def test_residual_of_a_grid_of_states():
    # a (6, 7) batch of states: the sums run over the contact points only (last axis)
    ch = chassis("coulomb")
    q = states(42, 18).reshape(5, 6, 7)
    got = np.stack(steady_residual(ch, *q), axis=-1)
    assert got.shape == (6, 7, 3)
    np.testing.assert_allclose(got, rhs(ch, q), rtol=1e-12, atol=1e-9)
