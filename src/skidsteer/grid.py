"""Grids of side speeds: ``START:STOP:STEP`` specs, checked before anything is allocated."""

from __future__ import annotations

import math

import numpy as np

from .errors import InputError

__all__ = ["parse_range", "paper_axis", "MAX_GRID_POINTS", "check_grid_size"]

#: Largest grid a single map computation accepts (about 1.2 kB of work memory a point in the
#: vectorised Newton solver, so 2e7 points need about 24 GB).
MAX_GRID_POINTS = 10_000_000


def paper_axis() -> np.ndarray:
    """The paper's axis: -0.5 to 0.5 m/s in steps of 0.1 (11 values)."""
    return np.round(np.linspace(-0.5, 0.5, 11), 12)


def parse_range(spec: str, *, name: str = "range", max_points: int = MAX_GRID_POINTS) -> np.ndarray:
    """Parse ``START:STOP:STEP`` (inclusive of STOP) or a single number, m/s.

    The number of points is checked against ``max_points`` before the array is made.

    Examples
    --------
    >>> parse_range("-0.5:0.5:0.25").tolist()
    [-0.5, -0.25, 0.0, 0.25, 0.5]
    """
    text = str(spec).strip()
    parts = text.split(":")
    if len(parts) not in (1, 3):
        raise InputError(name, "must be START:STOP:STEP or a single number", spec)
    try:
        nums = [float(p) for p in parts]
    except ValueError:
        raise InputError(name, "must be numbers, as START:STOP:STEP", spec) from None
    if not all(math.isfinite(v) for v in nums):
        raise InputError(name, "must be finite numbers", spec)
    if len(nums) == 1:
        return np.array(nums)
    start, stop, step = nums
    if step <= 0:
        raise InputError(name, "STEP must be > 0", spec)
    if start > stop:
        raise InputError(name, "START must not exceed STOP", spec)
    count = math.floor((stop - start) / step + 1e-9) + 1
    if count > max_points:
        raise InputError(name, f"would have {count} points, more than the limit {max_points}",
                         spec)
    axis = start + step * np.arange(count)
    # snap values within rounding of a multiple of the step (so 0.1*3 prints as 0.3)
    return np.round(axis, 12)


def check_grid_size(n1: int, n2: int, *, max_points: int = MAX_GRID_POINTS) -> None:
    """Refuse a grid of ``n1 * n2`` points beyond ``max_points`` before allocating it."""
    if n1 * n2 > max_points:
        raise InputError("grid", f"{n1} x {n2} = {n1 * n2} points is more than the limit "
                         f"{max_points} (it would exhaust memory)", n1 * n2)
