"""Hand a model to firmware: a dependency-free C99 runtime with the robot's map as a header.

:func:`write_c_runtime` writes, into one folder that drops into a firmware project:

- ``NAME_map.h``: the steady-state map (MODEL.md section 3) of a robot as tables in one
  ``ss_map`` named ``NAME_map``, defined once per program (``#define
  NAME_MAP_IMPLEMENTATION`` in one file before the include; ``NAME_MAP_STATIC`` for a
  private copy) (values printed with ``%.17g``, so a double
  build holds exactly the Python map; ``%.9g`` of the float32 value for ``real="float"``),
  and, where known, the equivalent differential drive (``NAME_B_EQ``,
  ``NAME_FORWARD_GAIN``). A comment names the robot's parameters, the source, the grid, the
  generator's version and the SHA-256 of the tables (:func:`table_checksum`).
- ``skidsteer.h``, ``skidsteer.c``, ``skidsteer.hpp``: the runtime (doc/runtime.md), copied
  from the package's ``runtime_c`` folder (their only copy; ``runtime/`` holds their tests).

Sources: a :class:`~skidsteer.robot.Robot` or preset name (the map is built on the
``SteadyStateMap.build`` default grid, -0.5..0.5 m/s step 0.1, or ``v1``/``v2``), a
:class:`~skidsteer.qkmap.SteadyStateMap` or a map JSON path, or a fit (a fit JSON path or
its dict, as ``skidsteer calibrate -o`` writes, checked as ``export ros2-control`` checks
it): a ``dynamic`` fit becomes the map of the fitted robot, an ``equivalent`` fit the
constants ``b_eq`` and ``forward_gain`` (no map); of a multi-fit document the equivalent fit
is taken unless ``model`` says otherwise.
"""

from __future__ import annotations

import contextlib
import hashlib
import math
import os
import re
import tempfile
from importlib import resources
from pathlib import Path

import numpy as np

from .. import __version__
from ..base.errors import InputError, SkidsteerError
from ..base.kinds import ModelKind
from ..kinematic.equivalent import B_EQ_DEFINITIONS, equivalent_drive
from ..kinematic.qkmap import SteadyStateMap
from ..model.robot import Robot

__all__ = ["write_c_runtime", "runtime_sources", "map_header", "table_checksum",
           "check_c_name", "load_source", "CModel", "RUNTIME_FILES", "HEADER_FORMAT"]

#: Files of the runtime, copied beside the map header.
RUNTIME_FILES = ("skidsteer.h", "skidsteer.c", "skidsteer.hpp")
#: Version of the layout of ``NAME_map.h``.
HEADER_FORMAT = 2
_NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_NAME_MAX = 40
_UNITS = {"mass": "kg", "yaw_inertia": "kg m^2", "track": "m", "wheelbase": "m",
          "cog_position": "", "friction": "", "slip_stiffness": "N s/m", "gravity": "m/s^2"}


def _param_text(key: str, value) -> str:
    """One robot parameter for the header's comment: numbers exactly (``repr``), with
    their unit; a wheel or track list (robot files v2) as its entries; text escaped."""
    unit = (" " + _UNITS[key]) if _UNITS.get(key) else ""
    if isinstance(value, bool):
        return f"{key} {str(value).lower()}"
    if isinstance(value, (int, float)):
        return f"{key} {float(value)!r}{unit}"
    if isinstance(value, (list, tuple)):
        items = []
        for v in value:
            if isinstance(v, dict):
                items.append("(" + " ".join(f"{k}={comment_text(str(x))}"
                                            for k, x in v.items() if x is not None) + ")")
            else:
                items.append(comment_text(str(v)))
        return f"{key} [{', '.join(items)}]"
    return f"{key} {comment_text(str(value))}"


# ----- checks and escaping -------------------------------------------------------------
def check_c_name(name) -> str:
    """``name`` if it is a C identifier of at most 40 characters whose generated names
    (``NAME_map``, ``NAME_MAP_...``) can collide neither with the runtime's nor with the
    identifiers C reserves, else InputError. Refused: a name that is ``ss`` or
    ``skidsteer`` or starts with ``ss_`` / ``skidsteer_`` (any case: the runtime's
    ``ss_`` / ``SS_`` / ``SKIDSTEER_`` prefixes, e.g. ``--name ss`` would define ``ss_map``,
    the runtime's type), and names that start with ``_`` or hold ``__`` (reserved to the
    implementation by C99 7.1.3)."""
    if not isinstance(name, str) or not _NAME_RE.match(name) or len(name) > _NAME_MAX:
        raise InputError("name", "must be a C identifier (a letter or _, then letters, "
                            f"digits or _; at most {_NAME_MAX} characters)", name)
    low = name.lower()
    for prefix in ("ss", "skidsteer"):
        if low == prefix or low.startswith(prefix + "_"):
            raise InputError("name", f"must not be '{prefix}' or start with '{prefix}_' "
                                "(in any case): the names it generates would collide with "
                                "the runtime's own (ss_map, SS_..., SKIDSTEER_...)", name)
    if name.startswith("_") or "__" in name:
        raise InputError("name", "must not start with '_' or contain '__' (identifiers "
                            "reserved to the C implementation, C99 7.1.3)", name)
    return name


def _check_real(real) -> str:
    if real not in ("double", "float"):
        raise InputError("real", "must be 'double' or 'float'", real)
    return real


def comment_text(text) -> str:
    """``text`` made safe inside a C block comment, on one line: printable ASCII is kept
    except ``\\`` and ``?`` (no escaped newlines, no trigraphs); everything else, and the
    ``*`` of ``*/`` and ``/*``, is written as ``\\xNN`` / ``\\uNNNN``."""
    out = []
    prev = ""
    for ch in str(text):
        code = ord(ch)
        if ch in "\\?" or code < 0x20 or code > 0x7e or (ch == "*" and prev == "/") \
                or (ch == "/" and prev == "*"):
            esc = f"\\x{code:02x}" if code < 0x100 else (
                f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}")
            out.append(esc)
            prev = ""
        else:
            out.append(ch)
            prev = ch
    return "".join(out)


def c_string(text) -> str:
    """``text`` as a C string literal (UTF-8 bytes; octal escapes outside printable ASCII,
    ``\\?`` against trigraphs)."""
    out = ['"']
    for b in str(text).encode("utf-8"):
        ch = chr(b)
        if ch in '"\\':
            out.append("\\" + ch)
        elif ch == "?":
            out.append("\\?")
        elif 0x20 <= b <= 0x7e:
            out.append(ch)
        else:
            out.append(f"\\{b:03o}")
    out.append('"')
    return "".join(out)


# ----- sources -------------------------------------------------------------------------
class CModel:
    """What goes into the header: a map and/or the equivalent drive, and where from."""

    def __init__(self, source: str, steady_map=None, robot=None, b_eq=None, gain=None,
                 notes=()):
        self.source = source
        self.map = steady_map
        self.robot = robot
        self.b_eq = b_eq
        self.gain = gain
        self.notes = list(notes)


def _from_fit(doc: dict, where: str, v1, v2, model: str | None = None) -> CModel:
    """A fit document as what the header holds: checked with the schema and limits of
    :mod:`skidsteer.export.fitdoc` (as ``export ros2-control`` checks it); of a multi-fit
    document the fit ``model``, by default the first of ``FIT_PREFERENCE["ros2-control"]``
    (``equivalent`` first, the model ``calibrate --cv`` recommends for steering)."""
    from .fitdoc import CheckedFit, fit_param, fit_robot, read_fit_document, select_fit

    if not isinstance(doc, dict):
        raise InputError(where, "is not a fit (a JSON object is expected)",
                         type(doc).__name__)
    checked = CheckedFit(read_fit_document(dict(doc)), where)
    doc = select_fit(checked, model, "ros2-control")
    where = doc.where
    kind = doc.get("model", ModelKind.EQUIVALENT)
    if kind == ModelKind.DYNAMIC:
        rob = fit_robot(doc)
        if rob is None:
            raise InputError(where, "is a dynamic fit without its robot (key 'robot')")
        params = doc.get("parameters") or {}
        keys = [k for k in rob.to_dict() if k != "name" and params.get(k) is not None]
        try:
            fitted = rob.replace(**{k: fit_param(doc, k) for k in keys})
        except InputError as exc:
            raise InputError(f"{where}: parameters.{exc.field}", exc.rule,
                             exc.value) from None
        m = SteadyStateMap.build(fitted, v1, v2, estimate_error=True)
        e = equivalent_drive(fitted)
        return CModel(f"dynamic fit {where}: the steady-state map of the fitted robot",
                      m, fitted, e.b_eq, 1.0,
                      [(f"equivalent drive: b_eq {B_EQ_DEFINITIONS['fitted_robot_spin']}, "
                        "forward_gain 1")])
    if kind != ModelKind.EQUIVALENT:
        raise InputError(where, f"is a {str(kind)!r} fit: the C runtime takes a dynamic fit "
                         "(as a map) or an equivalent fit (b_eq, forward_gain)", kind,
                         hint="give --model equivalent or --model dynamic")
    if v1 is not None or v2 is not None:
        raise InputError("v1/v2", "apply only where a map is built (a robot or a dynamic "
                         f"fit); {where} is an equivalent fit")
    b_eq = fit_param(doc, "b_eq", required=False)
    if b_eq is None:
        from .fitdoc import fit_track

        chi, track = fit_param(doc, "chi", required=False), fit_track(doc)
        if chi is None or track is None:
            raise InputError(where, "needs parameters.b_eq, or parameters.chi with a track")
        b_eq = chi * track
    gain = fit_param(doc, "forward_gain", required=False)
    gain = 1.0 if gain is None else gain
    robot = fit_robot(doc) if isinstance(doc.get("robot"), dict) else None
    return CModel(f"equivalent fit {where}", None, robot, b_eq, gain,
                  [(f"equivalent drive: b_eq {B_EQ_DEFINITIONS['fit']}; forward_gain "
                    "its forward gain")])


def load_source(source, *, v1=None, v2=None, where: str | None = None,
                model: str | None = None) -> CModel:
    """Resolve ``source`` (see the module docstring) into what the header holds;
    ``where`` names a map or fit dict's file in messages; ``model`` picks the fit of a
    multi-fit document (default: equivalent, then dynamic)."""
    if isinstance(source, SteadyStateMap):
        if v1 is not None or v2 is not None:
            raise InputError("v1/v2", "apply only where a map is built (a robot or a "
                                "dynamic fit), not to a given map")
        return _map_model(source, f"map {where}" if where else "a SteadyStateMap")
    if isinstance(source, dict):
        return _from_fit(source, where or "fit", v1, v2, model)
    if isinstance(source, Robot):
        return _robot_model(source, v1, v2)
    if isinstance(source, (str, os.PathLike)):
        text = str(source)
        if text.lower().endswith(".json"):
            from skidsteer.io import read_json

            doc = read_json(text, "map or fit JSON file")
            if isinstance(doc, dict) and doc.get("format") == "skidsteer.SteadyStateMap":
                if v1 is not None or v2 is not None:
                    raise InputError("v1/v2", "apply only where a map is built (a robot "
                                        f"or a dynamic fit), not to the map {text}")
                return _map_model(SteadyStateMap.load(text), f"map {text}")
            return _from_fit(doc, text, v1, v2, model)
        return _robot_model(Robot.load(text), v1, v2)
    raise InputError("source", "must be a Robot, a preset name, a robot TOML file, a "
                        "SteadyStateMap, a map JSON or a fit JSON", type(source).__name__)


def _robot_model(rob, v1, v2) -> CModel:
    m = SteadyStateMap.build(rob, v1, v2, estimate_error=True)
    e = equivalent_drive(rob)
    return CModel(f"prediction from the dimensions of {rob.name} (MODEL.md section 3): "
                  "steady states solved directly", m, rob, e.b_eq, 1.0,
                  [f"equivalent drive: b_eq at spin in place (v = +-{e.spin_speed:g} m/s), "
                   "forward_gain 1"])


def _map_model(m, where: str) -> CModel:
    b_eq = gain = None
    notes = []
    if m.robot is not None:
        try:
            b_eq, gain = equivalent_drive(m.robot).b_eq, 1.0
            notes.append("equivalent drive: the map's robot's b_eq at spin in place, "
                         "forward_gain 1")
        except SkidsteerError as exc:      # reported, not fatal: the map is the model
            notes.append(f"no equivalent drive: {exc}")
    return CModel(f"{where} (method {m.method!r})", m, m.robot, b_eq, gain, notes)


# ----- the header ----------------------------------------------------------------------
def _tables(m, real: str):
    """The three tables (non-converged points 0) and the mask, row-major, in ``real``."""
    dtype = np.float64 if real == "double" else np.float32
    conv = np.asarray(m.converged, dtype=bool)
    tabs = [np.where(conv, np.asarray(getattr(m, q), dtype=float), 0.0).astype(dtype)
            for q in ("V_F", "V_S", "yaw_rate")]
    return tabs, conv


def table_checksum(steady_map, real: str = "double") -> str:
    """SHA-256 (hex) of the header's tables: V_F, V_S, yaw_rate row-major as IEEE-754
    little-endian binary64 (``real="double"``) or binary32 (``"float"``), non-converged
    points as 0, followed by the converged mask (one byte 0/1 a point) when some point did
    not converge."""
    real = _check_real(real)
    tabs, conv = _tables(steady_map, real)
    h = hashlib.sha256()
    for t in tabs:
        h.update(t.astype(t.dtype.newbyteorder("<"), copy=False).tobytes())
    if not conv.all():
        h.update(conv.astype(np.uint8).tobytes())
    return h.hexdigest()


def _lit(x: float, real: str) -> str:
    """A C literal of ss_real type: exact for double; the float32 value for float."""
    x = float(x)
    if not math.isfinite(x):
        raise InputError("value", "a header value must be finite", x)
    if real == "double":
        text = f"{x:.17g}"
        return text if any(c in text for c in ".en") else text + ".0"
    text = f"{float(np.float32(x)):.9g}"
    return (text if any(c in text for c in ".en") else text + ".0") + "f"


def _array(name: str, ctype: str, values, real: str | None, per_line: int) -> list[str]:
    vals = [(_lit(v, real) if real else str(int(v))) for v in values]
    lines = [f"static const {ctype} {name}[{len(vals)}] = {{"]   # one TU holds them
    for k in range(0, len(vals), per_line):
        lines.append("    " + ", ".join(vals[k:k + per_line]) + ",")
    lines.append("};")
    return lines


def map_header(source, *, name: str = "robot", real: str = "double", v1=None,
               v2=None) -> str:
    """The text of ``NAME_map.h`` for ``source`` (see :func:`write_c_runtime`)."""
    name = check_c_name(name)
    real = _check_real(real)
    model = source if isinstance(source, CModel) else load_source(source, v1=v1, v2=v2)
    return _header_text(model, name, real)


def _header_text(model: CModel, name: str, real: str) -> str:
    up = name.upper()
    guard = f"{up}_MAP_H"
    m = model.map
    rob = model.robot
    lines = [f"/* {name}_map.h - a robot model for the skidsteer C runtime (skidsteer.h).",
             " *",
             f" * Generated by skidsteer {__version__} (skidsteer.export.c, header format "
             f"{HEADER_FORMAT}). Do not edit;",
             " * regenerate with `skidsteer export c`. Units SI, frames ROS REP 103 (see "
             "skidsteer.h).",
             f" * Source: {comment_text(model.source)}"]
    if rob is not None:
        params = ", ".join(_param_text(k, v) for k, v in rob.to_dict().items()
                           if k != "name" and v is not None)
        lines.append(f" * Robot: {comment_text(rob.name)}; {params}")
    else:
        lines.append(" * Robot: not recorded in the source")
    if m is not None:
        n1, n2 = m.v1.size, m.v2.size
        nbad = int(m.converged.size - np.count_nonzero(m.converged))
        itemsize = 8 if real == "double" else 4
        lines += [
            f" * Grid: v_left (v1) {float(m.v1[0])!r} .. {float(m.v1[-1])!r} m/s, {n1} points; "
            f"v_right (v2) {float(m.v2[0])!r} .. {float(m.v2[-1])!r} m/s, {n2} points",
            " * Converged: " + (f"all {n1 * n2} points" if nbad == 0 else
                                f"{n1 * n2 - nbad} of {n1 * n2} points; the others are 0 in "
                                f"{name}_map_converged (ss_map_twist returns "
                                "SS_UNCONVERGED_CELL there)"),
            f" * Tables: V_F (m/s), V_S (m/s), yaw_rate (rad/s), row-major [{n1}][{n2}], "
            f"ss_real = {real}, {3 * n1 * n2 * itemsize} bytes"
            + (f" + mask {n1 * n2} bytes" if nbad else ""),
            f" * SHA-256 of the tables ({'binary64' if real == 'double' else 'binary32'} "
            f"little-endian{', then the mask' if nbad else ''}): {table_checksum(m, real)}"]
        if m.interpolation_error:
            err = ", ".join(f"{k} {v:.3g}" for k, v in m.interpolation_error.items())
            lines.append(f" * Interpolation error at cell centres and edge midpoints "
                         f"(largest |bilinear - solver|, SI units): {comment_text(err)}")
    else:
        lines.append(" * Map: none (this source has only the equivalent drive)")
    if model.b_eq is not None:
        lines.append(f" * Equivalent drive: b_eq {float(model.b_eq)!r} m, forward_gain "
                     f"{float(model.gain)!r}")
    lines += [f" * Note: {comment_text(n)}" for n in model.notes]
    lines += [" */", f"#ifndef {guard}", f"#define {guard}", "", '#include "skidsteer.h"', ""]
    if real == "float":
        lines += ["#ifndef SS_REAL_FLOAT",
                  f'#error "{name}_map.h holds float tables: compile with -DSS_REAL_FLOAT, '
                  'or regenerate it with --real double"', "#endif"]
    else:
        lines += ["#ifdef SS_REAL_FLOAT",
                  f'#error "{name}_map.h holds double tables: compile without '
                  'SS_REAL_FLOAT, or regenerate it with --real float"', "#endif"]
    if m is not None:
        lines += ["", "/* One copy of the tables per program: in exactly one file,",
                  f" *     #define {up}_MAP_IMPLEMENTATION",
                  f" *     #include \"{name}_map.h\"",
                  f" * defines {name}_map (external linkage, C linkage in C++); every other "
                  "file that includes",
                  f" * this header sees its declaration. #define {up}_MAP_STATIC instead "
                  "gives the including",
                  " * file a private (static) copy (programs of one file). */"]
    lines += ["", f"#define {up}_MAP_GENERATOR {c_string('skidsteer ' + __version__)}",
              f"#define {up}_MAP_REAL {c_string(real)}",
              f"#define {up}_ROBOT_NAME {c_string(rob.name if rob is not None else '')}",
              f"#define {up}_HAS_MAP {1 if m is not None else 0}",
              f"#define {up}_HAS_EQUIVALENT {1 if model.b_eq is not None else 0}"]
    if model.b_eq is not None:
        lines += [f"#define {up}_B_EQ ((ss_real){_lit(model.b_eq, real)}) /* m */",
                  f"#define {up}_FORWARD_GAIN ((ss_real){_lit(model.gain, real)})"]
    if m is not None:
        tabs, conv = _tables(m, real)
        n1, n2 = m.v1.size, m.v2.size
        lines += [f"#define {up}_MAP_N1 {n1}", f"#define {up}_MAP_N2 {n2}",
                  f"#define {up}_MAP_N_POINTS {n1 * n2}",
                  f"#define {up}_MAP_SHA256 {c_string(table_checksum(m, real))}", "",
                  f"#ifdef {up}_MAP_STATIC",
                  f"#define {up}_MAP_DEFINE_HERE",
                  f"#define {up}_MAP_LINKAGE static",
                  "#else",
                  "#ifdef __cplusplus",
                  'extern "C" {',
                  "#endif",
                  f"extern const ss_map {name}_map;",
                  "#ifdef __cplusplus",
                  "}",
                  "#endif",
                  f"#define {up}_MAP_LINKAGE",
                  "#endif"]
    lines += ["", f"#endif /* {guard} */", ""]
    if m is not None:
        done = f"{up}_MAP_IMPLEMENTATION_DONE"
        lines += [f"#if (defined({up}_MAP_IMPLEMENTATION) || defined({up}_MAP_DEFINE_HERE)) "
                  f"&& !defined({done})", f"#define {done}"]
        per = 4 if real == "double" else 6
        for q, t in zip(("V_F", "V_S", "yaw_rate"), tabs):
            lines += _array(f"{name}_map_{q}", "ss_real", t.ravel().tolist(), real, per)
        if not conv.all():
            lines += _array(f"{name}_map_converged", "unsigned char",
                            conv.astype(int).ravel().tolist(), None, 32)
        half = 0.5 * (m.robot.track if m.robot is not None else 1.0)  # as map_inverse

        def axis(a):
            step = float((a[-1] - a[0]) / (a.size - 1)) if a.size > 1 else 1.0  # qkmap._step
            return (f"{{{_lit(a[0], real)}, {_lit(a[-1], real)}, {_lit(step, real)}, "
                    f"{a.size}}}")

        lines += ["", "#ifdef __cplusplus", 'extern "C" {', "#endif",
                  f"{up}_MAP_LINKAGE const ss_map {name}_map = {{",
                  f"    {axis(m.v1)}, /* v1: v_left, m/s: lo, hi, step, n */",
                  f"    {axis(m.v2)}, /* v2: v_right, m/s */",
                  f"    {name}_map_V_F, {name}_map_V_S, {name}_map_yaw_rate,",
                  f"    {name + '_map_converged' if not conv.all() else '0'}, /* converged "
                  f"mask{'' if not conv.all() else ': none, all points converged'} */",
                  f"    {_lit(half, real)}, /* half_track, m */",
                  f"    {n1 * n2} /* n_points: entries of each table */", "};",
                  "#ifdef __cplusplus", "}", "#endif",
                  f"#endif /* {up}_MAP_IMPLEMENTATION */", ""]
    return "\n".join(lines)


# ----- files ---------------------------------------------------------------------------
def runtime_sources() -> dict[str, bytes]:
    """The runtime's files as shipped in the package (``skidsteer/runtime_c``)."""
    base = resources.files("skidsteer") / "runtime_c"
    return {f: (base / f).read_bytes() for f in RUNTIME_FILES}


def check_out_dir(out_dir) -> Path:
    """``out_dir`` as a Path if it is a folder, or can be made in an existing folder."""
    p = Path(out_dir)
    if p.exists() and not p.is_dir():
        raise InputError(str(p), "is a file; give a folder for the C runtime")
    parent = p if p.is_dir() else (p.parent if str(p.parent) else Path("."))
    if not parent.is_dir():
        raise InputError(str(p), f"cannot be written: folder '{parent}' does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(str(p), "cannot be written: permission denied")
    return p


def write_c_runtime(source, out_dir, *, name: str = "robot", real: str = "double", v1=None,
                    v2=None, model: str | None = None) -> list[Path]:
    """Write ``NAME_map.h`` and the runtime (``skidsteer.h``, ``.c``, ``.hpp``) into
    ``out_dir``; return the paths written.

    Parameters
    ----------
    source : Robot, preset name or robot TOML path; SteadyStateMap or map JSON path; fit
        JSON path or fit dict (a ``dynamic`` fit gives a map, an ``equivalent`` fit
        ``NAME_B_EQ`` and ``NAME_FORWARD_GAIN``; of an ``all`` document the fit ``model``,
        default its equivalent fit, else its dynamic fit)
    out_dir : folder; made if missing (its parent must exist). A new folder appears whole
        (written beside it, then renamed); in an existing one each file is replaced
        atomically.
    name : C identifier: the map is ``NAME_map``, macros ``NAME_...``
    real : ``"double"`` or ``"float"`` (compile the runtime with ``-DSS_REAL_FLOAT``)
    v1, v2 : array_like, m/s, the grid of a map that is built here (default the
        ``SteadyStateMap.build`` default, -0.5..0.5 step 0.1)
    model : str, which fit of a multi-fit document (``equivalent`` or ``dynamic``)
    """
    name = check_c_name(name)
    real = _check_real(real)
    out = check_out_dir(out_dir)
    sources = runtime_sources()
    model = source if isinstance(source, CModel) else load_source(source, v1=v1, v2=v2, model=model)
    files = {f"{name}_map.h": _header_text(model, name, real).encode("ascii")}
    files.update(sources)
    from ..base.io import atomic_write

    if out.is_dir():
        return [atomic_write(out / fname, data) for fname, data in files.items()]
    # a new folder appears whole: written beside it, then renamed
    tmp = Path(tempfile.mkdtemp(dir=out.parent if str(out.parent) else ".",
                                prefix=f".{out.name}.", suffix=".tmp"))
    try:
        for fname, data in files.items():
            atomic_write(tmp / fname, data)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o777 & ~mask)      # mkdtemp makes it 0o700
        os.rename(tmp, out)
    except BaseException:
        for f in tmp.glob("*") if tmp.exists() else ():
            with contextlib.suppress(OSError):
                f.unlink()
        with contextlib.suppress(OSError):
            tmp.rmdir()
        raise
    return [out / f for f in files]
