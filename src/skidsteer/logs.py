"""Recorded robot data: steady windows of measured side speeds and body twist.

A :class:`SteadyWindows` table holds one row per window in which a constant command was held
and the robot had settled: mean measured side speeds and mean body twist. The DRIVE data
sets shipped in ``skidsteer/data`` (see its README for source and license) are in this
form and load with :func:`load_steady_csv` as they are.

CSV columns (SI units; extra columns are ignored):

| column | unit | meaning |
|---|---|---|
| ``v_left``, ``v_right`` | m/s | side circumferential speeds |
| ``wheel_left_rad_s``, ``wheel_right_rad_s`` | rad/s | used with a wheel radius when ``v_left``/``v_right`` are absent |
| ``v_x``, ``v_y`` | m/s | body-frame velocity (x forward, y left) |
| ``yaw_rate`` | rad/s | counter-clockwise positive |
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError, check_finite

__all__ = ["SteadyWindows", "load_steady_csv", "dataset_path", "DATASETS"]

#: Shipped data sets: name -> (file, wheel radius m, nominal track m, vendor track m,
#: vendor wheelbase m, robot mass kg). From the DRIVE data sets (data/README.md).
DATASETS = {
    "warthog_asphalt": ("warthog_asphalt_steady.csv", 0.30, 1.08, 1.136, 0.915, 260.0),
    "husky_deflated_tile": ("husky_deflated_tile_steady.csv", 0.165, 0.55, 0.571, 0.512, 50.0),
}


@dataclass(frozen=True)
class SteadyWindows:
    """Steady windows: arrays of shape (N,).

    Attributes
    ----------
    v_left, v_right : m/s, measured side speeds
    v_x, v_y : m/s, measured body-frame velocity
    yaw_rate : rad/s, measured yaw rate
    source : str, where the data came from
    """

    v_left: np.ndarray
    v_right: np.ndarray
    v_x: np.ndarray
    v_y: np.ndarray
    yaw_rate: np.ndarray
    source: str = ""

    def __post_init__(self) -> None:
        n = None
        for name in ("v_left", "v_right", "v_x", "v_y", "yaw_rate"):
            a = np.asarray(getattr(self, name), dtype=float)
            if a.ndim != 1:
                raise InputError(name, "must be a 1-D array", a.shape)
            if n is None:
                n = a.size
            elif a.size != n:
                raise InputError(name, f"must have {n} values like v_left", a.size)
            if not np.all(np.isfinite(a)):
                raise InputError(name, "must be finite (no NaN or inf)")
            object.__setattr__(self, name, a)

    def __len__(self) -> int:
        return int(self.v_left.size)

    def moving(self, min_speed: float = 1e-3) -> "SteadyWindows":
        """The windows in which some side speed exceeds ``min_speed`` (m/s)."""
        keep = np.maximum(np.abs(self.v_left), np.abs(self.v_right)) > min_speed
        return self.subset(keep)

    def subset(self, mask) -> "SteadyWindows":
        """The windows selected by a boolean mask or index array."""
        return SteadyWindows(self.v_left[mask], self.v_right[mask], self.v_x[mask],
                             self.v_y[mask], self.yaw_rate[mask], self.source)


def dataset_path(name: str) -> Path:
    """Path of a shipped data set (see :data:`DATASETS`)."""
    if name not in DATASETS:
        from .errors import suggest

        raise InputError("dataset", "is not a shipped data set", name,
                         hint=suggest(name, DATASETS) or "data sets: " + ", ".join(DATASETS))
    return Path(__file__).with_name("data") / DATASETS[name][0]


def load_steady_csv(path, *, wheel_radius: float | None = None) -> SteadyWindows:
    """Read a CSV of steady windows (columns in the module docstring).

    Parameters
    ----------
    path : file path, or the name of a shipped data set (``warthog_asphalt``,
        ``husky_deflated_tile``)
    wheel_radius : float, m, optional
        Needed only if the file has wheel angular speeds but no ``v_left``/``v_right``.
    """
    p = dataset_path(str(path)) if str(path) in DATASETS else Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(str(p), "file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(str(p), f"cannot be read ({exc})") from None
    reader = csv.DictReader(text.splitlines())
    cols = reader.fieldnames or []
    need = ("v_x", "v_y", "yaw_rate")
    missing = [c for c in need if c not in cols]
    if missing:
        raise InputError(f"{p}", "needs the columns " + ", ".join(missing), cols)
    rows = list(reader)
    if not rows:
        raise InputError(str(p), "has no data rows")

    def column(name):
        try:
            return np.array([float(r[name]) for r in rows])
        except (TypeError, ValueError) as exc:
            raise InputError(f"{p}: {name}", f"has a value that is not a number ({exc})") \
                from None

    if "v_left" in cols and "v_right" in cols:
        vl, vr = column("v_left"), column("v_right")
    elif "wheel_left_rad_s" in cols and "wheel_right_rad_s" in cols:
        if wheel_radius is None:
            raise InputError("wheel_radius", "is needed: the file has wheel angular speeds "
                             "(rad/s) but no v_left, v_right (m/s)")
        r = check_finite("wheel_radius", wheel_radius, positive=True)
        vl, vr = r * column("wheel_left_rad_s"), r * column("wheel_right_rad_s")
    else:
        raise InputError(str(p), "needs the columns v_left, v_right (m/s) or "
                         "wheel_left_rad_s, wheel_right_rad_s (rad/s)", cols)
    try:
        return SteadyWindows(vl, vr, column("v_x"), column("v_y"), column("yaw_rate"),
                             source=str(p))
    except InputError as exc:
        raise InputError(f"{p}: {exc.field}", exc.rule, exc.value) from None
