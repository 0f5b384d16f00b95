"""Fit the terrain library to the shipped DRIVE sets and score prediction from dimensions
(issue 19); prints the tables of doc/fidelity.md.

For each shipped set: the yaw-rate RMSE (rad/s) of the ideal drive (the data set's nominal
track), the vendor's odometry multiplier (where the preset has one), the map from the
robot's dimensions with the paper's default parameters, the map with the set's shipped
terrain ("in-terrain"), the same physics' own equivalent drive (b_eq at spin in place,
eq. 3.2), a constant b_eq fitted on the set, and leave-one-data-set-out (LOO): one friction
pair fitted on the *other three* sets together (each with its own rolling resistance), the
scored ground's rolling resistance from the literature (no ground has a second set). Then
the extended dynamic fit, v_y (map vs predicting 0), the forward gain, the map's
sensitivity to friction, and the first-window deficit after a command change with the
robot's own lag (gyro) and the localisation's lag (lidar) identified separately.

    PYTHONPATH=src python doc/scripts/fidelity.py [--fit]

About five minutes (the four LOO fits). ``--fit`` also refits the terrain parameters
(shared and per set) and prints them; the shipped terrain files are used for the
in-terrain rows either way.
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

#: The extended dynamic fit's free parameters (calibration.dynamic).
_EXT = ("friction", "friction_lateral", "rolling_resistance")
SETS = ("warthog_asphalt", "warthog_sand", "husky_deflated_tile", "husky_wetgrass")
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


#: Rolling resistance of a ground from the literature, for a ground the fit has not seen
#: (leave-one-data-set-out): J. Y. Wong, Theory of Ground Vehicles, 4th ed., Wiley 2008,
#: Table 1.1 (after Bekker): concrete 0.015 (car tyres; asphalt and tile taken alike),
#: medium-hard soil 0.08 (car tyres; grass), sand 0.20-0.30 (tractor to car tyres; 0.25).
LITERATURE_C_RR = {"asphalt": 0.015, "tile": 0.015, "grass": 0.08, "sand": 0.25}


def fit_shared(names, start=(1.0, 1.3)) -> tuple[float, float, dict]:
    """One friction pair (mu_x, mu_y) shared by the sets ``names`` (of any robot and
    ground), a rolling resistance per set; the same residuals as :func:`fit_terrain`.
    Returns (mu_x, mu_y, {set: c_rr})."""
    data = [(n, Robot.preset(DATASET_CONTEXT[n][0]), windows(n)) for n in names]
    k = len(names)

    def res(x):
        out = []
        for i, (n, rob, w) in enumerate(data):
            ter = get_terrain(DATASET_CONTEXT[n][1]).replace(
                friction=x[0], friction_lateral=x[1], rolling_resistance=x[2 + i])
            p = predict(apply_terrain(rob, ter), w)
            ey = np.where(p.converged, p.yaw_rate - w.yaw_rate, 1.0) / np.std(w.yaw_rate)
            ex = np.where(p.converged, p.v_x - w.v_x, 1.0) / np.std(w.v_x)
            out += [ey / np.sqrt(ey.size), 0.5 * ex / np.sqrt(ex.size)]
        return np.concatenate(out)

    lo, hi = [0.05, 0.05] + [0.0] * k, [3.0, 4.0] + [0.45] * k
    r = least_squares(res, list(start) + [0.05] * k, bounds=(lo, hi),
                      x_scale=[0.3, 0.3] + [0.05] * k, diff_step=1e-3, max_nfev=30)
    return float(r.x[0]), float(r.x[1]), {n: float(c) for n, c in zip(names, r.x[2:])}


def loo_terrain(name) -> tuple[Terrain, tuple]:
    """The terrain for set ``name`` learnt without it: friction shared by the other sets
    (:func:`fit_shared`), the rolling resistance of its ground from the literature."""
    mx, my, crr = fit_shared([m for m in SETS if m != name])
    tname = DATASET_CONTEXT[name][1]
    ter = get_terrain(tname).replace(friction=mx, friction_lateral=my,
                                     rolling_resistance=LITERATURE_C_RR[tname])
    return ter, (mx, my, crr)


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


def boot_se(y, n=2000):
    """Bootstrap standard error of the first-window deficit over changes (seeded)."""
    from skidsteer.calibration.prediction import first_window_deficit
    rng = np.random.default_rng(19)
    return float(np.std([first_window_deficit(y[rng.integers(0, len(y), len(y))])
                         for _ in range(n)]))


def first_window_section():
    from skidsteer.calibration.prediction import (command_steps, first_window_deficit,
                                                  first_window_lags)
    print("| set | changes (same sign / reversing) | measured gyro (%) | measured lidar (%) "
          "| lidar, DRIVE's window means (%) | robot lag tau (s) | localisation lag (s) "
          "| lags on reversals tau, d (s) | predicted gyro (%) | predicted lidar (%) "
          "| difference (points) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    lag = {}
    for n in SETS:
        st = command_steps(n + "_all")
        src = ""
        if st.gyro is None:       # no gyro: both lags carried from the same robot's tile set
            t = lag["husky_deflated_tile"]
            r = first_window_lags(st, tau=t.tau, delay=t.delay)
            src = " (both from husky_deflated_tile)"
        else:
            r = first_window_lags(st)
        lag[n] = r
        same = st.same_sign()
        icp = first_window_deficit(command_steps(n + "_all", lidar_column="yaw_rate_icp")
                                   .lidar[same])
        g = (f"{r.measured['gyro']:.1f} +- {boot_se(st.gyro[same]):.1f}"
             if "gyro" in r.measured else "no gyro")
        pg = f"{r.predicted['gyro']:.1f}" if "gyro" in r.predicted else "-"
        diffs = [f"{r.predicted[c] - r.measured[c]:+.1f} {c}" for c in ("gyro", "lidar")
                 if c in r.measured]
        rev = ("-" if np.isnan(r.delay_reversing)
               else f"{r.tau_reversing:.2f}, {r.delay_reversing:.2f}")
        bound = lambda ok: "" if ok else " (at bound)"  # noqa: E731
        print(f"| {n} | {r.n_same} / {r.n_reversing} | {g} | {r.measured['lidar']:.1f} +- "
              f"{boot_se(st.lidar[same]):.1f} | {icp:.1f} | {r.tau:.2f}{bound(r.tau_ok)}{src} | "
              f"{r.delay:.2f}{bound(r.delay_ok)} | {rev} | {pg} | "
              f"{r.predicted['lidar']:.1f} | {', '.join(diffs)} |")
    print()
    print("Carried to the same robot's other ground (nothing identified on the scored set):")
    print()
    for a, b in (("warthog_asphalt", "warthog_sand"), ("warthog_sand", "warthog_asphalt"),
                 ("husky_deflated_tile", "husky_wetgrass")):
        r = first_window_lags(command_steps(b + "_all"), tau=lag[a].tau, delay=lag[a].delay)
        parts = [f"{c} {r.predicted[c]:.1f} % against {r.measured[c]:.1f} % "
                 f"({r.predicted[c] - r.measured[c]:+.1f} points)" for c in ("gyro", "lidar")
                 if c in r.measured]
        print(f"- lags of {a} on {b}: " + "; ".join(parts))
    st = {n: command_steps(n + "_all") for n in SETS if n.startswith("warthog")}
    icp = ", ".join(f"{n} {s.n_icp[:, 1].mean():.1f} in window 1 against "
                    f"{s.n_icp[:, 2].mean():.1f} in window 2" for n, s in st.items())
    print()
    print(f"Lidar poses per window (mean over changes): {icp}.")


def speed_section():
    """The in-terrain map's yaw rate over the measured one (least squares) per bin of the
    faster side speed."""
    bins = ((0, 1), (1, 2), (2, 3), (3, 4.5))
    print("| set | " + " | ".join(f"{a}-{b} m/s" for a, b in bins) + " |")
    print("|---|---|---|---|---|")
    for n in ("warthog_asphalt", "warthog_sand"):
        w = windows(n)
        preset, tname = DATASET_CONTEXT[n]
        p = predict(apply_terrain(Robot.preset(preset), tname), w)
        vmax = np.maximum(np.abs(w.v_left), np.abs(w.v_right))
        cells = []
        for a, b in bins:
            k = (vmax >= a) & (vmax < b) & p.converged
            g = np.sum(p.yaw_rate[k] * w.yaw_rate[k]) / np.sum(w.yaw_rate[k] ** 2)
            cells.append(f"{g:.3f} ({np.count_nonzero(k)})")
        print(f"| {n} | " + " | ".join(cells) + " |")


def sensitivity_section():
    print("| set | mu_x 0.15, mu_y 0.3 | 0.6, 0.8 | 1.0, 1.3 | 1.8, 2.4 |")
    print("|---|---|---|---|---|")
    for n in SETS:
        w = windows(n)
        preset, tname = DATASET_CONTEXT[n]
        const = fit_equivalent(w, robust=False).rmse["yaw_rate"]
        cells = []
        for mx, my in ((0.15, 0.3), (0.6, 0.8), (1.0, 1.3), (1.8, 2.4)):
            ter = get_terrain(tname).replace(friction=mx, friction_lateral=my)
            p = predict(apply_terrain(Robot.preset(preset), ter), w)
            cells.append(f"{p.rmse(w)['yaw_rate'] / const:.2f}")
        print(f"| {n} | " + " | ".join(cells) + " |")


def main(argv):
    refit = "--fit" in argv
    if refit:
        mx, my, crr = fit_shared(SETS)
        print(f"shared fit, all sets: mu_x = {mx:.4g}, mu_y = {my:.4g}, c_rr = "
              + ", ".join(f"{n} {c:.4g}" for n, c in crr.items()))
        for n in SETS:
            # one set at a time, from its shipped terrain (for comparison only)
            ter, cost = fit_terrain([n], get_terrain(DATASET_CONTEXT[n][1]))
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
        ter = get_terrain(tname)
        s = scores(n, ter)
        const = fit_equivalent(w, robust=False).rmse["yaw_rate"]
        # leave this set out: friction shared by the other three sets, the rolling
        # resistance of this ground from the literature
        loo_t, (mx, my, _) = loo_terrain(n)
        src = (f"mu_x {mx:.3f}, mu_y {my:.3f} (other three sets), c_rr "
               f"{loo_t.rolling_resistance:g} (literature)")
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
    print("| set | yaw RMSE | mu_x | mu_y | c_rr | at a bound | not identifiable | success "
          "| CPU s |")
    print("|---|---|---|---|---|---|---|---|---|")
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
              f"{', '.join(f.at_bound) or 'none'} | "
              f"{', '.join(k for k in _EXT if not f.identifiable.get(k, True)) or 'none'} | "
              f"{f.success} | {cpu:.1f} |")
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
    print("Friction sensitivity: the map's yaw RMSE over the fitted constant's, for one "
          "friction pair on every set (rolling resistance of the shipped terrain):")
    print()
    sensitivity_section()
    print()
    print("Speed dependence: the in-terrain map's yaw rate over the measured one (least "
          "squares, windows in brackets) per bin of the faster side speed:")
    print()
    speed_section()
    print()
    print("First-window deficit after a command change:")
    print()
    first_window_section()


if __name__ == "__main__":
    main(sys.argv[1:])
