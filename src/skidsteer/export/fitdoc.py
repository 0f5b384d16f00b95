"""Fit documents (``skidsteer calibrate -o FIT.json``) read for export: one schema, checked
on load, and the plausibility limits of every number taken from them.

A fit document is ``{"model": NAME, "parameters": {...}, ...}`` for one fit, or
``{"model": "all", "fits": {NAME: {...}}, ...}`` (doc/calibration.md). The minimal document
the export needs is ``{"parameters": {"b_eq": B}}`` or ``{"parameters": {"chi": X,
"track": B}}`` (m), with optional ``forward_gain``; see doc/export.md for the keys of each
model. The schema (:class:`FitEntry`, :class:`FitDocument`) checks types strictly (a JSON
boolean or a string is not a number; ``NaN`` is refused); :data:`FIT_LIMITS` then bounds
each number the way :data:`skidsteer.model.robot.ROBOT_LIMITS` bounds a robot file, so a
tampered ``b_eq = 1e-300`` is refused instead of exported.
"""

from __future__ import annotations

from pathlib import Path

from ..base.kinds import ModelKind
from ..base.errors import InputError, check_range
from ..base.fitschema import FitDocument, FitEntry, check_fit_document
from ..model.robot import ROBOT_KEYS, ROBOT_LIMITS, Robot

__all__ = ["FitEntry", "FitDocument", "CheckedFit", "where_of", "FIT_LIMITS", "FIT_PREFERENCE", "read_fit_document",
           "select_fit", "fit_param", "fit_track", "fit_robot", "fitted_robot",
           "linear_coefficients"]

#: Order in which a multi-fit JSON's fits are chosen for each export.
FIT_PREFERENCE = {"ros2-control": ("equivalent", "icr", "linear", "dynamic"),
                  "icr": ("icr", "equivalent", "linear", "dynamic")}

_TRACK = ROBOT_LIMITS["track"]
#: Plausibility limits of fit parameters: name -> (low, high, unit, magnitude). With
#: ``magnitude`` the limits bound ``|value|`` (0 allowed); otherwise the value itself.
#: Lengths have the robot file's track limits (1e-3..1e3 m); gains and coefficients are
#: within 1e-3..1e3 (1/m for the yaw coefficients: 1/track).
FIT_LIMITS = {
    "b_eq": (*_TRACK, "m", False), "track": (*_TRACK, "m", False),
    "b_icr": (*_TRACK, "m", False),
    "y_icr_left": (*_TRACK, "m", True), "y_icr_right": (*_TRACK, "m", True),
    "x_icr": (*_TRACK, "m", True),
    "chi": (1e-3, 1e3, "", False), "forward_gain": (1e-3, 1e3, "", False),
    "wheel_radius": (1e-3, 10.0, "m", False),
    "alpha_left": (1e-3, 1e3, "", True), "alpha_right": (1e-3, 1e3, "", True),
    "vx_left": (1e-6, 1e3, "", True), "vx_right": (1e-6, 1e3, "", True),
    "vy_left": (1e-12, 1e3, "", True), "vy_right": (1e-12, 1e3, "", True),
    "yaw_left": (1e-6, 1e3, "1/m", True), "yaw_right": (1e-6, 1e3, "1/m", True),
}
class CheckedFit(dict):
    """A fit JSON document checked against its schema: the parsed JSON as a dict, and
    ``where``, the name its error messages use (the file's path, or ``"fit"``; for one fit
    of a multi-fit document ``"path (icr fit)"``)."""

    def __init__(self, data, where: str) -> None:
        super().__init__(data)
        self.where = str(where)

    def __missing__(self, key):
        if key == "_where":          # the key it replaces (before issue 24)
            import warnings

            warnings.warn("fit_document['_where'] is deprecated: read .where",
                          DeprecationWarning, stacklevel=2)
            return self.where
        raise KeyError(key)


def where_of(doc: dict) -> str:
    """The name a fit document's messages use: its ``where`` (a plain dict: ``"fit"``)."""
    return doc.where if isinstance(doc, CheckedFit) else str(doc.get("_where", "fit"))


def read_fit_document(fit) -> CheckedFit:
    """A fit JSON (path) or an already parsed dict, checked against its schema, as a
    :class:`CheckedFit` (its ``where`` the name used in messages)."""
    if isinstance(fit, dict):
        doc, where = fit, "fit"
    else:
        from ..base.io import read_json

        where = str(Path(fit))
        doc = read_json(fit, "fit JSON file")
    check_fit_document(doc, where)
    return CheckedFit(doc, where)


def select_fit(doc: dict, model: str | None, purpose: str) -> CheckedFit:
    """The fit ``model`` of a document (or the first of :data:`FIT_PREFERENCE` for
    ``purpose``), with the document's robot, track and data filled in."""
    where = where_of(doc)
    if doc.get("model") != ModelKind.ALL:
        if model is not None and doc.get("model", model) != model:
            raise InputError("model", f"is not the model of {where}", model,
                             hint=f"it holds the {doc.get('model')!r} fit")
        return doc if isinstance(doc, CheckedFit) else CheckedFit(doc, where)
    fits = doc["fits"]
    if model is not None:
        if model not in fits:
            raise InputError("model", f"is not a fit in {where}", model,
                             hint="fits: " + ", ".join(fits))
        name = model
    else:
        name = next((m for m in FIT_PREFERENCE[purpose] if m in fits), None)
        if name is None:
            raise InputError(where, "has no fit usable here", list(fits))
    sub = dict(fits[name])
    sub.setdefault("model", name)
    for key in ("robot", "track", "data"):
        if sub.get(key) is None:
            sub[key] = doc.get(key)
    return CheckedFit(sub, f"{where} ({name} fit)")


def fit_param(doc: dict, name: str, *, required: bool = True):
    """Parameter ``name`` of a fit, within :data:`FIT_LIMITS` (None if absent and not
    required)."""
    params = doc.get("parameters") or {}
    if params.get(name) is None:
        if required:
            raise InputError(f"{where_of(doc)}: parameters.{name}", "is missing")
        return None
    return _limited(f"{where_of(doc)}: parameters.{name}", name, params[name])


def _limited(field: str, name: str, value):
    if name in FIT_LIMITS:
        lo, hi, unit, mag = FIT_LIMITS[name]
        return check_range(field, value, lo, hi, unit, magnitude=mag)
    if name in ROBOT_LIMITS:
        lo, hi = ROBOT_LIMITS[name]
        return check_range(field, value, lo, hi, "(SI units)")
    return check_range(field, value, -1e6, 1e6, magnitude=False)


def fit_track(doc: dict) -> float | None:
    """The track of a fit (m): its parameter, its fixed value, the document's, or its
    robot's; None if none is known."""
    for value in ((doc.get("parameters") or {}).get("track"),
                  (doc.get("fixed") or {}).get("track"), doc.get("track"),
                  (doc.get("robot") or {}).get("track")):
        if value is not None:
            return _limited(f"{where_of(doc)}: track", "track", value)
    return None


def fit_wheels(doc: dict) -> tuple[float | None, list[str] | None, list[str] | None]:
    """The wheel radius (m) and the left and right wheel joints a fit was calibrated with
    (``calibrate -o`` records them), each None if the fit does not say. A joint the log
    read negated is recorded with a leading ``-``; the joint's name is without it."""
    r = doc.get("wheel_radius")
    if r is not None:
        r = _limited("wheel_radius", "wheel_radius", r)
    data = doc.get("data") or {}

    def names(key):
        v = data.get(key)
        return None if not v else [str(n).lstrip("-") for n in v]

    return r, names("left_joints"), names("right_joints")


def fit_robot(doc: dict) -> Robot | None:
    """The robot a fit was made for (checked as a robot file), or None."""
    data = doc.get("robot")
    if data is None:
        return None
    if not isinstance(data, dict):
        raise InputError(f"{where_of(doc)}: robot", "must be a JSON object",
                         type(data).__name__)
    try:
        return Robot.from_dict({k: v for k, v in data.items() if k in ROBOT_KEYS},
                               source=where_of(doc))
    except InputError as exc:
        raise InputError(f"{where_of(doc)}: robot.{exc.field}", exc.rule, exc.value) from None


def linear_coefficients(doc: dict) -> tuple[float, float, float, float, float, float, float]:
    """(a, c, d, e, f, g, S) of v_x = a vl + c vr, yaw = d vl + e vr, v_y = f vl + g vr, with
    the effective separation ``S = 2 (a + c) / (e - d)`` (m; computed exactly where the
    model has it as a parameter)."""
    model = doc.get("model")
    if model == ModelKind.ICR:
        yl = fit_param(doc, "y_icr_left")
        yr = fit_param(doc, "y_icr_right")
        x = fit_param(doc, "x_icr", required=False) or 0.0
        den = yl - yr
        if not den > 0:
            raise InputError(f"{where_of(doc)}", "has y_icr_left <= y_icr_right: not a "
                             "turning robot", [yl, yr])
        return -yr / den, yl / den, -1 / den, 1 / den, x / den, -x / den, den
    if model == ModelKind.LINEAR:
        names = ("vx_left", "vx_right", "yaw_left", "yaw_right", "vy_left", "vy_right")
        a, c, d, e = (fit_param(doc, n) for n in names[:4])
        f, g = (fit_param(doc, n, required=False) or 0.0 for n in names[4:])
        sep = 2 * (a + c) / (e - d) if e - d > 0 else float("nan")
        return a, c, d, e, f, g, sep
    # equivalent, or a minimal document with b_eq or chi (+ track)
    gain = fit_param(doc, "forward_gain", required=False) or 1.0
    b_eq = fit_param(doc, "b_eq", required=False)
    if b_eq is None:
        chi = fit_param(doc, "chi", required=False)
        track = fit_track(doc)
        if chi is None or track is None:
            raise InputError(f"{where_of(doc)}", "needs parameters.b_eq, or parameters.chi "
                             "with a track")
        b_eq = chi * track
    return gain / 2, gain / 2, -1 / b_eq, 1 / b_eq, 0.0, 0.0, gain * b_eq


def fitted_robot(fit, model: str | None = None) -> Robot:
    """The robot of a dynamic fit, with its fitted parameters: what ``map --fit`` maps.

    Parameters
    ----------
    fit : path of a fit JSON, or its dict (``skidsteer calibrate -o``)
    model : ``"dynamic"`` (the default; of an ``all`` document its dynamic fit)

    The fit is read with :func:`read_fit_document` (schema) and every parameter within
    :data:`FIT_LIMITS`. An equivalent, ICR or linear fit has no robot to map (its model is a
    formula; see ``export ros2-control``): refused.

    Examples
    --------
    >>> import skidsteer as ss                                          # doctest: +SKIP
    >>> rob = ss.fitted_robot("fit.json")                               # doctest: +SKIP
    >>> m = ss.SteadyStateMap.build(rob, v1, v2)                        # doctest: +SKIP
    """
    if model not in (None, "dynamic"):
        raise InputError("model", "must be 'dynamic': only a dynamic fit has a robot to map",
                         model)
    doc = read_fit_document(fit)
    if doc.get("model") == ModelKind.ALL:
        doc = select_fit(doc, "dynamic", "ros2-control")
    elif doc.get("model") != ModelKind.DYNAMIC:
        raise InputError(where_of(doc), f"is a {doc.get('model', 'equivalent')!r} fit: only "
                         "a dynamic fit has a robot to map", doc.get("model"),
                         hint="fit with calibrate --model dynamic (or all) and --robot")
    rob = fit_robot(doc)
    if rob is None:
        raise InputError(where_of(doc), "is a dynamic fit without its robot (key 'robot')")
    params = doc.get("parameters") or {}
    try:
        return rob.replace(**{k: fit_param(doc, k) for k in ROBOT_KEYS[1:]
                              if params.get(k) is not None})
    except InputError as exc:
        raise InputError(f"{where_of(doc)}: parameters.{exc.field}", exc.rule,
                         exc.value) from None
