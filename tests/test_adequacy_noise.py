"""The adequacy threshold relative to the data's noise (skidsteer.calibration.adequacy,
RMSE_TOLERANCE): a variation of chi between manoeuvre bins warns only when a constant chi
predicts the yaw rate more than 5 % worse than the best regressor tried."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from skidsteer.calibration.adequacy import RMSE_TOLERANCE, adequacy
from skidsteer.calibration.fits import fit_equivalent
from skidsteer.calibration.logs import load_steady_csv
from skidsteer.calibration.windows import SteadyWindows

DATA = Path(__file__).parent / "data" / "drive"


def _windows(noise, seed=0, n=300):
    # chi 1.5 on spins and tight turns (k < 1), 1.7 (+13 %) on arcs: eq. 3.2 per bin
    rng = np.random.default_rng(seed)
    vm = rng.uniform(-1, 1, n)
    dv = rng.uniform(-1.5, 1.5, n)
    vl, vr = vm - dv / 2, vm + dv / 2
    k = np.abs(vl + vr) / np.abs(vr - vl)
    b = np.where(k < 1, 1.5, 1.7) * 0.5
    yaw = dv / b + noise * rng.standard_normal(n)
    return SteadyWindows(vl, vr, vm + 0.01 * rng.standard_normal(n), 0 * vm, yaw)


def test_variation_within_the_noise_is_not_a_warning():
    for noise, warns in ((0.01, True), (0.6, False)):
        w = _windows(noise)
        fit = fit_equivalent(w, 0.5)
        a = adequacy(w, fit, 0.5)
        rm = a.extra["yaw_rmse"]
        assert (rm["equivalent"] > (1 + RMSE_TOLERANCE) * rm["best"]) == warns
        assert a.adequate != warns, (noise, a.message)


def test_drive_sets():
    # Warthog sand 2024-09-25 (pose columns): chi 9.8 % between curvature bins and the
    # constant chi within 3 % of the best regressor (linear map): adequate. Warthog asphalt
    # 2024-08-07: chi 12 % lower at 3.4-4.1 m/s and chi per speed bin 11 % better: a warning.
    sand = load_steady_csv(DATA / "warthog_sand_2024_9_25_14h32s32_steady.csv").moving()
    a = adequacy(sand, fit_equivalent(sand, 1.13642), 1.13642)
    assert a.adequate and a.extra["within_noise"]
    asphalt = load_steady_csv(DATA / "warthog_asphalt_2024_8_7_11h30s30_steady.csv").moving()
    a = adequacy(asphalt, fit_equivalent(asphalt, 1.13642), 1.13642)
    assert not a.adequate and "speed" in a.warnings[0]
