"""1-sigma coverage of the equivalent fit's b_eq and forward gain, and of every icr and
linear parameter, on held-out halves of the real DRIVE sets (issue 20: 58-78 %): the
difference of two disjoint halves' estimates over the combined sigma,
``z = (x_A - x_B) / sqrt(s_A^2 + s_B^2)``, should be within 1 in about 68 % of the
comparisons."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from skidsteer.calibration.calibrate import calibrate
from skidsteer.calibration.logs import load_steady_csv

DATA = Path(__file__).parent / "data" / "drive"
SETS = [("warthog_asphalt_2024_8_7_11h30s30_steady.csv", 1.13642),
        ("warthog_sand_2024_9_25_14h32s32_steady.csv", 1.13642),
        ("husky_deflated_tile_2023_12_12_16h16_steady.csv", 0.555)]


@pytest.mark.slow
def test_half_vs_half_coverage():
    z = {"b_eq": [], "forward_gain": [], "icr and linear": []}
    for name, track in SETS:
        for source in ("pose", "imu"):
            w = load_steady_csv(DATA / name, yaw_source=source).moving()
            i = np.arange(len(w))
            models = ("equivalent", "icr", "linear") if source == "pose" else ("equivalent",)
            # three ways to halve a run: in time, and in alternating blocks of 20 and 50
            for mask in (i < len(w) // 2, (i // 20) % 2 == 0, (i // 50) % 2 == 0):
                ra, rb = (calibrate(w.subset(m), track=track, models=models)
                          for m in (mask, ~mask))
                a, b = ra.fits["equivalent"], rb.fits["equivalent"]
                keys = ("b_eq", "forward_gain") if source == "pose" else ("b_eq",)
                for k in keys:
                    z[k].append((a.parameters[k] - b.parameters[k]) /
                                math.hypot(a.uncertainty[k], b.uncertainty[k]))
                for m in models[1:]:          # every fitted (and derived) parameter
                    fa, fb = ra.fits[m], rb.fits[m]
                    for k in fa.uncertainty.keys() & fb.uncertainty.keys():
                        z["icr and linear"].append(
                            (fa.parameters[k] - fb.parameters[k]) /
                            math.hypot(fa.uncertainty[k], fb.uncertainty[k]))
    for k, v in z.items():
        v = np.abs(np.array(v))
        assert 0.58 <= np.mean(v < 1) <= 0.78, (k, np.round(v, 2))
        assert 0.45 <= np.median(v) <= 0.95, (k, np.median(v))   # not covering by width
