"""Dynamic model (MODEL.md section 2): friction law, forces, equations of motion."""

import numpy as np
import pytest

import skidsteer as ss
from skidsteer.model.dynamics import (body_accelerations, contact_state, derivative, friction_gain,
                                friction_power, generalized_forces)


def test_friction_law_has_no_0_over_0(utar):
    ch = utar.chassis()
    with np.errstate(all="raise"):
        c = contact_state(ch, 0.0, 0.0, 0.0, 0.0, 0.0)
    # eq. 2.4: P = C u near zero slip, so P/u = C at u = 0 and the forces are zero
    assert np.all(c.gain == 5000.0)
    assert np.all(c.F == 0) and np.all(c.S == 0)


def test_friction_law_saturates_at_mu_w(utar):
    ch = utar.chassis()
    u = np.array([1e-4, 0.0165, 0.5, 10.0])
    gain = friction_gain(ch, u)
    # eq. 2.4: P = min(C u, mu0 W): W from MODEL.md loads (front M g (1-p)/2, rear M g p/2)
    W = np.array([60 * 9.81 * 0.46 / 2] * 2 + [60 * 9.81 * 0.54 / 2] * 2)
    assert gain * u == pytest.approx(np.minimum(5000 * u, 0.61 * W))


def test_forces_oppose_slip_direction(utar):
    ch = utar.chassis()
    c = contact_state(ch, 0.1, 0.02, 0.3, 0.2, -0.1)
    # eq. 2.5: (F, S) = P (s, -v^S)/u: magnitude P, along the slip
    p = np.hypot(c.F, c.S)
    assert p == pytest.approx(c.gain * c.speed)
    assert np.sign(c.F).tolist() == np.sign(c.slip).tolist()
    assert np.sign(c.S).tolist() == (-np.sign(c.lateral)).tolist()


def test_contact_velocities_eq_2_2(utar):
    ch = utar.chassis()
    vf, vs, r = 0.3, -0.05, 0.7
    c = contact_state(ch, vf, vs, r, 0.0, 0.0)
    a, b, p = 0.4, 0.5, 0.54
    # eq. 2.2 written out for wheels 1..4; slip s = v_i - v^F_i with v_i = 0
    vF = np.array([vf - b / 2 * r, vf + b / 2 * r, vf + b / 2 * r, vf - b / 2 * r])
    vS = np.array([vs + p * a * r, vs + p * a * r, vs - (1 - p) * a * r, vs - (1 - p) * a * r])
    assert c.slip == pytest.approx(-vF)
    assert c.lateral == pytest.approx(vS)


def test_yaw_moment_matches_model_formula(utar):
    ch = utar.chassis()
    args = (0.1, 0.03, -0.4, 0.3, -0.2)
    c = contact_state(ch, *args)
    F, S = c.F, c.S
    a, b, p = 0.4, 0.5, 0.54
    # MODEL.md: J phi'' = (-F1 + F2 + F3 - F4) b/2 + (S1 + S2) p a - (S3 + S4)(1-p) a
    expected = (-F[0] + F[1] + F[2] - F[3]) * b / 2 + (S[0] + S[1]) * p * a \
        - (S[2] + S[3]) * (1 - p) * a
    assert generalized_forces(ch, *args)[2] == pytest.approx(expected)


def test_friction_power_never_positive(utar):
    rng = np.random.default_rng(1)
    ch = utar.chassis()
    x = rng.uniform(-2, 2, size=(5, 10000))
    assert np.all(friction_power(ch, *x) <= 1e-12)


def test_friction_power_is_minus_sum_p_u(utar):
    # friction_power's docstring: sum(-F_i s_i + S_i v^S_i) = -sum(P_i u_i), with the slips of
    # eqs. 2.2-2.3 and P_i = min(C u_i, mu0 W_i) (eq. 2.4) written out here from the chassis
    rng = np.random.default_rng(2)
    ch = utar.chassis()
    vf, vs, r, v1, v2 = rng.uniform(-2, 2, size=(5, 2000))
    wheel = np.where(ch.is_left, v1[:, None], v2[:, None])   # v1 drives the left side
    s = wheel - (vf[:, None] - ch.y * r[:, None])                         # eq. 2.3
    lat = vs[:, None] + ch.x * r[:, None]                                 # eq. 2.2
    u = np.hypot(s, lat)
    P = np.minimum(ch.slip_stiffness * u, ch.friction * ch.load)          # eq. 2.4
    expected = -(P * u).sum(axis=-1)
    np.testing.assert_allclose(friction_power(ch, vf, vs, r, v1, v2), expected,
                               rtol=1e-12, atol=1e-9)
    # the lateral term alone is not negligible here, so dropping it would fail above
    assert np.max(np.abs((P * lat**2 / np.maximum(u, 1e-300)).sum(axis=-1))) > 1.0
    # any batch shape (module docstring): a scalar state and a (2, 1000) batch
    one = friction_power(ch, vf[0], vs[0], r[0], v1[0], v2[0])
    assert np.shape(one) == () and one == pytest.approx(expected[0], rel=1e-12)
    grid = friction_power(ch, *(x.reshape(2, 1000) for x in (vf, vs, r, v1, v2)))
    np.testing.assert_allclose(grid, expected.reshape(2, 1000), rtol=1e-12, atol=1e-9)


def test_world_and_body_forms_agree(utar):
    # eq. 2.6 (world) rotated into the body frame equals eq. 2.7
    ch = utar.chassis()
    phi, vf, vs, r = 0.7, 0.2, -0.03, 0.4
    xd, yd = vf * np.cos(phi) - vs * np.sin(phi), vf * np.sin(phi) + vs * np.cos(phi)
    d = derivative(0.0, np.array([0, 0, phi, xd, yd, r]), ch, ss.as_inputs((0.3, 0.1)))
    af, as_, ar = body_accelerations(ch, vf, vs, r, 0.3, 0.1)
    # d/dt of body velocity = R^T a_world - r * (perp)
    c, s = np.cos(phi), np.sin(phi)
    assert c * d[3] + s * d[4] == pytest.approx(af - r * vs)
    assert -s * d[3] + c * d[4] == pytest.approx(as_ + r * vf)
    assert d[5] == pytest.approx(ar)


def test_derivative_is_vectorized_for_solve_ivp(utar):
    ch = utar.chassis()
    inp = ss.as_inputs((0.2, 0.1))
    states = np.random.default_rng(0).normal(size=(6, 7))
    col = np.stack([derivative(0.0, states[:, k], ch, inp) for k in range(7)], axis=1)
    assert derivative(0.0, states, ch, inp) == pytest.approx(col)


def test_fleet_chassis_broadcasts(utar):
    heavy = utar.replace(mass=120.0)
    fleet = ss.Chassis.stack([utar.chassis(), heavy.chassis()])
    a = body_accelerations(fleet, 0.0, 0.0, 0.0, 0.3, 0.3)
    single = [body_accelerations(r.chassis(), 0.0, 0.0, 0.0, 0.3, 0.3) for r in (utar, heavy)]
    assert a[0] == pytest.approx([single[0][0], single[1][0]])


def test_equations_of_motion_at_random_states(utar):
    # eq. 2.7: M (V_F' - r V_S) = sum F, M (V_S' + r V_F) = sum S, J r' = moment; and
    # eq. 2.6: the world-frame accelerations are the body-frame forces rotated by the yaw,
    # over M. At random states (seeded), where every sum is far from zero
    ch = utar.chassis()
    rng = np.random.default_rng(7)
    vf, vs, r, v1, v2 = rng.uniform(-1, 1, (5, 50))
    fx, fy, mz = generalized_forces(ch, vf, vs, r, v1, v2)
    assert np.min(np.abs(fx)) > 1e-3 and np.min(np.abs(fy)) > 1e-3
    af, as_, ar = body_accelerations(ch, vf, vs, r, v1, v2)
    np.testing.assert_allclose(af, fx / 60.0 + r * vs, rtol=1e-12)     # U.T.A.R.: M = 60 kg
    np.testing.assert_allclose(as_, fy / 60.0 - r * vf, rtol=1e-12)
    np.testing.assert_allclose(ar, mz / 2.0, rtol=1e-12)               # J = 2 kg m^2
    phi = rng.uniform(-3, 3, 50)
    c, s = np.cos(phi), np.sin(phi)
    state = np.stack([np.zeros(50), np.zeros(50), phi, vf * c - vs * s, vf * s + vs * c, r])
    d = derivative(0.0, state, ch, lambda t: (v1, v2))
    np.testing.assert_allclose(d[0], vf * c - vs * s, rtol=1e-12)     # eq. 1.2
    np.testing.assert_allclose(d[1], vf * s + vs * c, rtol=1e-12)
    np.testing.assert_allclose(d[3], (fx * c - fy * s) / 60.0, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(d[4], (fx * s + fy * c) / 60.0, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(d[5], mz / 2.0, rtol=1e-12)


def test_derivative_reads_the_inputs_at_its_time(utar):
    # the side speeds are those of the schedule at time t (a ramp here)
    ch = utar.chassis()
    state = np.array([0.0, 0.0, 0.3, 0.1, 0.02, 0.2])
    ramp = derivative(2.0, state, ch, lambda t: (0.1 * t, 0.3))
    held = derivative(2.0, state, ch, lambda t: (0.2, 0.3))
    np.testing.assert_array_equal(ramp, held)
    assert not np.allclose(derivative(1.0, state, ch, lambda t: (0.1 * t, 0.3)), held)


def test_load_transfer_reports_the_loads_it_used():
    # with load transfer the normal loads move (module tyres, eq. 2.7 at steady motion):
    # contact_state returns them; they sum to the weight M g (a transfer, not a source)
    rob = ss.Robot.preset("utar").replace(load_transfer=True, cog_height=0.25)
    ch = rob.chassis()
    c = contact_state(ch, 0.4, 0.0, 1.0, 0.1, 0.7)
    assert c.load is not None
    assert not np.allclose(c.load, ch.load)
    assert float(np.sum(c.load)) == pytest.approx(float(np.sum(ch.load)), rel=1e-12)
