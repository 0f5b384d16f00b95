"""Robot files, version 2: the checks of a :class:`~skidsteer.model.robot.Robot`, the
mapping between robot files (TOML tables) and its fields, and the templates.

A version-1 file is the paper's eight keys (plus optional ``gravity``) and means what it
always meant. Version 2 adds optional keys (doc/robots.md): ``[[wheel]]`` and ``[[track]]``
tables that replace ``track``/``wheelbase``/``cog_position``; ``tyre_law`` with
``friction_lateral``/``slip_stiffness_lateral``; ``load_transfer`` with ``cog_height``;
``wheel_radius``, ``left_joints``, ``right_joints``, ``max_wheel_speed``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..base.errors import InputError, SupportError, check_finite, printable, suggest
from .layout import Track, Wheel, check_layout, layout_points, with_default_points
from .loads import equal_stiffness_loads
from .tyres import TYRE_LAWS

__all__ = ["check_finite", "check_robot", "robot_kwargs", "robot_dict", "robot_toml", "TEMPLATE_KINDS",
           "LOAD_TOLERANCE", "PAPER_KEYS", "V2_KEYS", "ROBOT_KEYS", "ROBOT_LIMITS",
           "ROBOT_TEMPLATE"]

#: Keys of the paper's (eight-key, "version 1") robot file, in the order of the template.
PAPER_KEYS = ("name", "mass", "yaw_inertia", "track", "wheelbase", "cog_position",
              "friction", "slip_stiffness", "gravity")
_REQUIRED = PAPER_KEYS[:-1]

#: Optional keys of a version-2 robot file (doc/robots.md). ``wheel`` and ``track`` as
#: arrays of tables (``[[wheel]]``, ``[[track]]``) replace track/wheelbase/cog_position.
V2_KEYS = ("tyre_law", "friction_lateral", "slip_stiffness_lateral", "load_transfer",
           "cog_height", "wheel_radius", "left_joints", "right_joints", "max_wheel_speed",
           "rolling_resistance", "actuator_lag", "terrain", "wheel")

#: Every key a robot file may hold (``track`` is the track width, or ``[[track]]`` tables).
ROBOT_KEYS = PAPER_KEYS + V2_KEYS

#: Accepted range of each numeric robot key (SI units). The bounds are far outside any
#: real robot; a value beyond them is a typo (a missing decimal point, grams for kg) and
#: would also overflow or underflow the numerics. cog_position is open at both ends.
ROBOT_LIMITS = {
    "mass": (1e-3, 1e6),            # kg
    "yaw_inertia": (1e-9, 1e9),     # kg m^2
    "track": (1e-3, 1e3),           # m
    "wheelbase": (1e-3, 1e3),       # m
    "cog_position": (0.0, 1.0),     # dimensionless, open interval
    "friction": (1e-4, 1e2),        # dimensionless
    "slip_stiffness": (1e-3, 1e12),  # N s/m
    "gravity": (1e-2, 1e3),         # m/s^2
    "friction_lateral": (1e-4, 1e2),        # dimensionless
    "slip_stiffness_lateral": (1e-3, 1e12),  # N s/m
    "cog_height": (1e-4, 1e3),      # m
    "wheel_radius": (1e-4, 1e2),    # m
    "max_wheel_speed": (1e-4, 1e3),  # m/s
    "rolling_resistance": (0.0, 1.0),   # dimensionless, 0 allowed
    "actuator_lag": (0.0, 10.0),        # s, 0 allowed
}

ROBOT_TEMPLATE = '''\
# skidsteer robot file. SI units. Frames as ROS REP 103 (x forward, y left, z up).
# The paper's eight keys, all required except gravity (default 9.81 m/s^2); the optional
# keys listed after them add to the model. Values are those of the paper's robot, U.T.A.R.
name = "U.T.A.R."
mass = 60.0              # M, kg
yaw_inertia = 2.0        # J, kg m^2, about the centre of gravity
track = 0.5              # b, m, wheel centre to wheel centre across the robot
wheelbase = 0.4          # a, m, front axle to rear axle
cog_position = 0.54      # p, in (0, 1): the front axle is p*wheelbase ahead of the centre of gravity
friction = 0.61          # mu0, wheel-ground friction coefficient
slip_stiffness = 5000.0  # C, N s/m, tyre slip stiffness (regularised Coulomb law, MODEL.md sec. 2)
gravity = 9.81           # g, m/s^2 (optional)
'''

#: Given loads must balance the weight and its moments to this fraction of ``M g``
#: (and ``M g L``, ``L`` the RMS contact radius).
LOAD_TOLERANCE = 1e-3

_WHEEL_KEYS = ("x", "y", "side", "load")
_TRACK_KEYS = ("side", "x_front", "x_rear", "y", "contact_points", "loads")
_GEOMETRY = ("track", "wheelbase", "cog_position")


def _limits():
    return ROBOT_LIMITS


def _check_value(key, value, *, positive=True):
    v = check_finite(key, value, positive=positive)
    lo, hi = _limits().get(key, (-math.inf, math.inf))
    if key != "cog_position" and not lo <= v <= hi:
        raise InputError(key, f"must be between {lo:g} and {hi:g} (SI units)", v)
    return v


def _entries(kind, items, cls, keys):
    if isinstance(items, (str, bytes, dict)) or not hasattr(items, "__iter__"):
        raise InputError(kind, f"must be a list of [[{kind}]] tables", type(items).__name__)
    out = []
    for i, item in enumerate(items):
        where = f"{kind}[{i}]"
        if isinstance(item, cls):
            out.append(item.check(where))
            continue
        if not isinstance(item, dict):
            raise InputError(where, "must be a table", type(item).__name__)
        for k in item:
            if k not in keys:
                raise InputError(f"{where}.{k}", f"is not a {kind} key",
                                 hint=suggest(k, keys) or f"{kind} keys: " + ", ".join(keys))
        req = ("x", "y", "side") if kind == "wheel" else ("side", "x_front", "x_rear", "y")
        for k in req:
            if k not in item:
                raise InputError(f"{where}.{k}", f"is missing (required {kind} key)")
        out.append(cls(**item).check(where))
    return tuple(out)


def _joints(key, value):
    if value is None:
        return None
    if isinstance(value, str) or not hasattr(value, "__iter__"):
        raise InputError(key, "must be a list of joint names", value)
    names = tuple(value)
    if not names or not all(isinstance(n, str) and n.strip() for n in names):
        raise InputError(key, "must be a non-empty list of non-empty joint names", value)
    return names


def check_robot(rob) -> None:
    """Validate and normalise a Robot in place (called by ``Robot.__post_init__``)."""
    put = object.__setattr__
    if not isinstance(rob.name, str) or not rob.name.strip():
        raise InputError("name", "must be a non-empty string", rob.name)
    for key in ("mass", "yaw_inertia", "friction", "slip_stiffness", "gravity"):
        if getattr(rob, key) is None:
            raise InputError(key, "is missing (required robot key)")
        put(rob, key, _check_value(key, getattr(rob, key)))
    if not isinstance(rob.source, str):
        raise InputError("source", "must be a string", rob.source)
    wheels = _entries("wheel", rob.wheels or (), Wheel, _WHEEL_KEYS)
    tracks = _entries("track", rob.tracks or (), Track, _TRACK_KEYS)
    put(rob, "wheels", wheels)
    put(rob, "tracks", tracks)
    weight = rob.mass * rob.gravity
    if wheels or tracks:
        for key in _GEOMETRY:
            if getattr(rob, key) is not None:
                raise InputError(key, "must not be given with [[wheel]] or [[track]] tables "
                                 "(they set the geometry)", getattr(rob, key))
        check_layout(wheels, tracks)
        tracks = with_default_points(wheels, tracks)
        put(rob, "tracks", tracks)
        x, y, side, stiff, given = layout_points(wheels, tracks)
        if given is not None:
            _check_given_loads(x, y, given, weight)
            loads = given
        else:
            loads = equal_stiffness_loads(x, y, weight, stiff)
            if not np.all(loads > 0):
                i = int(np.argmin(loads))
                raise SupportError("wheel", "the centre of gravity lies outside the contact "
                                   "points' support: the equal-stiffness load of point "
                                   f"{i} is not positive (positions are from the COG)",
                                   float(loads[i]))
        for arr in (x, y, side, loads):
            arr.setflags(write=False)
        put(rob, "_layout", (x, y, side, stiff, loads))
        left, right = side == 0, side == 1
        track = float(y[left].mean() - y[right].mean())
        if not track > 0:
            raise InputError("wheel", "the left side must lie to the left of the right side "
                             "(mean y of its contact points larger; y is positive to the "
                             "left, ROS REP 103)", track)
        put(rob, "track", track)
        ends = [v for t in tracks for v in (t.x_front, t.x_rear)] + [w.x for w in wheels]
        base = float(max(ends) - min(ends))
        put(rob, "wheelbase", base)
        put(rob, "cog_position", float(max(ends) / base) if base > 0 else 0.5)
    else:
        for key in _GEOMETRY:
            if getattr(rob, key) is None:
                raise InputError(key, "is missing (required robot key)")
            put(rob, key, _check_value(key, getattr(rob, key)))
        if not 0.0 < rob.cog_position < 1.0:
            raise InputError("cog_position", "must be strictly between 0 and 1",
                             rob.cog_position)
    _check_options(rob, put)


#: A given load below this fraction of the mean load (M g / n) is refused: the friction
#: limit mu0 W of such a point underflows against the others' (5e-324 N loads pass the
#: balance and then fail to converge).
MIN_LOAD_FRACTION = 1e-6


def _check_given_loads(x, y, loads, weight):
    floor = MIN_LOAD_FRACTION * weight / loads.size
    if float(loads.min()) < floor:
        i = int(np.argmin(loads))
        raise InputError("load", f"must be at least {MIN_LOAD_FRACTION:g} of the mean load "
                         f"M g / n = {weight / loads.size:.6g} N (point {i})",
                         float(loads[i]))
    total = float(loads.sum())
    if abs(total - weight) > LOAD_TOLERANCE * weight:
        raise InputError("load", f"must balance the weight M g = {weight:.6g} N (the loads "
                         f"sum to {total:.6g} N)", total)
    radius = float(np.sqrt(np.mean(x * x + y * y)))
    for name, mom in (("pitch", float((x * loads).sum())), ("roll", float((y * loads).sum()))):
        if abs(mom) > LOAD_TOLERANCE * weight * radius:
            raise InputError("load", f"must have no {name} moment about the centre of "
                             f"gravity (positions are measured from the COG); got "
                             f"{mom:.4g} N m", mom)


def _check_options(rob, put):
    if rob.tyre_law not in TYRE_LAWS:
        raise InputError("tyre_law", "must be one of " + ", ".join(TYRE_LAWS), rob.tyre_law,
                         hint=suggest(str(rob.tyre_law), TYRE_LAWS))
    for key in ("friction_lateral", "slip_stiffness_lateral"):
        v = getattr(rob, key)
        if v is None:
            continue
        if rob.tyre_law == "coulomb":
            raise InputError(key, "needs tyre_law = 'anisotropic' or 'janosi-hanamoto' (the "
                             "paper's coulomb law is isotropic)", v)
        put(rob, key, _check_value(key, v))
    if not isinstance(rob.load_transfer, (bool, np.bool_)):
        raise InputError("load_transfer", "must be true or false", rob.load_transfer)
    put(rob, "load_transfer", bool(rob.load_transfer))
    for key in ("cog_height", "wheel_radius", "max_wheel_speed"):
        if getattr(rob, key) is not None:
            put(rob, key, _check_value(key, getattr(rob, key)))
    if rob.load_transfer and rob.cog_height is None:
        raise InputError("cog_height", "is missing (load_transfer = true needs the height of "
                         "the centre of gravity, m)")
    for key in ("rolling_resistance", "actuator_lag"):       # issue 19; 0 = off
        lo, hi = ROBOT_LIMITS[key]
        v = getattr(rob, key)
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) \
                or not lo <= float(v) <= hi:
            raise InputError(key, f"must be a number in [{lo:g}, {hi:g}]", v)
        put(rob, key, float(v))
    if rob.terrain is not None and not isinstance(rob.terrain, str):
        raise InputError("terrain", "must be a terrain name or TOML path", rob.terrain)
    put(rob, "left_joints", _joints("left_joints", rob.left_joints))
    put(rob, "right_joints", _joints("right_joints", rob.right_joints))


def robot_kwargs(data: dict[str, Any]) -> dict[str, Any]:
    """Constructor arguments of a Robot from the tables of a robot file."""
    if not isinstance(data, dict):
        raise InputError("robot", "must be a table of keys", type(data).__name__)
    for key in data:
        if key not in ROBOT_KEYS:
            raise InputError(key, "is not a robot key", hint=suggest(key, ROBOT_KEYS)
                             or "valid keys: " + ", ".join(ROBOT_KEYS))
    kw = dict(data)
    layout = "wheel" in kw or isinstance(kw.get("track"), list)
    if isinstance(kw.get("track"), list):
        kw["tracks"] = kw.pop("track")
    if "wheel" in kw:
        kw["wheels"] = kw.pop("wheel")
    required = ("name", "mass", "yaw_inertia", "friction", "slip_stiffness") if layout \
        else PAPER_KEYS[:-1]
    if "terrain" in kw:         # the terrain gives friction and slip stiffness
        required = tuple(k for k in required if k not in ("friction", "slip_stiffness"))
    for key in required:
        if key not in kw:
            raise InputError(key, "is missing (required robot key)")
    return kw


def robot_dict(rob) -> dict[str, Any]:
    """The robot as the tables of a robot file (inverse of :func:`robot_kwargs`)."""
    skip = _GEOMETRY if rob.has_layout else ()
    d = {k: getattr(rob, k) for k in PAPER_KEYS if k not in skip}
    defaults = {"tyre_law": "coulomb", "load_transfer": False, "rolling_resistance": 0.0,
                "actuator_lag": 0.0}
    for k in V2_KEYS:
        if k == "wheel":
            continue
        v = getattr(rob, k)
        if v is not None and v != defaults.get(k):
            d[k] = list(v) if isinstance(v, tuple) else v
    if rob.wheels:
        d["wheel"] = [w.to_dict() for w in rob.wheels]
    if rob.tracks:
        d["track"] = [t.to_dict() for t in rob.tracks]
    return d


def _toml_escape(text: str) -> str:
    """Escape ``text`` for a TOML basic string (between double quotes). JSON's escapes
    are valid TOML: the quote and the backslash are escaped, a newline, tab or carriage
    return becomes ``\\n``, ``\\t``, ``\\r``, any other control character a ``\\u``
    escape; DEL and every other character that is not printable (C1 controls, line and
    paragraph separators, invisible format characters), which JSON leaves as they are,
    are escaped too, so the file shows on a terminal as text."""
    import json

    out = json.dumps(text, ensure_ascii=False)[1:-1]
    if out.isprintable():
        return out
    # DEL, C1 controls (U+0080-U+009F: a terminal may read U+009B as CSI), line and
    # paragraph separators, other invisible format characters: TOML \u / \U escapes
    return "".join(ch if ch.isprintable() else
                   (f"\\u{ord(ch):04x}" if ord(ch) < 0x10000 else f"\\U{ord(ch):08x}")
                   for ch in out)


def toml_comment(text: object) -> str:
    """``text`` as one TOML comment line (``# ...``): every character a TOML comment may
    not hold (newlines, control characters, DEL) and every one a terminal would act on is
    written as a visible escape (:func:`skidsteer.base.errors.printable`), so a user
    string (a file name, a link name) can neither end the comment and add a key nor drive
    the terminal that shows the file."""
    return "# " + printable(text)


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + _toml_escape(v) + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(e) for e in v) + "]"
    return repr(float(v)) if isinstance(v, float) else repr(v)


def robot_toml(rob) -> str:
    """TOML text of the robot that ``Robot.from_toml`` reads back (floats by ``repr``)."""
    d = robot_dict(rob)
    tables = {k: d.pop(k) for k in ("wheel", "track") if isinstance(d.get(k), list)}
    lines = [f"{k} = {_toml_value(v)}" for k, v in d.items()]
    for kind, rows in tables.items():
        for row in rows:
            lines += ["", f"[[{kind}]]"] + [f"{k} = {_toml_value(v)}" for k, v in row.items()
                                              if v is not None]
    return "\n".join(lines) + "\n"


#: Kinds of ``skidsteer robot template --kind``.
TEMPLATE_KINDS = ("four-wheel", "six-wheel", "tracked")

#: The head, key comments and optional-key block of a written robot file (Robot.to_toml).
FILE_HEADER = '''# skidsteer robot file, version 2 (doc/robots.md). SI units. Frames as ROS REP 103
# (x forward, y left, z up); positions from the centre of gravity (COG).
'''

#: The comment (symbol, unit, meaning) beside each key of a generated template
#: (``robot template --kind six-wheel`` / ``tracked``).
KEY_COMMENTS = {
    "mass": "M, kg",
    "yaw_inertia": "J, kg m^2, about the centre of gravity",
    "friction": "mu0, wheel-ground friction coefficient",
    "slip_stiffness": "C, N s/m, per wheel (a track's is spread over its points)",
    "gravity": "g, m/s^2 (optional, default 9.81)",
    "cog_height": "m, height of the COG above the ground (load transfer)",
    "wheel_radius": "m, for bags and exports",
    "left_joints": "wheel joints of the left side (bags, exports)",
    "right_joints": "wheel joints of the right side",
    "max_wheel_speed": "m/s, circumferential",
    "tyre_law": '"coulomb", "anisotropic" or "janosi-hanamoto"',
    "friction_lateral": "mu_y", "slip_stiffness_lateral": "C_y, N s/m",
    "x": "m, forward of the COG", "y": "m, left of the COG", "side": '"left" or "right"',
    "load": "N, normal load (optional)", "x_front": "m, front end of the ground run",
    "x_rear": "m, rear end of the ground run", "contact_points": "points along the run",
    "loads": "N, one per point, rear to front (optional)",
}

OPTIONAL_BLOCK = '''
# Optional keys (uncomment to use):
# gravity = 9.81               # g, m/s^2
# tyre_law = "coulomb"         # "coulomb" (the paper's), "anisotropic", "janosi-hanamoto",
#                              # "friction-ellipse"
# friction_lateral = 0.61      # mu_y (the laws other than coulomb); default: friction
# slip_stiffness_lateral = 5000.0  # C_y, N s/m; default: slip_stiffness
# load_transfer = false        # quasi-static load transfer in turns (needs cog_height)
# cog_height = 0.2             # m, height of the COG above the ground
# wheel_radius = 0.1           # m, for bags and exports
# left_joints = ["front_left_wheel_joint", "rear_left_wheel_joint"]
# right_joints = ["front_right_wheel_joint", "rear_right_wheel_joint"]
# max_wheel_speed = 1.0        # m/s, circumferential
# rolling_resistance = 0.0     # c_rr, force c_rr W against each contact's forward motion
# actuator_lag = 0.0           # s, first-order lag of the side speeds behind the commands
# terrain = "asphalt"          # a terrain's friction, lateral friction, rolling resistance
#                              # and slip stiffness (skidsteer.model.terrain; keys above win)
'''


