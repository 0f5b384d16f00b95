"""ctypes binding of the skidsteer C runtime, for tests and benchmarks (not shipped).

``build_shared(out_dir, real)`` compiles the package's runtime_c/skidsteer.c as a shared
object with the system C compiler; ``Runtime(path, real)`` loads it; ``runtime.map(steady_map)`` wraps a
``skidsteer.SteadyStateMap`` as an ``ss_map`` that points into numpy arrays (kept alive by
the wrapper), with the same layout and values that ``skidsteer export c`` writes.
"""

from __future__ import annotations

import ctypes
import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
RUNTIME = HERE.parent
#: The runtime's sources (one copy, shipped in the package).
SRC = RUNTIME.parent / "src" / "skidsteer" / "runtime_c"
STATUS = ("SS_OK", "SS_OUTSIDE", "SS_NOT_FINITE", "SS_INFEASIBLE", "SS_NO_CONVERGENCE",
          "SS_UNCONVERGED_CELL", "SS_BAD_ARGUMENT")


def find_cc() -> str | None:
    """The system C compiler: $CC, else cc, gcc or clang on PATH."""
    for cand in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if cand and shutil.which(cand):
            return shutil.which(cand)
    return None


def build_shared(out_dir, real: str = "double", cc: str | None = None,
                 flags=("-O2",)) -> Path:
    cc = cc or find_cc()
    if cc is None:
        raise RuntimeError("no C compiler found (set CC, or install cc/gcc/clang)")
    out = Path(out_dir) / f"libskidsteer_{real}.so"
    cmd = [cc, "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-fPIC", "-shared",
           *flags, *(["-DSS_REAL_FLOAT"] if real == "float" else []),
           str(SRC / "skidsteer.c"), "-o", str(out), "-lm"]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return out


def _types(real: str):
    R = ctypes.c_double if real == "double" else ctypes.c_float

    class Axis(ctypes.Structure):
        _fields_ = [("lo", R), ("hi", R), ("step", R), ("n", ctypes.c_int)]

    class Map(ctypes.Structure):
        _fields_ = [("v1", Axis), ("v2", Axis), ("V_F", ctypes.POINTER(R)),
                    ("V_S", ctypes.POINTER(R)), ("yaw_rate", ctypes.POINTER(R)),
                    ("converged", ctypes.POINTER(ctypes.c_ubyte)), ("half_track", R),
                    ("n_points", ctypes.c_long)]

    class Twist(ctypes.Structure):
        _fields_ = [("V_F", R), ("V_S", R), ("yaw_rate", R)]

    class Pose(ctypes.Structure):
        _fields_ = [("x", R), ("y", R), ("yaw", R), ("yaw_lo", R)]

    class Info(ctypes.Structure):
        _fields_ = [("iterations", ctypes.c_int), ("evaluations", ctypes.c_int),
                    ("residual", R), ("budget_hit", ctypes.c_int)]

    class Options(ctypes.Structure):
        _fields_ = [("guess", ctypes.POINTER(R)), ("max_evaluations", ctypes.c_int)]

    return R, Axis, Map, Twist, Pose, Info, Options


class CMap:
    """An ``ss_map`` over numpy copies of a SteadyStateMap's tables."""

    def __init__(self, rt: "Runtime", m):
        self.rt = rt
        dtype = np.float64 if rt.real == "double" else np.float32
        conv = np.ascontiguousarray(np.asarray(m.converged, dtype=np.uint8))
        self._tabs = [np.ascontiguousarray(np.where(conv, getattr(m, q), 0.0).astype(dtype))
                      for q in ("V_F", "V_S", "yaw_rate")]
        self._conv = conv
        R = rt.R

        def axis(a):
            step = float((a[-1] - a[0]) / (a.size - 1)) if a.size > 1 else 1.0
            return rt.Axis(float(a[0]), float(a[-1]), step, int(a.size))

        ptr = [t.ctypes.data_as(ctypes.POINTER(R)) for t in self._tabs]
        cptr = (ctypes.POINTER(ctypes.c_ubyte)() if conv.all()
                else conv.ctypes.data_as(ctypes.POINTER(ctypes.c_ubyte)))
        half = 0.5 * (m.robot.track if m.robot is not None else 1.0)
        self.struct = rt.Map(axis(m.v1), axis(m.v2), ptr[0], ptr[1], ptr[2], cptr, half,
                             int(m.v1.size * m.v2.size))
        self.ref = ctypes.byref(self.struct)

    def twist(self, vl, vr):
        out = self.rt.Twist()
        s = self.rt.lib.ss_map_twist(self.ref, vl, vr, ctypes.byref(out))
        return STATUS[s], (out.V_F, out.V_S, out.yaw_rate)

    def inverse(self, vf, r, guess=None):
        R = self.rt.R
        a, b = R(np.nan), R(np.nan)
        info = self.rt.Info()
        g = None if guess is None else (R * 2)(*guess)
        s = self.rt.lib.ss_map_inverse_ex(self.ref, vf, r, g, ctypes.byref(a), ctypes.byref(b),
                                          ctypes.byref(info))
        return STATUS[s], (a.value, b.value), (info.iterations, info.evaluations,
                                               info.residual)

    def inverse_budget(self, vf, r, max_evaluations, guess=None):
        """ss_map_inverse_opt: (status, (v_left, v_right), (iterations, evaluations,
        residual, budget_hit))."""
        R = self.rt.R
        a, b = R(np.nan), R(np.nan)
        info = self.rt.Info()
        g = None if guess is None else (R * 2)(*guess)
        opt = self.rt.Options(ctypes.cast(g, ctypes.POINTER(R)) if g is not None else None,
                              int(max_evaluations))
        s = self.rt.lib.ss_map_inverse_opt(self.ref, vf, r, ctypes.byref(opt), ctypes.byref(a),
                                           ctypes.byref(b), ctypes.byref(info))
        return STATUS[s], (a.value, b.value), (info.iterations, info.evaluations,
                                               info.residual, info.budget_hit)

    def inverse_plain(self, vf, r):
        R = self.rt.R
        a, b = R(np.nan), R(np.nan)
        s = self.rt.lib.ss_map_inverse(self.ref, vf, r, ctypes.byref(a), ctypes.byref(b))
        return STATUS[s], (a.value, b.value)

    def check(self):
        return STATUS[self.rt.lib.ss_map_check(self.ref)]


class Runtime:
    def __init__(self, path, real: str = "double"):
        self.real = real
        self.lib = ctypes.CDLL(str(path))
        (self.R, self.Axis, self.Map, self.Twist, self.Pose, self.Info,
         self.Options) = _types(real)
        R = self.R
        L = self.lib
        P = ctypes.POINTER
        L.ss_map_twist.argtypes = [P(self.Map), R, R, P(self.Twist)]
        L.ss_map_twist.restype = ctypes.c_int
        L.ss_map_inverse.argtypes = [P(self.Map), R, R, P(R), P(R)]
        L.ss_map_inverse.restype = ctypes.c_int
        L.ss_map_inverse_ex.argtypes = [P(self.Map), R, R, P(R), P(R), P(R), P(self.Info)]
        L.ss_map_inverse_ex.restype = ctypes.c_int
        L.ss_map_inverse_opt.argtypes = [P(self.Map), R, R, P(self.Options), P(R), P(R),
                                         P(self.Info)]
        L.ss_map_inverse_opt.restype = ctypes.c_int
        L.ss_pose_step.argtypes = [P(self.Pose), P(self.Twist), R]
        L.ss_pose_step.restype = ctypes.c_int
        L.ss_equivalent_twist.argtypes = [R, R, R, R, P(self.Twist)]
        L.ss_equivalent_twist.restype = ctypes.c_int
        L.ss_equivalent_inverse.argtypes = [R, R, R, R, P(R), P(R)]
        L.ss_equivalent_inverse.restype = ctypes.c_int
        L.ss_map_check.argtypes = [P(self.Map)]
        L.ss_map_check.restype = ctypes.c_int
        L.ss_status_string.argtypes = [ctypes.c_int]
        L.ss_status_string.restype = ctypes.c_char_p

    def map(self, m) -> CMap:
        return CMap(self, m)

    def pose_step(self, pose, twist, dt):
        """ss_pose_step: (x, y, yaw) after the step (yaw wrapped into (-pi, pi]); NaN
        where the runtime refused the step (its status: pose_step_status)."""
        st, p = self.pose_step_status(pose, twist, dt)
        return p if st == "SS_OK" else (math.nan, math.nan, math.nan)

    def pose_step_status(self, pose, twist, dt):
        p = self.Pose(*pose, 0.0)
        t = self.Twist(*twist)
        s = self.lib.ss_pose_step(ctypes.byref(p), ctypes.byref(t), dt)
        return STATUS[s], (p.x, p.y, p.yaw)

    def equivalent_twist(self, b_eq, gain, vl, vr):
        out = self.Twist(np.nan, np.nan, np.nan)
        s = self.lib.ss_equivalent_twist(b_eq, gain, vl, vr, ctypes.byref(out))
        return STATUS[s], (out.V_F, out.V_S, out.yaw_rate)

    def equivalent_inverse(self, b_eq, gain, vf, r):
        a, b = self.R(np.nan), self.R(np.nan)
        s = self.lib.ss_equivalent_inverse(b_eq, gain, vf, r, ctypes.byref(a), ctypes.byref(b))
        return STATUS[s], (a.value, b.value)

    def status_string(self, code: int) -> str:
        return self.lib.ss_status_string(code).decode()
