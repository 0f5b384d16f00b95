"""The C runtime (runtime/, doc/runtime.md) against the Python package.

- ctypes: src/skidsteer/runtime_c/skidsteer.c built as a shared object with the system C compiler (double
  and float), compared with SteadyStateMap.twist, SteadyStateMap.inverse, integrate_twist
  and the equivalent drive over random points (Hypothesis, derandomized) and numpy batches;
- the generated header (skidsteer.export.c) holds exactly the Python map;
- the C and C++ vector tests (runtime/tests), natively, with sanitizers, on 32-bit ARM under
  qemu, the Cortex-M4F build, and the operation counts of skidsteer.h;
- ``skidsteer export c`` end to end: the folder it writes compiles with the examples.

Tests that need a compiler or a cross toolchain are skipped, with the reason, where it is
missing (.ci/runtime-deps installs them). The reference of every comparison is the Python
package itself, named in each test.
"""

from __future__ import annotations

import ctypes
import hashlib
import importlib.util
import json
import math
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import skidsteer as ss
from skidsteer.export.c import (RUNTIME_FILES, c_string, check_c_name, comment_text,
                                map_header, runtime_sources, table_checksum, write_c_runtime)

ROOT = Path(__file__).resolve().parents[1]
RUNTIME = ROOT / "runtime"
#: The runtime's sources: one copy, shipped in the package (``skidsteer/runtime_c``).
SRC = ROOT / "src" / "skidsteer" / "runtime_c"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"skidsteer_runtime_{name}",
                                                  RUNTIME / "tests" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


cbind = _load("cbind")
vectors = _load("vectors")

CC = cbind.find_cc()
CXX = next((shutil.which(c) for c in (os.environ.get("CXX"), "c++", "g++", "clang++")
            if c and shutil.which(c)), None)
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (cc, gcc or clang) on PATH: "
                              "the C runtime cannot be built here")
needs_cxx = pytest.mark.skipif(CC is None or CXX is None, reason="no C and C++ compiler "
                               "(c++, g++ or clang++) on PATH")
WARN = ["-Wall", "-Wextra", "-Werror", "-pedantic"]
SETTINGS = dict(derandomize=True, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                       HealthCheck.function_scoped_fixture])
REL = {"double": 1e-12, "float": 1e-5}


def _run(cmd, **kw):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, check=False,
                          **kw)


def _compile(cmd):
    r = _run(cmd)
    assert r.returncode == 0, r.stderr[-3000:]


def _shared_dir(key: str, make) -> Path:
    """A folder made once for all xdist workers: the first worker takes a lock file and
    fills a temporary folder with ``make(tmp)``, then renames it into place; the others
    wait for it (at most 10 minutes; a lock older than that is taken over)."""
    import time

    base = Path(tempfile.gettempdir()) / f"skidsteer-runtime-tests-{os.getuid()}"
    base.mkdir(exist_ok=True)
    final = base / hashlib.sha256(key.encode()).hexdigest()[:16]
    lock = final.with_suffix(".lock")
    deadline = time.monotonic() + 600
    while not final.is_dir():
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            if time.monotonic() > deadline or time.time() - lock.stat().st_mtime > 600:
                lock.unlink(missing_ok=True)
            time.sleep(0.2)
            continue
        os.close(fd)
        try:
            if not final.is_dir():
                tmp = Path(tempfile.mkdtemp(dir=base, prefix=".tmp-"))
                make(tmp)
                os.rename(tmp, final)
        finally:
            lock.unlink(missing_ok=True)
    return final


def _source_key() -> str:
    """Everything the vectors depend on: the Python package, the test scripts, the log."""
    h = hashlib.sha256()
    for p in sorted((ROOT / "src" / "skidsteer").rglob("*.py")) + sorted(
            (RUNTIME / "tests").glob("*.py")) + [RUNTIME / "examples" / "wheel_speeds.csv"]:
        h.update(p.read_bytes())
    return h.hexdigest()


class _Vectors:
    """Vectors and test-map headers from runtime/tests/vectors.py, made on first use."""

    def __getitem__(self, real: str) -> Path:
        return _shared_dir(f"vectors-{real}-{_source_key()}",
                           lambda d: vectors.write_all(d, real))


@pytest.fixture(scope="session")
def vector_dirs():
    return _Vectors()


@pytest.fixture(scope="module")
def maps():
    return vectors.test_maps()


@pytest.fixture(scope="module")
def libs(tmp_path_factory):
    if CC is None:
        pytest.skip("no C compiler on PATH")
    d = tmp_path_factory.mktemp("libs")
    return {real: cbind.Runtime(cbind.build_shared(d, real, CC), real)
            for real in ("double", "float")}


@pytest.fixture(scope="module")
def cmaps(libs, maps):
    return {real: {name: rt.map(m) for name, m in maps.items()} for real, rt in libs.items()}


# ----- the runtime's files ---------------------------------------------------------------
def test_generator_copies_the_shipped_sources():
    """The runtime's sources exist once, in the package (``runtime_c/``, so pip users get
    them); what the generator copies is exactly those files."""
    shipped = runtime_sources()
    assert sorted(shipped) == sorted(RUNTIME_FILES)
    for name in RUNTIME_FILES:
        assert shipped[name] == (SRC / name).read_bytes()
        assert not (RUNTIME / name).exists(), f"runtime/{name}: a second copy"


def test_package_data_ships_the_runtime():
    """pyproject.toml's package-data puts runtime_c/ into wheels (checked by building one:
    skidsteer/runtime_c/skidsteer.{c,h,hpp} are in it)."""
    import tomllib

    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "runtime_c/*" in data["tool"]["setuptools"]["package-data"]["skidsteer"]


def _implementation() -> str:
    """The implementation part of skidsteer.h (after #if defined(SKIDSTEER_IMPLEMENTATION))."""
    text = (SRC / "skidsteer.h").read_text()
    return text[text.index("#if defined(SKIDSTEER_IMPLEMENTATION)"):]


def test_skidsteer_c_is_the_two_line_translation_unit():
    """stb style: skidsteer.c only defines SKIDSTEER_IMPLEMENTATION and includes the
    header, which holds everything (and a changelog)."""
    code = [ln for ln in (SRC / "skidsteer.c").read_text().splitlines()
            if ln.strip() and not ln.startswith("/*")]
    assert code == ["#define SKIDSTEER_IMPLEMENTATION", '#include "skidsteer.h"']
    header = (SRC / "skidsteer.h").read_text()
    assert "==== Changelog" in header and "SS_VERSION \"0.3.0\"" in header
    for macro in ("SSDEF", "SKIDSTEER_STATIC", "SKIDSTEER_PREFIX", "SS_NODISCARD"):
        assert f"#ifndef {macro}" in header or f"#ifdef {macro}" in header, macro
    # every function that returns a status carries SS_NODISCARD (13 with 0.3.0's
    # ss_adapt_update_currents)
    api = header[:header.index("#if defined(SKIDSTEER_IMPLEMENTATION)")]
    decls = re.findall(r"^(.*)SSDEF ss_status (ss_\w+)\(", api, flags=re.M)
    assert len(decls) == 13 and all("SS_NODISCARD" in pre for pre, _ in decls), decls


def test_runtime_uses_only_allowed_libm_and_no_allocation():
    """The implementation: no allocation, no I/O, no file-scope variables (no global
    state), and from libm only sin, cos, fabs, sqrt (and their float forms; sqrt only in the
    adaptation's outputs): the brief's sqrt, sin, cos, atan2, fabs at most."""
    src = _implementation()
    code = re.sub(r"/\*.*?\*/", "", src, flags=re.S)
    called = set(re.findall(r"\b([a-z_][a-z0-9_]*)\s*\(", code))
    other_libc = {"malloc", "calloc", "realloc", "free", "printf", "fprintf", "sprintf",
                  "snprintf", "puts", "fopen", "fwrite", "exit", "abort", "memcpy", "memset",
                  "strlen", "rand", "time", "clock"}
    other_libm = {"floor", "floorf", "ceil", "round", "trunc", "lround", "fmod", "exp", "log",
                  "pow", "tan", "asin", "acos", "atan", "hypot", "fmax", "fmin", "isnan",
                  "isfinite", "isinf", "copysign", "nextafter", "sqrtf", "sqrt", "atan2"}
    assert not called & (other_libc | other_libm)
    mapped = {f for _, f in re.findall(r"#define (SS__SIN|SS__COS|SS__FABS|SS__SQRT) (\w+)",
                                       src)}
    assert sorted(mapped) == ["cos", "cosf", "fabs", "fabsf", "sin", "sinf", "sqrt", "sqrtf"]
    assert set(re.findall(r"#include <([^>]+)>", src)) <= {"float.h", "limits.h", "math.h",
                                                           "stddef.h"}
    # file-scope declarations that are not functions would be global state
    assert re.findall(r"^(?:static\s+)?(?:const\s+)?[a-z_]\w*\s+\**\w+\s*(?:=|;|\[)",
                      code, flags=re.M) == []


# ----- the generated header --------------------------------------------------------------
def _header_arrays(text: str) -> dict:
    out = {}
    for name, body in re.findall(r"static const (?:ss_real|unsigned char) (\w+)\[\d+\] = "
                                 r"\{(.*?)\};", text, flags=re.S):
        out[name] = [float(v.rstrip("f")) for v in body.replace("\n", " ").split(",")
                     if v.strip()]
    return out


@pytest.mark.parametrize("real", ["double", "float"])
def test_header_holds_the_python_map(maps, real):
    """NAME_map.h's tables are SteadyStateMap's values (exactly in double; the float32
    values in float), row-major; the checksum is sha256 of those bytes."""
    for name in ("warthog", "holes"):
        m = maps[name]
        text = map_header(m, name=name, real=real)
        arrays = _header_arrays(text)
        conv = m.converged.ravel()
        for q in ("V_F", "V_S", "yaw_rate"):
            want = np.where(conv, getattr(m, q).ravel(), 0.0)
            got = np.array(arrays[f"{name}_map_{q}"])
            if real == "float":      # a C compiler rounds the %.9g literal to float
                want, got = want.astype(np.float32), got.astype(np.float32)
            assert np.array_equal(got, want)
        if m.success:
            assert f"{name}_map_converged" not in arrays
        else:
            assert arrays[f"{name}_map_converged"] == conv.astype(float).tolist()
        dtype = "<f8" if real == "double" else "<f4"
        h = hashlib.sha256(b"".join(np.where(conv, getattr(m, q).ravel(), 0.0).astype(dtype)
                                    .tobytes() for q in ("V_F", "V_S", "yaw_rate")))
        if not m.success:
            h.update(conv.astype(np.uint8).tobytes())
        assert table_checksum(m, real) == h.hexdigest()
        assert h.hexdigest() in text and f'"{h.hexdigest()}"' in text
        assert f"ss_real = {real}" in text and f"skidsteer {ss.__version__}" in text
        assert ("#ifndef SS_REAL_FLOAT" if real == "float" else "#ifdef SS_REAL_FLOAT") in text


def test_c_name_rule():
    for good in ("robot", "utar2", "A_b_9", "ssx", "ss1", "skid", "my_ss"):   # controls
        assert check_c_name(good) == good
    for bad in ("", "1robot", "my-robot", "a b", "robot\n", "é", "x" * 41, None, 3):
        with pytest.raises(ss.InputError, match="name: must be a C identifier"):
            check_c_name(bad)
    # issue 21: names whose generated identifiers collide with the runtime's (ss_map is
    # the runtime's type, SS_ and SKIDSTEER_ its macros) or are reserved (C99 7.1.3)
    for bad in ("ss", "SS", "ss_robot", "Ss_x", "skidsteer", "SKIDSTEER_x"):
        with pytest.raises(ss.InputError, match="would collide with the runtime"):
            check_c_name(bad)
    for bad in ("_x", "_Robot", "a__b"):
        with pytest.raises(ss.InputError, match="reserved to the C implementation"):
            check_c_name(bad)


@needs_cc
def test_colliding_name_would_not_compile_and_control_does(tmp_path):
    """Why --name ss is refused: a header written with it (bypassing the check) does not
    compile (ss_map names the runtime's type and the map); the control name ssx does."""
    from skidsteer.export.c import _header_text, load_source

    model = load_source("utar")
    shutil.copy(SRC / "skidsteer.h", tmp_path)
    for name, ok in (("ss", False), ("ssx", True)):
        (tmp_path / f"{name}_map.h").write_text(_header_text(model, name, "double"))
        main = tmp_path / f"{name}.c"
        main.write_text(f'#define {name.upper()}_MAP_STATIC\n#include "{name}_map.h"\n'
                        f'int main(void) {{ return {name}_map.v1.n == 11 ? 0 : 1; }}\n')
        r = _run([CC, "-std=c99", *WARN, "-I", tmp_path, "-c", main, "-o",
                  tmp_path / f"{name}.o"])
        assert (r.returncode == 0) == ok, (name, r.stderr[-500:])


def _c_unescape(lit: str) -> bytes:
    """Decode the C string literal that c_string writes (its escapes only)."""
    assert lit[0] == lit[-1] == '"'
    body, out, k = lit[1:-1], bytearray(), 0
    while k < len(body):
        ch = body[k]
        if ch == "\\":
            nxt = body[k + 1]
            if nxt in '"\\?':
                out.append(ord(nxt))
                k += 2
            else:
                out.append(int(body[k + 1:k + 4], 8))
                k += 4
        else:
            assert ch != '"'
            out.append(ord(ch))
            k += 1
    return bytes(out)


@settings(max_examples=400, **SETTINGS)
@given(st.text(max_size=40))
def test_user_text_cannot_escape_a_comment_or_string(text):
    c = comment_text(text)
    assert "*/" not in c and "/*" not in c and "??" not in c
    assert all(0x20 <= ord(ch) <= 0x7E for ch in c) and not c.endswith("\\")
    lit = c_string(text)
    assert all(0x20 <= ord(ch) <= 0x7E for ch in lit) and "??" not in lit
    assert _c_unescape(lit) == text.encode("utf-8")


@needs_cc
def test_hostile_robot_name_compiles_and_reads_back(tmp_path):
    """A robot name with */, /*, a newline, a quote, a backslash, trigraphs and non-ASCII
    stays inside its comment and its string: the header compiles with -Werror and the
    ROBOT_NAME macro prints the name back."""
    name = 'x */ int evil; /* "q" \\ ??= ??/\n#error injected\n é ☃'
    rob = ss.Robot.preset("utar").replace(name=name)
    (tmp_path / "robot_map.h").write_text(map_header(rob, name="hostile"))
    shutil.copy(SRC / "skidsteer.h", tmp_path)
    (tmp_path / "main.c").write_text('#include <stdio.h>\n#define HOSTILE_MAP_STATIC\n'
                                     '#include "robot_map.h"\n'
                                     'int main(void) { fputs(HOSTILE_ROBOT_NAME, stdout); '
                                     'return hostile_map.v1.n == 11 ? 0 : 1; }\n')
    _compile([CC, "-std=c99", *WARN, "-I", tmp_path, tmp_path / "main.c", "-o",
              tmp_path / "main"])
    r = subprocess.run([tmp_path / "main"], capture_output=True, check=False)
    assert r.returncode == 0 and r.stdout == name.encode("utf-8")


# ----- ctypes: C against Python ----------------------------------------------------------
def _status_twist(m, real, vl, vr):
    """Python's answer as (status, values): SteadyStateMap.twist (vectors.py py_twist); in
    float, the C float build's bound check emulated in float32 (vectors.py float_twist)."""
    if real == "double":
        return vectors.py_twist(m, vl, vr)
    return vectors.float_twist(m, vl, vr)


def _twist_tol(m, real, q, p):
    if real == "double":
        return REL[real] * max(1.0, abs(p))
    return REL[real] * max(abs(p), float(np.nanmax(np.abs(getattr(m, q)))))


MAP_NAMES = ["utar", "warthog", "holes", "row", "rough", "fwd"]


def _speed(axis):
    lo, hi = float(axis[0]), float(axis[-1])
    tol = 1e-9 * max(1.0, abs(lo), abs(hi))
    return st.one_of(st.floats(lo - 0.1, hi + 0.1), st.sampled_from(axis.tolist()),
                     st.sampled_from([lo - tol, hi + tol, lo - 2 * tol, hi + 2 * tol,
                                      lo - 0.5 * tol, hi + 0.5 * tol]),
                     st.floats(allow_nan=True, allow_infinity=True))


@needs_cc
@pytest.mark.parametrize("real", ["double", "float"])
@settings(max_examples=1000, **SETTINGS)
@given(data=st.data())
def test_twist_equals_python(cmaps, maps, real, data):
    """ss_map_twist = SteadyStateMap.twist: in the grid, on its lines and corners, at the
    bounds' tolerance, outside, NaN/inf, next to non-converged points."""
    name = data.draw(st.sampled_from(MAP_NAMES))
    m = maps[name]
    vl = float(data.draw(_speed(m.v1)))
    vr = float(data.draw(_speed(m.v2)))
    if real == "float":
        with np.errstate(over="ignore"):
            vl, vr = float(np.float32(vl)), float(np.float32(vr))
    want = _status_twist(m, real, vl, vr)
    # a grid line next to a hole: float and double pick other cells
    assume(want is not None)
    got = cmaps[real][name].twist(vl, vr)
    assert got[0] == want[0], (name, vl, vr)
    if want[0] == "SS_OK":
        for q, c, p in zip(("V_F", "V_S", "yaw_rate"), got[1], want[1]):
            assert abs(c - p) <= _twist_tol(m, real, q, p), (name, vl, vr, q, c, p)


@needs_cc
@pytest.mark.parametrize("real", ["double", "float"])
def test_twist_batch_equals_python(cmaps, maps, real):
    """20,000 random in-grid points per map: ss_map_twist against the numpy path of
    SteadyStateMap.twist (strict=False: NaN next to non-converged points)."""
    rng = np.random.default_rng(12)
    worst = 0.0
    for name, m in maps.items():
        a = rng.uniform(m.v1[0], m.v1[-1], 20000)
        b = rng.uniform(m.v2[0], m.v2[-1], 20000)
        if real == "float":
            a = np.clip(a.astype(np.float32), np.float32(m.v1[0]), np.float32(m.v1[-1]))
            b = np.clip(b.astype(np.float32), np.float32(m.v2[0]), np.float32(m.v2[-1]))
            a, b = a.astype(float), b.astype(float)
        ref = m.twist(a, b, bounds="clip", strict=False)
        cm = cmaps[real][name]
        for k in range(a.size):
            st_, val = cm.twist(a[k], b[k])
            if np.isnan(ref[0][k]):
                if real == "double":
                    assert st_ == "SS_UNCONVERGED_CELL"
                continue
            assert st_ == "SS_OK"
            for q, c, r in zip(("V_F", "V_S", "yaw_rate"), val, (x[k] for x in ref)):
                tol = _twist_tol(m, real, q, r)
                assert abs(c - r) <= tol, (name, a[k], b[k], q)
                worst = max(worst, abs(c - r))
    print(f"largest |C - Python| of the twist ({real}): {worst:.3g}")


def _inverse_tol(m, real, p):
    if real == "double":
        return REL[real] * max(1.0, abs(p))
    return REL[real] * vectors.scale(m)


@needs_cc
@pytest.mark.parametrize("real", ["double", "float"])
@settings(max_examples=300, **SETTINGS)
@given(data=st.data())
def test_inverse_equals_python(cmaps, maps, real, data):
    """ss_map_inverse = SteadyStateMap.inverse (map_inverse): the same status, and in double
    the same Newton steps and answer; in float where the answer is unambiguous
    (vectors.py _float_inverse_clear)."""
    # in float only maps without holes: there a start on a grid line may pick another cell
    name = data.draw(st.sampled_from(["utar", "warthog", "holes", "rough", "fwd"]
                                     if real == "double" else ["utar", "warthog", "fwd"]))
    m = maps[name]
    if data.draw(st.booleans()):          # a reachable twist
        a = data.draw(st.floats(float(m.v1[0]), float(m.v1[-1])))
        b = data.draw(st.floats(float(m.v2[0]), float(m.v2[-1])))
        F, _, Y = (float(x) for x in m.twist(a, b, strict=False))
        assume(math.isfinite(F))
    else:
        fmax = float(np.nanmax(np.abs(m.V_F)))
        ymax = float(np.nanmax(np.abs(m.yaw_rate)))
        F = data.draw(st.floats(-1.5 * fmax, 1.5 * fmax))
        Y = data.draw(st.floats(-1.5 * ymax, 1.5 * ymax))
    if real == "float":
        F, Y = float(np.float32(F)), float(np.float32(Y))
    st_py, v1, v2, its = vectors.py_inverse(m, [F], [Y])[0]
    got, (c1, c2), (c_its, c_evals, _) = cmaps[real][name].inverse(F, Y)
    assert c_evals <= 2 + 50 * 40
    if real == "double":
        assert (got, c_its) == (st_py, its), (name, F, Y)
        if st_py == "SS_OK":
            assert abs(c1 - v1) <= _inverse_tol(m, real, v1)
            assert abs(c2 - v2) <= _inverse_tol(m, real, v2)
        return
    fmax = float(np.nanmax(np.abs(m.V_F)))
    ymax = float(np.nanmax(np.abs(m.yaw_rate)))
    if vectors._float_inverse_clear(m, st_py, v1, v2, F, Y, vectors.scale(m), fmax, ymax,
                                    False):
        assert got == st_py, (name, F, Y)
        if st_py == "SS_OK":
            assert abs(c1 - v1) <= _inverse_tol(m, real, v1)
            assert abs(c2 - v2) <= _inverse_tol(m, real, v2)


@needs_cc
def test_inverse_batch_equals_python(cmaps, maps):
    """3,000 reachable twists per map, solved by SteadyStateMap.inverse at once (vectorised)
    and one by one in C: double identical in status, steps and answer; float within 1e-5
    of the grid's speed scale. Reports the largest differences."""
    rng = np.random.default_rng(21)
    worst = {"double": 0.0, "float": 0.0}
    for name in ("utar", "warthog"):
        m = maps[name]
        F, _, Y = m.twist(rng.uniform(m.v1[0], m.v1[-1], 3000),
                          rng.uniform(m.v2[0], m.v2[-1], 3000))
        inv = m.inverse(F, Y)
        assert inv.converged.all()
        for real in ("double", "float"):
            cm = cmaps[real][name]
            for k in range(F.size):
                f, y = (float(F[k]), float(Y[k])) if real == "double" else (
                    float(np.float32(F[k])), float(np.float32(Y[k])))
                st_, (a, b), (its, _, _) = cm.inverse(f, y)
                if real == "float":
                    ref = m.inverse(f, y) if (f, y) != (F[k], Y[k]) else None
                    r1, r2 = ((float(ref.v1), float(ref.v2)) if ref is not None
                              else (inv.v1[k], inv.v2[k]))
                    if not np.isfinite(r1):
                        continue
                else:
                    r1, r2 = inv.v1[k], inv.v2[k]
                    assert its == inv.iterations[k]
                assert st_ == "SS_OK", (name, real, f, y)
                d = max(abs(a - r1), abs(b - r2))
                assert d <= _inverse_tol(m, real, max(abs(r1), abs(r2))), (name, real, f, y)
                worst[real] = max(worst[real], d)
    print(f"largest |C - Python| of the inverse: double {worst['double']:.3g}, "
          f"float {worst['float']:.3g}")
    assert worst["double"] <= 1e-12


poses = st.tuples(st.floats(-100, 100), st.floats(-100, 100), st.floats(-10, 10))
twists = st.tuples(st.floats(-3, 3), st.floats(-0.5, 0.5),
                   st.one_of(st.floats(-10, 10), st.sampled_from([0.0, -0.0, 1e-12, 1e-3,
                                                                  -1e-2, 0.0999, 0.1001])))


@needs_cc
@pytest.mark.parametrize("real", ["double", "float"])
@settings(max_examples=1000, **SETTINGS)
@given(pose=poses, twist=twists, dt=st.sampled_from([1e-3, 0.01, 0.02, 0.1, 1.0]))
def test_pose_step_equals_integrate_twist(libs, real, pose, twist, dt):
    """ss_pose_step = integrate_twist (exact arc), including theta = 0 and the C side's
    small-angle series (|theta| < 1e-4 in double, 1e-2 in float)."""
    if real == "float":
        pose, twist, dt = (tuple(float(np.float32(x)) for x in pose),
                           tuple(float(np.float32(x)) for x in twist), float(np.float32(dt)))
    want = [float(x) for x in ss.integrate_twist(pose, twist, dt)]
    want[2] = vectors.wrap_yaw(want[2])           # ss_pose_step wraps yaw into (-pi, pi]
    got = list(libs[real].pose_step(pose, twist, dt))
    assert -math.pi <= got[2] <= math.pi + 1e-6
    # an angle: compare modulo 2 pi (float and double may wrap to opposite ends at +-pi)
    got[2] = want[2] + math.remainder(got[2] - want[2], 2 * math.pi)
    if real == "double":
        tol_xy = REL[real] * max(1.0, abs(want[0]), abs(want[1]))
        tol_yaw = REL[real] * max(1.0, abs(want[2]))
    else:
        tol_xy = REL[real] * max(1.0, abs(pose[0]), abs(pose[1]),
                                 dt * (abs(twist[0]) + abs(twist[1])))
        tol_yaw = REL[real] * max(1.0, abs(pose[2]), abs(twist[2] * dt))
    assert abs(got[0] - want[0]) <= tol_xy and abs(got[1] - want[1]) <= tol_xy
    assert abs(got[2] - want[2]) <= tol_yaw


@needs_cc
@pytest.mark.parametrize("real", ["double", "float"])
@settings(max_examples=600, **SETTINGS)
@given(b_eq=st.floats(0.1, 3.0), gain=st.floats(0.5, 1.5),
       a=st.floats(-3, 3), b=st.floats(-3, 3))
def test_equivalent_drive_equals_python(libs, real, b_eq, gain, a, b):
    """ss_equivalent_twist / _inverse = the equivalent fit's model: DiffDrive(b_eq) with
    v_x = forward_gain (v_left + v_right) / 2 (calibrate.py model_twist), and
    DiffDrive(b_eq).inverse(V_F / forward_gain, yaw_rate)."""
    if real == "float":
        b_eq, gain, a, b = (float(np.float32(x)) for x in (b_eq, gain, a, b))
    d = ss.DiffDrive(b_eq)
    vf, vs, r = (float(x) for x in d.twist(a, b))
    st_, got = libs[real].equivalent_twist(b_eq, gain, a, b)
    assert st_ == "SS_OK"
    for c, p in zip(got, (gain * vf, vs, r)):
        assert abs(c - p) <= REL[real] * max(1.0, abs(p))
    st_, got = libs[real].equivalent_inverse(b_eq, gain, a, b)
    want = [float(x) for x in d.inverse(a / gain, b)]
    assert st_ == "SS_OK"
    for c, p in zip(got, want):
        assert abs(c - p) <= REL[real] * max(1.0, abs(p))


@needs_cc
def test_bad_arguments_and_statuses(libs, cmaps):
    """Bad parameters and inputs are statuses, the outputs stay as they were (NaN here)."""
    rt = libs["double"]
    for call in (lambda: rt.equivalent_twist(0.0, 1.0, 0.1, 0.2),
                 lambda: rt.equivalent_inverse(1.0, -1.0, 0.1, 0.2)):
        st_, out = call()
        assert st_ == "SS_BAD_ARGUMENT" and all(math.isnan(x) for x in out)
    st_, out = rt.equivalent_twist(1.0, 1.0, math.nan, 0.2)
    assert st_ == "SS_NOT_FINITE" and all(math.isnan(x) for x in out)
    st_, out, _ = cmaps["double"]["row"].inverse(0.1, 0.0)
    assert st_ == "SS_BAD_ARGUMENT" and all(math.isnan(x) for x in out)
    with pytest.raises(ss.InputError, match="at least 2 x 2"):      # Python: the same refusal
        ss.SteadyStateMap.build("utar", [0.2], None).inverse(0.1, 0.0)
    names = {rt.status_string(k) for k in range(7)}
    assert len(names) == 7 and rt.status_string(42) == "unknown status"
    for m in cmaps["double"].values():
        assert m.check() == "SS_OK"
    # a pose step refuses NaN (the pose untouched: NaN out of the binding); control: finite
    assert rt.pose_step_status((1.0, 2.0, 3.0), (math.nan, 0.0, 0.0), 0.1)[0] == "SS_NOT_FINITE"
    assert rt.pose_step_status((1.0, 2.0, 3.0), (1.0, 0.0, 0.0), math.inf)[0] == "SS_NOT_FINITE"
    assert rt.pose_step_status((1.0, 2.0, 3.0), (1.0, 0.0, 1.0), 0.5)[0] == "SS_OK"


def _raw_map(rt, tab, lo=0.0, hi=1.0, n=2, n_points=None):
    """An ss_map of n x n points over [lo, hi]^2 whose three tables are all ``tab``
    (numpy arrays kept alive on the returned object)."""
    R = rt.R
    arr = np.full(n * n, tab, dtype=np.float64 if rt.real == "double" else np.float32)
    ptr = arr.ctypes.data_as(ctypes.POINTER(R))
    step = (hi - lo) / (n - 1)
    struct = rt.Map(rt.Axis(lo, hi, step, n), rt.Axis(0.0, 1.0, 1.0 / (n - 1), n), ptr, ptr,
                    ptr, ctypes.POINTER(ctypes.c_ubyte)(), 0.25,
                    n * n if n_points is None else n_points)

    class Holder:
        pass

    h = Holder()
    h.arr, h.struct = arr, struct
    h.twist = lambda a, b: cbind.STATUS[rt.lib.ss_map_twist(ctypes.byref(struct), a, b,
                                                            ctypes.byref(rt.Twist()))]
    h.check = lambda: cbind.STATUS[rt.lib.ss_map_check(ctypes.byref(struct))]
    return h


@needs_cc
@pytest.mark.parametrize("real", ["double", "float"])
def test_hostile_maps_and_their_controls(libs, real):
    """issue 21: SS_NOT_FINITE whenever an output is not finite (a 2 x 2 map of the largest
    finite value overflows inside a cell), ss_map_check refuses it and a span lo = -MAX,
    hi = MAX that overflows, and a table length that is not n1 n2; each with a control."""
    rt = libs[real]
    big = float(np.finfo(np.float64 if real == "double" else np.float32).max)
    m = _raw_map(rt, big)
    statuses = {m.twist(i / 20, j / 20) for i in range(21) for j in range(21)}
    assert "SS_NOT_FINITE" in statuses and statuses <= {"SS_OK", "SS_NOT_FINITE"}
    assert m.check() == "SS_NOT_FINITE"
    ones = _raw_map(rt, 1.0)                                          # control
    assert ones.twist(0.5, 0.5) == "SS_OK" and ones.check() == "SS_OK"
    span = _raw_map(rt, 1.0, lo=-big, hi=big)
    assert span.check() == "SS_BAD_ARGUMENT"
    assert span.twist(1e30, 0.5) in ("SS_OK", "SS_NOT_FINITE", "SS_BAD_ARGUMENT")  # step inf
    assert _raw_map(rt, 1.0, lo=-1e30, hi=1e30).check() == "SS_OK"   # control
    short = _raw_map(rt, 1.0, n_points=3)
    assert short.check() == "SS_BAD_ARGUMENT" and short.twist(0.5, 0.5) == "SS_BAD_ARGUMENT"


@needs_cc
def test_inverse_budget_and_over_range_requests(cmaps):
    """ss_map_inverse_opt's budget bounds the evaluations (SS_NO_CONVERGENCE, budget_hit);
    over-range requests stall within tens of evaluations in float too (strict descent:
    the issue's 652 evaluations came from 1 - 1e-4 alpha rounding to 1); controls: no
    budget, a budget that suffices."""
    for real in ("double", "float"):
        m = cmaps[real]["utar"]
        st_, _, info = m.inverse_budget(0.7, 0.3, 3)
        assert st_ == "SS_NO_CONVERGENCE" and info[1] <= 3 and info[3] == 1
        st_, _, info = m.inverse_budget(0.2, 0.1, 0)
        assert st_ == "SS_OK" and info[3] == 0
        st_, _, info = m.inverse_budget(0.2, 0.1, 6)
        assert st_ == "SS_OK" and info[1] <= 6
        worst = 0
        for vf in np.linspace(0.55, 0.8, 26):     # 0.05..0.3 m/s beyond the grid
            for guess in (None, (-0.5, -0.5), (0.5, -0.5)):
                st_, _, info = m.inverse_budget(float(vf), 0.1, 0, guess)
                assert st_ in ("SS_INFEASIBLE", "SS_NO_CONVERGENCE")
                worst = max(worst, info[1])
        assert worst <= 120, (real, worst)
        assert m.inverse_budget(0.0, 0.0, -1)[0] == "SS_BAD_ARGUMENT"


@needs_cc
def test_fast_math_builds_are_refused_callers_may_use_it(tmp_path):
    """issue 22: the implementation stops a -ffast-math / -ffinite-math-only build with its
    #error (its NaN/inf checks would be optimised away: a NaN became a cell index); the
    control: the same flags on a file that only calls the runtime compile."""
    for flag in ("-ffast-math", "-ffinite-math-only"):
        r = _run([CC, "-std=c99", "-O2", flag, "-c", SRC / "skidsteer.c", "-o",
                  tmp_path / "ss.o"])
        assert r.returncode != 0 and "needs IEEE NaN/inf semantics" in r.stderr, flag
    _compile([CC, "-std=c99", *WARN, "-O2", "-ffast-math", "-DUSE_IT", "-I", SRC, "-c",
              RUNTIME / "tests" / "ignore_status.c", "-o", tmp_path / "caller.o"])
    r = _run([CC, "-std=c99", *WARN, "-O2", "-I", SRC, "-c",
              RUNTIME / "tests" / "ignore_status.c", "-o", tmp_path / "drop.o"])
    assert r.returncode != 0 and "unused" in r.stderr     # SS_NODISCARD: a dropped status


@needs_cc
@pytest.mark.parametrize("real", ["double", "float"])
def test_adaptation_equals_its_python_reference(tmp_path, real):
    """ss_adapt_* against runtime/tests/adapt_ref.py (the ONLINE spec line by line in numpy
    float64) on seeded drives with skipped updates, NaN v_x, a change of ground and bad
    inputs and configurations: double to 1e-15 relative (in practice 0), float 1e-3."""
    spec = importlib.util.spec_from_file_location("adapt_ref", RUNTIME / "tests" / "adapt_ref.py")
    ref = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ref)
    n = ref.write(tmp_path)
    assert n > 5000
    exe = tmp_path / "test_adapt"
    _compile([CC, "-std=c99", *WARN, "-O2", *(["-DSS_REAL_FLOAT"] if real == "float" else []),
              "-I", SRC, RUNTIME / "tests" / "test_adapt.c", SRC / "skidsteer.c", "-lm", "-o",
              exe])
    r = _run([exe, tmp_path])
    assert r.returncode == 0 and re.search(r"^\d+ passed, 0 failed$", r.stdout, re.M), (
        r.stdout[-2000:] + r.stderr[-2000:])
    # the reference itself: the ice case's monitor flags the change of ground (the spec's
    # purpose), the single-ground drive does not
    cases = {name: ref.adapt_reference(cfg, rows) for name, cfg, rows in ref.cases()}
    ice = cases["ice"]
    assert ice[:1000, 9].all() and not ice[1000:1500, 9].all()
    assert cases["drive"][:, 9].all()
    assert abs(1 / cases["drive"][-1, 1] - 0.9) < 0.03      # b_eq of the simulated robot
    with pytest.raises(ValueError, match="b_prior must be finite"):
        ref.adapt_reference(ref.default_config(b_prior=math.nan), np.zeros((1, 5)))


# ----- the vector programs ---------------------------------------------------------------
def _build_vector_tests(out: Path, vec: Path, real: str, cc, cxx, flags=(), run=()):
    real_flag = ["-DSS_REAL_FLOAT"] if real == "float" else []
    obj = out / f"skidsteer-{real}.o"
    _compile([cc, "-std=c99", *WARN, "-Wshadow", "-Wconversion", "-Wdouble-promotion",
              *flags, *real_flag, "-c", SRC / "skidsteer.c", "-o", obj])
    progs = []
    for src, comp, std in (("test_vectors.c", cc, "-std=c99"),
                           ("test_wrapper.cpp", cxx, "-std=c++17")):
        exe = out / f"{Path(src).stem}-{real}"
        _compile([comp, std, *WARN, *flags, *real_flag, "-I", SRC, "-I", vec,
                  RUNTIME / "tests" / src, obj, "-lm", "-o", exe])
        progs.append(exe)
    results = []
    for exe in progs:
        r = _run([*run, exe, vec], timeout=300)
        assert r.returncode == 0 and re.search(r"^\d+ passed, 0 failed$", r.stdout, re.M), (
            r.stdout[-2000:] + r.stderr[-2000:])
        results.append(r.stdout)
    return results


@needs_cxx
@pytest.mark.parametrize("real", ["double", "float"])
def test_c_and_cpp_vector_programs(vector_dirs, tmp_path, real):
    """runtime/tests/test_vectors.c and test_wrapper.cpp on the Python vectors, natively."""
    out = _build_vector_tests(tmp_path, vector_dirs[real], real, CC, CXX, ["-O2"])
    print(out[0])


def _sanitizers_work(tmp_path) -> bool:
    src = tmp_path / "probe.c"
    src.write_text("int main(void) { return 0; }\n")
    r = _run([CC, "-fsanitize=address,undefined", src, "-o", tmp_path / "probe"])
    return r.returncode == 0 and _run([tmp_path / "probe"]).returncode == 0


@pytest.mark.crossbuild
@needs_cxx
@pytest.mark.parametrize("real", ["double", "float"])
def test_vector_programs_with_sanitizers(vector_dirs, tmp_path, real):
    if not _sanitizers_work(tmp_path):
        pytest.skip("the C compiler cannot build or run -fsanitize=address,undefined here")
    _build_vector_tests(tmp_path, vector_dirs[real], real, CC, CXX,
                        ["-O1", "-g", "-fsanitize=address,undefined",
                         "-fno-sanitize-recover=all", "-fno-omit-frame-pointer"])


ARM_TOOLS = ("arm-linux-gnueabihf-gcc", "arm-linux-gnueabihf-g++", "qemu-arm")


@pytest.mark.crossbuild
@pytest.mark.skipif(any(shutil.which(t) is None for t in ARM_TOOLS),
                    reason="32-bit ARM cross toolchain or qemu-arm missing "
                           "(arm-linux-gnueabihf-gcc/g++, qemu-user; .ci/runtime-deps)")
@pytest.mark.parametrize("real", ["double", "float"])
def test_vector_programs_on_32_bit_arm(vector_dirs, tmp_path, real):
    """The same vector programs cross-compiled for ARM hard-float, run under qemu-arm."""
    _build_vector_tests(tmp_path, vector_dirs[real], real, "arm-linux-gnueabihf-gcc",
                        "arm-linux-gnueabihf-g++", ["-O2"],
                        run=("qemu-arm", "-L", "/usr/arm-linux-gnueabihf"))


M4 = ["-Os", "-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard",
      "-ffunction-sections", "-fdata-sections"]


@pytest.mark.crossbuild
@pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None,
                    reason="arm-none-eabi-gcc missing (gcc-arm-none-eabi, "
                           "libnewlib-arm-none-eabi; .ci/runtime-deps)")
def test_cortex_m4f_build(tmp_path):
    """runtime + U.T.A.R. float map + a minimal main link for a Cortex-M4F with newlib-nano;
    the float build uses no software double routine and needs only sinf and cosf."""
    (tmp_path / "utar_map.h").write_text(map_header("utar", name="utar", real="float"))
    objs = []
    for src in (SRC / "skidsteer.c", RUNTIME / "tests" / "m4_map.c",
                RUNTIME / "tests" / "m4_main.c"):
        obj = tmp_path / (src.stem + ".o")
        _compile(["arm-none-eabi-gcc", "-std=c99", *WARN, *M4, "-DSS_REAL_FLOAT", "-I", SRC,
                  "-I", tmp_path, "-c", src, "-o", obj])
        objs.append(obj)
    elf = tmp_path / "firmware.elf"
    _compile(["arm-none-eabi-gcc", *M4, "--specs=nano.specs", "--specs=nosys.specs",
              "-Wl,--gc-sections", *objs, "-lm", "-o", elf])
    size = _run(["arm-none-eabi-size", objs[0], objs[1], elf]).stdout
    rows = {Path(r.split()[-1]).name: int(r.split()[0]) for r in size.splitlines()[1:]}
    print(size)
    # the tables: 3 x 121 float32 values and the ss_map struct
    assert 3 * 121 * 4 <= rows["m4_map.o"] <= 3 * 121 * 4 + 128
    assert 1000 < rows["skidsteer.o"] < 8000
    nm = _run(["arm-none-eabi-nm", elf]).stdout
    assert "__aeabi_d" not in nm
    undef = _run(["arm-none-eabi-nm", "-u", objs[0]]).stdout.split()
    assert sorted(u for u in undef if u != "U") == ["cosf", "sinf", "sqrtf"]


@pytest.mark.crossbuild
@needs_cxx
@pytest.mark.parametrize("real", ["double", "float"])
def test_operation_counts_of_the_header(vector_dirs, tmp_path, real):
    """runtime/tests/count_ops.cpp counts every flop of the runtime over the vectors and a
    fuzzer on the U.T.A.R. map (over-range requests, opposite-corner warm starts) and
    checks the worst cases stated in skidsteer.h; the header states those numbers and the
    fuzzer's worst found."""
    exe = tmp_path / "count_ops"
    _compile([CXX, "-std=c++17", *WARN, "-O1", *(["-DCOUNT_FLOAT"] if real == "float" else []),
              "-I", SRC, "-I", vector_dirs[real], RUNTIME / "tests" / "count_ops.cpp", "-o", exe])
    r = _run([exe, vector_dirs[real]], timeout=300)
    assert r.returncode == 0 and " 0 failed" in r.stdout, r.stdout + r.stderr
    header = (SRC / "skidsteer.h").read_text()
    worst = re.search(r"stated worst case (\d+) flops, (\d+) fabs", r.stdout)
    if real == "double":
        assert (f"{int(worst[1]):,} flops and {int(worst[2]):,} calls of fabs (in float 5"
                in header)
    assert "Worst case: 86 flops and 4 calls of fabs" in header and "(stated 86)" in r.stdout
    assert "Worst case: 66 flops (75 in float)" in header
    fz = re.search(r"fuzzer, U.T.A.R. map: (\d+) requests, at most (\d+) flops \((\d+) cell "
                   r"evaluations.*solved ones \(\d+\): at most (\d+) flops \((\d+) evaluations",
                   r.stdout)
    assert fz and int(fz[1]) == 200000
    # the header quotes the fuzzer's figures of this version
    assert f"{int(fz[2]):,} flops ({int(fz[3]):,}" in header.replace("\n * ", " ")
    assert f"{int(fz[4])}" in header
    assert re.search(r"budget of 12 evaluations: at most \d+ flops \(bound \d+\), (\d+) of",
                     r.stdout)


# ----- skidsteer export c ----------------------------------------------------------------
@pytest.fixture
def export_c_cli(run_cli):
    """`skidsteer export c`, wired into the export group as the wiring line does."""
    from skidsteer.cli.export import export
    from skidsteer.cli.export_c import export_c

    added = "c" not in export.commands
    export.add_command(export_c)
    yield run_cli
    if added:
        export.commands.pop("c", None)


def _one_error_line(err: str, *needles):
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("skidsteer: error: "), err
    for n in needles:
        assert n in lines[0], (n, err)


@needs_cxx
def test_export_c_end_to_end(export_c_cli, tmp_path):
    """The folder of `skidsteer export c --robot utar` compiles with the examples; the
    odometry example on wheel_speeds.csv equals the Python odometry of the same log
    (SteadyStateMap.twist + integrate_twist, zero-order hold) to its printed digits."""
    out = tmp_path / "gen"
    status, _, err = export_c_cli("export", "c", "--robot", "utar", "-o", out)
    assert status == 0, err
    assert sorted(p.name for p in out.iterdir()) == ["robot_map.h", "skidsteer.c",
                                                      "skidsteer.h", "skidsteer.hpp"]
    assert f"wrote {out / 'robot_map.h'}" in err
    exe = tmp_path / "odometry"
    _compile([CC, "-std=c99", *WARN, "-O2", "-I", out, RUNTIME / "examples" / "odometry.c",
              out / "skidsteer.c", "-lm", "-o", exe])
    r = _run([exe, RUNTIME / "examples" / "wheel_speeds.csv"])
    assert r.returncode == 0, r.stderr
    got = np.loadtxt(r.stdout.splitlines()[1:], delimiter=",")
    log = np.loadtxt(RUNTIME / "examples" / "wheel_speeds.csv", delimiter=",", skiprows=1)
    m = ss.SteadyStateMap.build("utar")
    pose, ref = (0.0, 0.0, 0.0), [(0.0, 0.0, 0.0)]
    for k in range(1, log.shape[0]):
        tw = m.twist(float(log[k - 1, 1]), float(log[k - 1, 2]))
        pose = tuple(float(p) for p in ss.integrate_twist(pose, tw, log[k, 0] - log[k - 1, 0]))
        ref.append(pose)
    assert got.shape == (log.shape[0], 4)
    assert np.max(np.abs(got[:, 1:] - np.array(ref))) <= 1e-8      # printed with %.9f
    # the ros2_control controller sketch, against the hpp and the stand-in headers only
    # (runtime/tests/ros2_control_standin: no ROS here), driven through its lifecycle
    _compile([CC, "-std=c99", *WARN, "-O2", "-c", out / "skidsteer.c", "-o",
              tmp_path / "ss.o"])
    _compile([CXX, "-std=c++17", *WARN, "-O2", "-I", out, "-I", RUNTIME / "examples",
              "-I", RUNTIME / "tests" / "ros2_control_standin",
              RUNTIME / "tests" / "controller_harness.cpp", tmp_path / "ss.o", "-o",
              tmp_path / "sketch"])
    r = _run([tmp_path / "sketch"])
    assert r.returncode == 0 and r.stdout.strip().endswith("ok"), r.stdout


def test_export_c_bad_input_one_line(export_c_cli, tmp_path):
    fit = tmp_path / "icr.json"
    fit.write_text(json.dumps({"model": "icr", "parameters": {"y_icr_left": 0.4,
                                                              "y_icr_right": -0.4}}))
    cases = [
        (["--robot", "utar", "--name", "1robot"], "name: must be a C identifier"),
        (["--robot", "utar", "--name", "my-robot"], "name: must be a C identifier"),
        (["--robot", "utar", "--name", "ss"], "would collide with the runtime"),
        (["--robot", "utar", "--name", "__x"], "reserved to the C implementation"),
        ([], "give exactly one of --robot"),
        (["--robot", "utar", "--fit", fit], "give exactly one of --robot"),
        (["--fit", fit], "is a 'icr' fit"),
        (["--robot", "utar", "--real", "half"], "--real"),
        (["--robot", "utar", "--v1", "0.5:-0.5:0.1"], "--v1"),
        (["--robot", "nosuchrobot"], "robot"),
        (["--map", tmp_path / "missing.json"], "file not found"),
    ]
    for args, needle in cases:
        status, _, err = export_c_cli("export", "c", *args, "-o", tmp_path / "out")
        assert status == 2, (args, err)
        _one_error_line(err, needle)
        assert not (tmp_path / "out").exists()
    status, _, err = export_c_cli("export", "c", "--robot", "utar", "-o",
                                  tmp_path / "no" / "such" / "dir")
    assert status == 2
    _one_error_line(err, "does not exist")


def test_export_c_sources(export_c_cli, tmp_path, maps):
    """--map: the JSON's tables; --fit equivalent: NAME_B_EQ and NAME_FORWARD_GAIN of the fit
    (doc/calibration.md's format); --fit dynamic: the fitted robot's map; --fit all
    --model dynamic: its dynamic fit; a map with non-converged points: its mask, and exit status 1."""
    utar = maps["utar"]
    mp = tmp_path / "utar.json"
    utar.save(mp)
    status, _, err = export_c_cli("export", "c", "--map", mp, "--name", "m", "-o",
                                  tmp_path / "a")
    assert status == 0, err
    arrays = _header_arrays((tmp_path / "a" / "m_map.h").read_text())
    assert np.array_equal(arrays["m_map_V_F"], utar.V_F.ravel())
    status, _, err = export_c_cli("export", "c", "--map", mp, "--v1", "0:0.2:0.1", "-o",
                                  tmp_path / "b")
    assert status == 2
    _one_error_line(err, "--v1/--v2")

    eq = tmp_path / "eq.json"      # the example of doc/calibration.md
    eq.write_text(json.dumps({"model": "equivalent", "parameters": {
        "b_eq": 1.762, "forward_gain": 1.017, "chi": 1.551, "track": 1.136}}))
    status, _, err = export_c_cli("export", "c", "--fit", eq, "--name", "w", "-o",
                                  tmp_path / "c")
    assert status == 0, err
    text = (tmp_path / "c" / "w_map.h").read_text()
    assert "#define W_HAS_MAP 0" in text and "#define W_B_EQ ((ss_real)1.762)" in text
    assert "#define W_FORWARD_GAIN ((ss_real)1.0169999999999999)" in text   # 1.017, %.17g
    assert str(eq) in text

    rob = ss.Robot.preset("warthog")
    dyn = {"model": "dynamic", "parameters": {"wheelbase": 0.8947, "friction": 0.9,
                                              "track": rob.track}, "robot": rob.to_dict()}
    fitted = rob.replace(wheelbase=0.8947, friction=0.9)
    for doc in (dyn, {"model": "all", "fits": {"equivalent": {"model": "equivalent",
                      "parameters": {"b_eq": 1.7}}, "dynamic": dyn}, "robot": rob.to_dict()}):
        f = tmp_path / "dyn.json"
        f.write_text(json.dumps(doc))
        pick = ["--model", "dynamic"] if doc.get("model") == "all" else []
        status, _, err = export_c_cli("export", "c", "--fit", f, *pick, "--v1", "-1:1:0.25",
                                      "--name", "d", "-o", tmp_path / "d")
        assert status == 0, err
        arrays = _header_arrays((tmp_path / "d" / "d_map.h").read_text())
        want = ss.SteadyStateMap.build(fitted, np.linspace(-1, 1, 9), None)
        assert np.array_equal(arrays["d_map_yaw_rate"], want.yaw_rate.ravel())
        shutil.rmtree(tmp_path / "d")

    holes = tmp_path / "holes.json"
    maps["holes"].save(holes)
    status, _, err = export_c_cli("export", "c", "--map", holes, "--name", "h", "-o",
                                  tmp_path / "e")
    assert status == 1 and "did not converge at 5 of 121" in err
    arrays = _header_arrays((tmp_path / "e" / "h_map.h").read_text())
    assert arrays["h_map_converged"] == maps["holes"].converged.ravel().astype(float).tolist()


@needs_cc
def test_float_header_needs_float_build(tmp_path):
    """A --real float header compiles only with -DSS_REAL_FLOAT (its #error), and holds
    float literals."""
    write_c_runtime("utar", tmp_path / "f", real="float")
    text = (tmp_path / "f" / "robot_map.h").read_text()
    assert "0.100000001f" in text                      # float32(0.1), %.9g
    main = tmp_path / "main.c"
    main.write_text('#define ROBOT_MAP_IMPLEMENTATION\n#include "robot_map.h"\n'
                    'int main(void) { return robot_map.v1.n - 11; }\n')
    base = [CC, "-std=c99", *WARN, "-I", tmp_path / "f", main, tmp_path / "f" / "skidsteer.c",
            "-lm", "-o", tmp_path / "main"]
    r = _run(base)
    assert r.returncode != 0 and "compile with -DSS_REAL_FLOAT" in r.stderr
    _compile(base + ["-DSS_REAL_FLOAT"])
    assert _run([tmp_path / "main"]).returncode == 0


def test_write_into_existing_folder_keeps_other_files(tmp_path):
    d = tmp_path / "fw"
    d.mkdir()
    (d / "main.c").write_text("keep me")
    paths = write_c_runtime("utar", d, name="utar")
    assert [p.name for p in paths] == ["utar_map.h", *RUNTIME_FILES]
    assert (d / "main.c").read_text() == "keep me"
    assert (d / "skidsteer.c").read_bytes() == (SRC / "skidsteer.c").read_bytes()
    with pytest.raises(ss.InputError, match="is a file"):
        write_c_runtime("utar", d / "main.c")


@pytest.mark.parametrize("preset, n_entries", [("osr", 6), ("bunker", 2)])
def test_export_c_takes_any_chassis(preset, n_entries, tmp_path):
    # issue 13 item 6: a wheel list (osr, six wheels) and tracks (bunker) export too; the
    # header's comment lists the layout and its tables hold that robot's map
    from skidsteer.export.c import write_c_runtime

    write_c_runtime(preset, tmp_path / "out", name=preset)
    header = (tmp_path / "out" / f"{preset}_map.h").read_text()
    robot_line = next(ln for ln in header.splitlines() if ln.startswith(" * Robot:"))
    key = "wheel [" if preset == "osr" else "track ["
    assert key in robot_line
    assert robot_line.split(key, 1)[1].count("(") == n_entries
    m = ss.SteadyStateMap.build(preset)
    assert repr(float(m.yaw_rate[0, -1])) in header      # %.17g round-trips the double


@needs_cxx
def test_runtime_script_passes(tmp_path):
    """runtime/test.sh, the C-side runner a firmware developer uses without Python's test
    suite, passes as it stands: its steps that no other test here makes (5: the build
    contract, float drift over an hour, the adaptation program; 6: the examples). Its steps
    2-4, 7 and 8 repeat test_c_and_cpp_vector_programs and the "crossbuild" tests
    (test_vector_programs_with_sanitizers, test_operation_counts_of_the_header,
    test_vector_programs_on_32_bit_arm, test_cortex_m4f_build: ``pytest -m crossbuild``);
    CI runs the whole script (.ci/run), with the M4F instruction counts, and those tests."""
    env = {**os.environ, "BUILD": str(tmp_path / "build"), "STEPS": "1 5 6"}
    r = subprocess.run(["bash", str(RUNTIME / "test.sh")], capture_output=True, text=True,
                       env=env, timeout=600)
    assert r.returncode == 0 and " 0 failed" in r.stdout, r.stdout[-3000:] + r.stderr[-2000:]
    assert "ok   controller-sketch" in r.stdout and "ok   adapt-float" in r.stdout, r.stdout[-3000:]
