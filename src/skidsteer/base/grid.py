"""Grids of side speeds: ``START:STOP:STEP`` specs, checked before anything is allocated."""

from __future__ import annotations

import math

import numpy as np

from .errors import InputError

__all__ = ["parse_range", "paper_axis", "MAX_GRID_POINTS", "BYTES_PER_POINT", "grid_limit",
           "check_grid_size"]

#: Largest grid a single map computation accepts, whatever the memory.
MAX_GRID_POINTS = 10_000_000
#: Peak work memory of one grid point when a map is solved and written (measured: 1.45 kB
#: with tracemalloc for a 300 x 300 map solved and rendered as CSV; rounded up).
BYTES_PER_POINT = 2000


def grid_limit() -> int:
    """Largest grid accepted here: ``min(MAX_GRID_POINTS, RAM / 2 / BYTES_PER_POINT)``.

    RAM is this machine's physical memory (``os.sysconf``); a map may use at most half of
    it. Where the memory size is unknown only ``MAX_GRID_POINTS`` applies.
    """
    import os

    try:
        ram = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return MAX_GRID_POINTS
    if ram <= 0:
        return MAX_GRID_POINTS
    return int(min(MAX_GRID_POINTS, ram // 2 // BYTES_PER_POINT))


def paper_axis() -> np.ndarray:
    """The paper's axis: -0.5 to 0.5 m/s in steps of 0.1 (11 values)."""
    return np.round(np.linspace(-0.5, 0.5, 11), 12)


def parse_range(spec: str, *, name: str = "range", max_points: int | None = None) -> np.ndarray:
    """Parse ``START:STOP:STEP`` (inclusive of STOP) or a single number, m/s.

    The spec is honoured exactly or refused with the reason: the values are the decimal
    numbers ``START + k STEP`` for ``k = 0, 1, ...`` while they do not exceed ``STOP``
    (counted in exact decimal arithmetic), each the double nearest to it. A spec whose
    values cannot all be told apart in double precision (two of them round to one double,
    say ``999.9999999999:1000:1e-13``) is refused, as is one with more points than
    ``max_points`` (default :func:`grid_limit`), before the array is made. Values must be
    finite and within ``+-MAX_SPEED`` (1000 m/s).

    Examples
    --------
    >>> parse_range("-0.5:0.5:0.25").tolist()
    [-0.5, -0.25, 0.0, 0.25, 0.5]
    >>> parse_range("1e-13:2.1e-12:1e-12").tolist()
    [1e-13, 1.1e-12, 2.1e-12]
    """
    from decimal import Decimal, InvalidOperation

    from .errors import MAX_SPEED

    text = str(spec).strip()
    parts = text.split(":")
    if len(parts) not in (1, 3):
        raise InputError(name, "must be START:STOP:STEP or a single number", spec)
    try:
        nums = [float(p) for p in parts]
        decs = [Decimal(p.strip()) for p in parts]
    except (ValueError, InvalidOperation):
        raise InputError(name, "must be numbers, as START:STOP:STEP", spec) from None
    if not all(math.isfinite(v) for v in nums) or not all(d.is_finite() for d in decs):
        raise InputError(name, "must be finite numbers", spec)
    if any(abs(v) > MAX_SPEED for v in nums[:2]):
        raise InputError(name, f"speeds must be within +-{MAX_SPEED:g} m/s", spec)
    if len(nums) == 1:
        return np.array(nums)
    start, stop, step = decs
    limit = grid_limit() if max_points is None else max_points
    if not step > 0:
        raise InputError(name, "STEP must be > 0", spec)
    if start > stop:
        raise InputError(name, "START must not exceed STOP", spec)
    if (stop - start) / step >= limit:      # exact decimal arithmetic, no overflow
        raise InputError(name, f"would have more than {limit} points (the grid limit, from "
                         "the memory; see skidsteer.base.grid.grid_limit)", spec)
    count = int((stop - start) // step) + 1
    # values = (S + k T) / 10^d with integers S, T: exact integers below 2^53 and an exact
    # power of ten (d <= 22) make each quotient the double nearest to the decimal value
    d = max(0, -int(start.as_tuple().exponent), -int(step.as_tuple().exponent))
    S, T = int(start.scaleb(d)), int(step.scaleb(d))
    top = max(abs(S), abs(S + (count - 1) * T))
    if d <= 22 and top < 2 ** 53:
        k = np.arange(count, dtype=np.int64)
        axis = (S + k * T).astype(float) / float(10 ** d)
    else:       # more digits than a double: each value rounded from its exact decimal
        axis = np.array([float(start + k * step) for k in range(count)])
    if count > 1 and not np.all(np.diff(axis) > 0):
        i = int(np.flatnonzero(np.diff(axis) <= 0)[0])
        raise InputError(name, "cannot be honoured in double precision: its values "
                         f"{start + i * step} and {start + (i + 1) * step} are the same "
                         f"double ({axis[i]!r}); give a coarser STEP", spec)
    return axis


def check_grid_size(n1: int, n2: int, *, max_points: int | None = None) -> None:
    """Refuse a grid of ``n1 * n2`` points beyond ``max_points`` (default
    :func:`grid_limit`) before allocating it."""
    limit = grid_limit() if max_points is None else max_points
    if n1 * n2 > limit:
        raise InputError("grid", f"{n1} x {n2} = {n1 * n2} points is more than the limit "
                         f"{limit} (about {BYTES_PER_POINT} bytes a point, at most half "
                         "the memory)", n1 * n2)
