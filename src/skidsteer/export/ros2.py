"""Hand a model to ROS 2: ``diff_drive_controller`` parameters, written as YAML by
ruamel.yaml (the ICR model is :mod:`skidsteer.export.icr`, fit documents
:mod:`skidsteer.export.fitdoc`).

``diff_drive_controller`` (ros-controls/ros2_controllers) turns wheel speeds into odometry
and ``cmd_vel`` into wheel speeds with the ideal differential drive (eq. 1.1), with three
correction factors: ``wheel_separation_multiplier`` (the track it uses is
``wheel_separation * wheel_separation_multiplier``) and ``left_wheel_radius_multiplier``,
``right_wheel_radius_multiplier`` (the side speeds it uses are ``multiplier * wheel_radius *
wheel angular speed``). Its model is therefore, with side speeds ``v_l``, ``v_r`` (m/s)::

    v_x = (g_l v_l + g_r v_r) / 2,    yaw_rate = (g_r v_r - g_l v_l) / S,    v_y = 0

with ``g_l``, ``g_r`` the radius multipliers and ``S`` the effective separation. A model
that is linear in the side speeds, ``v_x = a v_l + c v_r`` and ``yaw_rate = d v_l + e v_r``,
maps onto it as ``g_l = 2a``, ``g_r = 2c``, ``S = 2 (a + c) / (e - d)``: exact for the
equivalent differential drive (``S = forward_gain * b_eq``) and for a symmetric ICR model
(``S = y_icr_left - y_icr_right``); otherwise ``v_x`` is exact at all side speeds and the yaw
rate at spin in place (``v_y`` is dropped: the controller has none). The prediction
from the robot's dimensions uses ``g_l = g_r = 1`` (on flat ground the dynamic model drives straight without slip) and ``S = b_eq`` at spin in place
(:func:`skidsteer.kinematic.equivalent.equivalent_drive`, eq. 3.2). See doc/export.md.
"""

from __future__ import annotations

import io
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..base.kinds import ModelKind
from ..base.errors import InputError, check_finite, check_range, printable
from ..model.robot import ROBOT_KEYS, Robot
from .fitdoc import (FIT_PREFERENCE, fit_param, fit_robot, fit_track, linear_coefficients,
                     read_fit_document, select_fit, where_of)

__all__ = ["DriveMapping", "drive_mapping", "ros2_control_params", "ros2_control_yaml",
           "read_fit_document", "to_yaml", "DEFAULT_LEFT_WHEELS", "DEFAULT_RIGHT_WHEELS",
           "CONTROLLER_TYPE", "FIT_PREFERENCE", "OUTPUT_LIMITS"]

#: Controller type to declare under ``controller_manager`` (ros2_controllers).
CONTROLLER_TYPE = "diff_drive_controller/DiffDriveController"
#: Wheel joint names used when neither the user nor a preset gives them.
DEFAULT_LEFT_WHEELS = ("front_left_wheel_joint", "rear_left_wheel_joint")
DEFAULT_RIGHT_WHEELS = ("front_right_wheel_joint", "rear_right_wheel_joint")
#: Plausibility limits of the exported numbers (the robot file's track limits for the
#: separations, 1e-3..1e3 for the multipliers): a mapping beyond them comes from a
#: tampered or broken fit and is refused, never written.
OUTPUT_LIMITS = {"wheel_separation": (1e-3, 1e3, "m"), "effective_separation": (1e-3, 1e3, "m"),
                 "separation_multiplier": (1e-3, 1e3, ""),
                 "left_radius_multiplier": (1e-3, 1e3, ""),
                 "right_radius_multiplier": (1e-3, 1e3, "")}
#: A ROS 2 node name (the controller's): letters, digits and underscores, not starting
#: with a digit (rcl's rules for a base name).
_NODE_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@dataclass(frozen=True)
class DriveMapping:
    """A model expressed as ``diff_drive_controller``'s differential drive.

    Attributes
    ----------
    wheel_separation : m, the robot's geometric track (or ``S`` when no track is known)
    separation_multiplier : dimensionless, ``S / wheel_separation``
    left_radius_multiplier, right_radius_multiplier : dimensionless, ``g_l``, ``g_r``
    effective_separation : m, ``S``
    source : str, what the numbers come from
    robot_name : str or None;  preset : str or None, the matching preset
    notes : what the controller cannot represent, and other remarks
    formula : how ``separation_multiplier`` was computed, with the values (a YAML comment)
    """

    wheel_separation: float
    separation_multiplier: float
    left_radius_multiplier: float
    right_radius_multiplier: float
    effective_separation: float
    source: str
    robot_name: str | None = None
    preset: str | None = None
    notes: tuple[str, ...] = field(default_factory=tuple)
    formula: str = ""

    def __post_init__(self) -> None:
        for name, (lo, hi, unit) in OUTPUT_LIMITS.items():
            check_range(name, getattr(self, name), lo, hi, unit)


def _preset_of(spec, rob: Robot | None) -> str | None:
    from ..base.io import shipped_name
    from ..model.presets import PRESETS

    if isinstance(spec, str) and shipped_name(spec, PRESETS, fold_case=True) is not None:
        return spec.lower()
    if rob is not None:
        for key, (params, _) in PRESETS.items():
            if params["name"] == rob.name:
                return key
    return None


def drive_mapping(robot=None, fit=None, *, model: str | None = None,
                  spin_speed: float = 0.25) -> DriveMapping:
    """The ``diff_drive_controller`` form of a robot's physics or of a fit.

    Parameters
    ----------
    robot : Robot, preset name or TOML path: the prediction from its dimensions
    fit : path of a fit JSON, or its dict (see :func:`read_fit_document`)
    model : which fit of a multi-fit document (default: equivalent, icr, linear, dynamic)
    spin_speed : float, m/s, side speed of the spin-in-place evaluation of the physics

    Exactly one of ``robot`` and ``fit`` is given. See the module docstring for the mapping.
    Every number is checked against :data:`OUTPUT_LIMITS` (and the fit's against
    :data:`skidsteer.export.fitdoc.FIT_LIMITS`).
    """
    from ..kinematic.equivalent import equivalent_drive

    if (robot is None) == (fit is None):
        raise InputError("robot/fit", "give exactly one of a robot and a fit")
    if robot is not None:
        rob = Robot.load(robot)
        e = equivalent_drive(rob, spin_speed=spin_speed)
        return DriveMapping(rob.track, e.chi, 1.0, 1.0, e.b_eq,
                            f"prediction from the dimensions of {rob.name} (MODEL.md sec. 3, "
                            f"b_eq = {e.b_eq:.4f} m at spin in place, v = +-{spin_speed:g} m/s; "
                            f"chi {e.chi_min:.4f} to {e.chi_max:.4f} over |v| <= 0.5 m/s)",
                            rob.name, _preset_of(robot, rob),
                            formula=f"= b_eq / b = {e.b_eq:.6g} / {rob.track:.6g} (physics "
                                    "at spin in place, eq. 3.2)")
    doc = select_fit(read_fit_document(fit), model, "ros2-control")
    rob = fit_robot(doc)
    preset = _preset_of(None, rob)
    if doc.get("model") == ModelKind.DYNAMIC:
        if rob is None:
            raise InputError(where_of(doc), "is a dynamic fit without its robot")
        fitted = rob.replace(**{k: fit_param(doc, k) for k in ROBOT_KEYS[1:]
                                if k in (doc.get("parameters") or {})})
        e = equivalent_drive(fitted, spin_speed=spin_speed)
        return DriveMapping(fitted.track, e.chi, 1.0, 1.0, e.b_eq,
                            f"dynamic fit {where_of(doc)}: its robot's b_eq = {e.b_eq:.4f} m "
                            f"at spin in place", rob.name, preset,
                            formula=f"= b_eq / b = {e.b_eq:.6g} / {fitted.track:.6g} (the "
                                    "fitted robot's physics at spin in place, eq. 3.2)")
    a, c, d, e_, f, g, sep = linear_coefficients(doc)
    notes = []
    gl, gr = 2 * a, 2 * c
    if not (e_ - d > 0 and gl > 0 and gr > 0):
        raise InputError(where_of(doc), "does not describe a differential drive (it needs "
                         "yaw_rate rising with v_right - v_left and v_x rising with each side)",
                         {"g_left": gl, "g_right": gr, "d_yaw": e_ - d})
    if abs(f) + abs(g) > 0:
        notes.append(f"diff_drive_controller has no lateral velocity: v_y = {f:.4g} v_left "
                     f"{g:+.4g} v_right of the fit is dropped")
    if abs(gl - gr) > 1e-6 * max(gl, gr):
        notes.append(f"the sides differ (g_left {gl:.4f}, g_right {gr:.4f}): v_x is exact, "
                     "the yaw rate exact at spin in place and approximate otherwise")
    track = fit_track(doc)
    kind = doc.get("model") or "equivalent"
    if track is None:
        notes.append("the fit has no track: wheel_separation is the effective separation")
        track = sep
    if kind == ModelKind.ICR:
        formula = (f"= (y_icr_left - y_icr_right) / b = {sep:.6g} / {track:.6g}")
    elif kind == ModelKind.LINEAR:
        formula = (f"= 2 (vx_left + vx_right) / ((yaw_right - yaw_left) b) = {sep:.6g} / "
                   f"{track:.6g}")
    else:
        formula = (f"= forward_gain * b_eq / b = {gl:.6g} * {sep / gl:.6g} / {track:.6g}")
    return DriveMapping(track, sep / track, gl, gr, sep, f"{kind} fit {where_of(doc)}",
                        None if rob is None else rob.name, preset, tuple(notes), formula)


# ----- diff_drive_controller ------------------------------------------------------------
def _names(value, default: Sequence[str], field_name: str) -> list[str]:
    if value is None:
        return list(default)
    items = value.split(",") if isinstance(value, str) else list(value)
    names = [str(n).strip() for n in items]
    if not names or any(not n for n in names):
        raise InputError(field_name, "must be a comma-separated list of joint names", value)
    return names


def ros2_control_params(robot=None, fit=None, *, wheel_radius: float | None = None,
                        left_wheels=None, right_wheels=None,
                        controller_name: str = "diff_drive_controller",
                        model: str | None = None, spin_speed: float = 0.25,
                        publish_rate: float = 50.0, base_frame_id: str = "base_link",
                        odom_frame_id: str = "odom", with_manager: bool = False,
                        update_rate: float = 50.0) -> dict[str, Any]:
    """A ``diff_drive_controller`` parameter file, as a dict.

    Parameters
    ----------
    robot, fit, model, spin_speed : as in :func:`drive_mapping` (exactly one of robot, fit)
    wheel_radius : float, m; default the preset's (``PRESET_WHEEL_RADIUS``), else required
    left_wheels, right_wheels : list of joint names, or a comma-separated string; default
        the preset's ROS 2 joints, else ``front_left_wheel_joint,rear_left_wheel_joint``
        (and right)
    controller_name : the controller's node name, top-level key of the file
    publish_rate : float, Hz;  base_frame_id, odom_frame_id : frame names
    with_manager : also declare the controller under ``controller_manager`` with type
        ``diff_drive_controller/DiffDriveController`` and ``update_rate`` (Hz)

    Returns
    -------
    ``{controller_name: {"ros__parameters": {...}}}`` with ros2_controllers' parameter names:
    ``left_wheel_names``, ``right_wheel_names``, ``wheel_separation`` (m),
    ``wheel_radius`` (m), ``wheel_separation_multiplier``, ``left_wheel_radius_multiplier``,
    ``right_wheel_radius_multiplier``, ``publish_rate`` (Hz), ``odom_frame_id``,
    ``base_frame_id``, ``open_loop`` (False), ``enable_odom_tf`` (True).
    """
    return _ros2_control(robot, fit, wheel_radius, left_wheels, right_wheels, controller_name,
                         model, spin_speed, publish_rate, base_frame_id, odom_frame_id,
                         with_manager, update_rate)[0]


def _own_wheels(robot, fit, model):
    """Wheel radius (m) and (left, right) joints of the robot file, or of the fit's log."""
    if robot is not None:
        rob = Robot.load(robot)
        return (rob.wheel_radius, list(rob.left_joints or []) or None,
                list(rob.right_joints or []) or None)
    from .fitdoc import fit_wheels

    doc = read_fit_document(fit)
    r, left, right = fit_wheels(doc)
    if doc.get("model") == ModelKind.ALL and r is None:
        r, left, right = fit_wheels(select_fit(doc, model, "ros2-control"))
    return r, left, right


def _ros2_control(robot, fit, wheel_radius, left_wheels, right_wheels, controller_name, model,
                  spin_speed, publish_rate, base_frame_id, odom_frame_id, with_manager,
                  update_rate):
    from ..model.presets import preset_wheel_joints, preset_wheel_radius

    if not isinstance(controller_name, str) or not _NODE_NAME.match(controller_name):
        raise InputError("controller_name", "must be a ROS 2 node name (letters, digits "
                         "and underscores, not starting with a digit)", controller_name)
    for name, value in (("base_frame_id", base_frame_id), ("odom_frame_id", odom_frame_id)):
        if not isinstance(value, str) or not value.strip() or any(ch.isspace() for ch in value):
            raise InputError(name, "must be a non-empty name without spaces", value)
    publish_rate = check_finite("publish_rate", publish_rate, positive=True)
    update_rate = check_finite("update_rate", update_rate, positive=True)
    m = drive_mapping(robot, fit, model=model, spin_speed=spin_speed)
    # the wheels: given here, else the robot file's (wheel_radius, left/right_joints) or
    # what the fit recorded of its log, else the preset's
    own_r, own_left, own_right = _own_wheels(robot, fit, model)
    if wheel_radius is None:
        wheel_radius = own_r
    if wheel_radius is None:
        wheel_radius = preset_wheel_radius(m.preset) if m.preset else None
        if wheel_radius is None:
            raise InputError("wheel_radius", "is needed: " + (
                f"preset {m.preset!r} has no wheel radius" if m.preset else
                "neither the robot file nor the fit gives one, and the robot is not a "
                "preset with a known wheel radius"),
                hint="give --wheel-radius R (m), or wheel_radius in the robot file")
    r = check_finite("wheel_radius", wheel_radius, positive=True)
    joints = ((own_left, own_right) if own_left and own_right else
              preset_wheel_joints(m.preset) if m.preset else None)
    left = _names(left_wheels, joints[0] if joints else DEFAULT_LEFT_WHEELS, "left_wheels")
    right = _names(right_wheels, joints[1] if joints else DEFAULT_RIGHT_WHEELS, "right_wheels")
    if set(left) & set(right):
        raise InputError("right_wheels", "shares joints with left_wheels",
                         sorted(set(left) & set(right)))
    params = {
        "left_wheel_names": left,
        "right_wheel_names": right,
        "wheel_separation": m.wheel_separation,
        "wheel_radius": r,
        "wheel_separation_multiplier": m.separation_multiplier,
        "left_wheel_radius_multiplier": m.left_radius_multiplier,
        "right_wheel_radius_multiplier": m.right_radius_multiplier,
        "publish_rate": publish_rate,
        "odom_frame_id": odom_frame_id,
        "base_frame_id": base_frame_id,
        "open_loop": False,
        "enable_odom_tf": True,
    }
    params.update(_covariance_keys(fit))
    doc: dict[str, Any] = {}
    if with_manager:
        doc["controller_manager"] = {"ros__parameters": {
            "update_rate": int(update_rate) if float(update_rate).is_integer() else update_rate,
            controller_name: {"type": CONTROLLER_TYPE}}}
    doc[controller_name] = {"ros__parameters": params}
    return doc, m


def _covariance_keys(fit) -> dict[str, list[float]]:
    """``pose_covariance_diagonal`` and ``twist_covariance_diagonal`` from a fit document's
    ``twist_covariance`` (:mod:`skidsteer.calibration.covariance`: the 1-sigma of the fit's
    residuals per manoeuvre bin; SI units squared), or nothing (a robot, or an older fit)."""
    if fit is None:
        return {}
    doc = read_fit_document(fit)
    d = doc.get("twist_covariance")
    if not isinstance(d, dict):
        return {}
    out = {}
    for key in ("pose_covariance_diagonal", "twist_covariance_diagonal"):
        v = d.get(key)
        if not isinstance(v, list) or len(v) != 6:
            raise InputError(f"twist_covariance.{key}", "must be a list of 6 variances", v)
        vals = [check_finite(f"twist_covariance.{key}", x, nonnegative=True) for x in v]
        out[key] = vals
    return out


def ros2_control_yaml(robot=None, fit=None, **options) -> str:
    """:func:`ros2_control_params` as YAML text, with comments on where the numbers come
    from (options as there)."""
    from .. import __version__

    keys = ("wheel_radius", "left_wheels", "right_wheels", "controller_name", "model",
            "spin_speed", "publish_rate", "base_frame_id", "odom_frame_id", "with_manager",
            "update_rate")
    unknown = [k for k in options if k not in keys]
    if unknown:
        raise InputError(unknown[0], "is not an option of ros2_control_yaml")
    defaults = dict(wheel_radius=None, left_wheels=None, right_wheels=None,
                    controller_name="diff_drive_controller", model=None, spin_speed=0.25,
                    publish_rate=50.0, base_frame_id="base_link", odom_frame_id="odom",
                    with_manager=False, update_rate=50.0)
    defaults.update(options)
    doc, m = _ros2_control(robot, fit, *(defaults[k] for k in keys))
    comments = [f"diff_drive_controller parameters written by skidsteer {__version__}",
                f"controller type: {CONTROLLER_TYPE} (ros2_controllers)",
                f"source: {m.source}",
                f"effective separation S = wheel_separation * wheel_separation_multiplier = "
                f"{m.effective_separation:.4f} m" + (
                    f" = forward_gain * b_eq = {m.left_radius_multiplier:.4f} * "
                    f"{m.effective_separation / m.left_radius_multiplier:.4f} m (b_eq: "
                    "the equivalent fit's, fitted to the measured yaw rates)"
                    if m.source.startswith("equivalent fit") else
                    " (b_eq: " + ("predicted from the dimensions at spin in place)"
                                  if m.source.startswith("prediction") else
                                  "of the model, see source)"))]
    comments += [f"note: {n}" for n in m.notes]
    eol = {("ros__parameters", "wheel_separation_multiplier"): m.formula} if m.formula else {}
    return to_yaml(doc, comments, eol)


# ----- YAML (ruamel.yaml) ---------------------------------------------------------------
def _plain(value, where: str):
    """A value as a plain YAML-able Python object (numpy scalars to Python; floats finite)."""
    if isinstance(value, dict):
        return {str(k): _plain(v, f"{where}.{k}") for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v, where) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        x = float(value)
        if not math.isfinite(x):
            raise InputError(where, "cannot write a non-finite number", x)
        return x
    if isinstance(value, str):
        return value
    raise InputError(where, "cannot write a value of this type", type(value).__name__)


def _float_text(x: float) -> str:
    """Shortest repr with a decimal point and a signed exponent (``1.0e-05``), which every
    YAML reader (1.1 and 1.2, PyYAML, yaml-cpp, rcl) takes as a float."""
    text = repr(x)
    if "e" in text:
        mant, exp = text.split("e")
        if "." not in mant:
            mant += ".0"
        if exp[0] not in "+-":
            exp = "+" + exp
        return f"{mant}e{exp}"
    return text if "." in text or "n" in text else text + ".0"


def to_yaml(data: dict, comments: Sequence[str] = (), eol: dict | None = None) -> str:
    """Nested dicts of numbers, strings, booleans and lists of those as block YAML, written
    by ruamel.yaml (so any string is quoted and escaped as YAML needs), preceded by
    ``# comments``. ``eol`` maps a path of keys to a comment at the end of that key's line
    (the path may be a suffix: ``("ros__parameters", "x")`` matches under every top key).
    Comments are made printable (:func:`~skidsteer.base.errors.printable`): a user string in
    them cannot start a new line. Floats keep a decimal point (``1.0e-05``)."""
    from ..base.deps import require

    require("ruamel.yaml", "to write ros2_control YAML")
    from ruamel.yaml import YAML
    from ruamel.yaml.comments import CommentedMap, CommentedSeq

    from ruamel.yaml.scalarstring import DoubleQuotedScalarString

    plain = _plain(data, "yaml")
    eol = eol or {}

    def scalar(v):
        # a string with a line break or control character (NEL, U+2028, ESC, ...) is
        # written double-quoted, where YAML escapes it; plain style would fold it
        return DoubleQuotedScalarString(v) if isinstance(v, str) and not v.isprintable() \
            else v

    def build(d: dict, path: tuple) -> CommentedMap:
        out = CommentedMap()
        for key, value in d.items():
            if isinstance(value, dict):
                out[key] = build(value, path + (key,))
            elif isinstance(value, list):
                seq = CommentedSeq([scalar(v) for v in value])
                seq.fa.set_flow_style()
                out[key] = seq
            else:
                out[key] = scalar(value)
            for where, text in eol.items():
                if (path + (key,))[-len(where):] == tuple(where):
                    out.yaml_add_eol_comment(printable(text), key)
        return out

    doc = build(plain, ())
    yaml = YAML(typ="rt")
    yaml.default_flow_style = False
    yaml.allow_unicode = True
    yaml.width = 4096
    yaml.representer.add_representer(
        float, lambda rep, x: rep.represent_scalar("tag:yaml.org,2002:float", _float_text(x)))
    buf = io.StringIO()
    yaml.dump(doc, buf)
    head = "".join(f"# {printable(c)}\n" for c in comments)
    return head + buf.getvalue()


