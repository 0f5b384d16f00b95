"""Quasi-kinematic map (MODEL.md section 3): interpolation, bounds, files, kinematic use."""

import json

import numpy as np
import pytest

import skidsteer as ss
from skidsteer.base.errors import InputError
from skidsteer.kinematic.qkmap import SteadyStateMap
from helpers import reference_map_error, reference_twist


@pytest.fixture(scope="module")
def qk():
    return SteadyStateMap.build("utar", estimate_error=True)


def test_exact_at_grid_points(qk):
    st = ss.solve_steady_state("utar", 0.3, -0.2)
    assert qk.twist(0.3, -0.2)[2] == pytest.approx(float(st.yaw_rate), abs=1e-12)


def test_twist_is_bilinear_interpolation_of_the_nodes(qk, monkeypatch):
    # against scipy's RegularGridInterpolator on the same nodes (tests/helpers.py), on the
    # scalar path, the numpy array path and the compiled path (>= 4096 queries here: the
    # auto threshold is set to that, whatever the tuned default, so the path is reached)
    from skidsteer.solve import backend

    monkeypatch.setitem(backend.AUTO_MIN, "queries", 4096)
    rng = np.random.default_rng(4)
    for n in (1, 200, 5000):
        v1, v2 = rng.uniform(-0.5, 0.5, (2, n))
        got = qk.twist(float(v1[0]), float(v2[0])) if n == 1 else qk.twist(v1, v2)
        want = reference_twist(qk, v1, v2)
        for g, w in zip(got, want):
            np.testing.assert_allclose(np.ravel(g), w, rtol=0, atol=1e-13)


def test_stated_error_is_measured_independently(qk):
    # interpolation_error against the same measure taken with an independent interpolator
    want = reference_map_error(qk, "utar")
    for name in ("V_F", "V_S", "yaw_rate"):
        assert qk.interpolation_error[name] == pytest.approx(want[name], rel=1e-9, abs=1e-15)
        assert want[name] > 1e-6                # the 0.1 m/s grid does interpolate


def test_between_points_within_stated_error(qk):
    rng = np.random.default_rng(3)
    v1, v2 = rng.uniform(-0.5, 0.5, (2, 200))
    st = ss.solve_steady_state("utar", v1, v2)
    got = qk.twist(v1, v2)
    bound = reference_map_error(qk, "utar")
    for name, g in zip(("V_F", "V_S", "yaw_rate"), got):
        # the stated error is the largest seen at cell centres and edge midpoints; a query
        # anywhere is within 1.5 x that (the bound measured without the map's own twist)
        assert np.abs(g - getattr(st, name)).max() <= 1.5 * bound[name] + 1e-12


def test_bounds_tolerance_is_relative_1e_9(qk, monkeypatch):
    # the grid is [-0.5, 0.5] m/s: a query a rounding error past the edge (1e-12) is the
    # edge, one 1e-6 m/s past it is outside, on every path (scalar, array, compiled: 5000
    # queries with the auto threshold set to 4096)
    from skidsteer.solve import backend

    monkeypatch.setitem(backend.AUTO_MIN, "queries", 4096)
    edge = 0.5
    for q in (edge + 1e-12, -edge - 1e-12):
        assert qk.twist(q, 0.0)[2] == pytest.approx(qk.twist(np.sign(q) * edge, 0.0)[2])
    msg = ("v1: is outside the map's grid [-0.5, 0.5] m/s (use bounds='clip' to hold the "
           "edge value)")
    for q in (edge + 1e-6, -edge - 1e-6):
        with pytest.raises(InputError) as e:
            qk.twist(q, 0.0)
        assert str(e.value).startswith(msg)
        for n in (3, 5000):
            with pytest.raises(InputError) as e:
                qk.twist(np.full(n, q), np.zeros(n))
            assert str(e.value).startswith(msg)
    # the array paths accept the rounding error too
    for n in (3, 5000):
        inside = np.full(n, edge + 1e-12)
        assert np.all(np.isfinite(qk.twist(inside, np.zeros(n))[2]))


def test_save_load_round_trip(qk, tmp_path):
    for name in ("m.json", "m.csv"):
        qk.save(tmp_path / name)
        back = SteadyStateMap.load(tmp_path / name, robot="utar")
        assert back.yaw_rate == pytest.approx(qk.yaw_rate, abs=1e-11)
        assert back.v1 == pytest.approx(qk.v1)
    back = SteadyStateMap.load(tmp_path / "m.json")
    assert back.robot == qk.robot   # the JSON form carries the robot parameters
    data = json.loads((tmp_path / "m.json").read_text())
    assert data["units"]["yaw_rate"] == "rad/s"


def test_used_as_kinematic_model_matches_dynamic_at_steady_state(qk):
    # after the transient (< 1 s) the dynamic model turns at the map's yaw rate
    # ((0.2, 0) is a grid node, so the map holds the exact steady state there)
    dyn = ss.simulate("utar", (0.2, 0.0), 5.0)
    kin = qk.simulate((0.2, 0.0), 5.0)
    assert kin.yaw_rate[-1] == pytest.approx(dyn.yaw_rate[-1], abs=1e-6)
    # heading lags by the transient only: a few hundredths of a radian
    assert abs(kin.yaw[-1] - dyn.yaw[-1]) < 0.02


def test_table_layout(qk):
    lines = qk.table().splitlines()
    # paper's Table 1 layout: rows v1 from +0.5 down, columns v2 from -0.5 up
    assert lines[0].split()[1:] == [f"{v:.2f}" for v in np.linspace(-0.5, 0.5, 11)]
    assert lines[1].split()[0] == "0.50" and lines[-1].split()[0] == "-0.50"
    assert lines[-1].split()[-1] == "1.24"


def test_malformed_map_files(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text("{not json")
    with pytest.raises(InputError, match="not valid JSON"):
        SteadyStateMap.load(p)
    q = tmp_path / "bad.csv"
    q.write_text("v1,v2,V_F\n0,0,0\n")
    with pytest.raises(InputError, match="needs the columns"):
        SteadyStateMap.load(q)
