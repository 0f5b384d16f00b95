"""Build the shipped data sets of ``src/skidsteer/data/`` from the DRIVE window tables.

The source tables (``<set>_steady.csv`` and ``<set>_all.csv``, one row per 2-s window, cut
from the public norlab-ulaval DRIVE / doughnut_calib ``torch_ready_dataframe.pkl`` files;
data/README.md gives repositories, commits and the BSD-3-Clause notice) carry two kinds of
lidar velocity: DRIVE's window means ``icp_vx, icp_vy, icp_omega`` (biased high by 2-21 %:
DRIVE holds each ICP velocity over the rows up to the *next* update, so the row mean is
weighted by the next interval) and least-squares slopes of the lidar pose over the rows
where a new ICP pose appears (``*_pose``), which agree with the gyro within 0-2 %. The
shipped files use the pose slopes as ``v_x, v_y, yaw_rate`` and keep DRIVE's biased
values as ``v_x_icp, v_y_icp, yaw_rate_icp`` for traceability.

Side speeds are the measured wheel speeds times the robot's wheel radius from its vendor
description (Warthog 0.3 m, Husky 0.1651 m: the presets' ``wheel_radius``), not DRIVE's
calibrated radius.

    python doc/scripts/make_datasets.py SOURCE_DIR

SOURCE_DIR holds the DRIVE window tables named as in SETS below.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

OUT = Path(__file__).resolve().parents[2] / "src" / "skidsteer" / "data"

#: shipped name -> (source stem, wheel radius m)
SETS = {
    "warthog_asphalt": ("warthog_asphalt_2024_8_7_11h30s30", 0.3),
    "warthog_sand": ("warthog_sand_2024_9_25_14h32s32", 0.3),
    "husky_deflated_tile": ("husky_deflated_tile_2023_12_12_16h16", 0.1651),
    "husky_wetgrass": ("husky_wetgrass_derived", 0.1651),
}

COLUMNS = ["window", "calib_step", "wheel_left_rad_s", "wheel_right_rad_s", "v_left",
           "v_right", "v_x", "v_y", "yaw_rate", "yaw_rate_imu", "cmd_left_rad_s",
           "cmd_right_rad_s", "v_x_icp", "v_y_icp", "yaw_rate_icp", "n_icp_updates"]


def _fmt(x: float) -> str:
    return "%.6g" % x


def convert(src: Path, name: str, stem: str, radius: float, kind: str) -> int:
    rows = list(csv.DictReader(open(src / f"{stem}_{kind}.csv", newline="")))
    timed = kind == "all" and "start_time" in rows[0]
    cols = COLUMNS + (["steady", "transitory"] if kind == "all" else []) + (
        ["t_start", "t_end"] if timed else [])
    out = []
    for r in rows:
        wl, wr = float(r["wheel_left_rad_s"]), float(r["wheel_right_rad_s"])
        o = {"window": r["window"], "calib_step": r["calib_step"],
             "wheel_left_rad_s": r["wheel_left_rad_s"],
             "wheel_right_rad_s": r["wheel_right_rad_s"],
             "v_left": _fmt(wl * radius), "v_right": _fmt(wr * radius),
             "v_x": r["v_x_pose"], "v_y": r["v_y_pose"], "yaw_rate": r["yaw_rate_pose"],
             "yaw_rate_imu": r["yaw_rate_imu"], "cmd_left_rad_s": r["cmd_left_rad_s"],
             "cmd_right_rad_s": r["cmd_right_rad_s"], "v_x_icp": r["v_x"],
             "v_y_icp": r["v_y"], "yaw_rate_icp": r["yaw_rate"],
             "n_icp_updates": r["n_icp_updates"]}
        if kind == "all":
            o.update(steady=r["steady"], transitory=r["transitory"])
        if timed:
            o.update(t_start=r["start_time"], t_end=r["end_time"])
        out.append(o)
    suffix = "steady" if kind == "steady" else "all"
    path = OUT / f"{name}_{suffix}.csv"
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, lineterminator="\n")
        w.writeheader()
        w.writerows(out)
    return len(out)


def main(argv) -> None:
    if len(argv) != 1:
        raise SystemExit(__doc__)
    src = Path(argv[0])
    for name, (stem, radius) in SETS.items():
        for kind in ("steady", "all"):
            n = convert(src, name, stem, radius, kind)
            print(f"{name}_{kind}.csv: {n} rows (from {stem}_{kind}.csv, r = {radius} m)")


if __name__ == "__main__":
    main(sys.argv[1:])
