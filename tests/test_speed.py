"""The fast paths give the answers of the reference (numpy) paths. Nothing here is timed.

Reference values are the numpy implementations themselves (steady._newton multi-start,
simulate.rk4_step, SteadyStateMap.twist's numpy path), run in the same test.
"""

import os
import subprocess
import sys

import numpy as np
import pytest

import skidsteer as ss
from skidsteer.solve import backend as fast
from skidsteer.base.errors import InputError
from skidsteer.base.grid import paper_axis
from skidsteer.model.inputs import Schedule
from skidsteer.kinematic.qkmap import SteadyStateMap
from skidsteer.solve.steady import SolverError, solve_steady_state

needs_numba = pytest.mark.skipif(not fast.numba_available(), reason="numba not installed")

FIELDS = ("V_F", "V_S", "yaw_rate")


def assert_same_steady(a, b, tol=1e-12):
    """Same converged flags and, where converged, the same twist to ``tol``."""
    np.testing.assert_array_equal(a.converged, b.converged)
    for k in FIELDS:
        x, y = getattr(a, k), getattr(b, k)
        np.testing.assert_array_equal(np.isnan(x), np.isnan(y))
        np.testing.assert_allclose(x, y, rtol=tol, atol=tol, equal_nan=True)


@needs_numba
def test_paper_grid_numba_equals_numpy(utar):
    ax = paper_axis()
    V1, V2 = np.meshgrid(ax, ax, indexing="ij")
    a = solve_steady_state(utar, V1, V2, backend="numba")
    b = solve_steady_state(utar, V1, V2, backend="numpy")
    assert a.backend == "numba" and a.success and b.success
    assert_same_steady(a, b)
    assert np.all(a.residual <= 1e-12)
    # MODEL.md experiment 1: v1 = -0.12, v2 = 0.12 gives |yaw rate| 0.30 rad/s (paper)
    one = solve_steady_state(utar, -0.12, 0.12, backend="numba")
    assert abs(float(one.yaw_rate)) == pytest.approx(0.30, abs=0.005)


@needs_numba
def test_wide_grid_parallel_kernel_equals_numpy(utar):
    # 46 x 46 = 2116 points: above PARALLEL_MIN, so the threaded kernel runs
    from skidsteer.solve.backend import PARALLEL_MIN

    ax = np.linspace(-2.0, 2.0, 46)
    assert ax.size ** 2 >= PARALLEL_MIN
    V1, V2 = np.meshgrid(ax, ax, indexing="ij")
    a = solve_steady_state(utar, V1, V2, backend="numba")
    b = solve_steady_state(utar, V1, V2, backend="numpy")
    assert_same_steady(a, b)
    assert np.all(a.residual[a.converged] <= 1e-12)


@needs_numba
def test_unconverged_point_goes_to_numpy_and_is_reported(utar):
    # a point of the -2..2 step 4/999 grid where no Newton start converges (found by the
    # 1e6-point benchmark map); both backends must report it, with the same residual
    ax = np.linspace(-2.0, 2.0, 1000)
    v1, v2 = np.array([ax[50], 0.1]), np.array([ax[576], 0.2])
    a = solve_steady_state(utar, v1, v2, backend="numba")
    b = solve_steady_state(utar, v1, v2, backend="numpy")
    # no start of the kernel converges it, so the numpy solver gets it
    assert a.numpy_fallback_points == 1
    assert_same_steady(a, b)
    assert a.converged[1] and a.residual[1] <= 1e-12
    # the numpy solver converges it by its fallback (continuation; measured), on both paths
    assert a.converged[0] and b.converged[0] and b.fallback_points == 1
    assert a.residual[0] <= 1e-12 and b.residual[0] <= 1e-12


def _no_fallback(ch, v1, v2, fscale, mscale, crit, max_iter):
    """The numpy solver's fallback disabled: every point it is given stays unconverged."""
    k = v1.shape[0]
    return (np.full((k, 3), np.nan), np.full(k, np.inf), np.zeros(k, int),
            np.zeros(k, bool))


@needs_numba
def test_unconverged_point_is_reported_alike_by_both_backends(utar, monkeypatch):
    # with the numpy solver's fallback disabled the hard point above stays unconverged; the
    # kernel path must report it as the numpy path does: flag, NaN values, the residual it
    # reached, the message, an error on check()
    import skidsteer.solve.steady as steady

    monkeypatch.setattr(steady, "_fallback", _no_fallback)
    ax = np.linspace(-2.0, 2.0, 1000)
    v1, v2 = np.array([ax[50], 0.1]), np.array([ax[576], 0.2])
    a = solve_steady_state(utar, v1, v2, backend="numba")
    b = solve_steady_state(utar, v1, v2, backend="numpy")
    assert a.converged.tolist() == b.converged.tolist() == [False, True]
    np.testing.assert_allclose(a.residual[0], b.residual[0], rtol=1e-9)
    assert a.residual[0] > 1e-12 and np.isnan(a.V_F[0]) and np.isnan(b.V_F[0])
    assert b.message == UNCONVERGED
    assert a.message.startswith("did not converge at 1 of 2 points")
    with pytest.raises(SolverError, match="did not converge at 1 of 2 points"):
        a.check()


UNCONVERGED = ("did not converge at 1 of 2 points (a numerical failure: a steady state exists "
               "for every input, see doc/guarantees.md)")


@needs_numba
def test_unconverged_message_is_the_same_on_both_backends(utar, monkeypatch):
    import skidsteer.solve.steady as steady

    monkeypatch.setattr(steady, "_fallback", _no_fallback)
    ax = np.linspace(-2.0, 2.0, 1000)
    a = solve_steady_state(utar, [ax[50], 0.1], [ax[576], 0.2], backend="numba")
    assert a.message == UNCONVERGED


@needs_numba
def test_fleet_and_guess_numba_equals_numpy(utar):
    fleet = ss.Chassis.stack([utar.chassis(),
                              utar.replace(mass=80.0, friction=0.3, cog_position=0.4).chassis()])
    v1 = np.array([[0.1], [0.5], [-1.0]])
    v2 = np.array([0.3, -1.0])
    a = solve_steady_state(fleet, v1, v2, backend="numba")
    b = solve_steady_state(fleet, v1, v2, backend="numpy")
    assert a.V_F.shape == (3, 2)
    assert_same_steady(a, b)
    g = (np.full((3, 2), 0.2), 0.0, 0.1)
    a = solve_steady_state(fleet, v1, v2, guess=g, backend="numba")
    b = solve_steady_state(fleet, v1, v2, guess=g, backend="numpy")
    assert_same_steady(a, b)


def _same_trajectory(a, b, tol=1e-12):
    for k in ("t", "x", "y", "yaw", "V_F", "V_S", "yaw_rate", "v1", "v2"):
        np.testing.assert_allclose(getattr(a, k), getattr(b, k), rtol=tol, atol=tol,
                                   err_msg=k)
    assert a.nfev == b.nfev and a.success and b.success


@needs_numba
def test_batch_rk4_numba_equals_numpy(utar):
    rng = np.random.default_rng(3)
    v1, v2 = rng.uniform(-1, 1, 40), rng.uniform(-1, 1, 40)
    a = ss.simulate_batch(utar, (v1, v2), 1.5, backend="numba", method="rk4")
    b = ss.simulate_batch(utar, (v1, v2), 1.5, backend="numpy", method="rk4")
    assert a.backend == "numba" and b.backend == "numpy"
    _same_trajectory(a, b)
    # one robot, scalar inputs: shapes (T,) as on the numpy path
    a = ss.simulate_batch(utar, (0.12, 0.0), 1.0, backend="numba", method="rk4")
    b = ss.simulate_batch(utar, (0.12, 0.0), 1.0, backend="numpy", method="rk4")
    assert a.x.shape == a.v1.shape == (101,)
    _same_trajectory(a, b)
    # a batch Schedule whose breakpoint 0.37 s is not on the 0.01 s sample grid
    sched = Schedule([0.0, 0.37, 1.0], np.stack([v1, v2, -v1]), np.stack([v2, v1, v1]))
    a = ss.simulate_batch(utar, sched, 1.2, backend="numba", state0=[0, 0, 0.3, 0.1, 0, 0],
                          method="rk4")
    b = ss.simulate_batch(utar, sched, 1.2, backend="numpy", state0=[0, 0, 0.3, 0.1, 0, 0],
                          method="rk4")
    _same_trajectory(a, b)


@needs_numba
def test_batch_rk4_fleet_with_shared_schedule(utar):
    fleet = ss.Chassis.stack([utar.chassis(), utar.replace(friction=0.3, cog_position=0.4)
                              .chassis()])
    sched = Schedule([0.0, 0.5], [0.3, -0.2], [0.1, 0.4])   # one schedule for both robots
    a = ss.simulate_batch(fleet, sched, 1.0, backend="numba", method="rk4")
    b = ss.simulate_batch(fleet, sched, 1.0, backend="numpy", method="rk4")
    assert a.x.shape == (101, 2)
    _same_trajectory(a, b)
    # the other robot really moves differently (the fleet axis is not collapsed)
    assert abs(a.yaw_rate[-1, 0] - a.yaw_rate[-1, 1]) > 1e-4


@needs_numba
def test_batch_rk4_function_input_needs_numpy(utar):
    def f(t):
        return 0.2 * np.sin(t), 0.2

    with pytest.raises(InputError, match="backend"):
        ss.simulate_batch(utar, f, 0.1, backend="numba")
    tr = ss.simulate_batch(utar, f, 0.1)                      # auto: numpy path
    assert tr.backend == "numpy"


def test_backend_argument_is_checked(utar):
    with pytest.raises(InputError, match="backend"):
        solve_steady_state(utar, 0.1, 0.2, backend="fortran")
    with pytest.raises(InputError, match="backend"):
        ss.simulate_batch(utar, (0.1, 0.2), 0.1, backend="gpu")


def test_without_numba_auto_is_numpy(utar, monkeypatch):
    monkeypatch.setitem(fast._state, "available", False)
    assert fast.resolve_backend("auto") == "numpy"
    with pytest.raises(InputError, match="numba"):
        solve_steady_state(utar, 0.1, 0.2, backend="numba")
    st = solve_steady_state(utar, [-0.12, 0.12], [0.12, 0.0])
    assert st.backend != "numba" and st.success
    # 0.298 rad/s: MODEL.md experiment 1's steady yaw rate (the steady.py doctest)
    assert round(float(st.yaw_rate[0]), 3) == 0.298
    tr = ss.simulate_batch(utar, ([0.1], [0.2]), 0.05)
    assert tr.backend == "numpy"


def test_package_works_when_numba_cannot_be_imported():
    code = ("import sys; sys.modules['numba'] = None\n"
            "import numpy as np, skidsteer as ss\n"
            "from skidsteer.solve import backend as fast\n"
            "from skidsteer.solve.steady import solve_steady_state\n"
            "from skidsteer.kinematic.qkmap import SteadyStateMap\n"
            "assert fast.resolve_backend('auto') == 'numpy'\n"
            "st = solve_steady_state('utar', -0.12, 0.12)\n"
            "m = SteadyStateMap.build('utar')\n"
            "v = m.twist(np.linspace(-0.5, 0.5, 5000), 0.1)\n"
            "tr = ss.simulate_batch('utar', ([0.1, 0.2], [0.2, 0.1]), 0.05)\n"
            "ro = ss.simulate_batch('utar', ([0.1, 0.2], [0.2, 0.1]), 0.05, "
            "method='rodas4')\n"
            "assert ro.backend == 'numpy' and ro.success\n"
            "assert 'numba' not in [k for k, v in sys.modules.items() if v is not None]\n"
            "print(round(float(st.yaw_rate), 3), tr.backend, v[0].shape)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(os.environ), timeout=120)
    assert out.returncode == 0, out.stderr
    # 0.298 rad/s: the steady yaw rate of MODEL.md experiment 1 (steady.py doctest)
    assert out.stdout.split() == ["0.298", "numpy", "(5000,)"]


def test_import_skidsteer_does_not_import_numba():
    code = ("import sys, skidsteer, skidsteer.solve.steady, skidsteer.solve.simulate, skidsteer.kinematic.qkmap, "
            "skidsteer.cli\nprint('numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)
    assert out.stdout.strip() == "False", out.stderr


def test_cli_import_is_light_and_lazy_names_work():
    # `skidsteer --help` must not pay for numpy (cli_help_seconds, benchmarks/run.py)
    code = ("import sys, skidsteer, skidsteer.cli\n"
            "light = 'numpy' not in sys.modules\n"
            "import skidsteer.solve.steady\n"          # imports the submodule skidsteer.solve.simulate
            "from skidsteer import Robot, simulate\n"
            "tr = skidsteer.simulate('utar', (0.12, 0.0), 0.05)\n"
            "print(light, callable(skidsteer.simulate), simulate is skidsteer.simulate, "
            "tr.success, 'Chassis' in dir(skidsteer))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)
    assert out.stdout.split() == ["True"] * 5, out.stderr
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        ss.nope  # noqa: B018 (the attribute access is the test)


@needs_numba
def test_auto_loads_numba_only_for_big_problems():
    # loading numba costs about 0.5 s: the paper's map (121 points) or a short simulation
    # must not pay it; 1000 points or more use the kernels; the choice depends on the
    # size alone, not on what ran before (AUTO_MIN["steady_points"] = 1000)
    code = ("import sys, numpy as np, skidsteer as ss\n"
            "from skidsteer.kinematic.qkmap import SteadyStateMap\n"
            "from skidsteer.solve.steady import solve_steady_state\n"
            "m = SteadyStateMap.build('utar')\n"
            "m.twist(np.linspace(-0.5, 0.5, 5000), 0.1)\n"
            "tr = ss.simulate_batch('utar', ([0.1, 0.2], [0.2, 0.1]), 0.5)\n"
            "small = 'numba' in sys.modules\n"
            "big = solve_steady_state('utar', np.linspace(-1, 1, 1000), 0.3)\n"
            "after = solve_steady_state('utar', 0.1, 0.3)\n"
            "print(small, tr.backend, big.backend, after.backend)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert out.stdout.split() == ["False", "numpy", "numba", "numpy"], out.stderr


@needs_numba
def test_serial_and_parallel_twins_are_separate_kernels():
    # the bug of issue 23: a serial twin made from the parallel kernel's Python function
    # shared its on-disk cache entry, so one could load the other's machine code
    from skidsteer.solve import _engine, _kernels_implicit

    for par, ser in ((_engine.newton, _engine.newton_serial), (_engine.rk4, _engine.rk4_serial),
                     (_engine.bilinear, _engine.bilinear_serial),
                     (_kernels_implicit.rosenbrock_flat,
                      _kernels_implicit.rosenbrock_flat_serial)):
        assert par.py_func is not ser.py_func
        assert ser.py_func.__qualname__ == par.py_func.__qualname__ + "_serial"
        assert par.targetoptions.get("parallel") and not ser.targetoptions.get("parallel")


@needs_numba
def test_engine_threads_do_not_spin():
    # the engine runs its parallel kernels on numba's workqueue layer (idle threads sleep)
    # unless the user chose a layer; checked in fresh processes
    code = ("import numpy as np, numba, skidsteer as ss\n"
            "ax = np.linspace(-1, 1, 50)\n"
            "V1, V2 = np.meshgrid(ax, ax, indexing='ij')\n"
            "st = ss.solve_steady_state('utar', V1, V2)\n"
            "print(st.backend, numba.threading_layer())\n")
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_THREADING_LAYER"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, timeout=300)
    assert out.stdout.split() == ["numba", "workqueue"], out.stderr
    env["NUMBA_THREADING_LAYER"] = "omp"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, timeout=300)
    assert out.stdout.split() == ["numba", "omp"], out.stderr


def test_first_compile_is_announced_on_a_terminal_only(tmp_path):
    # an empty numba cache: the notice on a terminal, nothing on a pipe; a cache with the
    # engine in it: nothing (the notice's text is backend._announce_compile's)
    import pty

    code = "from skidsteer.solve import backend; backend._announce_compile()"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}

    def on_terminal():
        master, slave = pty.openpty()
        proc = subprocess.Popen([sys.executable, "-c", code], stderr=slave, env=env)
        os.close(slave)
        proc.wait(timeout=60)
        try:
            return os.read(master, 4096).decode()
        except OSError:
            return ""
        finally:
            os.close(master)

    assert "compiling the numba kernels once" in on_terminal()
    piped = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env=env, timeout=60)
    assert piped.stderr == ""
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "_engine.newton-1.py311.nbi").write_bytes(b"")
    assert on_terminal() == ""


@needs_numba
def test_engine_takes_any_law_and_number_of_points(utar):
    # one kernel for every chassis: six contact points and the Janosi-Hanamoto law with
    # load transfer, against the numpy reference path (same starts: 1e-10)
    c = utar.chassis()
    six = ss.Chassis(x=np.r_[c.x, 0.0, 0.0], y=np.r_[c.y, 0.25, -0.25],
                     side=np.r_[c.side, 0, 1], load=np.r_[c.load, 100.0, 100.0] * 0.8,
                     friction=0.5, slip_stiffness=5000.0, mass=c.mass + 20.0,
                     yaw_inertia=c.yaw_inertia)
    soft = utar.replace(tyre_law="janosi-hanamoto", load_transfer=True,
                        cog_height=0.3).chassis()
    ax = np.linspace(-0.8, 0.8, 9)
    V1, V2 = np.meshgrid(ax, ax, indexing="ij")
    for ch in (six, soft):
        a = solve_steady_state(ch, V1, V2, backend="numba")
        b = solve_steady_state(ch, V1, V2, backend="numpy")
        assert a.backend == "numba" and a.success
        assert_same_steady(a, b, tol=1e-10)
        np.testing.assert_array_equal(a.stable, b.stable)


# ----- quasi-kinematic queries ------------------------------------------------------
@pytest.fixture(scope="module")
def paper_map():
    return SteadyStateMap.build("utar")


def test_scalar_twist_equals_vector_path(paper_map):
    rng = np.random.default_rng(11)
    pts = list(rng.uniform(-0.5, 0.5, (50, 2))) + [(-0.5, -0.5), (0.5, 0.5), (0.5, -0.5),
                                                   (0.0, 0.0), (0.3, 0.1), (-0.2, 0.5)]
    for q1, q2 in pts:
        got = paper_map.twist(float(q1), float(q2))
        ref = paper_map.twist(np.array(q1), np.array(q2))        # 0-d arrays: numpy path
        assert all(isinstance(g, float) for g in got)
        assert got == tuple(float(r) for r in ref)               # same arithmetic, bitwise
    # clip mode and a point just outside the grid within the tolerance
    for q1, q2 in [(0.7, -0.9), (0.5 + 1e-12, 0.2), (-3.0, 0.0)]:
        got = paper_map.twist(q1, q2, bounds="clip")
        ref = paper_map.twist(np.array(q1), np.array(q2), bounds="clip")
        assert got == tuple(float(r) for r in ref)
    assert paper_map.twist(0.5 + 1e-12, 0.2) == paper_map.twist(0.5, 0.2)


def test_scalar_twist_errors_match_vector_path(paper_map):
    for args, kw in [((0.6, 0.0), {}), ((0.0, -0.51), {}), ((float("nan"), 0.0), {}),
                     ((0.0, float("inf")), {"bounds": "clip"}), ((0.0, 0.0), {"bounds": "x"})]:
        with pytest.raises(InputError) as e1:
            paper_map.twist(*args, **kw)
        with pytest.raises(InputError) as e2:
            paper_map.twist(*(np.array(a) for a in args), **kw)
        assert str(e1.value) == str(e2.value)


def _holey_map():
    ax = np.linspace(-0.5, 0.5, 5)
    base = SteadyStateMap.build("utar", ax, ax)
    conv = base.converged.copy()
    conv[2, 3] = False
    vals = [np.where(conv, getattr(base, k), np.nan) for k in FIELDS]
    return SteadyStateMap(ax, ax, *vals, conv, robot=base.robot)


def test_unconverged_grid_point_scalar_and_kernel_paths():
    m = _holey_map()
    # (0.05, 0.3) lies in the cells next to grid point (v1=0, v2=0.25)
    with pytest.raises(SolverError):
        m.twist(0.05, 0.3)
    assert all(np.isnan(v) for v in m.twist(0.05, 0.3, strict=False))
    assert not any(np.isnan(v) for v in m.twist(-0.45, -0.45))
    q1 = np.linspace(-0.5, 0.5, 5000)
    q2 = np.full(5000, 0.3)
    with pytest.raises(SolverError):
        m.twist(q1, q2)
    ref = m.twist(q1, q2, strict=False)                          # 5000 queries: numpy
    if fast.numba_available():
        got = m._twist_kernel(q1, q2, "error", False)            # the compiled engine
    else:
        got = ref
    for g, r in zip(got, ref):
        np.testing.assert_array_equal(g, r)                      # NaN at the same queries
    assert np.isnan(got[2]).any() and np.isfinite(got[2]).any()


@needs_numba
def test_vector_twist_kernel_equals_numpy_path(paper_map, monkeypatch):
    rng = np.random.default_rng(5)
    q1 = rng.uniform(-0.6, 0.6, (80, 70))
    q2 = rng.uniform(-0.6, 0.6, (80, 70))
    single = SteadyStateMap.build("utar", [0.2], paper_axis())    # a one-row map
    cases = [(paper_map, q1, q2, "clip"), (paper_map, q1 / 1.3, q2 / 1.3, "error"),
             (single, np.full(6000, 0.2), np.linspace(-0.5, 0.5, 6000), "error")]
    for m, a, b, bounds in cases:
        monkeypatch.setitem(fast.AUTO_MIN, "queries", 1)            # auto: the engine
        got = m.twist(a, b, bounds=bounds)
        monkeypatch.setitem(fast.AUTO_MIN, "queries", 10 ** 12)     # auto: numpy
        ref = m.twist(a, b, bounds=bounds)
        for g, r in zip(got, ref):
            assert g.shape == np.shape(a)
            np.testing.assert_allclose(g, r, rtol=1e-12, atol=1e-15)
    with pytest.raises(InputError, match="outside the map"):
        paper_map.twist(q1, q2)                                   # 0.6 is off the grid


@needs_numba
def test_warm_started_fine_grid_equals_numpy(utar):
    # rows 0.004 m/s apart (below twice the saturation slip mu0 W / C, about 0.03 m/s for
    # U.T.A.R.): the kernel starts each point from the row above and polishes the answer;
    # the numpy path starts cold. Both solve eq. 3.1 to the tolerance, so they agree to
    # what that tolerance allows on this ill-conditioned corner (issue 16: 1e-10)
    v1 = np.linspace(-1.9, -1.5, 101)
    v2 = np.linspace(-0.8, -0.3, 40)
    V1, V2 = np.meshgrid(v1, v2, indexing="ij")
    a = solve_steady_state(utar, V1, V2, backend="numba")
    b = solve_steady_state(utar, V1, V2, backend="numpy")
    assert a.success and b.success
    assert np.all(a.residual <= 1e-12)
    assert_same_steady(a, b, tol=1e-10)
    # warm starts take fewer Newton steps than the cold starts of the flat input
    c = solve_steady_state(utar, V1.ravel(), V2.ravel(), backend="numba")
    assert a.iterations.mean() < c.iterations.mean()
    d = solve_steady_state(utar, V1.ravel(), V2.ravel(), backend="numpy")
    assert_same_steady(c, d)                        # cold starts: the numpy path's steps


# ----- the stiff batch integrator ---------------------------------------------------
@needs_numba
@pytest.mark.parametrize("method", ["rodas4", "rodas3"])
def test_rosenbrock_batch_matches_tight_reference(utar, method):
    # reference: simulate() (LSODA) at rtol 1e-12, atol 1e-14, robot by robot; the
    # Rosenbrock methods at rtol 1e-7 must reach its final state to 1e-6 relative
    # (issue 16's accuracy bar), and converge as the tolerance shrinks
    rng = np.random.default_rng(16)
    n = 4
    times = np.array([0.0, 1.5, 3.0])
    V1, V2 = rng.uniform(-1, 1, (3, n)), rng.uniform(-1, 1, (3, n))
    sched = Schedule(times, V1, V2)
    refs = np.stack([ss.simulate(utar, Schedule(times, V1[:, i], V2[:, i]), 4.0,
                                 sample_dt=0.1, rtol=1e-12, atol=1e-14).final_state
                     for i in range(n)], axis=1)
    errs = []
    for rtol in (1e-5, 1e-7):
        tr = ss.simulate_batch(utar, sched, 4.0, sample_dt=0.1, method=method, rtol=rtol,
                               atol=rtol * 1e-2)
        assert tr.success and tr.integrator == method and tr.x.shape == (41, n)
        errs.append(np.max(np.abs(tr.final_state - refs) / np.maximum(np.abs(refs), 1.0)))
    assert errs[1] <= 1e-6 and errs[1] < errs[0] / 5
    # the samples agree with RK4's too (a different method, same model)
    rk = ss.simulate_batch(utar, sched, 4.0, sample_dt=0.1, method="rk4")
    np.testing.assert_allclose(tr.V_F, rk.V_F, atol=1e-5)


@needs_numba
def test_rosenbrock_fleet_and_state0(utar):
    fleet = ss.Chassis.stack([utar.chassis(), utar.replace(friction=0.3, cog_position=0.4)
                              .chassis()])
    s0 = [0.0, 0.0, 0.3, 0.2, 0.0, 0.1]
    a = ss.simulate_batch(fleet, (0.3, -0.2), 1.5, method="rodas4", rtol=1e-9,
                          atol=1e-11, state0=s0)
    for i, c in enumerate((utar.chassis(), fleet_row(fleet, 1))):
        ref = ss.simulate(c, (0.3, -0.2), 1.5, state0=s0, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(a.final_state[:, i], ref.final_state, rtol=1e-7,
                                   atol=1e-8)


def fleet_row(fleet, i):
    return ss.Chassis(side=fleet.side, **{k: getattr(fleet, k)[i] for k in
                                          ("x", "y", "load", "friction", "slip_stiffness",
                                           "mass", "yaw_inertia")})


def test_rosenbrock_refuses_what_it_cannot_do(utar):
    with pytest.raises(InputError, match="method"):
        ss.simulate_batch(utar, (0.1, 0.2), 0.1, method="rodas5")
    for backend in ("numpy", "auto"):
        with pytest.raises(InputError, match="function of time"):
            ss.simulate_batch(utar, lambda t: (0.1, 0.2), 0.1, method="rodas4",
                              backend=backend)
        with pytest.raises(InputError, match="rtol"):
            ss.simulate_batch(utar, (0.1, 0.2), 0.1, method="rodas4", rtol=-1.0,
                              backend=backend)


@needs_numba
@pytest.mark.parametrize("method", ["rodas4", "rodas3"])
def test_rosenbrock_numba_equals_numpy(utar, method):
    # the numpy reference runs the kernel's algorithm: the same steps, accepted and
    # rejected, and the same states to rounding, which the stiff transients amplify
    # (numpy's batched inverse replaces the kernel's cofactors): 1e-10 measured, 1e-8
    # required, against the methods' own error of about rtol = 1e-6
    rng = np.random.default_rng(61)
    times = np.array([0.0, 0.7])
    V1, V2 = rng.uniform(-1, 1, (2, 6)), rng.uniform(-1, 1, (2, 6))
    sched = Schedule(times, V1, V2)
    s0 = [0.1, -0.2, 0.3, 0.05, 0.0, -0.1]
    tols = {"rtol": 1e-6, "atol": 1e-8}       # the tolerance of the measurement above
    a = ss.simulate_batch(utar, sched, 1.5, method=method, backend="numba", state0=s0,
                          **tols)
    b = ss.simulate_batch(utar, sched, 1.5, method=method, backend="numpy", state0=s0,
                          **tols)
    assert a.backend == "numba" and b.backend == "numpy"
    assert (a.steps, a.rejected_steps) == (b.steps,
                                                            b.rejected_steps)
    for k in ("x", "y", "yaw", "V_F", "V_S", "yaw_rate", "v1", "v2"):
        np.testing.assert_allclose(getattr(a, k), getattr(b, k), rtol=1e-8, atol=1e-8,
                                   err_msg=k)
    # a fleet
    fleet = ss.Chassis.stack([utar.chassis(), utar.replace(friction=0.3).chassis()])
    a = ss.simulate_batch(fleet, (0.3, -0.2), 1.0, method=method, backend="numba", **tols)
    b = ss.simulate_batch(fleet, (0.3, -0.2), 1.0, method=method, backend="numpy", **tols)
    np.testing.assert_allclose(a.final_state, b.final_state, rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_rosenbrock_six_wheels_matches_lsoda(utar, backend):
    # six contact points (a middle axle), on both backends (the engine takes any number
    # of contact points): reference simulate() (LSODA) at rtol 1e-12
    c = utar.chassis()
    six = ss.Chassis(x=np.r_[c.x, 0.0, 0.0], y=np.r_[c.y, 0.25, -0.25],
                     side=np.r_[c.side, 0, 1], load=np.r_[c.load, 100.0, 100.0] * 0.8,
                     friction=0.5, slip_stiffness=5000.0, mass=c.mass + 20.0,
                     yaw_inertia=c.yaw_inertia)
    if backend == "numba" and not fast.numba_available():
        pytest.skip("numba not installed")
    tr = ss.simulate_batch(six, (0.4, -0.1), 2.0, method="rodas4", rtol=1e-8, atol=1e-10,
                           backend=backend)
    assert tr.backend == backend
    ref = ss.simulate(six, (0.4, -0.1), 2.0, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(tr.final_state, ref.final_state, rtol=1e-6, atol=1e-7)


@needs_numba
def test_compiled_solve_builds_every_field_and_checks_speeds():
    # the compiled path builds its SteadyState without the dataclass __init__
    # (steady._new_state): every field is set; on plain float arrays the kernel applies
    # check_speeds' test itself, so a bad speed still raises its error, naming the field
    import dataclasses

    from skidsteer.solve.steady import SteadyState

    v1, v2 = np.array([[0.1, -0.2], [0.4, 0.0]]), np.array([[0.3, 0.2], [-0.1, 0.5]])
    st = solve_steady_state("utar", v1, v2, backend="numba")
    assert set(vars(st)) == {f.name for f in dataclasses.fields(SteadyState)}
    ref = solve_steady_state("utar", v1, v2, backend="numpy")
    np.testing.assert_allclose(st.yaw_rate, ref.yaw_rate, rtol=0, atol=1e-12)
    assert st.v1 is not v1 and np.array_equal(st.v1, v1)       # a copy, as check_speeds'
    v1[0, 0] = 5.0
    assert st.v1[0, 0] == 0.1
    # the rounding floor from the packed robot: the numpy path's to rounding
    np.testing.assert_allclose(st.residual_floor, ref.residual_floor,
                               rtol=1e-14, atol=0)
    for bad in (np.nan, 1e4):
        w = v2.copy()
        w[1, 1] = bad
        with pytest.raises(InputError, match="v2"):
            solve_steady_state("utar", v1, w, backend="numba")


def test_scalar_fast_path_becomes_the_maps_twist_and_keeps_every_check():
    # the first query of two floats installs the fast closure as the map's own twist
    # (skipping the method's preamble); answers stay bitwise those of the numpy path,
    # and what the closure cannot answer takes the checked path with its messages
    m = SteadyStateMap.build("utar")
    q = (0.13, -0.21)
    first = m.twist(*q)
    assert "twist" in vars(m)
    arr = m.twist(np.array([q[0]]), np.array([q[1]]))      # the numpy path
    assert first == m.twist(*q) == tuple(float(a[0]) for a in arr)
    assert m(*q) == first and m.twist(*q, strict=False) == first
    with pytest.raises(InputError, match="v1"):
        m.twist(0.7, 0.0)                                    # outside the grid
    with pytest.raises(InputError, match="v2"):
        m.twist(0.1, float("nan"))
    assert m.twist(0.7, 0.0, bounds="clip") == m.twist(0.5, 0.0)
    assert m.twist(0, 0) == m.twist(0.0, 0.0)               # ints: the checked path


def test_scalar_query_arithmetic_gives_bilinear_cell3s_bits():
    # the scalar query (kinematic/scalarquery.py) writes out bilinear_cell3 (the package's
    # one bilinear interpolation): same operations, same bits, on a one-cell map of axes
    # [0, 1] x [0, 1] (step 1: the fractions are the queries themselves)
    from skidsteer.kinematic.scalarquery import scalar_twist
    from skidsteer.solve._arith import bilinear_cell3

    def refuse(v1, v2, bounds, strict):
        raise AssertionError("handed to the checked method")

    rng = np.random.default_rng(12)
    for _ in range(2000):
        c = rng.normal(size=(4, 3)).tolist()
        fi, fj = rng.uniform(0, 1, 2).tolist()
        q = scalar_twist([tuple(x for corner in c for x in corner)], 0.0, 1.0, 0.0, 1.0,
                         1.0, 1.0, 2, 2, refuse)
        assert q(fi, fj) == bilinear_cell3(*map(tuple, c), fi, fj)
    # reference values: a corner's own values at its fractions (eq. of bilinear weights)
    c = ((1.0, 2.0, 3.0), (4.0, 5.0, 6.0), (7.0, 8.0, 9.0), (10.0, 11.0, 12.0))
    q = scalar_twist([tuple(x for corner in c for x in corner)], 0.0, 1.0, 0.0, 1.0, 1.0,
                     1.0, 2, 2, refuse)
    assert q(0.0, 1.0) == c[1] and q(1.0, 0.0) == c[2] and q(1.0, 1.0) == c[3]
    assert q(0.5, 0.5) == (5.5, 6.5, 7.5)
    # a cell with an unconverged corner (None), ints, clip: the checked method answers
    seen = []
    q = scalar_twist([None], 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 2, 2,
                     lambda v1, v2, bounds, strict: seen.append((v1, v2, bounds, strict)))
    q(0.5, 0.5)
    q(0, 0)
    q(0.5, 0.5, bounds="clip", strict=False)
    q(float("nan"), 0.5)
    assert seen[:3] == [(0.5, 0.5, "error", True), (0, 0, "error", True),
                        (0.5, 0.5, "clip", False)] and len(seen) == 4


def test_scalar_fast_path_holey_and_oversized_maps(monkeypatch):
    from skidsteer.kinematic import qkmap

    m = _holey_map()
    q = (0.05, 0.3)                          # a cell next to the unconverged grid point
    with pytest.raises(SolverError, match="no converged steady state next to"):
        m.twist(*q)
    assert "twist" in vars(m)                # installed by the first float query
    with pytest.raises(SolverError, match="no converged steady state next to"):
        m.twist(*q)                          # the closure hands the hole to the method
    ok = m.twist(-0.45, -0.45)
    arr = m.twist(np.array([-0.45]), np.array([-0.45]))
    assert ok == tuple(float(a[0]) for a in arr)
    # above the cap no corner table is built: the checked method answers, same bits
    monkeypatch.setattr(qkmap, "FAST_QUERY_MAX_CELLS", 10)
    big = SteadyStateMap.build("utar")
    assert big.twist(0.13, -0.21) == tuple(
        float(a[0]) for a in big.twist(np.array([0.13]), np.array([-0.21])))
    assert "twist" not in vars(big)
