"""Fit each tyre law to the shipped DRIVE sets with the existing ``fit_dynamic``; print the
v_x, v_y, yaw-rate RMSE in-sample (all moving windows) and held out (fit on a seeded random
half, scored on the other half). doc/robots.md quotes the output.

For the anisotropic law the fit also frees ``friction_lateral`` (search 0.05..5) and
``slip_stiffness_lateral`` (C_y, 1e-3..1e3 times the start), candidates of ``fit_dynamic``
for that law.

    PYTHONPATH=src python doc/scripts/drive_tyre_laws.py
"""

from __future__ import annotations

import sys

import numpy as np

import skidsteer as cal
from skidsteer.calibration.logs import load_steady_csv

LATERAL = ("friction_lateral", "slip_stiffness_lateral")


LAWS = {
    "coulomb": ({}, None),
    "anisotropic": ({"tyre_law": "anisotropic"},
                    ("wheelbase", "cog_position", "friction", "slip_stiffness") + LATERAL),
    "janosi-hanamoto": ({"tyre_law": "janosi-hanamoto"}, None),
}


def run(dataset: str) -> None:
    w = load_steady_csv(dataset).moving()
    base = cal.dataset_robot(dataset)
    rng = np.random.default_rng(0)
    train = rng.permutation(len(w)) < len(w) // 2
    for law, (kw, free) in LAWS.items():
        start = base.replace(**kw)
        if law == "anisotropic":
            start = start.replace(friction_lateral=start.friction,
                                  slip_stiffness_lateral=start.slip_stiffness)
        row = [dataset, law]
        pred0 = cal.predict(start, w).rmse(w)
        row.append("pred %.3f/%.3f/%.3f" % (pred0["v_x"], pred0["v_y"], pred0["yaw_rate"]))
        fit = cal.fit_dynamic(w, start, free=free)
        r = fit.rmse
        row.append("in %.3f/%.3f/%.3f" % (r["v_x"], r["v_y"], r["yaw_rate"]))
        half = cal.fit_dynamic(w.subset(train), start, free=free)
        test = w.subset(~train)
        h = half.predict(test.v_left, test.v_right).rmse(test)
        row.append("held-out %.3f/%.3f/%.3f (n=%d)" % (h["v_x"], h["v_y"], h["yaw_rate"],
                                                       h["n"]))
        params = {k: round(v, 4) for k, v in fit.parameters.items()
                  if k in fit.identifiable}
        row.append(str(params))
        print(" | ".join(row), flush=True)


if __name__ == "__main__":
    for name in (sys.argv[1:] or ["warthog_asphalt", "husky_deflated_tile"]):
        run(name)
