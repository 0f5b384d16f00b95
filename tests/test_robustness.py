"""Numerical robustness: extreme robots, the whole speed range, and hour-long runs.

The sweep covers the corners of the parameter box of issue 5 (mass 1 and 5000 kg,
cog_position 0.05 and 0.95, friction 0.05 and 1.5, slip stiffness 1e2 and 1e6 N s/m) over
v1, v2 in -3..3 m/s. Every point must either converge (residual at most max(tol, rounding
floor), finite values) or be flagged (converged False, NaN values, a message). Since
steady_state.py gained its fallbacks (continuation in C, pseudo-transient continuation)
no point fails; before them 896 of 10 000 points of the 25 x 25 sweep failed (and 44 100
points of 100 random robots in the box, 21 x 21 speeds each, all converge too).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from skidsteer import Chassis, Robot, Schedule, simulate, simulate_batch
from skidsteer.solve.steady import solve_steady_state


def box_robot(mass, cog, friction, stiffness) -> Robot:
    """A robot of the given mass, sized like U.T.A.R. scaled by (mass/60)^(1/3).

    Track L = 0.5 m x scale, wheelbase 0.8 L; yaw inertia of a uniform plate L x 0.8 L,
    M (L^2 + (0.8 L)^2) / 12 (a closed form), so it scales with mass.
    """
    L = 0.5 * (mass / 60.0) ** (1 / 3)
    return Robot("box", mass=mass, yaw_inertia=mass * (L ** 2 + (0.8 * L) ** 2) / 12,
                 track=L, wheelbase=0.8 * L, cog_position=cog, friction=friction,
                 slip_stiffness=stiffness)


CORNERS = list(itertools.product([1.0, 5000.0], [0.05, 0.95], [0.05, 1.5], [1e2, 1e6]))
AXIS = np.linspace(-3.0, 3.0, 17)        # step 0.375 m/s


@pytest.mark.parametrize("mass,cog,friction,stiffness", CORNERS)
def test_extreme_robots_converge_or_flag(mass, cog, friction, stiffness):
    rob = box_robot(mass, cog, friction, stiffness)
    V1, V2 = np.meshgrid(AXIS, AXIS, indexing="ij")
    st = solve_steady_state(rob, V1, V2)
    crit = np.maximum(st.tol, st.residual_floor)
    ok = st.converged
    # converged points: finite and within the stated residual
    assert np.all(np.isfinite(st.V_F[ok]) & np.isfinite(st.V_S[ok])
                  & np.isfinite(st.yaw_rate[ok]))
    assert np.all(st.residual[ok] <= crit[ok])
    # flagged points: NaN, and counted in the message
    assert np.all(np.isnan(st.V_F[~ok]) & np.isnan(st.yaw_rate[~ok]))
    assert (st.message.startswith("converged at all") == st.success)
    # with the fallbacks every point of the box converges (measured: 0 failures)
    assert st.success, st.message
    # the centripetal force is carried by friction (eq. 3.1): M |r| |V| <= sum mu0 W_i
    weight = rob.mass * rob.gravity
    assert np.all(rob.mass * np.abs(st.yaw_rate) * st.speed <= friction * weight * (1 + 1e-9))
    # the COG never moves faster than the faster side (steady state of a dissipative model)
    assert np.all(st.speed <= np.maximum(np.abs(V1), np.abs(V2)) * (1 + 1e-9) + 1e-12)


def test_fleet_of_extreme_robots_matches_one_by_one():
    """A fleet (Chassis.stack) takes the same fallbacks per robot as single robots."""
    robots = [box_robot(*c) for c in CORNERS[::3]]
    fleet = Chassis.stack([r.chassis() for r in robots])
    v1 = np.array([-1.0, 2.25, 0.5, -3.0, 1.5, 0.0])[: len(robots)]
    v2 = np.array([1.25, -0.75, 3.0, -2.5, 1.5, 0.375])[: len(robots)]
    st = solve_steady_state(fleet, v1, v2)
    assert st.success
    for k, r in enumerate(robots):
        one = solve_steady_state(r, v1[k], v2[k])
        np.testing.assert_allclose([st.V_F[k], st.V_S[k], st.yaw_rate[k]],
                                   [one.V_F, one.V_S, one.yaw_rate], rtol=1e-7, atol=1e-9)


def _hour_schedule(period: float):
    """Six side-speed pairs (m/s), each held ``period`` s, repeated for one hour."""
    v1 = np.array([0.3, 0.5, -0.4, 0.12, -0.12, 0.0])
    v2 = np.array([0.3, -0.5, -0.1, 0.0, 0.12, 0.0])
    n = int(round(3600.0 / period))
    times = period * np.arange(n)
    return Schedule(times, np.resize(v1, n), np.resize(v2, n)), v1, v2


def _check_bounded(tr, v1, v2, track):
    vmax = float(np.max(np.maximum(np.abs(v1), np.abs(v2))))
    rmax = float(np.max(np.abs(v2 - v1))) / track       # differential drive, eq. 1.1
    assert tr.success, tr.message
    for a in (tr.x, tr.y, tr.yaw, tr.V_F, tr.V_S, tr.yaw_rate):
        assert np.all(np.isfinite(a))
    assert np.max(np.abs(tr.V_F)) <= 1.05 * vmax
    assert np.max(np.abs(tr.V_S)) <= 1.05 * vmax
    assert np.max(np.abs(tr.yaw_rate)) <= 1.05 * rmax
    # the COG cannot get farther than vmax * t from where it started
    dist = np.hypot(tr.x - tr.x[:1], tr.y - tr.y[:1])
    assert np.all(dist <= 1.05 * vmax * tr.t.reshape((-1,) + (1,) * (dist.ndim - 1)) + 1e-9)


def test_one_hour_adaptive_stays_bounded_and_steady(utar):
    """An hour of U.T.A.R. with the default batch integrator (rodas4, adaptive steps), and
    its first 12 minutes (every input twice) with scipy's LSODA at rtol 1e-9 (``simulate``),
    the reference integrator (an hour of it takes about 35 s of CPU)."""
    sched, v1, v2 = _hour_schedule(60.0)
    tr = simulate_batch(utar, sched, 3600.0, sample_dt=1.0)
    _check_bounded(tr, v1, v2, utar.track)
    # at the end of every 60 s segment the robot is at that input's steady state
    st = solve_steady_state(utar, v1, v2)
    ends = np.searchsorted(tr.t, sched.times[1:] - 1.0)
    k = np.arange(ends.size) % 6
    np.testing.assert_allclose(tr.yaw_rate[ends], st.yaw_rate[k], atol=1e-6)
    np.testing.assert_allclose(tr.speed[ends], st.speed[k], atol=1e-6)
    short = Schedule(sched.times[:12], sched.v1[:12], sched.v2[:12])
    ref = simulate(utar, short, 720.0, sample_dt=1.0)
    _check_bounded(ref, v1, v2, utar.track)
    np.testing.assert_allclose(ref.yaw_rate[ends[:11]], st.yaw_rate[k[:11]], atol=1e-6)
    # the two integrators' poses after 12 minutes (measured: 1.2e-7 m, 1.1e-8 rad apart)
    for a, b in ((tr.x, ref.x), (tr.y, ref.y), (tr.yaw, ref.yaw)):
        np.testing.assert_allclose(a[:721], b, atol=1e-5)


def test_one_hour_batch_rk4_stays_bounded_and_steady():
    # soft tyres keep the RK4 step long (default_step = 1/max_rate, 0.3 s for the 500 kg
    # robot); U.T.A.R. itself is covered by the adaptive test above
    robots = [box_robot(500.0, p, mu, 100.0) for p, mu in ((0.05, 0.05), (0.95, 1.5))]
    robots += [box_robot(m, p, mu, 100.0) for m, p, mu in ((500.0, 0.05, 1.5),
                                                            (5000.0, 0.95, 0.05))]
    fleet = Chassis.stack([r.chassis() for r in robots])
    sched, v1, v2 = _hour_schedule(60.0)
    sched = Schedule(sched.times, np.repeat(sched.v1[:, None], len(robots), 1),
                     np.repeat(sched.v2[:, None], len(robots), 1))
    tr = simulate_batch(fleet, sched, 3600.0, sample_dt=1.0, method="rk4")
    assert tr.V_F.shape == (3601, len(robots))
    _check_bounded(tr, v1, v2, min(r.track for r in robots))
    # the light robots settle within the 60 s segments: compare with the direct solver
    ends = np.searchsorted(tr.t, sched.times[1:] - 1.0)
    k = np.arange(ends.size) % 6
    for j in (0, 1):
        st = solve_steady_state(robots[j], v1, v2)
        np.testing.assert_allclose(tr.yaw_rate[ends, j], st.yaw_rate[k], atol=1e-5)
