"""kinematic/qkmap.py on every query path against an independent interpolator (issue 24).

The reference is scipy's ``RegularGridInterpolator`` on the map's own nodes
(tests/helpers.py ``reference_twist``: MODEL.md section 3 interpolates bilinearly between
the grid's steady states). Each test builds its own small map from arrays (no module-scoped
fixture: a mutant of the code that builds or caches a map is then run with every test that
uses it). The grid is deliberately lopsided (different sizes, steps and ranges on the two
axes) so that a mix-up of the axes shows. Paths: Python floats (the cached fast path and
the scalar path), small arrays (numpy) and the compiled kernel (forced with a low
``AUTO_MIN``).
"""

import json

import numpy as np
import pytest

from helpers import reference_twist
from skidsteer.base.errors import InputError, SolverError
from skidsteer.kinematic.qkmap import SteadyStateMap

V1 = np.round(np.linspace(-0.3, 0.6, 10), 12)        # step 0.1, 10 nodes
V2 = np.round(np.linspace(-0.4, 0.4, 5), 12)         # step 0.2, 5 nodes


def values(seed=41):
    """Smooth, distinct node values of the three quantities (m/s, m/s, rad/s)."""
    A, B = np.meshgrid(V1, V2, indexing="ij")
    rng = np.random.default_rng(seed)
    return (0.5 * (A + B) + 0.01 * rng.normal(size=A.shape),
            0.02 * A * B + 0.001 * rng.normal(size=A.shape),
            (B - A) / 0.8 + 0.05 * rng.normal(size=A.shape))


def lopsided(converged=None, **kw):
    f, s, r = values()
    conv = np.ones(f.shape, bool) if converged is None else converged
    return SteadyStateMap(V1, V2, f, s, r, conv, **kw)


def queries(n, seed=42):
    rng = np.random.default_rng(seed)
    return rng.uniform(V1[0], V1[-1], n), rng.uniform(V2[0], V2[-1], n)


@pytest.fixture
def kernel(monkeypatch):
    """Send every array query to the compiled kernel (the auto threshold set to 1)."""
    pytest.importorskip("numba")
    from skidsteer.solve import backend

    monkeypatch.setitem(backend.AUTO_MIN, "queries", 1)


def near_the_hole(v1, v2):
    """Queries in the four cells at holes()'s node (v1, v2) = (-0.1, 0.2) m/s."""
    return (v1 >= -0.2) & (v1 <= 0.0) & (v2 >= 0.0) & (v2 <= 0.4)


@pytest.mark.parametrize("kind", ["full", "holes"])
def test_scalar_paths_are_bilinear(kind):
    # floats: the fast path (built on first use, then cached; a map with a hole has its
    # own); ints and bounds="clip": the checked scalar path; against the independent
    # interpolator, away from the hole's cells
    m = lopsided() if kind == "full" else holes()
    v1, v2 = queries(80)
    keep = ~near_the_hole(v1, v2) if kind == "holes" else np.ones(80, bool)
    v1, v2 = v1[keep][:60], v2[keep][:60]
    want = reference_twist(m, v1, v2)
    for k in range(60):
        for got in (m.twist(float(v1[k]), float(v2[k])),
                    m.twist(float(v1[k]), float(v2[k])),                 # cached
                    m.twist(float(v1[k]), float(v2[k]), bounds="clip"),
                    m(float(v1[k]), float(v2[k]))):
            assert len(got) == 3
            for g, w in zip(got, want):
                assert g == pytest.approx(w[k], abs=1e-13)
    # nodes and the far edges of both axes are exact
    f, s, r = values()
    for i, j in ((0, 0), (9, 4), (9, 0), (0, 4), (5, 1), (8, 3)):
        got = m.twist(float(V1[i]), float(V2[j]))
        assert got == pytest.approx((f[i, j], s[i, j], r[i, j]), abs=1e-14)
    assert m.twist(0, 0) == pytest.approx(m.twist(0.0, 0.0), abs=1e-15)   # ints


def test_array_paths_are_bilinear(kernel):
    m = lopsided()
    v1, v2 = queries(500)
    want = reference_twist(m, v1, v2)
    got = m.twist(v1, v2)
    for g, w in zip(got, want):
        assert g.shape == (500,)
        np.testing.assert_allclose(g, w, rtol=0, atol=1e-13)
    # a (20, 25) batch keeps its shape
    got = m.twist(v1.reshape(20, 25), v2.reshape(20, 25))
    for g, w in zip(got, want):
        assert g.shape == (20, 25)
        np.testing.assert_allclose(g.ravel(), w, rtol=0, atol=1e-13)


def test_numpy_array_path_is_bilinear():
    m = lopsided()
    v1, v2 = queries(300, seed=43)
    want = reference_twist(m, v1, v2)
    for g, w in zip(m.twist(v1, v2), want):
        np.testing.assert_allclose(g, w, rtol=0, atol=1e-13)
    f, s, r = values()
    A, B = np.meshgrid(V1, V2, indexing="ij")
    got = m.twist(A, B)                                  # every node, both edges
    for g, w in zip(got, (f, s, r)):
        np.testing.assert_allclose(g, w, rtol=0, atol=1e-14)


@pytest.mark.parametrize("path", ["scalar", "numpy", "kernel"])
def test_clip_holds_the_edge_value(path, request):
    if path == "kernel":
        request.getfixturevalue("kernel")
    m = lopsided()
    q1 = np.array([-0.9, 0.7, 0.1, 2.0, -0.31])
    q2 = np.array([0.0, -0.5, 0.9, 3.0, 0.1])
    want = reference_twist(m, np.clip(q1, -0.3, 0.6), np.clip(q2, -0.4, 0.4))
    if path == "scalar":
        got = [m.twist(float(a), float(b), bounds="clip") for a, b in zip(q1, q2)]
        got = tuple(np.array(g) for g in zip(*got))
    else:
        got = m.twist(q1, q2, bounds="clip")
    for g, w in zip(got, want):
        np.testing.assert_allclose(g, w, rtol=0, atol=1e-13)


@pytest.mark.parametrize("path", ["float", "float-holes", "scalar", "numpy", "kernel"])
def test_outside_is_refused_on_each_axis(path, request):
    if path == "kernel":
        request.getfixturevalue("kernel")
    m = holes() if path == "float-holes" else lopsided()
    path = path.split("-")[0]
    cases = [((0.61, 0.0), "v1: is outside the map's grid [-0.3, 0.6] m/s (use bounds='clip' "
              "to hold the edge value) (got 0.61)"),
             ((-0.31, 0.0), "v1: is outside the map's grid [-0.3, 0.6] m/s (use "
              "bounds='clip' to hold the edge value) (got -0.31)"),
             ((0.0, 0.41), "v2: is outside the map's grid [-0.4, 0.4] m/s (use bounds='clip' "
              "to hold the edge value) (got 0.41)"),
             ((0.0, -0.41), "v2: is outside the map's grid [-0.4, 0.4] m/s (use "
              "bounds='clip' to hold the edge value) (got -0.41)")]
    for (a, b), text in cases:
        with pytest.raises(InputError) as e:
            if path == "float":
                m.twist(a, b)
            elif path == "scalar":
                m._twist_scalar(a, b, "error", True)
            else:
                m.twist(np.array([0.0, a]), np.array([0.0, b]))
        assert str(e.value) == text
    # a rounding error past an edge (relative 1e-9 of the larger bound) is on the grid
    for a, b in ((0.6 + 5e-10, 0.0), (-0.3 - 5e-10, 0.4 + 3e-10)):
        if path in ("float", "scalar"):
            got = m.twist(a, b) if path == "float" else m._twist_scalar(a, b, "error", True)
        else:
            got = tuple(g[0] for g in m.twist(np.array([a]), np.array([b])))
        want = reference_twist(m, min(max(a, -0.3), 0.6), min(max(b, -0.4), 0.4))
        for g, w in zip(got, want):
            assert float(g) == pytest.approx(float(w[0]), abs=1e-9)
    for bad, field in ((float("nan"), "v1"), (float("inf"), "v1")):
        with pytest.raises(InputError) as e:
            if path in ("float", "scalar"):
                m.twist(bad, 0.0, bounds="clip")
            else:
                m.twist(np.array([0.0, bad]), np.zeros(2), bounds="clip")
        assert str(e.value).startswith(f"{field}: must be finite")


def holes():
    conv = np.ones((10, 5), bool)
    conv[2, 3] = False                         # node (v1, v2) = (-0.1, 0.2)
    return lopsided(converged=conv)


@pytest.mark.parametrize("path", ["float", "scalar", "numpy", "kernel"])
def test_a_hole_is_nan_or_an_error(path, request):
    if path == "kernel":
        request.getfixturevalue("kernel")
    m = holes()
    near = [(-0.15, 0.1), (-0.05, 0.3), (-0.1, 0.2), (-0.15, 0.3), (-0.05, 0.1)]   # 4 cells
    far = [(0.3, -0.3), (0.55, 0.35), (-0.25, -0.1)]
    want_far = reference_twist(m, *np.array(far).T)
    if path in ("float", "scalar"):
        def one(a, b, strict):
            if path == "float":
                return m.twist(a, b, strict=strict)
            return m._twist_scalar(a, b, "error", strict)
        for a, b in near:
            got = one(a, b, False)
            assert all(np.isnan(g) for g in got)
            with pytest.raises(SolverError) as e:
                one(a, b, True)
            assert str(e.value) == (f"the map has no converged steady state next to "
                                    f"v1={a:.4g}, v2={b:.4g} m/s")
        for k, (a, b) in enumerate(far):
            for g, w in zip(one(a, b, True), want_far):
                assert g == pytest.approx(w[k], abs=1e-13)
        return
    q1, q2 = np.array([a for a, _ in far + near]), np.array([b for _, b in far + near])
    got = m.twist(q1, q2, strict=False)
    for g, w in zip(got, want_far):
        np.testing.assert_allclose(g[:3], w, rtol=0, atol=1e-13)
        assert np.all(np.isnan(g[3:]))
    with pytest.raises(SolverError) as e:
        m.twist(q1, q2)
    assert str(e.value) == ("the map has no converged steady state next to v1=-0.15, "
                            "v2=0.1 m/s")


def test_summary_counts_holes_and_unstable_points():
    m = lopsided()
    assert m.success and m.n_unstable == 0
    assert m.message == "converged at all 50 grid points"
    stable = np.ones((10, 5), bool)
    stable[4, 1] = stable[7, 0] = False
    conv = np.ones((10, 5), bool)
    conv[2, 3] = conv[7, 0] = False
    u = lopsided(converged=conv, stable=stable)
    assert not u.success and u.n_unstable == 1
    assert u.message == ("steady state did not converge at 2 of 50 grid points (first at "
                         "v1=-0.1, v2=0.2 m/s); they are marked converged=0 and left empty; "
                         "1 grid points are unstable states (first at v1=0.1, v2=-0.2 m/s), "
                         "marked stable=0")
    s = lopsided(stable=stable)
    assert s.message == ("converged at all 50 grid points; 2 grid points are unstable "
                         "states (first at v1=0.1, v2=-0.2 m/s), marked stable=0")


def test_render_table_csv_and_json():
    m = lopsided()
    text = m.render()
    assert text.splitlines()[0] == "yaw_rate [rad/s] of map, rows v1 [m/s], columns v2 [m/s]"
    assert text.splitlines()[1:] == m.table().splitlines()
    assert m.render("table", "V_S").splitlines()[0] == ("V_S [m/s] of map, rows v1 [m/s], "
                                                        "columns v2 [m/s]")
    rows = m.table("V_F", decimals=3).splitlines()
    # paper's Table 1 layout: v1 from the top (largest) down, v2 from the left up
    assert rows[0].split() == ["v1\\v2"] + [f"{v:.3f}" for v in V2]
    assert rows[1].split()[0] == "0.600" and rows[-1].split()[0] == "-0.300"
    f, _, _ = values()
    assert rows[-1].split()[1:] == [f"{x:.3f}" for x in f[0]]
    assert m.render("csv") == m.to_csv_text()
    doc = json.loads(m.render("json"))
    assert doc == m.to_dict()
    assert np.allclose(np.array(doc["yaw_rate"], dtype=float), values()[2], atol=0)
    assert m.rows()[0][:5] == pytest.approx((-0.3, -0.4, f[0, 0], values()[1][0, 0],
                                             values()[2][0, 0]))
    with pytest.raises(InputError) as e:
        m.grid("speed")
    assert str(e.value) == "quantity: must be one of V_F, V_S, yaw_rate (got 'speed')"
    np.testing.assert_array_equal(m.grid("V_S"), values()[1])


def test_render_names_the_robot():
    m = SteadyStateMap.build("utar", V1, V2)
    assert m.render().splitlines()[0] == ("yaw_rate [rad/s] of U.T.A.R., rows v1 [m/s], "
                                          "columns v2 [m/s]")


def test_arrays_are_read_only_copies():
    f, s, r = values()
    m = SteadyStateMap(V1, V2, f, s, r, np.ones((10, 5), bool), residual=np.zeros((10, 5)),
                       stable=np.ones((10, 5), int))
    f[0, 0] = 99.0                               # the caller's array, changed afterwards
    assert m.V_F[0, 0] != 99.0
    for name in ("V_F", "V_S", "yaw_rate", "converged", "residual", "stable"):
        assert not getattr(m, name).flags.writeable
    assert m.converged.dtype == bool and m.stable.dtype == bool
    assert m.residual.dtype == float
    with pytest.raises(InputError) as e:
        SteadyStateMap(V1, V2, f, s, r, np.ones((10, 5), bool), stable=np.ones((5, 10), bool))
    assert str(e.value) == "stable: must have shape (len(v1), len(v2)) = (10, 5) (got (5, 10))"
    # NaN is allowed where the point did not converge
    conv = np.ones((10, 5), bool)
    conv[1, 1] = False
    f2 = f.copy()
    f2[1, 1] = np.nan
    assert not SteadyStateMap(V1, V2, f2, s, r, conv).success


def test_build_matches_the_steady_solver_and_its_stability():
    import skidsteer as ss

    m = SteadyStateMap.build("utar", V1, V2)
    A, B = np.meshgrid(V1, V2, indexing="ij")
    st = ss.solve_steady_state("utar", A, B)
    for name in ("V_F", "V_S", "yaw_rate"):
        np.testing.assert_allclose(getattr(m, name), getattr(st, name), rtol=0, atol=1e-14)
    assert m.success and m.method == "solve" and m.robot.name == "U.T.A.R."
    assert m.stable is not None and m.stable.all() and m.residual.max() <= 1e-9
    assert m.interpolation_error == {}
    assert not m.V_F.flags.writeable
    e = SteadyStateMap.build("utar", V1, V2, estimate_error=True).interpolation_error
    assert set(e) == {"V_F", "V_S", "yaw_rate"} and all(v > 0 for v in e.values())


def test_measure_error_against_the_direct_solver():
    # the largest |interpolated - direct| over nodes, cell centres and edge midpoints,
    # direct from the steady solver and interpolated by the independent interpolator
    from helpers import reference_map_error

    m = SteadyStateMap.build("utar", V1, V2)
    got = m.measure_error()
    want = reference_map_error(m, "utar")
    for name in ("V_F", "V_S", "yaw_rate"):
        assert got[name] == pytest.approx(want[name], rel=1e-9, abs=1e-15)
    assert m.measure_error("utar") == got


def test_simulate_uses_the_interpolated_twist_and_bounds():
    # constant inputs: the kinematic model turns at the interpolated yaw rate (section 3)
    m = lopsided()
    run = m.simulate((0.25, 0.1), 1.0, dt=0.01)
    want = reference_twist(m, 0.25, 0.1)
    assert run.yaw_rate[-1] == pytest.approx(float(want[2][0]), abs=1e-12)
    with pytest.raises(InputError):
        m.simulate((0.9, 0.1), 0.1)
    clipped = m.simulate((0.9, 0.1), 0.1, bounds="clip")
    assert clipped.yaw_rate[-1] == pytest.approx(float(reference_twist(m, 0.6, 0.1)[2][0]),
                                                 abs=1e-12)


def test_inverse_method_is_the_map_inverse():
    m = lopsided()
    inv = m.inverse(0.1, 0.05)
    assert inv.method == "map" and bool(inv.converged)
    got = reference_twist(m, float(inv.v1), float(inv.v2))
    assert float(got[0][0]) == pytest.approx(0.1, abs=1e-10)
    assert float(got[2][0]) == pytest.approx(0.05, abs=1e-10)


def test_load_gives_a_csv_map_its_robot(tmp_path):
    m = SteadyStateMap.build("utar", V1, V2)
    p = m.save(tmp_path / "m.csv")
    bare = SteadyStateMap.load(p)
    assert bare.robot is None
    withr = SteadyStateMap.load(p, robot="utar")
    assert withr.robot.name == "U.T.A.R."
    np.testing.assert_allclose(withr.yaw_rate, m.yaw_rate, atol=1e-12)
    j = SteadyStateMap.load(m.save(tmp_path / "m.json"), robot="husky")
    assert j.robot.name == "U.T.A.R."             # the JSON's own robot is kept


def test_one_point_axis():
    # a single v1 value: the map interpolates along v2 only
    f, s, r = (a[3:4] for a in values())
    m = SteadyStateMap(V1[3:4], V2, f, s, r, np.ones((1, 5), bool))
    want = np.interp(0.1, V2, r[0])
    assert m.twist(0.0, 0.1)[2] == pytest.approx(want, abs=1e-14)
    assert float(m.twist(np.array([0.0]), np.array([0.1]))[2][0]) == pytest.approx(want,
                                                                                   abs=1e-14)
    assert m.twist(0.0, 0.1, bounds="clip")[2] == pytest.approx(want, abs=1e-14)


def test_the_first_query_outside_is_named():
    # an array query: the value reported is the first one outside, not one on the edge
    m = lopsided()
    with pytest.raises(InputError) as e:
        m.twist(np.array([-0.3, 0.6, 0.7]), np.zeros(3))
    assert str(e.value).endswith("(got 0.7)")
    with pytest.raises(InputError) as e:
        m.twist(np.zeros(3), np.array([0.4, -0.4, -0.5]))
    assert str(e.value).endswith("(got -0.5)")


def test_two_point_axes_on_every_path(request):
    # a 2 x 2 map is one cell: bilinear between its four corners on every path
    f, s, r = (a[np.ix_([0, 9], [0, 4])] for a in values())
    m = SteadyStateMap(V1[[0, 9]], V2[[0, 4]], f, s, r, np.ones((2, 2), bool))
    q1, q2 = np.array([-0.3, 0.6, 0.15, 0.5]), np.array([-0.4, 0.4, 0.0, -0.3])
    want = reference_twist(m, q1, q2)
    got = m.twist(q1, q2)
    for g, w in zip(got, want):
        np.testing.assert_allclose(g, w, rtol=0, atol=1e-14)
    for k in range(4):
        for g, w in zip(m.twist(float(q1[k]), float(q2[k]), bounds="clip"), want):
            assert g == pytest.approx(w[k], abs=1e-14)
        for g, w in zip(m.twist(float(q1[k]), float(q2[k])), want):
            assert g == pytest.approx(w[k], abs=1e-14)


def test_measure_error_of_small_maps_and_holes():
    # a 2 x 2 map can be measured; a map with a hole is measured where it has a twist;
    # a map with no converged point has nothing to measure (NaN)
    two = SteadyStateMap.build("utar", [-0.5, 0.5], [-0.5, 0.5])
    e = two.measure_error()
    assert all(np.isfinite(v) and v > 0 for v in e.values())
    h = holes()
    got = h.measure_error("utar")
    assert all(np.isfinite(v) for v in got.values())
    f, s, r = values()
    none = SteadyStateMap(V1, V2, f, s, r, np.zeros((10, 5), bool))
    assert all(np.isnan(v) for v in none.measure_error("utar").values())


def test_call_and_inverse_pass_their_keywords():
    m = lopsided()
    assert m(0.9, 0.0, bounds="clip") == pytest.approx(m.twist(0.6, 0.0), abs=1e-15)
    inv = m.inverse(0.1, 0.05, v_max=0.01)
    assert inv.v_max == 0.01 and not bool(inv.feasible)


def zeros_map(v1, v2):
    z = np.zeros((len(v1), len(v2)))
    return SteadyStateMap(np.asarray(v1, float), np.asarray(v2, float), z, z, z,
                          np.ones(z.shape, bool))


@pytest.mark.parametrize("path", ["float", "numpy"])
def test_bounds_tolerance_scales_with_the_largest_bound(path):
    # tol = 1e-9 max(1, |lo|, |hi|) m/s (_bounds_tol): 1e-9 on [-0.5, 0.5], 3e-9 on
    # [-3, 2] and on [-2, 3]
    def ask(m, a, b):
        if path == "float":
            return m.twist(a, b)
        return m.twist(np.array([a]), np.array([b]))
    small = zeros_map([-0.5, 0.0, 0.5], [-0.5, 0.5])
    ask(small, 0.5 + 7e-10, 0.0)
    with pytest.raises(InputError):
        ask(small, 0.5 + 1.5e-9, 0.0)
    wide = zeros_map(np.arange(-3.0, 2.5), [-3.0, 2.0])
    ask(wide, 2.0 + 2.5e-9, 2.0 + 2.5e-9)
    with pytest.raises(InputError):
        ask(wide, 2.0 + 3.5e-9, 0.0)
    other = zeros_map(np.arange(-2.0, 3.5), [-2.0, 3.0])
    ask(other, -2.0 - 2.5e-9, -2.0 - 2.5e-9)


def test_axis_rules_exactly():
    z = np.zeros((2, 2))
    c = np.ones((2, 2), bool)
    cases = [(lambda: SteadyStateMap([0.5, -0.5], [0.0, 1.0], z, z, z, c),
              "v1: must be strictly increasing (got [0.5, -0.5])"),
             (lambda: SteadyStateMap([0.0, 1.0], [0.1, 0.1], z, z, z, c),
              "v2: must be strictly increasing (got [0.1, 0.1])"),
             (lambda: zeros_map(np.linspace(0.6, 0.0, 7), [0.0, 1.0]),
              "v1: must be strictly increasing (got [0.6, 0.5, 0.4, 0.3, 0.2])"),
             (lambda: SteadyStateMap.build("utar", [0.2, 0.1], [0.0, 0.1]),
              "v1: must be strictly increasing (got [0.2, 0.1])"),
             (lambda: SteadyStateMap.build("utar", [0.0, 0.1], [0.2, 0.1]),
              "v2: must be strictly increasing (got [0.2, 0.1])")]
    for call, text in cases:
        with pytest.raises(InputError) as e:
            call()
        assert str(e.value) == text
    # evenly spaced within 1e-6 of the step (+1e-12 m/s): 5e-8 off a 0.1 step is a grid,
    # 2e-7 off is not; the 7-value axis's message lists its first five values
    zeros_map([0.0, 0.1, 0.2 + 5e-8, 0.3], [0.0, 1.0])
    with pytest.raises(InputError) as e:
        zeros_map([0.0, 0.1, 0.2 + 2e-7, 0.3, 0.4, 0.5, 0.6], [0.0, 1.0])
    assert str(e.value) == ("v1: must be evenly spaced (a regular grid) (got [0.0, 0.1, "
                            "0.20000020000000002, 0.3, 0.4])")
    # lists are accepted and kept as arrays
    m = SteadyStateMap(list(V1), list(V2), *values(), np.ones((10, 5), bool))
    assert isinstance(m.v1, np.ndarray) and isinstance(m.v2, np.ndarray)


def test_converged_given_as_numbers_and_arrays_owned_by_the_caller():
    f, s, r = values()
    conv = np.ones((10, 5), int)
    conv[2, 3] = 0
    res = np.zeros((10, 5))
    m = SteadyStateMap(V1, V2, f, s, r, conv, residual=res)
    assert m.converged.dtype == bool and not m.success
    assert m.message.startswith("steady state did not converge at 1 of 50 grid points")
    res[0, 0] = 5.0                        # the caller's array, changed afterwards
    assert m.residual[0, 0] == 0.0
    assert len(m.twist(-0.15, 0.1, strict=False)) == 3
    assert len(m._twist_scalar(-0.15, 0.1, "error", False)) == 3


def test_build_defaults_and_by_simulation():
    d = SteadyStateMap.build()              # U.T.A.R. on the paper's grid (Table 1)
    assert d.robot.name == "U.T.A.R." and d.v1.size == 11 and d.method == "solve"
    s = SteadyStateMap.build("utar", [-0.2, 0.2], [-0.2, 0.2], method="simulate")
    assert s.method == "simulate" and s.stable is not None and s.stable.all()
    ref = SteadyStateMap.build("utar", [-0.2, 0.2], [-0.2, 0.2])
    np.testing.assert_allclose(s.yaw_rate, ref.yaw_rate, atol=1e-6)    # the paper's method


def test_render_json_layout_and_simulate_options():
    m = lopsided()
    text = m.render("json")
    assert text.splitlines()[1].startswith(' "') and not text.splitlines()[1].startswith('  ')
    assert m.to_dict()["version"] == 1
    run = m.simulate((0.25, 0.1), 1.0, dt=0.05, pose0=(1.0, 2.0, 0.5))
    assert len(run.t) == 21 and run.x[0] == 1.0 and run.y[0] == 2.0
    assert len(m.simulate((0.25, 0.1), 1.0).t) == 101


def test_table_leaves_a_hole_empty():
    # the hole at node (v1, v2) = (-0.1, 0.2) is printed "n/c" (format_table gets the flags)
    row = [ln for ln in holes().table().splitlines() if ln.split()[0] == "-0.10"][0]
    assert row.split()[4] == "n/c" and "n/c" not in lopsided().table()


def test_the_first_float_query_installs_the_fast_path(monkeypatch):
    # SteadyStateMap._make_fast's contract: the first query of two Python floats builds
    # the scalar fast path and installs it as the map's own `twist` (an instance
    # attribute, with the method's docstring); it answers queries inside the grid whose
    # four corners converged by itself, without the checked scalar or array paths
    m = lopsided()
    assert "twist" not in vars(m)
    v1, v2 = queries(20, seed=43)
    want = reference_twist(m, v1, v2)
    first = m.twist(float(v1[0]), float(v2[0]))
    assert "twist" in vars(m) and m.twist.__doc__ == SteadyStateMap.twist.__doc__
    assert first == pytest.approx(tuple(w[0] for w in want), abs=1e-13)

    def not_here(*a, **k):
        raise AssertionError("a float query inside the grid left the fast path")

    monkeypatch.setattr(SteadyStateMap, "_twist_scalar", not_here)
    monkeypatch.setattr(SteadyStateMap, "_twist_kernel", not_here)
    monkeypatch.setattr(SteadyStateMap, "_cell", not_here)
    for k in range(20):
        got = m.twist(float(v1[k]), float(v2[k]))
        assert got == pytest.approx(tuple(w[k] for w in want), abs=1e-13)
    # the same on a fresh map whose first query is a call: the fast path answers that too
    h = holes()
    far = h(0.3, -0.3)
    assert "twist" in vars(h)
    assert far == pytest.approx(tuple(w[0] for w in reference_twist(h, [0.3], [-0.3])),
                                abs=1e-13)


def test_the_fast_path_keeps_strict_and_bounds():
    # a hole's message from the first float query (the one that builds the fast path) and
    # from later ones with the default strict=True; bounds="clip" passed on to the checked
    # path (a query beyond the top of v1 = 0.6 m/s is held at that edge)
    h = holes()
    text = "the map has no converged steady state next to v1=-0.15, v2=0.1 m/s"
    for _ in range(2):
        with pytest.raises(SolverError) as e:
            h.twist(-0.15, 0.1)
        assert str(e.value) == text
    assert "twist" in vars(h)
    assert all(np.isnan(g) for g in h.twist(-0.15, 0.1, strict=False))
    assert h.twist(0.9, -0.3, bounds="clip") == h.twist(0.6, -0.3)
    with pytest.raises(InputError):
        h.twist(0.9, -0.3)


def test_fast_path_limits(monkeypatch):
    # _make_fast builds no table for a one-point axis or for more than
    # FAST_QUERY_MAX_CELLS cells (the method's scalar path answers, the same values);
    # a 2 x 2 map (one cell) has one. Limit lowered to 20 cells for the test
    from skidsteer.kinematic import qkmap

    monkeypatch.setattr(qkmap, "FAST_QUERY_MAX_CELLS", 20)

    def grid(n1, n2):
        a, b = np.linspace(-0.5, 0.5, n1), np.linspace(-0.4, 0.4, n2)
        A, B = np.meshgrid(a, b, indexing="ij")
        return SteadyStateMap(a, b, 0.5 * (A + B), 0.1 * A * B, (B - A) / 0.8,
                              np.ones(A.shape, bool))

    for (n1, n2), fast in (((2, 2), True), ((5, 6), True), ((6, 5), True),   # 20 cells
                           ((4, 8), False), ((8, 4), False), ((3, 12), False),  # 21, 22
                           ((5, 1), False), ((1, 5), False)):
        m = grid(n1, n2)
        q1 = float(m.v1[0] if n1 == 1 else m.v1[-1] * 0.3)
        q2 = float(m.v2[0] if n2 == 1 else m.v2[-1] * 0.7)
        got = m.twist(q1, q2)
        assert ("twist" in vars(m)) is fast, (n1, n2)
        assert got == pytest.approx(tuple(w[0] for w in reference_twist(m, [q1], [q2])),
                                    abs=1e-13)


def test_measure_error_where_the_largest_error_is_high_on_both_axes():
    # on a grid from -0.2 to 0.8 m/s the largest V_S and yaw-rate errors lie at midpoints
    # in the upper half of both axes (the slip grows with speed): every midpoint counts,
    # against the independent reference (scipy's interpolator and the steady solver)
    from helpers import reference_map_error

    a = np.linspace(-0.2, 0.8, 6)
    m = SteadyStateMap.build("utar", a, a)
    got = m.measure_error()
    want = reference_map_error(m, "utar")
    for name in ("V_F", "V_S", "yaw_rate"):
        assert got[name] == pytest.approx(want[name], rel=1e-9, abs=1e-15)


def test_an_axis_of_micro_steps_uneven_by_rounding_is_a_grid():
    # the evenly-spaced rule allows 1e-6 of the step plus 1e-12 m/s: with 1 um/s steps the
    # absolute term dominates, and 2.5e-13 m/s off the mean step is still a grid
    m = zeros_map([0.0, 1e-6, 2e-6 + 5e-13], [0.0, 1.0])
    assert m.v1.size == 3
    with pytest.raises(InputError):
        zeros_map([0.0, 1e-6, 2e-6 + 5e-12], [0.0, 1.0])


def _refuse(*a, **k):
    raise AssertionError("this query took the wrong path")


def test_each_query_takes_its_path(monkeypatch, kernel):
    # twist's dispatch: two Python numbers (ints, or a float with an int) go to the scalar
    # path; arrays at or above the backend's threshold (set to 1 here) to the compiled
    # kernel, for bounds="error" and "clip" alike; an array with a float is an array
    # query. Each answer against the independent interpolator
    m = lopsided()
    ref = lambda a, b: tuple(w[0] for w in reference_twist(m, [a], [b]))   # noqa: E731
    kernel_path = SteadyStateMap._twist_kernel
    monkeypatch.setattr(SteadyStateMap, "_cell", _refuse)          # the numpy path
    monkeypatch.setattr(SteadyStateMap, "_make_fast", _refuse)     # floats' fast path
    monkeypatch.setattr(SteadyStateMap, "_twist_kernel", _refuse)
    assert m.twist(0, 0) == pytest.approx(ref(0.0, 0.0), abs=1e-13)
    assert m.twist(0.25, 0) == pytest.approx(ref(0.25, 0.0), abs=1e-13)
    assert m.twist(0, 0.1, bounds="clip") == pytest.approx(ref(0.0, 0.1), abs=1e-13)
    monkeypatch.setattr(SteadyStateMap, "_twist_scalar", _refuse)
    monkeypatch.setattr(SteadyStateMap, "_twist_kernel", kernel_path)
    q1, q2 = np.array([0.1, -0.2]), np.array([0.3, 0.1])
    want = reference_twist(m, q1, q2)
    for kw in ({}, {"bounds": "error"}, {"bounds": "clip"}):
        for g, w in zip(m.twist(q1, q2, **kw), want):
            np.testing.assert_allclose(g, w, rtol=0, atol=1e-13)
    mixed = m.twist(q1, 0.1)
    for g, w in zip(mixed, reference_twist(m, q1, [0.1, 0.1])):
        np.testing.assert_allclose(g, w, rtol=0, atol=1e-13)


def test_small_arrays_take_the_numpy_path(monkeypatch):
    # below the backend's threshold (the default AUTO_MIN) an array query is answered by
    # numpy, not the compiled kernel
    m = lopsided()
    monkeypatch.setattr(SteadyStateMap, "_twist_kernel", _refuse)
    q1, q2 = np.array([0.1, -0.2]), np.array([0.3, 0.1])
    for g, w in zip(m.twist(q1, q2), reference_twist(m, q1, q2)):
        np.testing.assert_allclose(g, w, rtol=0, atol=1e-13)
