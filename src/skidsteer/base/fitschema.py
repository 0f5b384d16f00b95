"""The fit document's schema (``skidsteer calibrate -o FIT.json``): one schema for every
command that reads a fit (export, predict, the C export), so a value that is not a finite
number is one line and exit 2 wherever the fit is read.

A fit document is ``{"model": NAME, "parameters": {...}, ...}`` for one fit, or
``{"model": "all", "fits": {NAME: {...}}, ...}`` (doc/calibration.md). Types are strict (a
JSON boolean or a string is not a number; ``NaN`` is refused). The plausibility limits of
the numbers are :data:`skidsteer.export.fitdoc.FIT_LIMITS`. pydantic is imported with this
module, which is imported only when a fit is read.
"""

from __future__ import annotations

from typing import Literal, Optional

from pydantic import BaseModel, ConfigDict, field_validator

from .errors import InputError
from .kinds import ModelKind
from .schema import STRICT, validate

__all__ = ["FitEntry", "FitDocument", "check_fit_document"]

_MODELS = Literal["equivalent", "icr", "linear", "dynamic"]


class _FitData(BaseModel):
    """Where a fit's data came from: what export reads of it (its joints)."""

    model_config = ConfigDict(**{**STRICT, "extra": "allow"})
    left_joints: Optional[list[str]] = None
    right_joints: Optional[list[str]] = None


class FitEntry(BaseModel):
    """One fit: its model, parameters (finite numbers or null), and where it came from."""

    model_config = ConfigDict(**STRICT)
    model: Optional[_MODELS] = None
    parameters: dict[str, Optional[float]]
    fixed: Optional[dict[str, Optional[float]]] = None
    track: Optional[float] = None
    robot: Optional[dict] = None
    wheel_radius: Optional[float] = None        # m, of the logged wheels (issue 14)
    data: Optional[_FitData] = None


class FitDocument(BaseModel):
    """A multi-fit document (``"model": "all"``): its fits, and the shared robot and track."""

    model_config = ConfigDict(**STRICT)
    model: Literal["all"]
    fits: dict[str, FitEntry]
    track: Optional[float] = None
    robot: Optional[dict] = None
    wheel_radius: Optional[float] = None
    data: Optional[_FitData] = None

    @field_validator("fits")
    @classmethod
    def _not_empty(cls, v):
        if not v:
            raise ValueError("has model 'all' but no fits")
        return v


def check_fit_document(doc, where: str) -> None:
    """Check a parsed fit document against :class:`FitEntry` / :class:`FitDocument`
    (:class:`~skidsteer.base.errors.InputError` naming ``where`` and the key path)."""
    if not isinstance(doc, dict):
        raise InputError(where, "is not a fit (a JSON object is expected)", type(doc).__name__)
    if doc.get("model") == ModelKind.ALL:
        if not isinstance(doc.get("fits"), dict) or not doc["fits"]:
            raise InputError(where, "has model 'all' but no fits")
        validate(FitDocument, doc, where)
    else:
        if not isinstance(doc.get("parameters"), dict):
            raise InputError(where, "is not a fit: it has no 'parameters' object",
                             sorted(doc)[:8])
        validate(FitEntry, doc, where)
