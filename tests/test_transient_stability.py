"""Issue 19, item 7: the stability of a steady state with load transfer is decided on the
dynamics the time simulation integrates, whose loads follow the actual accelerations
(sum of forces over M), not eq. 3.1's steady-motion ones.

Reference values: the growth of a small disturbance in a numpy RK4 simulation from the
perturbed steady state (simulate_batch, model.dynamics.body_accelerations with the actual
accelerations), and a central-difference Jacobian of body_accelerations; neither uses
skidsteer.solve.stability or the analytic Jacobians under test.
"""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from skidsteer import Robot, simulate_batch
from skidsteer.model.dynamics import body_accelerations
from skidsteer.solve._arith import hurwitz_stable
from skidsteer.solve.equations import dynamic_jacobian, steady_jacobian
from skidsteer.solve.simulate import default_step
from skidsteer.solve.stability import is_stable, stability, velocity_jacobian
from skidsteer.solve.steady import solve_steady_state

# a tall robot: COG 0.72 m above the ground, higher than its 0.61 m track (a constructed
# robot, 330 kg; stiff tyres, mu0 0.45). Reversing at v1 = -2.0, v2 = -0.8 m/s its steady
# turn keeps every wheel on the ground (smallest load 0.37 of the static one)
TALL = Robot("tall", mass=330.0, yaw_inertia=9.7, track=0.61, wheelbase=0.685,
             cog_position=0.666, friction=0.45, slip_stiffness=10900.0,
             load_transfer=True, cog_height=0.72)
V1, V2 = -2.0, -0.8


def fd_jacobian(chassis, q, v1, v2, h=1e-7):
    """Central-difference Jacobian (1/s) of eq. 2.7's right-hand side as the simulation
    evaluates it (body_accelerations: loads from the actual accelerations)."""
    cols = []
    for e in np.eye(3) * h:
        up = np.array(body_accelerations(chassis, *(q + e), v1, v2))
        dn = np.array(body_accelerations(chassis, *(q - e), v1, v2))
        cols.append((up - dn) / (2 * h))
    return np.stack(cols, -1)


def envelope_growth(robot, q, v1, v2, duration):
    """Growth rate (1/s) of a 1e-5 m/s disturbance of V_S from the steady state ``q``,
    from numpy RK4 (step 2 / max_rate, inside RK4's 2.78 limit): the log of the
    deviation's envelope (its maximum over windows of 0.3 s, longer than the 0.29 s
    period of the oscillating mode) from the first to the last window, over the time
    between them."""
    s0 = np.array([0.0, 0.0, 0.0, q[0], q[1] + 1e-5, q[2]])
    tr = simulate_batch(robot, (v1, v2), duration, state0=s0, sample_dt=0.01,
                        dt=2 * default_step(robot.chassis()), backend="numpy", method="rk4")
    assert tr.success and tr.backend == "numpy"
    dev = np.hypot(tr.V_F - q[0], tr.V_S - q[1])
    starts = np.arange(0.3, duration - 0.3 + 1e-9, 0.3)
    env = np.array([dev[(tr.t >= a - 1e-9) & (tr.t < a + 0.3 - 1e-9)].max() for a in starts])
    return np.log(env[-1] / env[0]) / (starts[-1] - starts[0]), env[-1] / env[0]


def test_tall_robot_verdict_follows_the_actual_accelerations():
    st = solve_steady_state(TALL, V1, V2, backend="numpy")
    assert st.converged and st.residual < 1e-12
    q = np.array([st.V_F, st.V_S, st.yaw_rate], dtype=float)
    ch = TALL.chassis()
    m = ch.mass
    # the old verdict: Routh-Hurwitz on eq. 3.1's Jacobian (loads moved by -r V_S, r V_F)
    _, Js = steady_jacobian(ch, *q, V1, V2)
    assert hurwitz_stable(*Js.ravel().tolist(), m, ch.yaw_inertia)
    # the new one: unstable, on the Jacobian of the simulated dynamics
    assert not is_stable(ch, *q, V1, V2)
    stable, growth = stability(ch, *q, V1, V2)
    assert not stable and growth == pytest.approx(0.645, abs=0.01)
    assert st.stable is not None and not st.stable       # solve_steady_state marks it
    assert "unstable" in st.message
    # the analytic linearisation is the simulated right-hand side's (central differences)
    A_fd = fd_jacobian(ch, q, V1, V2)
    A = velocity_jacobian(ch, *q, V1, V2)
    np.testing.assert_allclose(A, A_fd, atol=1e-6 * np.abs(A_fd).max())
    assert np.abs(Js / np.array([m, m, ch.yaw_inertia])[:, None] - A_fd).max() > 100
    # the simulation: the disturbance grows (envelope 1.7x from 0.3 to 1.2 s, rate
    # measured 0.62 1/s against the predicted 0.645; eq. 3.1's Jacobian predicted decay,
    # slowest mode -1.23 1/s, a factor 0.33 over that time)
    rate, ratio = envelope_growth(TALL, q, V1, V2, 1.5)
    assert ratio > 1.5 and rate == pytest.approx(growth, rel=0.1)


def test_slightly_lower_cog_is_stable_in_both_and_decays():
    # at cog_height 0.70 m the same turn is stable on both Jacobians; the simulated
    # disturbance decays at the predicted rate (measured 3.3 1/s against 3.41)
    rob = TALL.replace(cog_height=0.70)
    st = solve_steady_state(rob, V1, V2, backend="numpy")
    q = np.array([st.V_F, st.V_S, st.yaw_rate], dtype=float)
    stable, growth = stability(rob.chassis(), *q, V1, V2)
    assert st.stable and stable and growth == pytest.approx(-3.41, abs=0.02)
    rate, ratio = envelope_growth(rob, q, V1, V2, 1.2)
    assert ratio < 0.2 and rate == pytest.approx(growth, rel=0.1)   # exp(-3.41 * 0.6) = 0.13


@pytest.mark.skipif(importlib.util.find_spec("numba") is None, reason="numba not installed")
def test_compiled_paths_give_the_new_verdict_and_dynamics():
    # the engine's Newton kernel solves the root, its stability is decided on the numpy
    # linearisation; the Rosenbrock methods run the actual-acceleration dynamics on numpy
    st = solve_steady_state(TALL, V1, V2, backend="numba")
    assert st.backend == "numba" and st.converged and not st.stable
    q = np.array([st.V_F, st.V_S, st.yaw_rate], dtype=float)
    s0 = np.array([0.0, 0.0, 0.0, q[0], q[1] + 1e-5, q[2]])
    rk = simulate_batch(TALL, (V1, V2), 0.25, state0=s0, sample_dt=0.01, backend="numpy",
                        method="rk4")
    ro = simulate_batch(TALL, (V1, V2), 0.25, state0=s0, sample_dt=0.01, method="rodas4",
                        rtol=1e-10, atol=1e-12, backend="numba")
    assert ro.backend == "numpy"
    # both integrate the same equations (RK4's error at its default step ~1e-10 here)
    np.testing.assert_allclose(ro.V_S, rk.V_S, atol=1e-8)
    np.testing.assert_allclose(ro.yaw_rate, rk.yaw_rate, atol=1e-8)


def test_without_load_transfer_the_jacobian_is_eq_3_1s():
    # the paper's robot and the tall robot without transfer: bit for bit the old Jacobian
    rng = np.random.default_rng(3)
    q = rng.uniform(-0.5, 0.5, (3, 7))
    v1, v2 = rng.uniform(-1, 1, (2, 7))
    for rob in (Robot.preset("utar"), TALL.replace(load_transfer=False)):
        ch = rob.chassis()
        R0, J0 = steady_jacobian(ch, *q, v1, v2)
        R1, J1 = dynamic_jacobian(ch, *q, v1, v2)
        assert np.array_equal(R0, R1) and np.array_equal(J0, J1)


def test_default_batch_method_with_load_transfer_is_rodas4_at_lsoda_accuracy():
    # issue 23: simulate_batch's default is the Rosenbrock rodas4 for a robot with load
    # transfer too (its numpy reference integrates the transient loads). Reference: one
    # robot at a time with scipy's solve_ivp LSODA at rtol 1e-11 (simulate(), the same
    # eq. 2.7 with the loads of the actual accelerations); the benchmark's accuracy goal
    # for the default method is 1e-6 relative on the final state (benchmarks/run.py)
    from skidsteer.model.inputs import Schedule
    from skidsteer.solve.simulate import simulate

    rob = TALL.replace(cog_height=0.5)
    rng = np.random.default_rng(23)
    times = np.array([0.0, 0.5])
    S1, S2 = rng.uniform(-1.0, 1.0, (2, 2)), rng.uniform(-1.0, 1.0, (2, 2))
    tr = simulate_batch(rob, Schedule(times, S1, S2), 1.0, sample_dt=0.1)
    assert tr.integrator == "rodas4" and tr.success
    for i in range(2):
        ref = simulate(rob, Schedule(times, S1[:, i], S2[:, i]), 1.0, sample_dt=0.1,
                       rtol=1e-11, atol=1e-13)
        want = np.array([getattr(ref, k)[-1] for k in ("x", "y", "yaw", "V_F", "V_S",
                                                        "yaw_rate")])
        got = tr.final_state[:, i]
        err = np.max(np.abs(got - want) / np.maximum(np.abs(want), 1.0))
        assert err < 1e-6, (i, err)
