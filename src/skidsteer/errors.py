"""Error types of skidsteer.

Every input problem raises :class:`InputError` (a :class:`ValueError`) whose message names
the field or argument, the rule it broke and the value given, on one line, so the CLI can
print it as it is and exit with status 2.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable

__all__ = ["SkidsteerError", "InputError", "SolverError", "check_finite", "suggest"]


class SkidsteerError(Exception):
    """Base class of all errors skidsteer raises on purpose."""


class SolverError(SkidsteerError):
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


def _short(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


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
    x = float(value)
    if math.isnan(x) or math.isinf(x):
        raise InputError(field, "must be finite", value)
    if positive and not x > 0:
        raise InputError(field, "must be > 0", value)
    if nonnegative and not x >= 0:
        raise InputError(field, "must be >= 0", value)
    return x


def _is_np_real(value: object) -> bool:
    try:
        import numpy as np
    except ImportError:  # pragma: no cover
        return False
    return isinstance(value, (np.integer, np.floating))
