"""Fit the terrain library to the shipped DRIVE sets and score prediction from dimensions
(issue 19); prints the tables of doc/fidelity.md.

For each shipped set: the yaw-rate RMSE (rad/s) of the ideal drive (the data set's nominal
track), the vendor's odometry multiplier (where the preset has one), the map from the
robot's dimensions with the paper's default parameters, the map with the terrain fitted
on that set ("in-terrain"), the same physics' own equivalent drive (b_eq at spin in place,
eq. 3.2), a constant b_eq fitted on the set, and leave-one-data-set-out (LOO): the terrain's
parameters fitted on the *other* sets only (a set whose terrain has no other data falls back
to the firm-ground mean of the other fits; labelled so). Then v_y (map vs predicting 0), the
forward gain, and the first-window deficit after a command change, with the robot's own lag
from the gyro and the localisation lag from the lidar-minus-gyro deficit.

    PYTHONPATH=src python doc/scripts/fidelity.py [--fit]

``--fit`` refits the terrain parameters (about a minute) and prints them; without it the
shipped terrain files are used for the in-terrain rows.
"""

from __future__ import annotations

import sys

import numpy as np
from scipy.optimize import least_squares

from skidsteer.calibration.fits import fit_equivalent
from skidsteer.calibration.logs import DATASET_CONTEXT, DATASETS, load_steady_csv
from skidsteer.calibration.prediction import ideal_drive, predict
from skidsteer.model.presets import VENDOR_ODOMETRY
from skidsteer.model.robot import Robot
from skidsteer.model.terrain import Terrain, apply_terrain, get_terrain
from skidsteer.solve.steady import solve_steady_state

SETS = ("warthog_asphalt", "warthog_sand", "husky_deflated_tile", "husky_wetgrass")
FIRM = ("warthog_asphalt", "husky_deflated_tile")
#: fitted parameters and their bounds
PARAMS = (("friction", 0.05, 3.0), ("friction_lateral", 0.05, 4.0),
          ("rolling_resistance", 0.0, 0.45))


def rms(e):
    e = np.asarray(e, float)
    return float(np.sqrt(np.mean(e * e)))


def windows(name):
    return load_steady_csv(name).moving()


def terrain_from(x, base: Terrain) -> Terrain:
    return base.replace(**{k: float(v) for (k, _, _), v in zip(PARAMS, x)})


def fit_terrain(names, base: Terrain) -> tuple[Terrain, float]:
    """Terrain parameters minimising yaw-rate and v_x residuals (each over its data
    spread) on the sets ``names`` together."""
    data = [(Robot.preset(DATASET_CONTEXT[n][0]), windows(n)) for n in names]

    def res(x):
        ter = terrain_from(x, base)
        out = []
        for rob, w in data:
            p = predict(apply_terrain(rob, ter), w)
            ey = np.where(p.converged, p.yaw_rate - w.yaw_rate, 1.0) / np.std(w.yaw_rate)
            ex = np.where(p.converged, p.v_x - w.v_x, 1.0) / np.std(w.v_x)
            out += [ey / np.sqrt(ey.size), 0.5 * ex / np.sqrt(ex.size)]
        return np.concatenate(out)

    x0 = [getattr(base, k) for k, _, _ in PARAMS]
    lo = [a for _, a, _ in PARAMS]
    hi = [b for _, _, b in PARAMS]
    x0 = np.clip(x0, np.add(lo, 1e-6), np.subtract(hi, 1e-6))
    r = least_squares(res, x0, bounds=(lo, hi), x_scale=[0.3, 0.3, 0.05], diff_step=1e-3,
                      max_nfev=60)
    return terrain_from(r.x, base), float(r.cost)


def spin_b_eq(robot) -> float:
    st = solve_steady_state(robot, -0.25, 0.25)
    return 0.5 / float(st.yaw_rate)


def scores(name, ter: Terrain):
    """Map and its equivalent drive with terrain ``ter`` on set ``name``."""
    w = windows(name)
    rob = apply_terrain(Robot.preset(DATASET_CONTEXT[name][0]), ter)
    p = predict(rob, w)
    beq = spin_b_eq(rob)
    return {"map": p.rmse(w), "eq": rms((w.v_right - w.v_left) / beq - w.yaw_rate),
            "b_eq": beq, "pred": p}


def gain(vx, vl, vr):
    vf = (vl + vr) / 2
    keep = (np.abs(vf) > 0.2 * np.abs(vf).max()) & np.isfinite(vx)
    return float(np.sum(vx[keep] * vf[keep]) / np.sum(vf[keep] ** 2))


def step_windows(name):
    """Per command step with a steady second window (|yaw| > 0.2 rad/s): yaw rate of the
    window before the step (y0), of window 1 (transitory) and window 2, from lidar and gyro
    (gyro None without an IMU)."""
    from skidsteer.calibration.logs import _Table
    t = _Table(name + "_all")
    step = t.column("calib_step")
    yl, trans = t.column("yaw_rate"), t.column("transitory")
    yg = t.column("yaw_rate_imu") if t.rows[0]["yaw_rate_imu"] != "" else None
    idx = [i for i in np.flatnonzero(trans == 1)
           if 0 < i < step.size - 1 and step[i + 1] == step[i] and abs(yl[i + 1]) > 0.2]
    idx = np.array(idx)
    g = None if yg is None else (yg[idx - 1], yg[idx], yg[idx + 1])
    return (yl[idx - 1], yl[idx], yl[idx + 1]), g


def deficit(y0, y1, y2):
    """First-window deficit, %: 1 - sum |window 1| / sum |window 2| (same sign as window 2)."""
    return 100 * (1 - np.sum(y1 * np.sign(y2)) / np.sum(np.abs(y2)))


def model_deficit(y0, y2, tau, delay=0.0):
    from skidsteer.model.inputs import lagged_window_mean
    return deficit(y0, lagged_window_mean(y0, y2, 2.0, tau, delay), y2)


def solve_for(target, f, lo, hi):
    """x in [lo, hi] with f(x) = target (bisection; f increasing); clipped at the ends."""
    if f(lo) >= target:
        return lo
    if f(hi) <= target:
        return hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < target else (lo, mid)
    return 0.5 * (lo + hi)


def lags(name):
    """(measured lidar deficit, gyro deficit, tau robot s, localisation delay s, n)."""
    lid, gyr = step_windows(name)
    dl = deficit(*lid)
    if gyr is None:
        return dl, float("nan"), float("nan"), float("nan"), lid[0].size
    dg = deficit(*gyr)
    tau = solve_for(dg, lambda x: model_deficit(gyr[0], gyr[2], x), 0.0, 2.0)
    delay = solve_for(dl, lambda d: model_deficit(lid[0], lid[2], tau, d), 0.0, 1.9)
    return dl, dg, tau, delay, lid[0].size


def main(argv):
    refit = "--fit" in argv
    fitted = {}
    if refit:
        for n in SETS:
            ter, cost = fit_terrain([n], get_terrain(DATASET_CONTEXT[n][1]))
            fitted[n] = ter
            print(f"fit {n}: " + ", ".join(f"{k} = {getattr(ter, k):.4g}"
                                             for k, _, _ in PARAMS) + f" (cost {cost:.4g})")
    print()
    print("| set | ideal drive | vendor odometry | map, paper defaults | map, terrain (in-terrain) "
          "| its equivalent drive | fitted constant b_eq | map, LOO terrain | LOO from |")
    print("|---|---|---|---|---|---|---|---|---|")
    rows = {}
    for n in SETS:
        w = windows(n)
        preset, tname = DATASET_CONTEXT[n]
        rob0 = Robot.preset(preset)
        ideal = ideal_drive(w, DATASETS[n][2]).rmse(w)["yaw_rate"]
        vend = VENDOR_ODOMETRY.get(preset)
        vend_r = ideal_drive(w, vend[0] * vend[1]).rmse(w)["yaw_rate"] if vend else np.nan
        default = predict(rob0, w).rmse(w)["yaw_rate"]
        ter = fitted.get(n, get_terrain(tname))
        s = scores(n, ter)
        const = fit_equivalent(w, robust=False).rmse["yaw_rate"]
        # leave this set out: fit the terrain on the other sets of its ground, or else on
        # the firm-ground sets other than this one
        others = [m for m in SETS if m != n and DATASET_CONTEXT[m][1] == tname]
        src = "same terrain, other sets" if others else "other firm-ground sets"
        if not others:
            others = [m for m in FIRM if m != n]
        loo_t, _ = fit_terrain(others, get_terrain(tname)) if refit else (
            _mean_terrain([fitted.get(m, get_terrain(DATASET_CONTEXT[m][1])) for m in others],
                          ter), 0)
        loo = scores(n, loo_t)
        rows[n] = dict(ideal=ideal, vendor=vend_r, default=default, map=s["map"]["yaw_rate"],
                       eq=s["eq"], const=const, loo=loo["map"]["yaw_rate"],
                       loo_eq=loo["eq"], s=s, loo_s=loo)
        print(f"| {n} | {ideal:.3f} | {vend_r:.3f} | {default:.3f} | {s['map']['yaw_rate']:.3f} "
              f"| {s['eq']:.3f} (b_eq {s['b_eq']:.3f} m) | {const:.3f} | "
              f"{loo['map']['yaw_rate']:.3f} | {src} |")
    print()
    print("Extended dynamic fit (calibration.fit_dynamic on the set itself, started from its "
          "terrain: mu_x, mu_y, c_rr free), yaw-rate RMSE in-sample:")
    print()
    print("| set | yaw RMSE | mu_x | mu_y | c_rr | at a bound | success | CPU s |")
    print("|---|---|---|---|---|---|---|---|")
    import time
    from skidsteer.calibration.dynamic import fit_dynamic
    for n in SETS:
        preset, tname = DATASET_CONTEXT[n]
        t0 = time.process_time()
        f = fit_dynamic(windows(n), apply_terrain(Robot.preset(preset), tname))
        cpu = time.process_time() - t0
        par = f.parameters
        print(f"| {n} | {f.rmse['yaw_rate']:.4f} | {par['friction']:.3f} | "
              f"{par['friction_lateral']:.3f} | {par['rolling_resistance']:.4f} | "
              f"{', '.join(f.at_bound) or 'none'} | {f.success} | {cpu:.1f} |")
    print()
    print("| set | v_y RMSE map (in-terrain) | map (LOO) | predicting v_y = 0 | forward gain data "
          "| map (in-terrain) | map (LOO) | ratio map/const (in) | ratio map/const (LOO) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for n in SETS:
        w = windows(n)
        r = rows[n]
        p, pl = r["s"]["pred"], r["loo_s"]["pred"]
        print(f"| {n} | {r['s']['map']['v_y']:.3f} | {r['loo_s']['map']['v_y']:.3f} | "
              f"{rms(w.v_y):.3f} | {gain(w.v_x, w.v_left, w.v_right):.3f} | "
              f"{gain(p.v_x, w.v_left, w.v_right):.3f} | {gain(pl.v_x, w.v_left, w.v_right):.3f}"
              f" | {r['map'] / r['const']:.2f} | {r['loo'] / r['const']:.2f} |")
    print()
    print("| set | first-window deficit, lidar (%) | gyro (%) | robot lag tau from gyro (s) "
          "| localisation lag (s) | steps |")
    print("|---|---|---|---|---|---|")
    lag = {n: lags(n) for n in SETS}
    for n in SETS:
        dl, dg, tau, delay, k = lag[n]
        print(f"| {n} | {dl:.1f} | {dg:.1f} | {tau:.3f} | {delay:.3f} | {k} |")
    print()
    print("Cross-check, the robot's lag carried to the robot's other terrain (same localisation "
          "lag identification), predicted vs measured lidar deficit:")
    for a, b in (("warthog_asphalt", "warthog_sand"), ("warthog_sand", "warthog_asphalt")):
        tau = lag[a][2]
        lid, gyr = step_windows(b)
        pg = model_deficit(gyr[0], gyr[2], tau)
        pl = model_deficit(lid[0], lid[2], tau, lag[b][3])
        print(f"- tau from {a} ({tau:.3f} s) on {b}: gyro deficit {pg:.1f} % (measured "
              f"{lag[b][1]:.1f} %), lidar {pl:.1f} % (measured {lag[b][0]:.1f} %)")


def _mean_terrain(ters, base):
    return base.replace(**{k: float(np.mean([getattr(t, k) for t in ters]))
                           for k, _, _ in PARAMS})


if __name__ == "__main__":
    main(sys.argv[1:])
