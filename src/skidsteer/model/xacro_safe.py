"""A confined xacro expander: a ``.xacro`` file is a program; this runs none of its code.

xacro evaluates every ``${...}`` with Python's ``eval`` (it only checks the names at the
top level of the expression, so ``${[c for c in ().__class__.__base__.__subclasses__()
...]}`` runs anything), resolves ``$(env ...)``, loads YAML files and includes any file
it is given. This module keeps xacro's own macro engine (macros, blocks, properties,
``xacro:if``, namespaces, ``xacro:arg``) and replaces, while it expands one file, the
four places where a description reaches outside itself:

- **expressions** ``${...}`` are parsed with :mod:`ast` and evaluated by a small
  interpreter that knows only numbers, strings, booleans, the names of xacro properties
  and macro parameters that hold such values, ``+ - * / // % **``, unary ``- + not``,
  comparisons, ``and or``, ``a if c else b``, and the functions of :data:`FUNCTIONS`
  (also as ``math.NAME``). Anything else (attributes, subscripts, lambdas,
  comprehensions, ``xacro.load_yaml``, ``xacro.message``, ``python.*``) is refused;
- **substitutions** ``$(...)``: ``$(arg NAME)`` (``xacro:arg`` defaults and
  ``--arg NAME=VALUE``), ``$(find PKG)`` (only through ``packages={PKG: DIR}``, that is
  ``--package PKG=DIR``), ``$(dirname)``, and ``$(optenv NAME DEFAULT)``, which gives
  its DEFAULT: the environment is never read. ``$(env ...)``, ``$(eval ...)``,
  ``$(anon ...)``, ``$(cwd)`` are refused;
- **files**: the description and every ``<xacro:include>`` must lie (symbolic links
  resolved) inside the description's folder or one of the package folders; at most
  :data:`MAX_FILE_BYTES` each, no ``<!DOCTYPE>`` (no entities);
- **messages**: xacro's warnings are collected and returned, one printable line each.

Work is bounded: :data:`MAX_MACRO_CALLS` macro calls, :data:`MAX_EVALUATIONS`
evaluations (elements, texts), :data:`MAX_TEXT` characters
per value, :data:`MAX_TOTAL_BYTES` read, :data:`MAX_SECONDS` of time, Python's recursion
limit for nested macros.

A trusted file that needs more (a YAML file, an environment variable, Python) is
expanded by you: ``xacro FILE > robot.urdf`` (with ROS sourced), then the URDF is read.
"""

from __future__ import annotations

import ast
import math
import operator
import os
import re
import threading
import time
from pathlib import Path
from typing import Any

from ..base.errors import InputError, printable

__all__ = ["expand_xacro", "FUNCTIONS", "MAX_FILE_BYTES", "MAX_EVALUATIONS", "MAX_TEXT",
           "MAX_MACRO_CALLS", "MAX_TOTAL_BYTES", "MAX_SECONDS"]

#: Largest description file (and each included file) read, bytes.
MAX_FILE_BYTES = 10_000_000
#: Most text evaluations (attributes, text nodes, expressions) in one expansion: a real
#: description needs a few thousand; this bounds the expanded document's size too.
MAX_EVALUATIONS = 500_000
#: Most macro calls in one expansion: real descriptions make tens to hundreds; xacro's
#: DOM inserts each expansion among its siblings in time proportional to their number.
MAX_MACRO_CALLS = 2_000
#: Most bytes read by one expansion, all files together (an include repeated many times).
MAX_TOTAL_BYTES = 50_000_000
#: Longest value (a string property, an expanded attribute) allowed, characters.
MAX_TEXT = 100_000
#: Longest expansion, seconds of wall time.
MAX_SECONDS = 30.0
#: Largest exponent magnitude of ``**`` (beyond it a float overflows anyway).
_MAX_POW = 1024

HOW_TO_EXPAND = ("to import a file you trust, expand it yourself "
                 "(xacro FILE > robot.urdf, with ROS sourced) and import the URDF")

#: Functions an expression may call (also as ``math.NAME``): numbers in, a number out.
FUNCTIONS = {
    "sin": math.sin, "cos": math.cos, "tan": math.tan, "asin": math.asin,
    "acos": math.acos, "atan": math.atan, "atan2": math.atan2, "sqrt": math.sqrt,
    "radians": math.radians, "degrees": math.degrees, "fabs": math.fabs, "abs": abs,
    "floor": math.floor, "ceil": math.ceil, "exp": math.exp, "log": math.log,
    "hypot": math.hypot, "pow": math.pow, "min": min, "max": max, "round": round,
    "int": int, "float": float, "bool": bool, "str": str,
}
_CONSTANTS = {"pi": math.pi, "e": math.e, "tau": math.tau, "inf": math.inf,
              "True": True, "False": False}
_BINOPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
           ast.Div: operator.truediv, ast.FloorDiv: operator.floordiv,
           ast.Mod: operator.mod, ast.Pow: operator.pow}
_CMPOPS = {ast.Eq: operator.eq, ast.NotEq: operator.ne, ast.Lt: operator.lt,
           ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge,
           ast.In: lambda a, b: a in b, ast.NotIn: lambda a, b: a not in b}
_SCALARS = (int, float, bool, str)

_LOCK = threading.Lock()


class Refused(Exception):
    """A construct the confined expander does not run (raised inside xacro's engine and
    turned into an :class:`~skidsteer.base.errors.InputError` at its boundary)."""


def _short(text) -> str:
    s = printable(str(text))
    return s if len(s) <= 80 else s[:77] + "..."


class _Evaluator:
    """Evaluates one ``${...}`` expression over a xacro symbol table (module docstring)."""

    def __init__(self, symbols, text):
        self.symbols = symbols
        self.text = text

    def refuse(self, what):
        raise Refused(f"the expression ${{{_short(self.text)}}} uses {what}, which the "
                      f"importer does not run; {HOW_TO_EXPAND}")

    def value(self, node):
        meth = getattr(self, "_" + type(node).__name__, None)
        if meth is None:
            self.refuse(_describe(node))
        out = meth(node)
        if isinstance(out, str) and len(out) > MAX_TEXT:
            raise Refused(f"the expression ${{{_short(self.text)}}} makes a string longer "
                          f"than {MAX_TEXT} characters")
        if isinstance(out, int) and not isinstance(out, bool) and abs(out) > 10 ** 300:
            raise Refused(f"the expression ${{{_short(self.text)}}} makes an integer "
                          "beyond 1e300")
        return out

    def _Expression(self, node):
        return self.value(node.body)

    def _Constant(self, node):
        if isinstance(node.value, _SCALARS):
            return node.value
        self.refuse(f"a constant of type {type(node.value).__name__}")

    def _Name(self, node):
        name = node.id
        if name.startswith("_"):
            self.refuse(f"the name {name}")
        try:
            val = self.symbols[name]
        except (KeyError, NameError):
            val = None
            found = False
        else:
            found = True
        if found and isinstance(val, _SCALARS):
            return val
        if name in _CONSTANTS:
            return _CONSTANTS[name]
        if found:
            self.refuse(f"the name {name} (not a number or a string)")
        raise Refused(f"the expression ${{{_short(self.text)}}} uses {name}, which is "
                      "not a property")

    def _UnaryOp(self, node):
        v = self.value(node.operand)
        if isinstance(node.op, ast.Not):
            return not v
        self._number(v, node)
        if isinstance(node.op, ast.USub):
            return -v
        if isinstance(node.op, ast.UAdd):
            return +v
        self.refuse("the operator ~")

    def _number(self, v, node):
        if not isinstance(v, (int, float)):
            self.refuse(f"arithmetic on {type(v).__name__} values")

    def _BinOp(self, node):
        op = _BINOPS.get(type(node.op))
        if op is None:
            self.refuse(f"the operator {type(node.op).__name__}")
        a, b = self.value(node.left), self.value(node.right)
        if isinstance(a, str) or isinstance(b, str):
            if isinstance(node.op, ast.Add) and isinstance(a, str) and isinstance(b, str):
                return a + b
            self.refuse("string arithmetic other than joining two strings with +")
        self._number(a, node)
        self._number(b, node)
        if isinstance(node.op, ast.Pow) and abs(b) > _MAX_POW:
            self.refuse(f"an exponent beyond {_MAX_POW}")
        try:
            return op(a, b)
        except (ArithmeticError, ValueError) as exc:
            raise Refused(f"the expression ${{{_short(self.text)}}} fails: {exc}") from None

    def _BoolOp(self, node):
        if isinstance(node.op, ast.And):
            out = True
            for v in node.values:
                out = self.value(v)
                if not out:
                    return out
            return out
        out = False
        for v in node.values:
            out = self.value(v)
            if out:
                return out
        return out

    def _Compare(self, node):
        left = self.value(node.left)
        for op, comp in zip(node.ops, node.comparators):
            right = self.value(comp)
            f = _CMPOPS.get(type(op))
            if f is None:
                self.refuse(f"the comparison {type(op).__name__}")
            if isinstance(op, (ast.In, ast.NotIn)) and not (
                    isinstance(left, str) and isinstance(right, str)):
                self.refuse("'in' on values other than strings")
            try:
                ok = f(left, right)
            except TypeError as exc:
                raise Refused(f"the expression ${{{_short(self.text)}}} fails: {exc}") \
                    from None
            if not ok:
                return False
            left = right
        return True

    def _IfExp(self, node):
        return self.value(node.body) if self.value(node.test) else self.value(node.orelse)

    def _Call(self, node):
        f = node.func
        if isinstance(f, ast.Name) and f.id in FUNCTIONS:
            fn = FUNCTIONS[f.id]
        elif (isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name)
              and f.value.id == "math" and f.attr in FUNCTIONS):
            fn = FUNCTIONS[f.attr]
        else:
            self.refuse(f"a call of {_describe(f)}")
        if node.keywords:
            self.refuse("keyword arguments")
        args = [self.value(a) for a in node.args]
        if fn is str:
            if len(args) != 1:
                self.refuse("str() with other than one argument")
        elif fn in (int, float, bool):
            if len(args) != 1 or not isinstance(args[0], _SCALARS):
                self.refuse(f"{f.id if isinstance(f, ast.Name) else f.attr}() of that")
            if isinstance(args[0], str) and len(args[0]) > 400:
                self.refuse("a conversion of a long string")
        else:
            for a in args:
                self._number(a, node)
        try:
            return fn(*args)
        except (ArithmeticError, ValueError, TypeError) as exc:
            raise Refused(f"the expression ${{{_short(self.text)}}} fails: {exc}") from None

    def _Attribute(self, node):
        if isinstance(node.value, ast.Name) and node.value.id == "math" and (
                node.attr in _CONSTANTS):
            return _CONSTANTS[node.attr]
        self.refuse(_describe(node))


def _describe(node) -> str:
    """A short name for an expression node, for the refusal message."""
    try:
        text = ast.unparse(node)
    except Exception:      # noqa: BLE001 - only for the message
        text = type(node).__name__
    return _short(text)


def safe_eval(expr, symbols, _locals=None):
    """The replacement of ``xacro.safe_eval``: the confined evaluator above."""
    text = str(expr).strip()
    if len(text) > MAX_TEXT:
        raise Refused(f"an expression longer than {MAX_TEXT} characters")
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError:
        raise Refused(f"the expression ${{{_short(text)}}} is not valid") from None
    except (RecursionError, MemoryError):     # the parser's stack overflows
        raise Refused(f"the expression ${{{_short(text)}}} is nested too deep") from None
    try:
        return _Evaluator(symbols, text).value(tree)
    except RecursionError:
        raise Refused(f"the expression ${{{_short(text)}}} is nested too deep") from None


_OPTENV = re.compile(r"^optenv\s+(\S+)\s*(.*)$", re.S)


class _Session:
    """The state of one expansion: allowed folders, packages, args, budgets, messages."""

    def __init__(self, top: Path, packages: dict[str, Path], args: dict[str, str]):
        self.top = top
        self.packages = packages
        self.roots = [top.parent] + list(packages.values())
        self.args = args
        self.messages: list[str] = []
        self.evaluations = 0
        self.bytes_read = 0
        self.macro_calls = 0
        self.deadline = time.monotonic() + MAX_SECONDS

    def allowed(self, path: Path) -> bool:
        real = Path(os.path.realpath(path))
        return any(real == r or r in real.parents for r in self.roots)

    def read(self, filename: str) -> str:
        p = Path(filename)
        if not p.is_absolute():
            p = self.top.parent / p
        if not self.allowed(p):
            raise Refused(f"<xacro:include> of {_short(filename)} reads outside the "
                          "description's folder and the --package folders")
        p = Path(os.path.realpath(p))           # read what was checked, not the link
        try:
            size = p.stat().st_size
        except OSError as exc:
            raise Refused(f"cannot read {_short(filename)}: {exc.strerror}") from None
        if not p.is_file():
            raise Refused(f"{_short(filename)} is not a file")
        if size > MAX_FILE_BYTES:
            raise Refused(f"{_short(filename)} is larger than {MAX_FILE_BYTES} bytes")
        self.bytes_read += size
        if self.bytes_read > MAX_TOTAL_BYTES:
            raise Refused(f"the description and its includes exceed {MAX_TOTAL_BYTES} "
                          "bytes together (a file included over and over?)")
        text = p.read_text(encoding="utf-8", errors="replace")
        if "<!DOCTYPE" in text or "<!ENTITY" in text:
            raise Refused(f"{_short(filename)} declares a DOCTYPE or entities, which a "
                          "description does not need")
        return text

    def tick(self):
        self.evaluations += 1
        if self.evaluations > MAX_EVALUATIONS:
            raise Refused(f"the expansion needs more than {MAX_EVALUATIONS} evaluations "
                          "(elements, macro calls, texts; a macro that doubles itself?)")
        if self.evaluations % 64 == 0 and time.monotonic() > self.deadline:
            raise Refused(f"the expansion takes longer than {MAX_SECONDS:g} s")

    def extension(self, text: str, filestack) -> str:
        """``$(...)`` of the description (module docstring)."""
        inner = text[2:-1].strip()
        word, _, rest = inner.partition(" ")
        rest = rest.strip()
        if word == "arg":
            table = self._arg_table()
            if rest not in table:
                raise Refused(f"$(arg {_short(rest)}) has no value: declare it with "
                              f"<xacro:arg> or pass --arg {_short(rest)}=VALUE")
            return table[rest]
        if word == "find":
            if rest not in self.packages:
                raise Refused(f"$(find {_short(rest)}) needs the package's folder: pass "
                              f"--package {_short(rest)}=DIR")
            return str(self.packages[rest])
        if word == "dirname" and not rest:
            current = filestack[-1] if filestack and filestack[-1] else str(self.top)
            return os.path.dirname(os.path.abspath(current))
        if word == "optenv":
            m = _OPTENV.match(inner)
            return m.group(2).strip() if m else ""
        raise Refused(f"the substitution $({_short(inner)}) is not run (only $(arg), "
                      f"$(find) through --package, $(dirname) and $(optenv) with its "
                      f"default are); {HOW_TO_EXPAND}")

    def _arg_table(self):
        import xacro

        return xacro.substitution_args_context.get("arg", {})


def _parse_packages(packages) -> dict[str, Path]:
    out = {}
    for name, folder in dict(packages or {}).items():
        if not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.\-]*", str(name)):
            raise InputError("--package", "must be NAME=DIR with a package name of letters, "
                             "digits, _ . -", name)
        p = Path(folder)
        if not p.is_dir():
            raise InputError("--package", f"{printable(name)}: is not a folder", str(folder))
        out[str(name)] = Path(os.path.realpath(p))
    return out


def _parse_args(args) -> dict[str, str]:
    """``--arg NAME=VALUE`` pairs (a mapping) as xacro's mappings, each name checked."""
    mappings = {}
    for k, v in dict(args or {}).items():
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", str(k)):
            raise InputError("--arg", "must be NAME=VALUE with a name of letters, digits "
                             "and _", k)
        mappings[str(k)] = str(v)
    return mappings


#: The functions of the xacro module that :class:`_Hooks` replaces while it expands.
_HOOKED = ("parse", "eval_text", "eval_extension", "safe_eval", "warning", "message",
           "error", "print_location", "load_yaml", "get_include_files", "eval_all",
           "handle_macro_call")


class _Hooks:
    """xacro's functions confined to a :class:`_Session`: files read through its checks,
    every evaluation and macro call counted against its budgets, warnings collected,
    ``$(...)`` and ``load_yaml`` refused but for the confined substitutions. ``install``
    puts them into the xacro module (hold ``_LOCK``), ``restore`` takes them out."""

    def __init__(self, session: _Session, xacro: Any):
        self.session, self.xacro = session, xacro
        self.orig = {n: getattr(xacro, n) for n in _HOOKED}
        self.old = (xacro.root_dir, xacro.verbosity)

    def install(self) -> None:
        x = self.xacro
        x.parse, x.eval_text = self.parse, self.eval_text
        x.eval_extension, x.safe_eval = self.eval_extension, safe_eval
        x.warning = x.message = x.error = self.collect
        x.print_location = self.no_location
        x.load_yaml = self.load_yaml
        x.get_include_files = self.get_include_files
        x.eval_all, x.handle_macro_call = self.eval_all, self.handle_macro_call
        x.root_dir = os.sep
        x.verbosity = 0

    def restore(self) -> None:
        for n, f in self.orig.items():
            setattr(self.xacro, n, f)
        self.xacro.root_dir, self.xacro.verbosity = self.old
        self.xacro.substitution_args_context["arg"] = {}

    def parse(self, inp, filename=None):
        import xml.dom.minidom

        if inp is None:
            text = self.session.read(filename)
            try:
                return xml.dom.minidom.parseString(text)
            except Exception as exc:   # expat errors
                raise Refused(f"{_short(filename)} is not valid XML: {exc}") from None
        return self.orig["parse"](inp, filename)

    def eval_text(self, text, symbols):
        self.session.tick()
        out = self.orig["eval_text"](text, symbols)
        if isinstance(out, str) and len(out) > MAX_TEXT:
            raise Refused(f"a value longer than {MAX_TEXT} characters")
        return out

    def eval_extension(self, s):
        return self.session.extension(s, self.xacro.filestack)

    def eval_all(self, node, macros, symbols):
        self.session.tick()
        return self.orig["eval_all"](node, macros, symbols)

    def handle_macro_call(self, node, macros, symbols):
        session = self.session
        session.tick()
        if node.tagName.startswith("xacro:"):
            session.macro_calls += 1
            if session.macro_calls > MAX_MACRO_CALLS:
                raise Refused(f"the expansion makes more than {MAX_MACRO_CALLS} macro calls "
                              "(a macro that doubles itself?)")
        return self.orig["handle_macro_call"](node, macros, symbols)

    def get_include_files(self, filename_spec, symbols):
        """xacro's, with a glob confined to the allowed folders (a pattern outside them
        is refused before it lists anything)."""
        import glob

        spec = self.xacro.abs_filename_spec(str(self.eval_text(filename_spec, symbols)))
        m = re.search(r"[*[?]", spec)
        if m:
            folder = os.path.dirname(spec[:m.start()]) or "."
            if not self.session.allowed(Path(folder)):
                raise Refused(f"<xacro:include> of {_short(spec)} lists files outside the "
                              "description's folder and the --package folders")
            names = [f for f in sorted(glob.glob(spec)) if self.session.allowed(Path(f))]
            if not names:
                self.collect(f"include pattern {spec} matched no files")
        else:
            names = [spec]
        for f in names:
            self.xacro.all_includes.append(f)
            yield f

    def collect(self, *args, **kwargs):
        text = " ".join(str(a) for a in args)
        self.session.messages.append(printable(" ".join(text.split())))

    @staticmethod
    def no_location(*args, **kwargs):
        return None

    @staticmethod
    def load_yaml(*args, **kwargs):
        raise Refused(f"xacro.load_yaml reads a file; {HOW_TO_EXPAND}")


def _expansion_error(path, exc: Exception, xacro: Any) -> InputError:
    """The InputError (one line, naming ``path``) for what stopped an expansion."""
    if isinstance(exc, Refused):
        return InputError(str(path), str(exc))
    if isinstance(exc, RecursionError):
        return InputError(str(path), "nests macros or includes too deep (a macro "
                          "that calls itself?)")
    if isinstance(exc, xacro.XacroException):
        return _xacro_error(path, exc, xacro)
    if isinstance(exc, MemoryError):
        return InputError(str(path), "needs too much memory to expand")
    msg = " ".join(str(exc).split()) or type(exc).__name__
    return InputError(str(path), f"xacro could not expand it: {printable(msg)[:300]}")


def _xacro_error(path, exc: Exception, xacro: Any) -> InputError:
    """:func:`_expansion_error` of a ``XacroException``: that of the exception it wraps
    when that is a refusal or a recursion, else xacro's message."""
    inner = exc
    while isinstance(inner, xacro.XacroException) and inner.exc is not None:
        inner = inner.exc
    if isinstance(inner, Refused):
        return InputError(str(path), str(inner))
    if isinstance(inner, RecursionError):
        return InputError(str(path), "nests macros or properties too deep")
    msg = " ".join(str(exc).split()) or type(exc).__name__
    return InputError(str(path), f"xacro could not expand it: "
                      f"{_short(msg) if len(msg) > 300 else printable(msg)}")


def expand_xacro(path, *, packages=None, args=None) -> tuple[str, list[str]]:
    """Expand a xacro file without running its code (module docstring).

    Parameters
    ----------
    path : the ``.xacro`` file
    packages : mapping of package name -> folder, for ``$(find NAME)``
    args : mapping of xacro argument name -> value (``--arg NAME=VALUE``)

    Returns
    -------
    (xml, messages) : the expanded URDF text, and xacro's warnings (printable lines)
    """
    from ..base.deps import require

    xacro: Any = require("xacro", f"to expand {Path(path).name}")   # untyped package
    top = Path(os.path.realpath(path))
    pk = _parse_packages(packages)
    mappings = _parse_args(args)
    session = _Session(top, pk, mappings)
    with _LOCK:
        hooks = _Hooks(session, xacro)
        try:
            hooks.install()
            try:
                doc = xacro.process_file(str(top), mappings=dict(mappings))
                text = doc.toxml()
            except Exception as exc:   # noqa: BLE001 - xacro raises many kinds
                raise _expansion_error(path, exc, xacro) from None
        finally:
            hooks.restore()
    return text, session.messages
