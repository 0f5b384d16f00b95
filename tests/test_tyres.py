"""Tyre laws beyond Coulomb, and load transfer (skidsteer.model.tyres, model.loads):
friction power, symmetry, zero yaw on a straight, the direct and simulated steady states,
the exact Jacobian, the compiled kernels, and convergence over the robustness box of
doc/guarantees.md."""

import dataclasses
import importlib.util

import numpy as np

import skidsteer as ss
import pytest

from skidsteer import Robot
from skidsteer.model.dynamics import contact_state, friction_power
from skidsteer.model.tyres import gain_and_derivatives
from skidsteer.solve.by_simulation import steady_state_by_simulation
from skidsteer.solve.equations import steady_jacobian
from skidsteer.solve.steady import solve_steady_state
from test_robustness import CORNERS, box_robot

NUMBA = importlib.util.find_spec("numba") is not None

#: every law, and load transfer with the paper's law and with another law
LAWS = {
    "coulomb": {},
    "anisotropic": dict(tyre_law="anisotropic", friction_lateral=0.9,
                        slip_stiffness_lateral=10000.0),
    "janosi-hanamoto": dict(tyre_law="janosi-hanamoto"),
    "coulomb+transfer": dict(load_transfer=True, cog_height=0.25),
    "anisotropic+transfer": dict(tyre_law="anisotropic", friction_lateral=0.4,
                                 slip_stiffness_lateral=2000.0, load_transfer=True,
                                 cog_height=0.25),
}


def law_robot(name, base=None):
    return (base or Robot.preset("utar")).replace(**LAWS[name])


@pytest.mark.parametrize("law", LAWS)
def test_friction_power_is_never_positive(law):
    ch = law_robot(law).chassis()
    rng = np.random.default_rng(1)
    q = rng.uniform(-2, 2, (5, 20000))
    p = friction_power(ch, *q)
    assert np.all(p <= 1e-12)             # dissipative: -sum k (s^2 + rho v_S^2) <= 0
    assert np.all(np.isfinite(p))


@pytest.mark.parametrize("law", LAWS)
def test_mirror_symmetry_and_straight_line(law):
    rob = law_robot(law)          # U.T.A.R. is left-right symmetric
    v = np.linspace(-1, 1, 9)
    V1, V2 = np.meshgrid(v, v, indexing="ij")
    a = solve_steady_state(rob, V1, V2)
    b = solve_steady_state(rob, V2, V1)   # mirrored inputs: mirrored motion
    assert a.success and b.success
    np.testing.assert_allclose(b.V_F, a.V_F, atol=1e-12)
    np.testing.assert_allclose(b.V_S, -a.V_S, atol=1e-12)
    np.testing.assert_allclose(b.yaw_rate, -a.yaw_rate, atol=1e-12)
    s = solve_steady_state(rob, v, v)     # v1 = v2: straight ahead, no yaw, no side slip
    assert np.all(np.abs(s.yaw_rate) <= 1e-12) and np.all(np.abs(s.V_S) <= 1e-12)
    np.testing.assert_allclose(s.V_F, v, atol=1e-12)


@pytest.mark.parametrize("law", [pytest.param(law, marks=pytest.mark.slow)
                                 if law.endswith("+transfer") and not NUMBA else law
                                 for law in LAWS])
def test_direct_and_simulated_steady_states_agree(law):
    # the simulations run on the compiled engine where numba is installed (solve/_settle.py,
    # load transfer included); the numpy path takes 10-25 s with load transfer: -m slow
    rob = law_robot(law)
    v1 = np.array([-0.12, 0.12, 0.3])      # the paper's experiments 1 and 2, and a turn
    v2 = np.array([0.12, 0.0, 0.5])
    d = solve_steady_state(rob, v1, v2)
    s = steady_state_by_simulation(rob, v1, v2)
    assert d.success and s.success
    for q in ("V_F", "V_S", "yaw_rate"):
        np.testing.assert_allclose(getattr(s, q), getattr(d, q), atol=1e-6)


@pytest.mark.parametrize("law", LAWS)
def test_jacobian_is_exact(law):
    ch = law_robot(law).chassis()
    rng = np.random.default_rng(2)
    q = rng.uniform(-0.6, 0.6, (3, 200))
    v1, v2 = rng.uniform(-0.6, 0.6, (2, 200))
    _R, J = steady_jacobian(ch, *q, v1, v2)
    h = 1e-7
    # central differences are exact to O(h^2) where the law is smooth within the stencil:
    # leave out the points where some contact's slip speed u_i (eq. 2.3) is within 1e-4 m/s
    # of the Coulomb law's kink u = mu0 W_i / C (eq. 2.4), with the loads the law uses
    c = contact_state(ch, *q, v1, v2)
    load = ch.load if c.load is None else c.load
    kink = ch.friction * load / ch.slip_stiffness
    smooth = np.all(np.abs(c.speed - kink) > 1e-4, axis=-1)
    assert smooth.sum() >= 150, smooth.sum()      # measured: all 200 on every law
    scale = np.abs(J).max()
    for j in range(3):
        dq = np.zeros((3, 1))
        dq[j] = h
        Rp, _ = steady_jacobian(ch, *(q + dq), v1, v2)
        Rm, _ = steady_jacobian(ch, *(q - dq), v1, v2)
        fd = (Rp - Rm) / (2 * h)
        err = np.abs(fd - J[..., j])[smooth]
        assert np.all(err <= 1e-5 * scale), (law, j, err.max() / scale)


def test_anisotropic_with_equal_values_is_exactly_coulomb():
    utar = Robot.preset("utar")
    same = utar.replace(tyre_law="anisotropic", friction_lateral=utar.friction,
                        slip_stiffness_lateral=utar.slip_stiffness)
    a, b = utar.chassis(), same.chassis()
    assert a.is_coulomb and not b.is_coulomb
    rng = np.random.default_rng(3)
    q = rng.uniform(-1, 1, (5, 5000))
    ca, cb = contact_state(a, *q), contact_state(b, *q)
    assert np.array_equal(ca.F, cb.F) and np.array_equal(ca.S, cb.S)   # bit for bit
    v = np.linspace(-0.5, 0.5, 11)
    V1, V2 = np.meshgrid(v, v, indexing="ij")
    np.testing.assert_allclose(solve_steady_state(same, V1, V2).yaw_rate,
                               solve_steady_state(utar, V1, V2).yaw_rate, atol=1e-14)


def test_janosi_hanamoto_shape():
    # k = C (1 - exp(-z)) / z, z = C u / (mu W): slope C at zero slip, limit mu W
    c, muw = 5000.0, 0.61 * 150.0
    u = np.array([0.0, 1e-12, muw / c * 0.00999, muw / c * 0.01001, muw / c, 1.0, 100.0])
    k, dk, dkw = gain_and_derivatives(1, u, 150.0, 0.61, c)
    z = c * u / muw
    exact = np.where(z > 0, -np.expm1(-z) / np.where(z > 0, z, 1), 1.0) * c
    np.testing.assert_allclose(k, exact, rtol=1e-13)
    assert k[0] == c and np.all(np.isfinite(dk)) and np.all(np.isfinite(dkw))
    assert k[4] * u[4] == pytest.approx(muw * (1 - np.exp(-1)), rel=1e-14)   # 63 % at z=1
    # the series and the closed form meet at z = 0.01 (derivative continuous to 1e-12)
    assert dk[2] == pytest.approx(dk[3], rel=1e-2)
    eps = 1e-6
    for ui in (1e-3, 0.05, 0.3):
        fd = (gain_and_derivatives(1, ui + eps, 150.0, 0.61, c)[0]
              - gain_and_derivatives(1, ui - eps, 150.0, 0.61, c)[0]) / (2 * eps)
        assert gain_and_derivatives(1, ui, 150.0, 0.61, c)[1] == pytest.approx(fd, rel=1e-6)


def test_load_transfer_loads_the_outer_side():
    rob = law_robot("coulomb+transfer")
    ch = rob.chassis()
    st = solve_steady_state(rob, 0.5, 0.3)            # a right turn at speed
    from skidsteer.model.tyres import effective_loads

    w, active = effective_loads(ch, st.V_F, st.V_S, st.yaw_rate)
    assert float(st.yaw_rate) < 0 and active.all()
    # turning right the outer side is the left one (y > 0): it carries more
    assert w[ch.y > 0].sum() > w[ch.y < 0].sum()
    assert w.sum() == pytest.approx(rob.mass * rob.gravity, rel=1e-13)
    # sum y dW = -h M a_y with a_y = r V_F (model/loads.py)
    dw = w - ch.load
    assert (ch.y * dw).sum() == pytest.approx(
        -0.25 * rob.mass * float(st.yaw_rate * st.V_F), rel=1e-10)
    # off by default: the paper's loads, and the paper's steady state
    assert Robot.preset("utar").chassis().is_coulomb


@pytest.mark.slow
@pytest.mark.parametrize("law", ["anisotropic", "janosi-hanamoto", "anisotropic+transfer"])
def test_solver_converges_over_the_robustness_box(law):
    # doc/guarantees.md, section on robustness: the corners of the box of issue 5
    axis = np.linspace(-3.0, 3.0, 5)     # the corners and the middle of the speed range
    V1, V2 = np.meshgrid(axis, axis, indexing="ij")
    failed = 0
    for mass, cog, friction, stiffness in CORNERS:
        base = box_robot(mass, cog, friction, stiffness)
        kw = dict(LAWS[law])
        if "friction_lateral" in kw:      # the lateral values relative to the corner's
            kw["friction_lateral"] = friction * (1.5 if law == "anisotropic" else 0.7)
            kw["slip_stiffness_lateral"] = stiffness * (4.0 if law == "anisotropic" else 0.4)
        if "cog_height" in kw:
            kw["cog_height"] = 0.3 * base.track
        st = solve_steady_state(base.replace(**kw), V1, V2,
                                backend="numba" if NUMBA else "numpy")
        crit = np.maximum(st.tol, st.residual_floor)
        assert np.all(st.residual[st.converged] <= crit[st.converged])
        failed += st.status
    assert failed == 0


@pytest.mark.skipif(not NUMBA, reason="numba not installed")
@pytest.mark.parametrize("law", ["anisotropic", "janosi-hanamoto", "coulomb+transfer",
                                 "anisotropic+transfer"])
def test_compiled_kernels_match_numpy(law):
    from skidsteer import Chassis, simulate_batch

    rob = law_robot(law)
    v = np.linspace(-0.8, 0.8, 13)
    V1, V2 = np.meshgrid(v, v, indexing="ij")
    a = solve_steady_state(rob, V1, V2, backend="numpy")
    b = solve_steady_state(rob, V1, V2, backend="numba")
    assert a.success and b.success and b.backend == "numba"
    for q in ("V_F", "V_S", "yaw_rate"):
        np.testing.assert_allclose(getattr(b, q), getattr(a, q), atol=1e-12)
    # a fleet of two robots of the law, and the RK4 batch
    fleet = Chassis.stack([rob.chassis(), rob.replace(friction=0.4).chassis()])
    fa = solve_steady_state(fleet, 0.3, -0.1, backend="numpy")
    fb = solve_steady_state(fleet, 0.3, -0.1, backend="numba")
    np.testing.assert_allclose(fb.yaw_rate, fa.yaw_rate, atol=1e-12)
    ta = simulate_batch(rob, (V1[::4, ::4], V2[::4, ::4]), 0.5, backend="numpy",
                        method="rk4")
    tb = simulate_batch(rob, (V1[::4, ::4], V2[::4, ::4]), 0.5, backend="numba",
                        method="rk4")
    np.testing.assert_allclose(tb.yaw_rate, ta.yaw_rate, atol=1e-12)
    np.testing.assert_allclose(tb.x, ta.x, atol=1e-12)


def test_laws_change_the_chassis_not_the_paper():
    utar = Robot.preset("utar")
    ch = dataclasses.replace(utar.chassis())      # the default chassis is the paper's
    assert ch.tyre_law == "coulomb" and ch.is_coulomb and not ch.has_load_transfer


def test_fleet_of_other_law_hands_unconverged_points_to_numpy(monkeypatch):
    # a fleet (batch of robots) on the anisotropic law whose kernel leaves points
    # unconverged: those points are solved again on the numpy path (as for the paper's
    # law), with the same answers as the numpy backend (found fitting the DRIVE sets)
    import skidsteer.solve.backend as tb

    utar = ss.Robot.preset("utar").replace(tyre_law="anisotropic", friction_lateral=0.4,
                                           slip_stiffness_lateral=5000.0)
    fleet = ss.Chassis.stack([utar.chassis(), utar.replace(friction=0.5).chassis()])
    v1, v2 = np.array([[-0.3], [0.2]]).T, np.array([[0.3], [0.4]]).T
    real = tb.newton_numba

    def half_fails(*args, **kw):
        out, its, flags, counts = real(*args, **kw)
        flags[0].reshape(-1)[::2] = False     # pretend the kernel left every other point
        counts[0] = np.count_nonzero(~flags[0])
        return out, its, flags, counts

    monkeypatch.setattr(tb, "newton_numba", half_fails)
    st = ss.solve_steady_state(fleet, v1, v2, backend="numba")
    ref = ss.solve_steady_state(fleet, v1, v2, backend="numpy")
    assert st.converged.all()
    np.testing.assert_allclose(st.yaw_rate, ref.yaw_rate, rtol=0, atol=1e-10)
