"""Calibration: wall times of the commands (issue 14, "Fast, with progress") and the full
coverage study of the stated uncertainties (issue 14, "Honest uncertainties").

Usage::

    python benchmarks/calibration.py              # timings, then the coverage study
    python benchmarks/calibration.py --speed      # timings only (about 30 s)
    python benchmarks/calibration.py --coverage   # coverage only (about 3 minutes on 2 cores)
    python benchmarks/calibration.py --dynamic    # the dynamic fit's coverage (about 30 min)

Timings are of fresh processes (``python -m skidsteer ...``), median of 3, after one run
that fills numba's on-disk cache (compile time is not counted). The coverage study
calibrates simulated logs of robots with known parameters
(:func:`skidsteer.calibration.synthetic.coverage_study`) and prints, per parameter, the
fraction of robots whose one-sigma interval holds the truth (68 % ideally) and the median
``|error| / sigma`` (0.674 ideally), over several seeds and conditions.

``--dynamic`` measures the dynamic fit's one-sigma coverage
(:func:`skidsteer.calibration.synthetic.dynamic_coverage`): simulated logs fitted by
halves, against the truth and half against half, for the paper's law (robots of
:func:`~skidsteer.calibration.synthetic.draw_robots` from U.T.A.R.) and the extended
physics (:func:`~skidsteer.calibration.synthetic.draw_terrain_robots` from U.T.A.R. on
gravel), several seeds; then the shipped DRIVE sets half against half
(doc/calibration.md, "The dynamic fit's uncertainty").
"""

from __future__ import annotations

import argparse
import os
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

COMMANDS = [
    ("calibrate warthog_asphalt (all models)", ["calibrate", "warthog_asphalt"]),
    ("calibrate husky_deflated_tile (all models)", ["calibrate", "husky_deflated_tile"]),
    ("calibrate warthog_asphalt --cv 5", ["calibrate", "warthog_asphalt", "--cv", "5"]),
    # issue 19: the extended dynamic fit (friction-ellipse, rolling resistance) on 200
    # real windows; goal <= 10 s
    ("calibrate warthog_sand --terrain sand --model dynamic",
     ["calibrate", "warthog_sand", "--robot", "warthog", "--terrain", "sand",
      "--model", "dynamic"]),
    ("predict --robot warthog --terrain asphalt", ["predict", "--robot", "warthog",
                                                  "--terrain", "asphalt",
                                                  "warthog_asphalt"]),
    ("equivalent --vary (2000 robots)", ["equivalent", "--vary", "friction=0.4:0.9",
                                         "--vary", "cog_position=0.45:0.55"]),
]


def wall(args, repeat=3) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "skidsteer", *args], check=False,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def speed() -> None:
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        fit = Path(tmp) / "fit.json"
        subprocess.run([sys.executable, "-m", "skidsteer", "calibrate", "warthog_asphalt",
                        "-o", str(fit)], check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)          # also fills numba's cache
        rows = COMMANDS + [("predict --fit (2000 bootstrap replicates)",
                            ["predict", "--fit", str(fit), "husky_deflated_tile"])]
        print(f"{'command':<46} {'wall [s]':>9}")
        for label, args in rows:
            print(f"{label:<46} {wall(args):>9.2f}")


def coverage() -> None:
    import numpy as np

    from skidsteer.calibration.synthetic import coverage_study

    cases = [("realistic (tests): v_max 1.0 m/s, detector on", {}, (0, 100, 200)),
             ("fast: v_max 1.5 m/s", {"v_max": 1.5}, (300,)),
             ("slow: v_max 0.6 m/s", {"v_max": 0.6}, (400,)),
             ("transients not filtered (max_std None)", {"max_std": None}, (500,))]
    names = ("b_eq", "wheelbase", "cog_position", "friction")
    print(f"{'condition':<46} {'seed':>5} {'n':>4} " +
          " ".join(f"{k:>16}" for k in names))
    for label, kw, seeds in cases:
        for seed in seeds:
            t = time.perf_counter()
            r = coverage_study(150, seed=seed, **kw)
            cells = []
            for k in names:
                z = r["z"].get(k)
                cells.append(f"{r['coverage'][k]:>6.2f} ({np.median(np.abs(z)):.2f}) n{z.size:<3d}"
                             if z is not None else f"{'-':>16}")
            print(f"{label:<46} {seed:>5} {150:>4} " + " ".join(f"{c:>16}" for c in cells) +
                  f"   {time.perf_counter() - t:.0f} s", flush=True)
    print("cells: fraction of robots whose 1-sigma interval holds the truth (median "
          "|error|/sigma), robots where the parameter was fitted")


def _cell(z) -> str:
    import numpy as np

    z = np.abs(np.asarray(z))
    return f"{np.mean(z < 1):.2f} ({np.median(z):.2f}) n{z.size}"


def dynamic(robots: int = 30, paper_seeds=(1, 2, 3, 4, 5, 6, 7), extended_seeds=(11, 12, 13),
            n_windows: int = 160) -> None:
    """The dynamic fit's coverage on simulated logs (truth, halves) and on the shipped sets
    (halves), printed as one line per seed and pooled per parameter."""
    import math

    import numpy as np

    from skidsteer.calibration.dynamic import fit_dynamic
    from skidsteer.calibration.logs import DATASET_CONTEXT, load_steady_csv
    from skidsteer.calibration.synthetic import (draw_robots, draw_terrain_robots,
                                                 dynamic_coverage)
    from skidsteer.model.robot import Robot
    from skidsteer.model.terrain import apply_terrain

    cases = [("paper's law, from U.T.A.R.", paper_seeds,
              lambda s: (draw_robots(robots, seed=s), "utar")),
             ("extended physics, from U.T.A.R. on gravel", extended_seeds,
              lambda s: (draw_terrain_robots(robots, seed=s),
                         apply_terrain(Robot.preset("utar"), "gravel")))]
    print(f"{robots} robots of {n_windows} windows a seed, fitted by halves; cells: fraction "
          "within one sigma (median |z|) n")
    for label, seeds, make in cases:
        pooled_t: dict = {}
        pooled_h: dict = {}
        for seed in seeds:
            t = time.perf_counter()
            fleet, start = make(seed)
            r = dynamic_coverage(fleet, start, n_windows=n_windows, seed=seed + 1)
            for k, v in r["z_truth"].items():
                pooled_t.setdefault(k, []).extend(v)
            for k, v in r["z_half"].items():
                pooled_h.setdefault(k, []).extend(v)
            zt = np.concatenate(list(r["z_truth"].values()))
            zh = np.concatenate(list(r["z_half"].values()))
            print(f"{label:<44} seed {seed:>3}: truth {_cell(zt):<20} halves {_cell(zh):<20}"
                  f" {time.perf_counter() - t:.0f} s", flush=True)
        for k in pooled_t:
            print(f"{label:<44} {k:>18}: truth {_cell(pooled_t[k]):<20} halves "
                  f"{_cell(pooled_h.get(k, [])):<20}")
        print(f"{label:<44} {'all, pooled':>18}: truth "
              f"{_cell(np.concatenate(list(pooled_t.values()))):<20} halves "
              f"{_cell(np.concatenate(list(pooled_h.values()))):<20}")
    z = []
    for name in ("warthog_asphalt", "warthog_sand", "husky_deflated_tile", "husky_wetgrass"):
        preset, terrain = DATASET_CONTEXT[name]
        w = load_steady_csv(name).moving()
        idx = np.arange(len(w))
        halves = (w.subset(idx[:len(w) // 2]), w.subset(idx[len(w) // 2:]))
        for rob in (Robot.preset(preset), apply_terrain(Robot.preset(preset), terrain)):
            a, b = (fit_dynamic(h, rob) for h in halves)
            z += [(a.parameters[k] - b.parameters[k]) /
                  math.hypot(a.uncertainty[k], b.uncertainty[k])
                  for k in a.uncertainty.keys() & b.uncertainty.keys()]
    print(f"{'shipped DRIVE sets, preset and preset with terrain':<44} halves {_cell(z)}, "
          f"max {np.max(np.abs(z)):.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", action="store_true")
    ap.add_argument("--coverage", action="store_true")
    ap.add_argument("--dynamic", action="store_true")
    a = ap.parse_args()
    both = not (a.speed or a.coverage or a.dynamic)
    if a.speed or both:
        speed()
    if a.coverage or both:
        coverage()
    if a.dynamic or both:
        dynamic()


if __name__ == "__main__":
    main()
