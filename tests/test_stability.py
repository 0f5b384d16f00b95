"""Issue 11, class 9: every steady state carries its local stability, and an unstable root
of eq. 3.1 is never returned unmarked.

Reference values are independent of skidsteer.solve.stability: the eigenvalues come from a
central-difference Jacobian of model.dynamics.body_accelerations (MODEL.md eq. 2.7), and
the state reached from rest from an explicit RK4 simulation (simulate_batch).
"""

from __future__ import annotations

import importlib.util
import itertools

import numpy as np
import pytest

from skidsteer import Robot, simulate_batch
from skidsteer.model.dynamics import body_accelerations
from skidsteer.solve.steady import solve_steady_state

# a heavy robot on soft tyres (issue 11: about 4000 kg, C about 260 N s/m, p 0.73,
# mu0 0.33), whose direct roots near 1 m/s include unstable ones
HEAVY = Robot("heavy soft", mass=4000.0, yaw_inertia=85.5, track=0.3643, wheelbase=0.28,
              cog_position=0.73, friction=0.33, slip_stiffness=260.0)


def fd_growth(chassis, V_F, V_S, r, v1, v2, h=1e-7):
    """Largest real part of the eigenvalues of eq. 2.7's Jacobian, by central differences
    (1/s): independent of the solver's analytic Jacobian."""
    q = np.stack([V_F, V_S, r], -1)
    cols = []
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        up = body_accelerations(chassis, *(q + e).T, v1, v2)
        dn = body_accelerations(chassis, *(q - e).T, v1, v2)
        cols.append(np.stack([(u - d) / (2 * h) for u, d in zip(up, dn)], -1))
    A = np.stack(cols, -1)
    return np.linalg.eigvals(A).real.max(-1)


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_unstable_root_replaced_by_the_state_from_rest(backend):
    # both paths (the compiled kernel's fast path too) attach the stability
    if backend == "numba" and importlib.util.find_spec("numba") is None:
        pytest.skip("numba not installed")
    rng = np.random.default_rng(2)                      # seeded speeds near 1 m/s
    v1, v2 = rng.uniform(0.5, 1.5, (2, 40))
    st = solve_steady_state(HEAVY, v1, v2, backend=backend)
    assert st.success and st.stable is not None and st.stable.all()
    assert st.unstable_repaired >= 5             # measured 18 of 40
    assert "replaced by the stable state" in st.message
    # the state the robot reaches from rest: RK4 for 400 s (the slowest mode decays at
    # 0.01 1/s here)
    tr = simulate_batch(HEAVY, (v1, v2), 400.0, sample_dt=1.0, method="rk4")
    np.testing.assert_allclose(st.yaw_rate, tr.yaw_rate[-1], atol=1e-6)
    np.testing.assert_allclose(st.V_F, tr.V_F[-1], atol=1e-6)
    assert np.all(fd_growth(HEAVY.chassis(), st.V_F, st.V_S, st.yaw_rate, v1, v2) < 1e-6)


def test_symmetric_unstable_point_is_marked(tmp_path, run_cli):
    # v1 = v2: from rest the model drives straight (the mirror symmetry keeps phi' = 0),
    # a state that grows away under any disturbance: returned, but marked unstable
    st = solve_steady_state(HEAVY, 1.0, 1.0)
    assert st.converged and st.yaw_rate == 0.0 and not bool(st.stable)
    assert fd_growth(HEAVY.chassis(), st.V_F, st.V_S, st.yaw_rate, 1.0, 1.0) > 0.1
    assert "unstable (stable=False" in st.message
    # ... in the map's CSV and JSON too, and the CLI says so in one warning line
    (tmp_path / "h.toml").write_text(HEAVY.to_toml())
    status, out, err = run_cli("map", "--robot", tmp_path / "h.toml", "--v1", "0.9:1.1:0.1",
                               "--v2", "0.9:1.1:0.1", "--format", "csv")
    rows = [r.split(",") for r in out.splitlines()]
    assert rows[0][-1] == "stable"
    assert {(r[0], r[1]): r[-1] for r in rows[1:]}[("1", "1")] == "0"
    assert status == 0 and len(err.splitlines()) == 1 and "marked stable=0" in err
    from skidsteer.kinematic.qkmap import SteadyStateMap

    m = SteadyStateMap.build(HEAVY, [0.9, 1.0, 1.1], [0.9, 1.0, 1.1])
    m.save(tmp_path / "m.json")
    import json

    d = json.loads((tmp_path / "m.json").read_text())
    assert d["stable"][1][1] is False and d["residual"][1][1] <= 1e-12
    assert "interpolation_error" not in d                      # not estimated
    back = SteadyStateMap.load(tmp_path / "m.json")
    assert not back.stable[1, 1] and back.n_unstable == m.n_unstable >= 1


def box_robot(mass, cog, friction, stiffness) -> Robot:
    """The robustness box of doc/guarantees.md (test_robustness.box_robot)."""
    L = 0.5 * (mass / 60.0) ** (1 / 3)
    return Robot("box", mass=mass, yaw_inertia=mass * (L ** 2 + (0.8 * L) ** 2) / 12,
                 track=L, wheelbase=0.8 * L, cog_position=cog, friction=friction,
                 slip_stiffness=stiffness)


CORNERS = list(itertools.product([1.0, 5000.0], [0.05, 0.95], [0.05, 1.5], [1e2, 1e6]))
AXIS = np.linspace(-3.0, 3.0, 13)


@pytest.mark.slow
def test_sweep_no_unstable_state_unmarked():
    """Over the robustness box: every direct steady state is checked against the
    independent finite-difference eigenvalues; none is unstable and unmarked. Where an
    RK4 simulation from rest is cheap (M/(4C) >= 0.1 s: the 5000 kg, C = 100 N s/m
    corners, where the unstable roots are) the returned stable state is the one reached
    from rest. Measured: 2704 points, 16 unstable roots repaired, 24 marked (v1 = v2
    exactly, see test_symmetric_unstable_point_is_marked), 0 unmarked; 276 settled points
    compared with RK4, 0 mismatched."""
    counts = dict(points=0, repaired=0, marked=0, unmarked=0, compared=0, mismatched=0)
    V1, V2 = (a.ravel() for a in np.meshgrid(AXIS, AXIS, indexing="ij"))
    for mass, cog, fr, c in CORNERS:
        rob = box_robot(mass, cog, fr, c)
        st = solve_steady_state(rob, V1, V2)
        assert st.success
        g = fd_growth(rob.chassis(), st.V_F, st.V_S, st.yaw_rate, V1, V2)
        rate = np.abs(g).max()
        truly_unstable = g > 1e-6 * max(rate, 1.0)
        counts["points"] += V1.size
        counts["repaired"] += st.unstable_repaired
        counts["marked"] += int(np.count_nonzero(~st.stable))
        counts["unmarked"] += int(np.count_nonzero(truly_unstable & st.stable))
        if mass / (4 * c) >= 0.1:        # RK4 affordable: the heavy, soft corners
            tr = simulate_batch(rob, (V1, V2), 200.0, sample_dt=1.0, method="rk4")
            settled = np.abs(tr.yaw_rate[-1] - tr.yaw_rate[-2]) < 1e-9
            ok = st.stable & settled
            counts["compared"] += int(ok.sum())
            counts["mismatched"] += int(np.count_nonzero(
                np.abs(st.yaw_rate[ok] - tr.yaw_rate[-1][ok]) > 1e-5))
    print(counts)
    assert counts["unmarked"] == 0, counts
    assert counts["mismatched"] == 0, counts
    assert counts["compared"] > 200


def test_routh_hurwitz_matches_eigenvalues_on_random_matrices():
    # reference: numpy's eigenvalues of the same matrices (stable: largest real part below
    # 1e-9 of the spectral radius, the margin of skidsteer.solve._arith), on seeded
    # random 3x3 Jacobians with a spread of scales, and matrices with an exact zero
    # eigenvalue (a mode that neither grows nor decays: stable within the margin)
    from skidsteer.solve._arith import hurwitz_stable

    rng = np.random.default_rng(23)
    J = rng.normal(size=(20000, 3, 3)) * 10.0 ** rng.uniform(-3, 3, (20000, 1, 1))
    m, jz = 50.0, 5.0
    A = J / np.array([m, m, jz])[:, None]
    lam = np.linalg.eigvals(A)
    ref = lam.real.max(-1) < 1e-9 * np.abs(lam).max(-1)
    far = np.abs(lam.real.max(-1)) > 1e-6 * np.abs(lam).max(-1)   # not at the boundary
    got = hurwitz_stable(*(J[:, i, j] for i in range(3) for j in range(3)), m, jz)
    np.testing.assert_array_equal(got[far], ref[far])
    assert 0.05 < ref.mean() < 0.5                       # both outcomes are exercised
    zero = np.diag([-1.0, -2.0, 0.0]) * np.array([m, m, jz])[:, None]
    assert hurwitz_stable(*zero.ravel().tolist(), m, jz)
    grow = np.diag([-1.0, -2.0, 1e-3]) * np.array([m, m, jz])[:, None]
    assert not hurwitz_stable(*grow.ravel().tolist(), m, jz)
    assert not hurwitz_stable(*([np.nan] + [0.0] * 8), m, jz)


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_stability_flags_match_finite_difference_eigenvalues(backend):
    # the flags of both paths (the engine's Routh-Hurwitz test at each root, numpy's on
    # the analytic Jacobian) against the eigenvalues of a central-difference Jacobian of
    # eq. 2.7 (fd_growth), at the direct roots (repair off) of the heavy robot near 1 m/s
    if backend == "numba" and importlib.util.find_spec("numba") is None:
        pytest.skip("numba not installed")
    from skidsteer.solve.stability import attach_stability, is_stable

    rng = np.random.default_rng(5)
    v1, v2 = rng.uniform(0.5, 1.5, (2, 60))
    ch = HEAVY.chassis()
    st = solve_steady_state(HEAVY, v1, v2, backend=backend)
    flags = is_stable(ch, st.V_F, st.V_S, st.yaw_rate, v1, v2)
    g = fd_growth(ch, st.V_F, st.V_S, st.yaw_rate, v1, v2)
    clear = np.abs(g) > 1e-4                             # away from the boundary
    np.testing.assert_array_equal(flags[clear], (g < 0)[clear])
    assert np.array_equal(st.stable, flags)
    with_growth = attach_stability(ch, st, repair=False, growth=True)
    np.testing.assert_allclose(with_growth.growth_rate, g, atol=1e-5)
