"""Steady states (MODEL.md section 3): direct solve against the paper's simulation method."""

import numpy as np
import pytest

import skidsteer as ss
from skidsteer.base.grid import paper_axis
from skidsteer.solve.steady import SolverError, solve_steady_state
from skidsteer.solve.equations import steady_residual
from skidsteer.solve.by_simulation import steady_state_by_simulation


@pytest.fixture(scope="module")
def paper_grid():
    V1, V2 = np.meshgrid(paper_axis(), paper_axis(), indexing="ij")
    return V1, V2


@pytest.fixture(scope="module")
def solved(paper_grid):
    return solve_steady_state("utar", *paper_grid)


def test_direct_solve_converges_on_paper_grid(solved, paper_grid):
    assert solved.success and solved.status == 0
    assert solved.residual.max() <= 1e-12
    # the residual of eq. 3.1, recomputed, is tiny in newtons
    R = steady_residual(ss.Robot.preset("utar").chassis(), solved.V_F, solved.V_S,
                        solved.yaw_rate, *paper_grid)
    assert max(np.abs(r).max() for r in R) < 1e-8


def test_equal_side_speeds_give_straight_motion(solved, paper_grid):
    diag = np.isclose(paper_grid[0], paper_grid[1])
    # v1 = v2: zero yaw rate and zero lateral speed, V_F = v1 (no slip, MODEL.md sec. 2)
    assert np.abs(solved.yaw_rate[diag]).max() < 1e-12
    assert np.abs(solved.V_S[diag]).max() < 1e-12
    assert solved.V_F[diag] == pytest.approx(paper_grid[0][diag], abs=1e-12)


def test_mirror_symmetry(solved):
    # swapping v1 and v2 mirrors the robot about its x axis: V_F kept, V_S and phi' negated
    assert solved.V_F.T == pytest.approx(solved.V_F, abs=1e-12)
    assert solved.V_S.T == pytest.approx(-solved.V_S, abs=1e-12)
    assert solved.yaw_rate.T == pytest.approx(-solved.yaw_rate, abs=1e-12)


def test_paper_table_1_values(solved):
    # The paper's Table 1 (f3 on the -0.5..0.5 grid, two decimals): the spin-in-place
    # corner f3(v1=-0.5, v2=0.5) = 1.24 rad/s and the point (v1=0.5, v2=0) = -0.61 rad/s.
    assert round(float(solved.yaw_rate[0, 10]), 2) == 1.24
    assert round(float(solved.yaw_rate[10, 5]), 2) == -0.61


def test_simulated_steady_state_agrees_with_direct(solved, paper_grid):
    sim = steady_state_by_simulation("utar", *paper_grid)
    assert sim.success
    for k in ("V_F", "V_S", "yaw_rate"):
        assert np.abs(getattr(sim, k) - getattr(solved, k)).max() < 1e-6
    # the paper: the robot settles "in under a second"
    assert np.nanmax(sim.settling_time) < 1.0


def test_solve_ivp_method_agrees(solved):
    pts = [(0, 10), (10, 5), (3, 7)]
    v1 = np.array([paper_axis()[i] for i, _ in pts])
    v2 = np.array([paper_axis()[j] for _, j in pts])
    sim = steady_state_by_simulation("utar", v1, v2, method="solve_ivp")
    assert sim.success
    ref = np.array([solved.yaw_rate[i, j] for i, j in pts])
    assert np.abs(sim.yaw_rate - ref).max() < 1e-6


def test_fleet_broadcasts_against_inputs(utar):
    fleet = ss.Chassis.stack([utar.chassis(), utar.replace(friction=0.3).chassis()])
    st = solve_steady_state(fleet, np.array([-0.2, -0.2]), np.array([0.2, 0.2]))
    one = solve_steady_state(utar.replace(friction=0.3), -0.2, 0.2)
    assert st.success and st.yaw_rate[1] == pytest.approx(float(one.yaw_rate), abs=1e-12)


def test_unconverged_points_are_reported_not_hidden(monkeypatch):
    # one Newton iteration cannot reach 1e-12 on a saturated point, and with the fallbacks
    # disabled the solver must say so: flag, NaN values, a message, an error on check()
    import skidsteer.solve.steady as steady

    def no_fallback(ch, v1, v2, fscale, mscale, crit, max_iter):
        k = v1.shape[0]
        return (np.full((k, 3), np.nan), np.full(k, np.inf), np.zeros(k, int),
                np.zeros(k, bool))

    monkeypatch.setattr(steady, "_fallback", no_fallback)
    st = solve_steady_state("utar", [-0.3, 0.2], [0.4, 0.2], max_iter=1, backend="numpy")
    # (0.2, 0.2) drives straight: the load-weighted start is exact, so it converges
    assert st.converged.tolist() == [False, True] and st.status == 1
    assert np.isnan(st.yaw_rate[0]) and "did not converge at 1 of 2" in st.message
    with pytest.raises(SolverError, match="did not converge"):
        st.check()


def test_simulation_converges_as_step_shrinks():
    # RK4 from rest at (0.12, 0): the state at t = 0.2 s converges as dt shrinks
    out = []
    for dt in (4e-4, 2e-4, 1e-4, 5e-5):
        tr = ss.simulate_batch("utar", (0.12, 0.0), 0.2, dt=dt, sample_dt=0.2, method="rk4")
        out.append(np.array([tr.V_F[-1], tr.V_S[-1], tr.yaw_rate[-1]]))
    errs = [np.abs(out[k] - out[-1]).max() for k in range(3)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[1] < 1e-7


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_residual_is_scaled_by_weight_and_weight_times_radius(utar, backend):
    # SteadyState.residual's docstring: the max-norm of eq. 3.1 with the forces scaled by
    # M g and the moment by M g L, L the RMS contact-point radius. A start already inside a
    # loose tolerance is returned as it is, so the residual reported is the one at the start
    # (recomputed here from eq. 2.7's sums in model.dynamics, not from the solver's module).
    if backend == "numba":
        pytest.importorskip("numba")
    from skidsteer.model.dynamics import generalized_forces

    ch = utar.chassis()
    st = solve_steady_state(utar, -0.12, 0.12)
    vf, vs, r = float(st.V_F), float(st.V_S), float(st.yaw_rate) + 2e-3   # off in yaw rate
    fx, fy, mz = generalized_forces(ch, vf, vs, r, -0.12, 0.12)
    weight = float(ch.load.sum())                                    # M g, N
    radius = float(np.sqrt(np.mean(ch.x ** 2 + ch.y ** 2)))          # L, m
    force_part = max(abs(fx + ch.mass * r * vs), abs(fy - ch.mass * r * vf)) / weight
    moment_part = abs(mz) / (weight * radius)
    assert moment_part > 2.5 * force_part          # the moment decides the residual here
    off = solve_steady_state(utar, -0.12, 0.12, tol=1e-2, guess=(vf, vs, r), backend=backend)
    assert bool(off.converged) and int(off.iterations) == 0
    assert float(off.yaw_rate) == r
    assert float(off.residual) == pytest.approx(max(force_part, moment_part), rel=1e-9)
