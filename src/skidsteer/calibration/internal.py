"""Helpers shared by the modules of :mod:`skidsteer.calibration` (internal: not part of the
public API, no compatibility promise); here so that no module imports another's private
names.

- :func:`clean_json`: plain, JSON-safe data (fit files, reports);
- :func:`check_windows`, :func:`measured`: the windows a fit uses and its measured channels;
- :func:`mad_sigma`: the robust residual scale of :mod:`skidsteer.calibration.robust`;
- :func:`model_form`: the between-bin (model-form) spread of b_eq (DerSimonian-Laird);
- :func:`import_rosbags`: the bag reader, from the ``[ros]`` extra.
"""

from __future__ import annotations

import math

import numpy as np

from ..base.errors import InputError
from .windows import SteadyWindows

__all__ = ["CHANNELS", "MAD_TO_SIGMA", "clean_json", "check_windows", "measured", "mad_sigma", "model_form",
           "import_rosbags"]

#: The twist channels every fit predicts: m/s, m/s, rad/s.
CHANNELS = ("v_x", "v_y", "yaw_rate")
MAD_TO_SIGMA = 1.4826   # sigma of a Gaussian from its median absolute deviation


def clean_json(obj):
    """JSON-safe plain data: numpy scalars to floats, non-finite floats to None."""
    if isinstance(obj, dict):
        return {str(k): clean_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [clean_json(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return clean_json(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else None
    return obj


def check_windows(windows: SteadyWindows, need: int) -> SteadyWindows:
    """The moving windows of ``windows``, refusing other objects and fewer than ``need``."""
    if not isinstance(windows, SteadyWindows):
        raise InputError("windows", "must be a SteadyWindows table", type(windows).__name__)
    mov = windows.moving()
    if len(mov) < need:
        raise InputError("windows", f"needs at least {need} moving windows to fit", len(mov))
    return mov


def measured(w: SteadyWindows, channels=CHANNELS) -> np.ndarray:
    """The measured channels (m/s, m/s, rad/s by default) stacked, shape (C, N)."""
    return np.stack([getattr(w, c) for c in channels])


def mad_sigma(r: np.ndarray, floor: np.ndarray) -> np.ndarray:
    """Robust scale of each channel of ``r`` (C, N): 1.4826 x its median absolute deviation,
    at least ``floor`` (C,); channel units."""
    med = np.median(np.abs(r - np.median(r, axis=-1, keepdims=True)), axis=-1)
    return np.maximum(MAD_TO_SIGMA * med, floor)


def import_rosbags():
    """rosbags' ``AnyReader`` and a ROS 2 Humble type store (the ``[ros]`` extra)."""
    from ..base.deps import require

    highlevel = require("rosbags.highlevel", "to read ROS bags")
    typesys = require("rosbags.typesys", "to read ROS bags")
    return highlevel.AnyReader, typesys.get_typestore(typesys.Stores.ROS2_HUMBLE)


def model_form(bins: list[dict]) -> tuple[float, float]:
    """``(tau, sigma_mf)``, m: the DerSimonian-Laird between-bin standard deviation of b_eq,
    and the model-form term it adds to the pooled b_eq's standard error,
    ``sigma_mf^2 = 1 / sum 1/(s_j^2 + tau^2) - 1 / sum 1/s_j^2`` (random- minus fixed-effect
    variance of the pooled value)."""
    b = np.array([x["b_eq"] for x in bins])
    s = np.array([x["b_eq_sigma"] for x in bins])
    ok = np.isfinite(s) & (s > 0)
    if np.count_nonzero(ok) < 2:
        return 0.0, 0.0
    b, s = b[ok], s[ok]
    wt = 1 / s ** 2
    mu = float(np.sum(wt * b) / wt.sum())
    q = float(np.sum(wt * (b - mu) ** 2))
    denom = float(wt.sum() - np.sum(wt ** 2) / wt.sum())
    tau2 = max(0.0, (q - (b.size - 1)) / denom) if denom > 0 else 0.0
    var_re = 1 / float(np.sum(1 / (s ** 2 + tau2)))
    var_fe = 1 / float(wt.sum())
    return math.sqrt(tau2), math.sqrt(max(var_re - var_fe, 0.0))
