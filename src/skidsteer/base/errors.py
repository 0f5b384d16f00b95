"""Error types of skidsteer.

Every input problem raises :class:`InputError` (a :class:`ValueError`) whose message names
the field or argument, the rule it broke and the value given, on one line, so the CLI can
print it as it is and exit with status 2.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, SupportsFloat, SupportsIndex, cast

if TYPE_CHECKING:
    import numpy as np

__all__ = ["SkidsteerError", "InputError", "SolverError", "check_finite", "check_int",
           "check_range", "check_speeds", "check_speed_pair", "check_body_state", "printable",
           "suggest", "MAX_SPEED", "MAX_YAW_RATE", "MAX_POSITION", "MAX_TIME_SAMPLES",
           "MAX_DRAWS", "MAX_SEED", "check_seed", "check_time_samples", "SupportError"]

#: Largest side speed or body speed accepted anywhere, m/s. Ground robots move at a few
#: m/s; beyond this the inputs are a typo (and squares of speeds near 1e150 overflow).
MAX_SPEED = 1000.0
#: Largest yaw rate accepted in a state given by the user, rad/s: MAX_SPEED over the
#: smallest accepted track (1e-3 m, ``skidsteer.model.robot.ROBOT_LIMITS``) would be 1e6;
#: 1e4 rad/s (1 600 turns a second) is already far beyond any ground robot.
MAX_YAW_RATE = 1e4
#: Largest position or heading accepted in a state given by the user (m, rad): beyond
#: 1e9 the spacing of doubles exceeds a micrometre and a pose loses its meaning.
MAX_POSITION = 1e9


#: Most time samples one simulation or log holds (``duration / sample_dt``): 1e7 samples
#: of a few states are a few hundred MB; beyond that a command would run out of memory.
MAX_TIME_SAMPLES = 10_000_000
#: Most random draws of a Monte-Carlo band (``--samples``); each draw is one solve.
MAX_DRAWS = 100_000
#: Largest seed accepted (numpy's generators take any non-negative integer; a seed is a
#: label, and 2**63 - 1 keeps it one machine integer in files and C).
MAX_SEED = 2 ** 63 - 1


class SkidsteerError(Exception):
    """Base class of all errors skidsteer raises on purpose."""


class SolverError(SkidsteerError, RuntimeError):
    """A numerical solver did not converge (the CLI reports it and exits with status 1)."""


class InputError(SkidsteerError, ValueError):
    """An argument, a robot field or a file that breaks a rule.

    Attributes
    ----------
    field : str
        Name of the argument, key or file the problem is in.
    rule : str
        The rule that was broken, in words ("must be > 0").
    value : object
        The value that was given (``None`` when it was missing).
    """

    def __init__(self, field: str, rule: str, value: object = None, *, hint: str = ""):
        self.field = field
        self.rule = rule
        self.value = value
        self.hint = hint
        msg = f"{field}: {rule}"
        if value is not None:
            msg += f" (got {_short(value)})"
        if hint:
            msg += f"; {hint}"
        super().__init__(msg)


class SupportError(InputError):
    """The centre of gravity lies outside the contact points' support (a load is not
    positive). An :class:`InputError` for a robot the user gave; a fit that moves the
    geometry catches this type to treat the trial step as infeasible instead."""


def _short(value: object) -> str:
    text = printable(repr(value))
    return text if len(text) <= 60 else text[:57] + "..."


def printable(text: object) -> str:
    """``text`` with every character that is not printable (control characters, ANSI
    escapes, line and paragraph separators, newlines) written as a Python escape, so that
    a user string cannot start a new line or drive the terminal where it is shown (an
    error message, a YAML comment, a table). Printable non-ASCII text is kept."""
    s = str(text)
    if s.isprintable():
        return s
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in s)


def suggest(name: str, valid: Iterable[str]) -> str:
    """Return ``"did you mean 'x'?"`` for the valid name nearest to ``name``, or ``""``."""
    close = difflib.get_close_matches(name, list(valid), n=1, cutoff=0.5)
    return f"did you mean '{close[0]}'?" if close else ""


def check_finite(field: str, value: object, *, positive: bool = False,
                 nonnegative: bool = False) -> float:
    """Return ``value`` as a float after checking it is a finite real number.

    Raises :class:`InputError` naming ``field`` if it is not a number (booleans and strings
    are refused), is NaN or infinite, or breaks the optional sign rule.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)) and not _is_np_real(value):
        raise InputError(field, "must be a real number", value)
    try:
        x = float(cast(SupportsFloat, value))
    except OverflowError:      # an int beyond the float range
        raise InputError(field, "must be finite", value) from None
    if math.isnan(x) or math.isinf(x):
        raise InputError(field, "must be finite", value)
    if positive and not x > 0:
        raise InputError(field, "must be > 0", value)
    if nonnegative and not x >= 0:
        raise InputError(field, "must be >= 0", value)
    return x


def check_seed(field: str, value: object) -> int:
    """A random seed: a whole number in ``[0, MAX_SEED]`` (numpy refuses negative seeds
    with its own error; this names the field and the rule instead)."""
    return check_int(field, value, minimum=0, maximum=MAX_SEED)


def check_time_samples(field: str, duration: object, sample_dt: object, *,
                       max_samples: int = MAX_TIME_SAMPLES, dt_field: str = "sample_dt"
                       ) -> float:
    """Check ``duration`` (s, > 0) against the samples it asks for: ``duration /
    sample_dt`` at most ``max_samples`` (default :data:`MAX_TIME_SAMPLES`), so the limit
    is met before any array is made. Returns the duration."""
    d = check_finite(field, duration, positive=True)
    dt = check_finite(dt_field, sample_dt, positive=True)
    if d / dt > max_samples:
        raise InputError(field, f"asks for {d / dt:.3g} samples of {dt:g} s; at most "
                         f"{max_samples:,} (a duration of at most {max_samples * dt:g} s "
                         f"at this sampling: use a longer {dt_field} or a shorter {field})", d)
    return d


def check_int(field: str, value: object, *, minimum: int | None = None,
              maximum: int | None = None) -> int:
    """Return ``value`` as an int after checking it is a whole number in range.

    Booleans, floats (even 3.0) and strings are refused: a count is given as an integer.
    """
    if isinstance(value, bool) or not (isinstance(value, int) or _is_np_int(value)):
        raise InputError(field, "must be a whole number", value)
    n = int(cast(SupportsIndex, value))
    if minimum is not None and n < minimum:
        raise InputError(field, f"must be >= {minimum}", value)
    if maximum is not None and n > maximum:
        raise InputError(field, f"must be <= {maximum}", value)
    return n


def check_range(field: str, value: object, lo: float, hi: float, unit: str = "", *,
                magnitude: bool = False) -> float:
    """Return ``value`` as a float after :func:`check_finite` and the plausibility limits
    ``lo <= value <= hi`` (of ``|value|`` with ``magnitude=True``, where 0 is also
    accepted); ``unit`` names the unit in the message."""
    x = check_finite(field, value)
    u = f" {unit}" if unit else ""
    if magnitude:
        if x != 0 and not lo <= abs(x) <= hi:
            raise InputError(field, f"must be 0 or of magnitude {lo:g} to {hi:g}{u}", value)
    elif not lo <= x <= hi:
        raise InputError(field, f"must be between {lo:g} and {hi:g}{u}", value)
    return x


def real_array(field: str, value: object, what: str) -> np.ndarray:
    """``value`` as a float array, refusing what is not a real number: booleans, complex
    numbers, strings (even ``'0.1'``), None and other objects."""
    import numbers

    import numpy as np

    try:
        raw = np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(field, f"must be {what}", _brief(value)) from None
    kind = raw.dtype.kind
    if kind in "iuf" and isinstance(value, (list, tuple)) and _has_bool(value):
        kind = "b"          # numpy turns True among numbers into 1 without a word
    if kind == "O":
        flat = raw.ravel().tolist()
        if not all(isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))
                   for v in flat):
            raise InputError(field, f"must be {what}", _brief(value))
    elif kind not in "iuf":
        rule = {"b": "booleans", "c": "complex numbers", "U": "strings", "S": "strings"}.get(
            kind, f"of type {raw.dtype}")
        raise InputError(field, f"must be {what}, not {rule}", _brief(value))
    try:
        return raw.astype(float)
    except (TypeError, ValueError, OverflowError):
        raise InputError(field, f"must be {what}", _brief(value)) from None


def _has_bool(items: Iterable[object]) -> bool:
    for v in items:
        if isinstance(v, bool) or type(v).__name__ == "bool_":
            return True
        if isinstance(v, (list, tuple)) and _has_bool(v):
            return True
    return False


def check_speeds(field: str, value: object) -> np.ndarray:
    """Return ``value`` as a float numpy array of speeds (m/s), checked.

    Refuses what is not a real number (booleans, complex numbers, strings such as
    ``'0.1'``), NaN, infinities and magnitudes above :data:`MAX_SPEED`. Every public
    function that takes speeds checks them here, as :func:`skidsteer.simulate` does.
    """
    import numpy as np

    if type(value) is np.ndarray and value.dtype == np.float64 and value.size:
        # the common case: a copy (as below), finite and within the limit exactly when
        # its largest and smallest values are (NaN propagates and compares False); else
        # the checks below name the rule
        arr = value.astype(float)
        if np.maximum.reduce(arr, axis=None) <= MAX_SPEED \
                and np.minimum.reduce(arr, axis=None) >= -MAX_SPEED:
            return arr
    arr = real_array(field, value, "numbers (m/s)")
    if not np.all(np.isfinite(arr)):
        raise InputError(field, "must be finite (no NaN or inf)", _brief(arr))
    if arr.size and float(np.max(np.abs(arr))) > MAX_SPEED:
        raise InputError(field, f"must be within +-{MAX_SPEED:g} m/s",
                         float(arr.flat[int(np.argmax(np.abs(arr)))]))
    return arr


def check_speed_pair(v1: object, v2: object,
                     names: tuple[str, str] = ("v1", "v2")) -> Sequence[np.ndarray]:
    """Check two arrays of speeds (m/s) with :func:`check_speeds` and broadcast them
    together; a shape mismatch names the second."""
    import numpy as np

    a1, a2 = check_speeds(names[0], v1), check_speeds(names[1], v2)
    if a1.shape == a2.shape:
        return a1, a2
    try:
        return np.broadcast_arrays(a1, a2)
    except ValueError:
        raise InputError(names[1], f"must broadcast against {names[0]} {a1.shape}",
                         a2.shape) from None


def check_body_state(field: str, value: object, rows: int = 6) -> np.ndarray:
    """A state ``[x, y, yaw, V_F, V_S, yaw_rate]`` (m, m, rad, m/s, m/s, rad/s; shape
    (6, ...)) given by the user, as a float array: real numbers, finite, speeds within
    :data:`MAX_SPEED`, yaw rate within :data:`MAX_YAW_RATE`, pose within
    :data:`MAX_POSITION`: the limits of the robot file's speeds, so no state reaches the
    integrators that they could not handle (1e300 m/s would overflow, or take forever)."""
    import numpy as np

    s = real_array(field, value, "numbers [x, y, yaw, V_F, V_S, yaw_rate]")
    if s.shape[:1] != (rows,):
        raise InputError(field, f"must have {rows} rows [x, y, yaw, V_F, V_S, yaw_rate]",
                         s.shape)
    if not np.all(np.isfinite(s)):
        raise InputError(field, "must be finite", _brief(s))
    for rows_, limit, what in (((0, 1, 2), MAX_POSITION, "pose (m, rad)"),
                               ((3, 4), MAX_SPEED, "speeds V_F, V_S (m/s)"),
                               ((5,), MAX_YAW_RATE, "yaw rate (rad/s)")):
        part = np.abs(s[list(rows_)])
        if part.size and float(part.max()) > limit:
            raise InputError(field, f"{what} must be within +-{limit:g}",
                             float(s[list(rows_)].flat[int(np.argmax(part))]))
    return s


def _brief(value: object) -> object:
    try:
        import numpy as np

        arr = np.asarray(value)
        if arr.ndim and arr.size > 6:
            return f"array of shape {arr.shape}"
        return arr.tolist() if arr.ndim else value
    except Exception:  # noqa: BLE001 - only used to describe a bad value
        return value


def _is_np_int(value: object) -> bool:
    try:
        import numpy as np
    except ImportError:  # pragma: no cover
        return False
    return isinstance(value, np.integer)


def _is_np_real(value: object) -> bool:
    try:
        import numpy as np
    except ImportError:  # pragma: no cover
        return False
    return isinstance(value, (np.integer, np.floating))
