"""Speed benchmarks of skidsteer, each against the baseline a scipy or numpy user would
write, measured side by side in one process (issue 16).

Usage::

    python benchmarks/run.py              # full sizes (about 1-2 minutes on 2 cores)
    python benchmarks/run.py --quick      # smaller baselines (about 15-25 s)
    python benchmarks/run.py --curves     # also the accuracy-cost curves of the integrators
    python benchmarks/run.py --json       # the figures as JSON instead of a table
    python benchmarks/run.py --quick --gate   # CI: exit 1 if a ratio is below its floor
                                          # (with the contention figures)
    python benchmarks/run.py --contention # also each command beside one busy process
    python benchmarks/run.py --save FILE  # also write the JSON to FILE (the figures of
                                          # README and doc/performance.md: figures.py)

If ``OPENBLAS_CORETYPE`` / ``OPENBLAS_L2_SIZE`` are set in your environment, run the
benchmark with both unset (``env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE python
benchmarks/run.py``); the JSON records the BLAS kernel in use.

Every time is the median of at least 5 repeats, with its spread (min, max), on both
sides of a ratio alike; compile time of the numba kernels is never counted (warm-up
first). The machine's load average is printed at the start and the end. Rows
(doc/performance.md says what limits each):

1. paper grid (11 x 11): ``solve_steady_state`` against ``scipy.optimize.root`` ('hybr',
   analytic Jacobian) per point, ``fsolve`` per point, a plain vectorised numpy Newton,
   and the paper's method (simulation from rest until settled);
2. 1e6-point map over -2..2 m/s: time and CPU time, convergence, difference from the
   cold-started solver (today's answers before issue 16);
3. batch simulation: 1000 robots x 10 s (``simulate_batch`` with its default method,
   Rosenbrock ``rodas4``) against plain ``solve_ivp`` LSODA one by one at rtol 1e-8, both against a tight reference;
4. map queries: vectorised against ``RegularGridInterpolator``, one scalar query against
   a plain-Python bilinear function;
5. numpy fallbacks against straightforward numpy code of the same algorithm;
6. ``skidsteer --help`` in a fresh process;
7. (``--contention``, ``--gate``) each command, and ``skidsteer map`` in a fresh process,
   idle and beside one busy process: the ratio of the times.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if (ROOT / "src" / "skidsteer").is_dir():
    sys.path.insert(0, str(ROOT / "src"))
    os.environ["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH",
                                                                             "")
sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402

import baselines as bl  # noqa: E402
import skidsteer as ss  # noqa: E402
from skidsteer.base.grid import paper_axis  # noqa: E402
from skidsteer.kinematic.qkmap import SteadyStateMap  # noqa: E402
from skidsteer.model.inputs import Schedule  # noqa: E402
from skidsteer.solve import backend as fast  # noqa: E402
from skidsteer.solve.by_simulation import steady_state_by_simulation  # noqa: E402
from skidsteer.solve.simulate import default_step  # noqa: E402
from skidsteer.solve.steady import solve_steady_state  # noqa: E402

#: figure -> (goal text, test of the value, unit); issues 16 and 23's goals
GOALS = {
    "paper_grid_seconds": ("<= 1e-4", lambda v: v <= 1e-4, "s"),
    "paper_grid_speedup_numpy_backend": ("stated", None, "x"),
    "paper_grid_speedup_root": ("stated", None, "x"),
    "paper_grid_speedup_fsolve": ("stated", None, "x"),
    "paper_grid_speedup_numpy_newton": ("stated", None, "x"),
    "paper_grid_speedup_paper_method": (">= 1000", lambda v: v >= 1000, "x"),
    "paper_grid_max_diff": ("<= 1e-6", lambda v: v <= 1e-6, "m/s, rad/s"),
    "map_1e6_cpu_seconds": ("<= 0.25", lambda v: v <= 0.25, "s"),
    "map_1e6_seconds": ("stated", None, "s"),
    "map_1e6_speedup_numpy": ("stated", None, "x"),
    "map_1e6_stability_share": ("<= 0.05", lambda v: v <= 0.05, ""),
    "map_1e6_not_converged": ("== 0", lambda v: v == 0, "points"),
    "map_1e6_max_diff": ("<= 1e-10", lambda v: v <= 1e-10, "m/s, rad/s"),
    "map_1e6_peak_rss_mb": ("<= 1024", lambda v: v <= 1024, "MB"),
    "batch_sim_speedup_lsoda": (">= 200", lambda v: v >= 200, "x"),
    "batch_sim_rel_error": ("<= 1e-6", lambda v: v <= 1e-6, ""),
    "batch_sim_lsoda_rel_error": ("<= 1e-6", lambda v: v <= 1e-6, ""),
    "qk_queries_per_second": (">= 1e7", lambda v: v >= 1e7, "1/s"),
    "qk_speedup_grid_interpolator": (">= 10", lambda v: v >= 10, "x"),
    "qk_scalar_seconds": ("<= 1e-6", lambda v: v <= 1e-6, "s"),
    "qk_scalar_over_plain_python": ("< 1", lambda v: v < 1, ""),
    "numpy_steady_over_plain": ("<= 1.5", lambda v: v <= 1.5, ""),
    "numpy_rk4_over_plain": ("<= 1.5", lambda v: v <= 1.5, ""),
    "numpy_twist_over_plain": ("<= 1.5", lambda v: v <= 1.5, ""),
    "cli_help_seconds": ("<= 0.1", lambda v: v <= 0.1, "s"),
    "busy_over_idle_max": ("<= 2", lambda v: v <= 2, ""),
}

#: The CI gate (``--gate``): figure -> (floor text, test). Each is a ratio of two rows
#: measured in the same run (so the machine's speed and load cancel), with a floor set
#: well under its goal: a failure means the code got slower, not the machine.
FLOORS = {
    "paper_grid_speedup_numpy_backend": (">= 3", lambda v: v >= 3),
    "map_1e6_speedup_numpy": (">= 20", lambda v: v >= 20),
    "batch_sim_speedup_lsoda": (">= 50", lambda v: v >= 50),
    "qk_speedup_grid_interpolator": (">= 3", lambda v: v >= 3),
    "qk_scalar_over_plain_python": ("<= 1.5", lambda v: v <= 1.5),
    "numpy_steady_over_plain": ("<= 3", lambda v: v <= 3),
    "numpy_rk4_over_plain": ("<= 3", lambda v: v <= 3),
    "numpy_twist_over_plain": ("<= 3", lambda v: v <= 3),
    "busy_over_idle_max": ("<= 3", lambda v: v <= 3),
}


def timed(fn, repeat: int = 5, number: int = 1) -> dict:
    """Wall time per call of ``fn``: median, min and max over ``repeat`` (at least 5) runs
    of ``number`` calls each, s; and the median CPU time of the process (all threads)."""
    runs, cpu = [], []
    for _ in range(max(5, repeat)):
        c0, t0 = time.process_time(), time.perf_counter()
        for _ in range(number):
            fn()
        runs.append((time.perf_counter() - t0) / number)
        cpu.append((time.process_time() - c0) / number)
    return {"median": statistics.median(runs), "min": min(runs), "max": max(runs),
            "repeats": len(runs), "number": number, "cpu_median": statistics.median(cpu)}


def _ratio(name: str, ours: dict, plain: dict) -> dict:
    """A numpy fallback against plain numpy code, both single-threaded: the ratio of
    their median CPU times (what a shared machine's load does not change), and of their
    median wall times as ``<name>_wall``."""
    return {name: ours["cpu_median"] / plain["cpu_median"],
            name + "_wall": ours["median"] / plain["median"]}


def load() -> list:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return []


def machine() -> dict:
    info = {"python": platform.python_version(), "numpy": np.__version__,
            "cores": os.cpu_count(), "platform": platform.platform(),
            "backend": fast.resolve_backend("auto"),
            "openblas_env": {k: os.environ[k] for k in ("OPENBLAS_CORETYPE",
                                                         "OPENBLAS_L2_SIZE")
                             if k in os.environ}}
    try:
        import numba

        info["numba"] = numba.__version__
        info["numba_threads"] = numba.config.NUMBA_NUM_THREADS
    except ImportError:
        info["numba"] = None
    try:
        from threadpoolctl import threadpool_info

        info["blas"] = [{k: d.get(k) for k in ("internal_api", "version", "architecture",
                                                "num_threads")} for d in threadpool_info()]
    except ImportError:
        pass
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                info["cpu"] = line.split(":", 1)[1].strip()
                break
    except OSError:
        info["cpu"] = platform.processor()
    return info


def _q(st):
    return np.stack([np.ravel(st.V_F), np.ravel(st.V_S), np.ravel(st.yaw_rate)], -1)


# ----- 1. the paper's grid ----------------------------------------------------------
def bench_paper_grid(robot, quick: bool) -> dict:
    ch = robot.chassis()
    ax = paper_axis()
    V1, V2 = np.meshgrid(ax, ax, indexing="ij")
    # ours: the compiled engine (a program that solves small grids many times asks for it;
    # "auto" keeps numpy below 1000 points, where loading numba would not pay)
    be = fast.resolve_backend("auto")
    direct = solve_steady_state(robot, V1, V2, backend=be)
    ref = _q(direct)
    out = {"paper_grid": timed(lambda: solve_steady_state(robot, V1, V2, backend=be), 7, 50)}
    out["paper_grid_numpy"] = timed(
        lambda: solve_steady_state(robot, V1, V2, backend="numpy"), 5, 5)
    out["paper_grid_numpy_newton"] = timed(lambda: bl.numpy_newton(ch, V1, V2), 5, 5)
    for name, fn in (("root", bl.root_per_point), ("fsolve", bl.fsolve_per_point)):
        q, ok = fn(ch, V1, V2)
        err = np.abs(q - ref).max(axis=1)
        out[f"paper_grid_{name}"] = timed(lambda fn=fn: fn(ch, V1, V2), 5)
        out[f"paper_grid_{name}_wrong_points"] = int(np.count_nonzero(~ok | (err > 1e-6)))
    # quick: 6 points spread over the grid (every 23rd: one on the diagonal), timed and
    # scaled per point
    rows = slice(None, None, 23) if quick else slice(None)
    S1, S2 = V1.ravel()[rows], V2.ravel()[rows]
    sim = steady_state_by_simulation(robot, S1, S2, method="solve_ivp")
    scale = V1.size / S1.size
    t = timed(lambda: steady_state_by_simulation(robot, S1, S2, method="solve_ivp"), 5)
    out["paper_grid_paper_method"] = {k: (v * scale if isinstance(v, float) else v)
                                      for k, v in t.items()}
    out["paper_grid_paper_method_points"] = int(S1.size)
    # the paper's method with the batch RK4 on the same points (not scaled: the batch's
    # cost is its slowest point's steps): the numpy reference and the compiled engine
    # (solve/_settle.py, the same steps), and their ratio
    for key, b in (("paper_grid_paper_method_batch_numpy", "numpy"),
                   ("paper_grid_paper_method_batch", be)):
        steady_state_by_simulation(robot, S1, S2, backend=b)
        out[key] = timed(lambda b=b: steady_state_by_simulation(robot, S1, S2, backend=b), 5)
    out["paper_grid_paper_method_batch_speedup"] = (
        out["paper_grid_paper_method_batch_numpy"]["median"]
        / out["paper_grid_paper_method_batch"]["median"])
    out["paper_grid_max_diff"] = max(float(np.max(np.abs(
        getattr(sim, k) - np.ravel(getattr(direct, k))[rows]))) for k in
        ("V_F", "V_S", "yaw_rate"))
    ours = out["paper_grid"]["median"]
    out["paper_grid_seconds"] = ours
    for name in ("root", "fsolve", "numpy_newton", "paper_method"):
        out[f"paper_grid_speedup_{name}"] = out[f"paper_grid_{name}"]["median"] / ours
    out["paper_grid_speedup_numpy_backend"] = out["paper_grid_numpy"]["median"] / ours
    out.update(_ratio("numpy_steady_over_plain", out["paper_grid_numpy"],
                      out["paper_grid_numpy_newton"]))
    out["paper_grid_all_converged"] = bool(direct.success and sim.success)
    return out


# ----- 2. the 1e6-point map ---------------------------------------------------------
#: Peak resident memory of a fresh process that builds the 1e6-point map (Linux VmHWM).
_MEMORY_PROBE = r"""
import resource, numpy as np
from skidsteer import warm_up
from skidsteer.kinematic.qkmap import SteadyStateMap


def peak_mb():
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return float(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


warm_up()
before = peak_mb()
ax = np.linspace(-2.0, 2.0, 1000)
m = SteadyStateMap.build("utar", ax, ax)
print(before, peak_mb())
"""


def _stability_loop(test):
    """A loop of the engine's stability test over (9, N) Jacobians (timed: its cost per
    point is what the Newton kernel adds at each root)."""
    def loop(J, m, jz):
        n = 0
        for p in range(J.shape[1]):
            n += test(J[0, p], J[1, p], J[2, p], J[3, p], J[4, p], J[5, p], J[6, p],
                      J[7, p], J[8, p], m, jz)
        return n
    return loop


def bench_map(robot, quick: bool) -> dict:
    if fast.resolve_backend("auto") != "numba":
        return {"map_note": "numba is not installed: the 1e6-point map is not measured"}
    n = 1000
    ax = np.linspace(-2.0, 2.0, n)
    m = SteadyStateMap.build(robot, ax, ax)
    out = {"map_1e6": timed(lambda: SteadyStateMap.build(robot, ax, ax), 5)}
    out["map_1e6_seconds"] = out["map_1e6"]["median"]
    out["map_1e6_cpu_seconds"] = out["map_1e6"]["cpu_median"]
    out["map_1e6_not_converged"] = int(m.converged.size - m.converged.sum())
    # baseline: the numpy backend on every 100th row (10^4 points), per point
    S1, S2 = np.meshgrid(ax[::100], ax, indexing="ij")
    t_np = timed(lambda: solve_steady_state(robot, S1, S2, backend="numpy"), 5)
    out["map_1e6_numpy_10000"] = t_np
    out["map_1e6_numpy_seconds_per_point"] = t_np["median"] / S1.size
    out["map_1e6_speedup_numpy"] = t_np["median"] / S1.size * ax.size ** 2 / \
        out["map_1e6_seconds"]
    # the stability test's share: the kernel's Routh-Hurwitz test against the whole build
    from numba import njit

    from skidsteer.solve import _engine

    rh = njit(error_model="numpy")(_stability_loop(_engine._stable))
    J = np.random.default_rng(1).normal(size=(9, ax.size ** 2))
    rh(J, 1.0, 1.0)
    t_rh = timed(lambda: rh(J, 1.0, 1.0), 5)
    out["map_1e6_stability_seconds"] = t_rh["median"]
    out["map_1e6_stability_share"] = t_rh["cpu_median"] / out["map_1e6_cpu_seconds"]
    # today's answers: every point started cold (the solver before issue 16), timed too
    V1, V2 = np.meshgrid(ax, ax, indexing="ij")
    cold = solve_steady_state(robot, V1.ravel(), V2.ravel())
    if not quick:
        out["map_1e6_cold_start"] = timed(lambda: solve_steady_state(robot, V1.ravel(),
                                                                     V2.ravel()), 5)
    q = np.stack([m.V_F.ravel(), m.V_S.ravel(), m.yaw_rate.ravel()], -1)
    both = m.converged.ravel() & cold.converged
    out["map_1e6_max_diff"] = float(np.max(np.abs(q[both] - _q(cold)[both])))
    st = solve_steady_state(robot, V1, V2)
    out["map_1e6_mean_iterations"] = float(st.iterations.mean())
    out["map_1e6_mean_iterations_cold"] = float(cold.iterations.mean())
    if not quick:
        res = subprocess.run([sys.executable, "-c", _MEMORY_PROBE], capture_output=True,
                             text=True, check=True)
        before, after = res.stdout.split()
        out["map_1e6_peak_rss_mb"] = float(after)
        out["map_1e6_rss_before_mb"] = float(before)
    return out


# ----- 3. batch simulation ----------------------------------------------------------
def _schedule(n_rob, duration, seed=20240607):
    rng = np.random.default_rng(seed)
    times = np.arange(0.0, duration, 2.0)            # new side speeds every 2 s
    return times, rng.uniform(-1.0, 1.0, (times.size, n_rob)), \
        rng.uniform(-1.0, 1.0, (times.size, n_rob))


def _rel_error(got, ref) -> float:
    """Largest |got - ref| / max(|ref|, 1) over the six state components (SI units)."""
    return float(np.max(np.abs(got - ref) / np.maximum(np.abs(ref), 1.0)))


def bench_batch(robot, quick: bool) -> dict:
    if fast.resolve_backend("auto") != "numba":
        return {"batch_note": "numba is not installed: the batch simulation is not measured"}
    ch = robot.chassis()
    n_rob = 200 if quick else 1000
    n_check = 5
    duration = 10.0
    times, V1, V2 = _schedule(n_rob, duration)
    sched = Schedule(times, V1, V2)

    def ours():                 # the default method and tolerances (issue 23)
        return ss.simulate_batch(robot, sched, duration, sample_dt=0.1)

    tr = ours()
    t_batch = timed(ours, 5)
    refs = np.stack([bl.lsoda_one(ch, times, V1[:, i], V2[:, i], duration, 1e-12, 1e-14)
                     for i in range(n_check)], axis=1)
    got = []

    def one_by_one():
        got.clear()
        for i in range(n_check):
            got.append(bl.lsoda_one(ch, times, V1[:, i], V2[:, i], duration, 1e-8, 1e-10))

    t_ivp = timed(one_by_one, 5)
    per_robot_ivp = t_ivp["median"] / n_check
    per_robot_batch = t_batch["median"] / n_rob
    return {"batch_sim": t_batch, "batch_sim_lsoda_5_robots": t_ivp,
            "batch_sim_robots": n_rob, "batch_sim_duration": duration,
            "batch_sim_rtol": tr.rtol,
            "batch_sim_integrator": tr.integrator,
            "batch_sim_steps_per_robot": (tr.steps / n_rob if tr.steps is not None
                                          else tr.nfev / 4),
            "batch_sim_speedup_lsoda": per_robot_ivp / per_robot_batch,
            "batch_sim_robot_seconds_per_second": duration / per_robot_batch,
            "batch_sim_lsoda_robot_seconds_per_second": duration / per_robot_ivp,
            "batch_sim_rel_error": _rel_error(tr.final_state[:, :n_check], refs),
            "batch_sim_lsoda_rel_error": _rel_error(np.stack(got, axis=1), refs),
            "batch_sim_checked_robots": n_check}


def accuracy_cost_curves(robot, quick: bool) -> dict:
    """Final-state error against cost for each integrator: RK4 over its step, Rodas3 and
    Rodas4 over their tolerance (compiled batches of 200 robots), LSODA one by one over
    its tolerance; errors against LSODA at rtol 1e-12 on the first 5 robots."""
    ch = robot.chassis()
    n_rob, n_check, duration = 200, 5, 10.0
    times, V1, V2 = _schedule(n_rob, duration)
    sched = Schedule(times, V1, V2)
    refs = np.stack([bl.lsoda_one(ch, times, V1[:, i], V2[:, i], duration, 1e-12, 1e-14)
                     for i in range(n_check)], axis=1)
    curves = {}
    h = default_step(ch)

    def point(fn, label):
        tr = fn()
        t = timed(fn, 5)["median"]
        return {"setting": label, "seconds_per_robot_second": t / (n_rob * duration),
                "rel_error": _rel_error(tr.final_state[:, :n_check], refs)}

    curves["rk4"] = [point(lambda f=f: ss.simulate_batch(robot, sched, duration, dt=h * f,
                                                         sample_dt=0.1, method="rk4"),
                           f"dt={h * f:.3g}")
                     for f in ((1.0, 0.5) if quick else (2.5, 1.0, 0.5, 0.25))]
    tols = (1e-3, 1e-5, 1e-7) if quick else (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8)
    for method in ("rodas3", "rodas4"):
        curves[method] = [point(lambda r=r, mth=method: ss.simulate_batch(
            robot, sched, duration, sample_dt=0.1, method=mth, rtol=r, atol=r * 1e-2),
            f"rtol={r:g}") for r in tols]
    curves["lsoda_one_by_one"] = []
    for r in ((1e-6, 1e-8) if quick else (1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)):
        got = []

        def run(r=r):
            got.clear()
            for i in range(n_check):
                got.append(bl.lsoda_one(ch, times, V1[:, i], V2[:, i], duration, r,
                                        r * 1e-2))

        t = timed(run, 5)["median"]
        curves["lsoda_one_by_one"].append({
            "setting": f"rtol={r:g}", "seconds_per_robot_second": t / (n_check * duration),
            "rel_error": _rel_error(np.stack(got, axis=1), refs)})
    return curves


# ----- 4. map queries ---------------------------------------------------------------
def bench_qk(robot, quick: bool) -> dict:
    m = SteadyStateMap.build(robot)
    n = 10 ** 6
    rng = np.random.default_rng(7)
    q1, q2 = rng.uniform(-0.5, 0.5, n), rng.uniform(-0.5, 0.5, n)
    rgi = bl.grid_interpolator(m)
    pts = np.stack([q1, q2], -1)
    ours = m.twist(q1, q2)
    out = {"qk_vector": timed(lambda: m.twist(q1, q2), 5),
           "qk_vector_grid_interpolator": timed(lambda: rgi(pts), 5)}
    out["qk_vector_max_diff_grid_interpolator"] = float(np.max(np.abs(
        np.stack(ours, -1) - rgi(pts))))
    out["qk_queries_per_second"] = n / out["qk_vector"]["median"]
    out["qk_speedup_grid_interpolator"] = (out["qk_vector_grid_interpolator"]["median"]
                                           / out["qk_vector"]["median"])
    # one query from Python
    plain = bl.plain_bilinear(m)
    calls = 5000 if quick else 20000
    out["qk_scalar"] = timed(lambda: m.twist(0.13, -0.21), 7, calls)
    out["qk_scalar_plain_python"] = timed(lambda: plain(0.13, -0.21), 7, calls)
    one = np.array([[0.13, -0.21]])
    out["qk_scalar_grid_interpolator"] = timed(lambda: rgi(one), 5, calls // 10)
    out["qk_scalar_max_diff_plain_python"] = max(abs(a - b) for a, b in zip(
        m.twist(0.13, -0.21), plain(0.13, -0.21)))
    out["qk_scalar_seconds"] = out["qk_scalar"]["median"]
    out["qk_scalar_over_plain_python"] = (out["qk_scalar"]["median"]
                                          / out["qk_scalar_plain_python"]["median"])
    # the numpy path against plain numpy bilinear code (arrays below the kernel's size)
    nb = bl.numpy_bilinear(m)
    s1, s2 = q1[:4000], q2[:4000]
    out["qk_numpy_path_4000"] = timed(lambda: m.twist(s1, s2), 7, 20)   # auto: numpy
    out["qk_plain_numpy_4000"] = timed(lambda: nb(s1, s2), 7, 20)
    out.update(_ratio("numpy_twist_over_plain", out["qk_numpy_path_4000"],
                      out["qk_plain_numpy_4000"]))
    return out


# ----- 5. numpy RK4 fallback --------------------------------------------------------
def bench_numpy_rk4(robot, quick: bool) -> dict:
    ch = robot.chassis()
    n = 10_000
    rng = np.random.default_rng(3)
    v1, v2 = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    h = default_step(ch)
    steps = 10 if quick else 20
    ours = timed(lambda: ss.simulate_batch(robot, (v1, v2), steps * h, dt=h,
                                           sample_dt=steps * h, backend="numpy",
                                           method="rk4"), 5)
    plain = timed(lambda: bl.numpy_rk4(ch, v1, v2, h, steps), 5)
    return {"numpy_rk4_10000": ours, "plain_numpy_rk4_10000": plain,
            **_ratio("numpy_rk4_over_plain", ours, plain)}


# ----- 6. the command line ----------------------------------------------------------
def bench_cli(quick: bool) -> dict:
    def run(args):
        subprocess.run([sys.executable, *args], check=True, stdout=subprocess.DEVNULL)

    run(["-m", "skidsteer", "--help"])                # warm the OS file cache
    t_help = timed(lambda: run(["-m", "skidsteer", "--help"]), 5 if quick else 9)
    t_pass = timed(lambda: run(["-c", "pass"]), 5 if quick else 9)
    return {"cli_help": t_help, "cli_python_startup": t_pass,
            "cli_help_seconds": t_help["median"],
            "cli_help_over_python": t_help["median"] / t_pass["median"]}


# ----- 7. beside a busy process -------------------------------------------------------
_BUSY = "while True:\n    pass\n"


def _cli_map(out: Path, n: int):
    """``skidsteer map`` of an n x n grid over -2..2 m/s in a fresh process (the command a
    user runs: start-up, numba's cached kernels loaded, the solve, the CSV written)."""
    step = 4.0 / (n - 1)
    def run():
        subprocess.run([sys.executable, "-m", "skidsteer", "map", "--v1", f"-2:2:{step:.9g}",
                        "--v2", f"-2:2:{step:.9g}", "--format", "csv", "-o", str(out)],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return run


def _wall(fn, number: int) -> float:
    """Wall time per call of ``number`` calls of ``fn``, s."""
    t0 = time.perf_counter()
    for _ in range(number):
        fn()
    return (time.perf_counter() - t0) / number


def bench_contention(robot, quick: bool) -> dict:
    """Each command idle and beside one busy process (a Python loop on one core, another
    user's job): the ratio of the wall times, medians of 5 idle and 5 busy runs taken in
    turn. A thread team that spins while it
    waits for its slowest thread collapses here; the goal is at most 2x (issue 23), the
    CI floor 3x (``busy_over_idle_max``, the worst command)."""
    import tempfile

    ax = np.linspace(-2.0, 2.0, 300 if quick else 1000)
    V1, V2 = np.meshgrid(ax, ax, indexing="ij")
    P1, P2 = np.meshgrid(paper_axis(), paper_axis(), indexing="ij")
    m = SteadyStateMap.build(robot)
    rng = np.random.default_rng(7)
    q1, q2 = rng.uniform(-0.5, 0.5, 10 ** 6), rng.uniform(-0.5, 0.5, 10 ** 6)
    times, S1, S2 = _schedule(200, 10.0)
    sched = Schedule(times, S1, S2)
    be = fast.resolve_backend("auto")
    tmp = Path(tempfile.mkdtemp(prefix="skidsteer-bench-"))
    cmds = {"paper_grid": (lambda: solve_steady_state(robot, P1, P2, backend=be), 300),
            "map": (lambda: solve_steady_state(robot, V1, V2), 1),
            "queries": (lambda: m.twist(q1, q2), 1),
            "batch": (lambda: ss.simulate_batch(robot, sched, 10.0, sample_dt=0.1), 1),
            "cli_map": (_cli_map(tmp / "map.csv", 101 if quick else 401), 1)}
    cmds["cli_map"][0]()                              # the OS file cache, numba's cache
    out = {}
    try:
        for k, (f, n) in cmds.items():
            # idle and busy repeats alternate, so that a change of the machine's other
            # load during the run moves both sides alike
            idle, busy = [], []
            for _ in range(5):
                idle.append(_wall(f, n))
                busy_proc = subprocess.Popen([sys.executable, "-c", _BUSY])
                try:
                    time.sleep(0.3)
                    busy.append(_wall(f, n))
                finally:
                    busy_proc.kill()
                    busy_proc.wait()
            t_idle, t_busy = statistics.median(idle), statistics.median(busy)
            out[f"busy_over_idle_{k}"] = t_busy / t_idle
            out[f"contention_{k}_idle_seconds"] = t_idle
    finally:
        for f in tmp.iterdir():
            f.unlink()
        tmp.rmdir()
    out["busy_over_idle_max"] = max(out[f"busy_over_idle_{k}"] for k in cmds)
    return out


# ----- report -------------------------------------------------------------------------
def table(res: dict) -> str:
    lines = [f"{'figure':<34} {'value':>11} {'unit':<10} {'goal':<9} result", "-" * 72]
    for key, (goal, test, unit) in GOALS.items():
        if key not in res:
            lines.append(f"{key:<34} {'n/a':>11} {unit:<10} {goal:<9} not measured")
            continue
        v = res[key]
        text = f"{v:.3g}" if isinstance(v, float) else str(v)
        verdict = "" if test is None else ("pass" if test(v) else "FAIL")
        lines.append(f"{key:<34} {text:>11} {unit:<10} {goal:<9} {verdict}")
    return "\n".join(lines)


def rows(res: dict) -> str:
    """Each timed row: median and spread."""
    out = [f"{'row (s per call)':<34} {'median':>10} {'min':>10} {'max':>10} {'cpu':>10}",
           "-" * 78]
    for k, v in res.items():
        if isinstance(v, dict) and "median" in v:
            out.append(f"{k:<34} {v['median']:>10.4g} {v['min']:>10.4g} {v['max']:>10.4g} "
                       f"{v.get('cpu_median', float('nan')):>10.4g}")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="smaller baselines (about 15-25 s on 2 cores)")
    ap.add_argument("--curves", action="store_true",
                    help="also measure the integrators' accuracy-cost curves")
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    ap.add_argument("--gate", action="store_true",
                    help="exit 1 if a ratio of FLOORS is below its floor (CI)")
    ap.add_argument("--contention", action="store_true",
                    help="also time each command beside one busy process (--gate does)")
    ap.add_argument("--save", type=Path, help="also write the JSON figures to this file")
    args = ap.parse_args(argv)

    robot = ss.Robot.preset("utar")
    t0 = time.perf_counter()
    load_start = load()
    if fast.resolve_backend("auto") == "numba":
        ss.warm_up()                                # compile or load the kernel cache
    res = {"quick": args.quick, "machine": machine(), "load_average_start": load_start,
           "warm_up_seconds": time.perf_counter() - t0}
    for part in (bench_paper_grid, bench_map, bench_batch, bench_qk, bench_numpy_rk4):
        res.update(part(robot, args.quick))
    res.update(bench_cli(args.quick))
    if (args.contention or args.gate) and fast.resolve_backend("auto") == "numba":
        res.update(bench_contention(robot, args.quick))
    if args.curves:
        res["curves"] = accuracy_cost_curves(robot, args.quick)
    res["load_average_end"] = load()
    res["passed"] = {k: bool(t(res[k])) for k, (_g, t, _u) in GOALS.items()
                     if t is not None and k in res}
    res["gate"] = {k: bool(t(res[k])) for k, (_f, t) in FLOORS.items() if k in res}
    res["total_seconds"] = time.perf_counter() - t0
    failed = [f"{k} = {res[k]:.3g} (floor {FLOORS[k][0]})" for k, ok in res["gate"].items()
              if not ok]
    if args.save:
        from skidsteer.base.io import atomic_write

        atomic_write(args.save, json.dumps(res, indent=1) + "\n")
    if args.json:
        print(json.dumps(res, indent=1))
    else:
        report(res)
    if args.gate:
        if failed:
            print("benchmark gate FAILED: " + "; ".join(failed), file=sys.stderr)
            return 1
        print(f"benchmark gate passed ({len(res['gate'])} ratios above their floors)",
              file=sys.stderr)
    return 0


def report(res: dict) -> None:
    """Print the figures as tables."""
    mi = res["machine"]
    print(f"skidsteer benchmarks ({'quick' if res['quick'] else 'full'}), backend "
          f"{mi['backend']}, {mi['cores']} cores, {mi.get('cpu', '?')}; load average "
          f"{res['load_average_start']} at the start, {res['load_average_end']} at the end")
    print(table(res))
    print()
    print(rows(res))
    if "batch_sim_rel_error" in res:
        print(f"\nbatch: {res['batch_sim_robots']} robots x 10 s, "
              f"{res['batch_sim_integrator']} rtol "
              f"{res['batch_sim_rtol']:g}, {res['batch_sim_steps_per_robot']:.0f} steps a "
              f"robot; LSODA rtol 1e-8 one by one ({res['batch_sim_checked_robots']} "
              f"robots), both against LSODA rtol 1e-12")
    print(f"paper grid: root wrong at {res['paper_grid_root_wrong_points']} points, fsolve "
          f"at {res['paper_grid_fsolve_wrong_points']} (of 121; off by > 1e-6 or failed)")
    for name, pts in res.get("curves", {}).items():
        print(f"curve {name}: " + "; ".join(
            f"{p['setting']} {p['seconds_per_robot_second']:.3g} s/robot-s "
            f"err {p['rel_error']:.2g}" for p in pts))
    print(f"total {res['total_seconds']:.0f} s")


if __name__ == "__main__":
    sys.exit(main())
