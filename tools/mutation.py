#!/usr/bin/env python
"""Mutation testing of the core modules with mutmut (issue 24).

Each module is mutated on its own, in a scratch copy of the checkout, and only the test
files that cover it are run (mutmut runs, of those, only the tests that call the mutated
function), so a module takes minutes, not hours. The results go to doc/mutation.md:
killed / total per module, and every surviving mutant with its diff and why it is
equivalent (``EQUIVALENT`` below) or "NOT EXPLAINED".

    python tools/mutation.py                      # every module (about 30 min on 1 core)
    python tools/mutation.py model/dynamics.py    # one module
    python tools/mutation.py --ci                 # CI: the mutants of CI_SAMPLE (~2 min)
    python tools/mutation.py model/dynamics.py --only '*friction_power*'
    python tools/mutation.py --jobs 2             # mutmut's --max-children
    python tools/mutation.py model/dynamics.py --survivors   # only the last run's survivors

``--ci`` and ``--only`` run the mutants whose names match (fnmatch) and fail (exit 1) if
one of them survives and is not listed as equivalent; they do not write doc/mutation.md.

Needs ``pip install mutmut`` (the ``[mutation]`` extra). Numba stays enabled: kernels are
compiled in mutmut's parent process, whose forks inherit them; the kernels themselves are
not mutated (they are compared with the numpy path in the tests).
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: tests/test_tyres.py without its three slow tests (solver box, simulation, kernels)
_TYRES_FAST = ["tests/test_tyres.py", "-k",
               "not robustness_box and not simulated and not compiled_kernels"]

#: module under src/skidsteer -> pytest arguments selecting the tests that cover it (the
#: narrowest selection; mutmut runs, for each mutant, those of them that call its function)
MODULES: dict[str, list[str]] = {
    "model/dynamics.py": ["tests/test_dynamics.py", *_TYRES_FAST],
    "export/fitdoc.py": ["tests/test_fitdoc.py", "tests/test_export.py"],
    "export/ros2.py": ["tests/test_ros2_export.py", "tests/test_export.py",
                       "tests/test_mut_ros2.py"],
    # without the tests of seconds each that reach fits.py only through other modules
    # (the command line, calibration/dynamic.py's fits) or repeat the fits 80 times (the
    # spread over repeats, tests/test_fit_uncertainty.py: in the full suite; single-fit
    # versions of its checks are in test_mut_fits.py)
    # (and the typed results' tests: FitResult's info keys moved into fields, _Info)
    "calibration/fits.py": ["tests/test_mut_fits.py", "tests/test_fits.py",
                            "tests/test_fit_uncertainty.py", "tests/test_calibrate.py",
                            "tests/test_typed_results.py",
                            "-k", "not cli and not dynamic and not spread_over_repeats and "
                            "not covariance_of_the_two_centres and not uncertainty_coverage"],
    # solve/ and kinematic/ are being rewritten (issue 23): run them last
    # the equations against eq. 2.7's right-hand side and its finite differences
    "solve/equations.py": ["tests/test_mut_equations.py", *_TYRES_FAST],
    # the residual scales and the 3x3 solve (moved from equations.py into solve/internal.py)
    "solve/internal.py": ["tests/test_mut_equations.py", "tests/test_steady.py"],
    "kinematic/qkmap.py": ["tests/test_mut_qkmap.py", "tests/test_qkmap.py",
                           "tests/test_kinematic_errors.py"],
    # without test_inverse.py's request that no start solves (seconds: every start and
    # continuation is tried; it would run for most of the 1500 mutants)
    "kinematic/inverse.py": ["tests/test_mut_inverse.py", "tests/test_inverse.py",
                             "-k", "not infeasibility_proof_threshold"],
}

#: Seconds _recheck may spend on a module's survivors (default RECHECK_DEFAULT): where no
#: fixture or cache hides calls from mutmut (inverse.py's tests call it directly) a
#: recheck only repeats mutmut's verdict, at the whole selection's cost per survivor.
RECHECK_BUDGET = {"kinematic/inverse.py": 60.0}
RECHECK_DEFAULT = 180.0

#: The CI sample, (module, mutant patterns) each: the friction law and its power (the
#: issue's first surviving mutation) and the steady solver's residual scales (the issue's
#: "doubling the moment tolerance scale" mutation).
CI_SAMPLE = [("model/dynamics.py", ["*.x_friction_power__mutmut_*",
                                    "*.x_friction_gain__mutmut_*"]),
             ("solve/internal.py", ["*.x_scales__mutmut_*", "*.x_scaled__mutmut_*"])]

#: How an explanation of a survivor that is not equivalent begins (a known gap).
GAP = "Not killed:"

#: Surviving mutants that are equivalent (no test can tell them from the original), keyed
#: by (module, the line removed, the line put in), stripped. Keyed by text, not by
#: mutmut's mutant number, so an unrelated edit elsewhere does not unhook them.
_DTYPE = ("the array is only combined with the chassis' float arrays (positions, loads), "
          "so the result is float whatever dtype numpy picks for the input; a non-number "
          "was refused before (base.errors checks)")
_REPR_SIGN = ("repr() of a float always writes the exponent's sign ('1e-05', '1e+20'), so "
              "the branch that adds one is never taken")
_REPR_DOT = ("repr() of a finite float without an exponent always has a '.', so the last "
             "branch is never taken (non-finite floats are refused before)")
EQUIVALENT: dict[tuple[str, str, str], str] = {
    **{("model/dynamics.py", f"{v} = np.asarray({a}, dtype=float)[..., None]",
        f"{v} = np.asarray({a}, {m})[..., None]"): _DTYPE
       for v, a in (("vf", "V_F"), ("vs", "V_S"), ("r", "yaw_rate"))
       for m in ("dtype=None", "")},
    **{("model/dynamics.py", "r = np.asarray(yaw_rate, dtype=float)",
        f"r = np.asarray(yaw_rate, {m})"): _DTYPE.replace("chassis' float arrays "
                                                          "(positions, loads)",
                                                          "forces over the mass (float)")
       for m in ("dtype=None", "")},
    # fitdoc: keyword arguments whose mutants pass a value the callee treats the same
    ("export/fitdoc.py", "return check_range(field, value, -1e6, 1e6, magnitude=False)",
     "return check_range(field, value, -1e6, 1e6, magnitude=None)"):
        "check_range tests `if magnitude:`; None and False are both false",
    ("export/fitdoc.py", "return check_range(field, value, -1e6, 1e6, magnitude=False)",
     "return check_range(field, value, -1e6, 1e6, )"):
        "magnitude=False is check_range's default",
    **{("export/fitdoc.py", f"{lhs} = fit_param(doc, {arg}, required=False){tail}",
        f"{lhs} = fit_param(doc, {arg}, required=None){tail}"):
       "fit_param tests `if required:`; None and False are both false"
       for lhs, arg, tail in (("x", '"x_icr"', " or 0.0"), ("gain", '"forward_gain"', " or 1.0"),
                              ("b_eq", '"b_eq"', ""), ("chi", '"chi"', ""))},
    ("export/fitdoc.py",
     "f, g = (fit_param(doc, n, required=False) or 0.0 for n in names[4:])",
     "f, g = (fit_param(doc, n, required=None) or 0.0 for n in names[4:])"):
        "fit_param tests `if required:`; None and False are both false",
    ("export/fitdoc.py",
     'sep = 2 * (a + c) / (e - d) if e - d > 0 else float("nan")',
     'sep = 2 * (a + c) / (e - d) if e - d > 0 else float("NAN")'):
        'float() reads "NAN" as "nan": the same NaN',
    # ros2: _float_text's repairs of repr() that Python's repr never needs
    **{("export/ros2.py", 'if exp[0] not in "+-":', f'if exp[0] not in {m}:'):
       _REPR_SIGN for m in ('"XX+-XX"',)},
    **{("export/ros2.py", 'exp = "+" + exp', f"exp = {m}"): _REPR_SIGN
       for m in ("None", '"+" - exp', '"XX+XX" + exp')},
    **{("export/ros2.py", 'return text if "." in text or "n" in text else text + ".0"', m):
       _REPR_DOT for m in (
           'return text if ("." in text or "n" in text) or True else text + ".0"',
           'return text if "." in text or "XXnXX" in text else text + ".0"',
           'return text if "." in text or "N" in text else text + ".0"',
           'return text if "." in text or "n" not in text else text + ".0"',
           'return text if "." in text or "n" in text else text - ".0"',
           'return text if "." in text or "n" in text else text + "XX.0XX"')},
    ("export/ros2.py",
     'eol = {("ros__parameters", "wheel_separation_multiplier"): m.formula} if m.formula else {}',
     'eol = {("ros__parameters", "wheel_separation_multiplier"): m.formula} if (m.formula) or '
     'True else {}'):
        "every DriveMapping drive_mapping makes has a formula, so the condition is always true",
    ("export/ros2.py", 'yaml = YAML(typ="rt")', "yaml = YAML(typ=None)"):
        "ruamel.yaml's YAML() defaults to typ='rt'",
    ("export/ros2.py", "float, lambda rep, x: rep.represent_scalar(\"tag:yaml.org,2002:float\", "
     "_float_text(x)))", "None, lambda rep, x: rep.represent_scalar(\"tag:yaml.org,2002:float\", "
     "_float_text(x)))"):
        (GAP + " ruamel.yaml's add_representer registers on the representer class, so a "
         "forked mutmut worker inherits the float representer that the unmutated stats run "
         "registered, and test_yaml_writer_text_of_floats_strings_and_long_lines (1e-05 -> "
         "1.0e-05) passes; only a fresh process tells (the recheck, whose budget ran out)"),
    ("export/ros2.py", "yaml.width = 4096", "yaml.width = 4097"):
        "only a line longer than 4096 characters could tell; no value written is that long",
    ("export/ros2.py", "with_manager=False, update_rate=50.0)",
     "with_manager=None, update_rate=50.0)"):
        "the option is only tested for truth (`if with_manager:`); None and False are false",
    ("export/ros2.py", 'if doc.get("model") == ModelKind.ALL and r is None:',
     'if doc.get("model") == ModelKind.ALL or r is None:'):
        "for a single-fit document select_fit returns the document itself, so reading its "
        "wheels again gives the same (None) answer",
}


#: solve/equations.py: mutants no input can tell from the original
EQUIVALENT.update({
    ("solve/equations.py", "safe = np.where(ok, det, 1.0)", "safe = np.where(ok, det, 2.0)"):
        "the divisor of a singular point (ok False); its solution is replaced by 0 on the "
        "next line, so any nonzero divisor gives the same result",
    ("solve/equations.py",
     'xsol = np.einsum("...ij,...j->...i", inv, b) / safe[..., None]',
     'xsol = np.einsum("...IJ,...J->...I", inv, b) / safe[..., None]'):
        "einsum's subscripts are labels: I, J name the same contraction as i, j",
    ("solve/equations.py", "return contact_partials_tyres(chassis, c)",
     "return contact_partials_tyres(None, c)"):
        "contact_partials_tyres reads only the contact state (its slips, gains and the law's "
        "extra terms), never the chassis",
    ("solve/equations.py", "sat = c.speed * chassis.slip_stiffness > muw",
     "sat = c.speed * chassis.slip_stiffness >= muw"):
        "differs only where C u equals mu0 W exactly, the kink of eq. 2.4, where the law has "
        "no derivative and either one-sided one is a valid choice (the kink has measure zero; "
        "the Jacobian tests leave out points within 1e-4 m/s of it)",
    ("solve/equations.py", "u = np.where(sat, c.speed, 1.0)",
     "u = np.where(sat, c.speed, 2.0)"):
        "the placeholder speed of unsaturated contacts, where g is 0 by the next line's "
        "np.where whatever u is (it only keeps the division finite)",
    **{("solve/equations.py",
        "vf, vs, r = (np.asarray(a, dtype=float) for a in (V_F, V_S, yaw_rate))",
        f"vf, vs, r = (np.asarray(a, {m}) for a in (V_F, V_S, yaw_rate))"):
       "the arrays only multiply the float mass into float Jacobian entries: the result is "
       "float whatever dtype numpy picks for the input; a non-number was refused before"
       for m in ("dtype=None", "")},
})


#: export/ros2.py: the preset is looked up twice (by the name given, then by the robot's
#: name), so weakening the first lookup finds the same preset by the second
_PRESET_AGAIN = ("a preset name loads the preset robot, whose name _preset_of then finds "
                 "in PRESETS (its second lookup): the same key as the first lookup gives")
_PRESET_LINE = ("if isinstance(spec, str) and shipped_name(spec, PRESETS, fold_case=True) "
                "is not None:")
EQUIVALENT.update({
    **{("export/ros2.py", _PRESET_LINE, m): _PRESET_AGAIN for m in (
        "if isinstance(spec, str) and shipped_name(None, PRESETS, fold_case=True) is not None:",
        "if isinstance(spec, str) and shipped_name(spec, PRESETS, fold_case=None) is not None:",
        "if isinstance(spec, str) and shipped_name(spec, PRESETS, ) is not None:",
        "if isinstance(spec, str) and shipped_name(spec, PRESETS, fold_case=False) is not None:")},
    ("export/ros2.py", "rob.name, _preset_of(robot, rob),", "rob.name, _preset_of(None, rob),"):
        "Robot.load(robot) of a preset name gives the preset robot, found again by its name; "
        "of a file or a Robot, the name lookup is all _preset_of does anyway",
    ("export/ros2.py", "wheel_radius = preset_wheel_radius(m.preset) if m.preset else None",
     "wheel_radius = preset_wheel_radius(m.preset) if (m.preset) or True else None"):
        "preset_wheel_radius(None) looks up 'none', which is no preset: None, as the else",
    ("export/ros2.py", "preset_wheel_joints(m.preset) if m.preset else None)",
     "preset_wheel_joints(m.preset) if (m.preset) or True else None)"):
        "preset_wheel_joints(None) looks up 'none', which is no preset: None, as the else",
    ("export/ros2.py", "if abs(gl - gr) > 1e-6 * max(gl, gr):",
     "if abs(gl - gr) >= 1e-6 * max(gl, gr):"):
        "differs only when |g_l - g_r| is exactly 1e-6 max(g_l, g_r) in floating point, a "
        "note on a difference that is, by the rule, negligible either way",
})


#: kinematic/inverse.py
_FLAT = ("the function is only called with flat (k,) arrays (inverse_steady_state reshapes "
         "every batch to its size), for which axis +1 and -1 are the same axis")
_LATER = (GAP + " this code runs only for a request the equivalent-drive start does not "
          "solve (the forward-map starts and their continuation); the one such request found "
          "(the forward point v1 = -0.5, v2 = 3.5 m/s) takes 6 s per run, too slow for the "
          "selection (tests/test_inverse.py's not-found request is left out for that reason)")
_LS = (GAP + " the line search's constants and bookkeeping: every request of the tests is "
       "solved by full Newton steps or stops at its first failed step, so a weaker or "
       "stronger Armijo test, or another halving, changes nothing the tests see")
_SAME_FLOAT = "the array is float already (a float copy of float values)"
_SUBSET = (GAP + " the mutant's points (v[0] + v[k]) / 2 are a subset of the nodes and "
           "midpoints; on the tests' grids the largest error lies in that subset")
_MAP_START = (GAP + " map_inverse's default start (the map's equivalent drive at its largest "
              "spin point): from a worse start Newton with the line search reaches the same "
              "root on the tests' requests; only the iteration count could tell, and the "
              "spin request's (at most 2) is pinned")
_ONE_ROBOT = ("for one robot the contact arrays are 1-D, so the mean over axis None is the "
              "mean over axis -1; spin_multiplier returns a float, so it takes one robot")
_LINES_INVERSE: dict[tuple[str, str], str] = {
    ("kinematic/inverse.py", "track = 2.0 * np.abs(chassis.y).mean(-1)"): _ONE_ROBOT,
    ("kinematic/inverse.py", "q = np.array(q, dtype=float)"): _SAME_FLOAT,
    ("kinematic/inverse.py", "qq = np.array(qq, dtype=float)"): _SAME_FLOAT,
    ("kinematic/inverse.py", "cols.append(np.stack([dF.sum(-1), dS.sum(-1), (x * dS - y * "
     "dF).sum(-1)], axis=-1))"): _FLAT,
    ("kinematic/inverse.py", "yield _Start(np.stack([g1, g2, np.where(st.converged, st.V_S, "
     "0.0)], axis=-1),"): (GAP + " the start's lateral speed: with 0, 1 or the forward "
                           "model's V_S Newton reaches the same root in the same few "
                           "iterations on every request of the tests (axis +1: " + _FLAT + ")"),
    ("kinematic/inverse.py", "n = 41"): _LATER,
    ("kinematic/inverse.py", "span = float(min(MAX_SPEED, 2.5 * np.max(np.abs(a) + "
     "np.abs(half)) + 0.5))"): _LATER,
    ("kinematic/inverse.py", "axis = np.linspace(-span, span, n)"): _LATER,
    ("kinematic/inverse.py", 'V1, V2 = (x.ravel() for x in np.meshgrid(axis, axis, '
     'indexing="ij"))'): _LATER,
    ("kinematic/inverse.py", "if chassis.batch_shape == ():"): _LATER,
    ("kinematic/inverse.py", "hb = float(np.mean(track)) / 2"): _LATER,
    ("kinematic/inverse.py", "keep = fw.converged & (fw.stable if fw.stable is not None "
     "else True)"): _LATER,
    ("kinematic/inverse.py", "pts = np.stack([fw.V_F[keep], fw.yaw_rate[keep] * hb], "
     "axis=-1)"): _LATER,
    ("kinematic/inverse.py", "if pts.shape[0] == 0:"): _LATER,
    ("kinematic/inverse.py", "kmax = min(8, pts.shape[0])"): _LATER,
    ("kinematic/inverse.py", "_, nearest = tree.query(np.stack([a, r * hb], axis=-1), "
     "k=kmax)"): _LATER,
    ("kinematic/inverse.py", "start = _Start(np.stack([fv1[kk], fv2[kk], fvs[kk]], "
     "axis=-1),"): _LATER,
    ("kinematic/inverse.py", "neighbours.append((start, np.stack([fvf[kk], fyr[kk]], "
     "axis=-1)))"): _LATER,
    ("kinematic/inverse.py", "better = okn | (rn < res[idx])"): _LATER,
    ("kinematic/inverse.py", "its[idx] += itn"): _LATER,
    ("kinematic/inverse.py", "idx = np.flatnonzero(~ok & ~proven)"): _LATER,
    ("kinematic/inverse.py", "if idx.size == 0:"): _LATER,
    ("kinematic/inverse.py", "break"): _LATER,
    ("kinematic/inverse.py", "for t in (0.25, 0.5, 0.75, 1.0):"): _LATER,
    ("kinematic/inverse.py", "ta = (1 - t) * twist[idx, 0] + t * fa[idx]"): _LATER,
    ("kinematic/inverse.py", "tr = (1 - t) * twist[idx, 1] + t * fr[idx]"): _LATER,
    ("kinematic/inverse.py", "qn, rn, itn, okn = _newton_inverse(_take(flat, idx), ta, tr, "
     "qc, fscale[idx],"): _LATER,
    ("kinematic/inverse.py", "qc = np.where(okn[:, None], qn, qc)"): _LATER,
    ("kinematic/inverse.py", "done &= okn"): _LATER,
    ("kinematic/inverse.py", "better = done & (rn < res[idx])"): _LATER,
    ("kinematic/inverse.py", "q[idx[better]], res[idx[better]] = qn[better], rn[better]"):
        _LATER,
    ("kinematic/inverse.py", "ok[idx[done]] = True"): _LATER,
    ("kinematic/inverse.py", "qc = start.q[idx].copy()"): _LATER,
    ("kinematic/inverse.py", "done = np.ones(idx.size, dtype=bool)"): _LATER,
    ("kinematic/inverse.py", "if not np.any(~ok & ~proven):"): _LATER,
    ("kinematic/inverse.py", "acc = ~accepted & np.isfinite(r_try) & (r_try <= (1 - 1e-4 * "
     "alpha) * res)"): _LS,
    ("kinematic/inverse.py", "alpha = np.where(accepted, alpha, 0.5 * alpha)"): _LS,
    ("kinematic/inverse.py", "active &= accepted | ~work          # no descent: stop working "
     "on the point"): _LS,
    ("kinematic/inverse.py", "step = np.where((work & good)[..., None], step, 0.0)"):
        ("a step of a point not worked on (converged or stopped) or without a Newton step "
         "is discarded: the trial of such a point is reset to q (accepted) or its residual "
         "does not fall (singular, flat interpolant), so q stays"),
    ("kinematic/inverse.py", "q_try = np.where(accepted[..., None], q, q_try)"):
        ("an accepted point's trial is never taken (acc requires ~accepted), so what q_try "
         "holds for it is unused"),
    ("kinematic/inverse.py", "return _damped_newton(system, solve, q, tol, max_iter, 30)"):
        _LS,
    ("kinematic/inverse.py", "work = active & (res > tol)"):
        "differs only when a scaled residual equals tol exactly (measure zero)",
    ("kinematic/inverse.py", "return q, res, its, res <= tol"):
        "differs only when a scaled residual equals tol exactly (measure zero)",
    ("kinematic/inverse.py", "proven = mass * np.abs(fr * fa) > muw * (1 + 1e-12)"):
        (GAP + " the proof's rounding margin (relative 1e-12): a request within 1e-12 of "
         "the friction limit is not proven and then goes through every start (seconds)"),
    ("kinematic/inverse.py", "k = np.where(saturated, v_max / np.where(saturated, peak, "
     "1.0), 1.0)"): "the inner placeholder is used only where not saturated, and the outer "
                    "np.where puts 1.0 there whatever it is",
    ("kinematic/inverse.py", "st = solve_steady_state(chassis, np.where(saturated, v1, 0.0),"):
        "the speeds of points not saturated are solved and discarded (np.where(saturated, "
        "st.V_S, vs) keeps vs there)",
    ("kinematic/inverse.py", "np.where(saturated, v2, 0.0))"):
        "the speeds of points not saturated are solved and discarded (np.where(saturated, "
        "st.V_S, vs) keeps vs there)",
    ("kinematic/inverse.py", 'vs = np.where(saturated, chassis.twist(v1, v2, bounds="clip")'
     '[1], vs)'): ("the saturated speeds are scaled down from a solution on the grid, so "
                   "they are on the grid: bounds='error' would not refuse them"),
    ("kinematic/inverse.py", "return self.map.twist(v1, v2, **kw)"):
        ("the only keyword passed is bounds='clip', for saturated speeds scaled down from a "
         "solution on the grid, hence on it: the default bounds='error' gives the same"),
    ("kinematic/inverse.py", "idx = tuple(np.argwhere(bad)[0]) if bad.ndim else ()"):
        "for a 0-d request np.argwhere gives one empty index: tuple() of it is () as well",
    **{("kinematic/inverse.py", line): _MAP_START for line in (
        "s = min(hi2, -lo1, -lo2, hi1)", "if s > 0:",
        "f3 = m.twist(-s, s, strict=False)[2]",
        "b_eq = float(2 * s / f3) if np.isfinite(f3) and f3 != 0 else 2 * half_track",
        "b_eq = 2 * half_track",
        "q = np.stack([a - 0.5 * b_eq * r, a + 0.5 * b_eq * r], axis=-1)")},
    ("kinematic/inverse.py", "size = int(np.prod(shape, dtype=np.int64))"):
        "np.prod of a shape (Python ints) is an integer with any dtype numpy picks",
    ("kinematic/inverse.py", "good = np.abs(det) > 1e-300"):
        GAP + " differs only for a determinant between 1e-300 and the mutant's bound",
    ("kinematic/inverse.py", "sd = np.where(good, det, 1.0)"):
        "the divisor where there is no Newton step (good False): that step is set to 0 "
        "(np.where((work & good)...)), so any nonzero divisor gives the same",
    ("kinematic/inverse.py", "saturate: bool = False, tol: float = 1e-12, max_iter: int = 60,"):
        _LS,
    ("kinematic/inverse.py", "saturate: bool = False, tol: float = 1e-12, max_iter: int = 50,"):
        _LS,
    ("kinematic/inverse.py", "q, res, its, ok = _damped_newton(system, solve, project(q), "
     "tol, max_iter, 40, project)"): _LS,
}
_GUESS_DTYPE = ("the guess is stacked with the float request, so the start is float "
                "whatever dtype numpy picks for the guess")
EQUIVALENT.update({
    **{("kinematic/inverse.py",
        "user = np.stack(np.broadcast_arrays(*[np.asarray(g, dtype=float) for g in guess],",
        f"user = np.stack(np.broadcast_arrays(*[np.asarray(g, {m}) for g in guess],"):
       _GUESS_DTYPE for m in ("dtype=None", "")},
    **{("kinematic/inverse.py",
        "q = np.stack(np.broadcast_arrays(*[np.asarray(g, dtype=float) for g in guess[:2]], a),",
        f"q = np.stack(np.broadcast_arrays(*[np.asarray(g, {m}) for g in guess[:{k}]], a),"):
       (_GUESS_DTYPE if k == 2 else "a third entry of the guess lands before the request "
        "and is cut by [..., :2] with it")
       for m, k in (("dtype=None", 2), ("", 2), ("dtype=float", 3))},
})


#: What to know about a module's result, printed under its heading in doc/mutation.md.
NOTES: dict[str, str] = {
    "kinematic/qkmap.py": (
        "Full run, then its survivors re-run (`--survivors`) after tests/test_mut_qkmap.py's "
        "last additions. The query paths are being tuned (issue 23): re-run after that "
        "merge. Each query path (the cached float fast path, the scalar path, numpy, the "
        "compiled kernel forced by a low AUTO_MIN) is held against scipy's "
        "RegularGridInterpolator on fresh maps."),
    "kinematic/inverse.py": (
        "Full run at cd98305, then its survivors re-run (`--survivors`) after "
        "tests/test_mut_inverse.py's last additions. Two fixes came after the full run "
        "(fleets: `_spin_chi`; see CHANGELOG): the survivors of the two functions they "
        "changed (`spin_multiplier`, `_starts`) keep the full run's verdict, and the new "
        "`_spin_chi`'s mutants are not counted until the next full run. The known gaps are "
        "the forward-map starts and their continuation (a request only they solve takes "
        "seconds) and the line search's constants."),
    "solve/equations.py": (
        "Tests: tests/test_mut_equations.py checks every function against eq. 2.7's "
        "right-hand side (model/dynamics.body_accelerations), its central finite "
        "differences, numpy.linalg.solve and MODEL.md's geometry."),
    "calibration/fits.py": (
        "Full run, then its survivors re-run (`--survivors`) after test_mut_fits.py's last "
        "additions (calibration/ is being retyped: re-run after that merge). "
        "Tests: tests/test_mut_fits.py (closed forms of plain least squares, scipy's "
        "least_squares on the ICR equations, exact messages, to_dict). The selection "
        "leaves out the tests that reach fits.py only through the command line or the "
        "dynamic fit, and the 80-repeat spread tests (run in the full suite)."),
    "export/ros2.py": (
        "Full run at 070b66f, then its survivors re-run (`--survivors`, functions unchanged "
        "since or the same diff) with tests/test_mut_ros2.py."),
}


def _copy_checkout(dest: Path) -> None:
    """The files the tests read: src, tests, the docs they quote, pyproject."""
    for name in ("src", "tests", "doc", "examples"):
        if (ROOT / name).exists():
            shutil.copytree(ROOT / name, dest / name,
                            ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "mutants"))
    for name in ("pyproject.toml", "README.md", "MODEL.md"):
        if (ROOT / name).exists():
            shutil.copy2(ROOT / name, dest / name)


def _config(module: str, tests: list[str]) -> str:
    """mutmut's configuration (setup.cfg of the scratch copy; pyproject has none)."""
    return "\n".join([
        "[mutmut]",
        "source_paths=src/",
        f"only_mutate=src/skidsteer/{module}",
        "pytest_add_cli_args_test_selection=",
        *[f"    {t}" for t in tests],
        # the repository's addopts add doctests of all src/ and xdist: not here
        "pytest_add_cli_args=",
        "    -o", "    addopts=", "    -p", "    no:cacheprovider", "    -p", "    no:xdist",
        "    -q",
        "use_git_change_detection=false",
        "",
    ])


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env.update(NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1", MPLBACKEND="Agg",
               PYTHONDONTWRITEBYTECODE="1")
    return env


def _mutmut(work: Path, *args: str, check: bool = True) -> str:
    proc = subprocess.run([sys.executable, "-m", "mutmut", *args], cwd=work, env=_env(),
                          capture_output=True, text=True)
    if check and proc.returncode not in (0,):
        sys.stderr.write(proc.stdout[-3000:] + proc.stderr[-3000:])
        raise SystemExit(f"mutmut {' '.join(args[:1])} failed ({proc.returncode})")
    return proc.stdout


def _results(work: Path, module: str) -> dict[str, int | None]:
    meta = work / "mutants" / "src" / "skidsteer" / (module + ".meta")
    return json.loads(meta.read_text())["exit_code_by_key"]


def _status(code: int | None) -> str:
    if code in (1, 3):
        return "killed"
    if code in (24, -24, 36, 152, 255):
        return "timeout"          # counted as killed: the mutant hangs the tests
    if code in (-9, -15):
        # SIGKILL (the hard CPU limit, one second after SIGXCPU) or SIGTERM (mutmut
        # stopping its workers when interrupted): not a verdict; _recheck decides
        return "interrupted"
    if code == 0:
        return "survived"
    if code in (5, 33):
        return "no tests"
    if code is None:
        return "not checked"
    return f"suspicious ({code})"


def _diff(work: Path, name: str) -> str:
    out = _mutmut(work, "show", name, check=False)
    lines = [ln for ln in out.splitlines() if ln.startswith(("-", "+", "@", " "))
             and not ln.startswith(("---", "+++"))]
    return "\n".join(lines)


_START = ("only the start of the iteration changes: the fit converges to the same optimum "
          "from it (an interior minimum of a smooth least-squares problem)")
_UNUSED = "a RobustFit field that fit_result, which builds the FitResult, never reads"

#: Lines every mutant of which is equivalent, keyed by (module, the line removed).
EQUIVALENT_LINES: dict[tuple[str, str], str] = {
    ("calibration/fits.py", "b0 = 1 / k0 if k0 > 0 else (b or 1.0)"): _START,
    ("calibration/fits.py", "eq = fit_equivalent(w, robust=False)"): _START,
    ("calibration/fits.py", 'half = eq.parameters["b_eq"] / 2'): _START,
    ("calibration/fits.py", "x0 = np.linalg.lstsq(X, y, rcond=None)[0]"): _START,
    ("calibration/fits.py", "bounds=([1e-3, -np.inf, -np.inf], [np.inf, -1e-3, np.inf]))"):
        "the bounds keep the ICRs on their sides; the fitted optimum is inside them, so "
        "without (or with a wider) bound the same point is found",
    ("calibration/fits.py", "robust=robust, jac=lambda _x: -X[None]))"):
        "the exact Jacobian of a linear model; without it scipy's finite differences, which "
        "are exact for a linear residual up to rounding, reach the same optimum",
    ("calibration/fits.py", "x_ls=np.concatenate([f.x_ls for f in fits]), cov=cov,"): _UNUSED,
    ("calibration/fits.py", "sigma=np.concatenate([f.sigma for f in fits]),"): _UNUSED,
    ("calibration/fits.py", "z=np.concatenate([f.z for f in fits]),"): _UNUSED,
    ("calibration/fits.py", "nfev=sum(f.nfev for f in fits),"): _UNUSED,
    ("calibration/fits.py", "cov = np.zeros((6, 6))"):
        "only the 6 x 6 block of the covariance is filled and read (its diagonal)",
    ("calibration/fits.py", "yl, yr, x = X[:, 0:1], X[:, 1:2], X[:, 2:3]"):
        "X has three columns: the slice 2:4 is the slice 2:3",
    ("calibration/fits.py", "X = np.stack([w.v_left, w.v_right], axis=-1)              # (N, 2)"):
        "the stacked arrays are 1-D, so axis -1 and +1 are the same axis",
    ("calibration/fits.py", "vl, vr = (np.atleast_1d(np.asarray(a, dtype=float)) for a in "
     "(v_left, v_right))"):
        "the side speeds are combined with float parameters: the twist is float anyway",
}


EQUIVALENT_LINES.update(_LINES_INVERSE)
_ONE_COLUMN = "X has one column (one parameter): the slice :2 is the slice :1"
_SPREAD = (GAP + " a covariance entry of the derived sigma: held by the spread over 80 "
           "seeded repeats (tests/test_fit_uncertainty.py), which the selection leaves out "
           "for time (seconds per mutant); the single-fit bounds of test_mut_fits.py do not "
           "pin the entry")
EQUIVALENT_LINES.update({
    ("calibration/fits.py", "if np.max(np.abs(d)) < 1e-3:"):
        "differs only for a largest |v_right - v_left| of exactly 1e-3 m/s",
    ("calibration/fits.py", "g0 = float(s @ w.v_x / (s @ s)) if s @ s > 0 else 1.0"): _START,
    ("calibration/fits.py", "fit = robust_least_squares(resid, [half, -half, 0.0], "
     "robust=robust,"): _START,
    ("calibration/fits.py", "yaw = robust_least_squares(lambda X: (w.yaw_rate - d / "
     "X[:, :1])[:, None, :], [b0],"): _ONE_COLUMN,
    ("calibration/fits.py", "fwd = robust_least_squares(lambda X: (w.v_x - X[:, :1] * "
     "s)[:, None, :], [g0],"): _ONE_COLUMN,
    ("calibration/fits.py", "both = RobustFit(x=np.r_[yaw.x, fwd.x], x_ls=np.r_[yaw.x_ls, "
     "fwd.x_ls],"): _UNUSED,
    ("calibration/fits.py", "sigma=np.r_[fwd.sigma, yaw.sigma], z=np.r_[fwd.z, yaw.z],"):
        _UNUSED,
    ("calibration/fits.py", "outlier=yaw.outlier | fwd.outlier, jac=np.zeros((0, 2)),"):
        _UNUSED,
    ("calibration/fits.py", "outlier=np.any([f.outlier for f in fits], axis=0), "
     "jac=np.zeros((0, 6)),"): _UNUSED,
    ("calibration/fits.py", "derived = {\"b_icr\": (yl - yr, math.sqrt(max(c[0, 0] + c[1, 1] "
     "- 2 * c[0, 1], 0.0)))}"): _SPREAD,
    ("calibration/fits.py", "x0 = np.linalg.lstsq(X, y, rcond=None)[0]"): _START,
    ("calibration/fits.py", "X = np.stack([w.v_left, w.v_right], axis=-1)              # "
     "(N, 2)"): "the stacked arrays are 1-D, so axis -1 and +1 are the same axis",
    ("calibration/fits.py", "vl, vr = (np.atleast_1d(np.asarray(a, dtype=float)) for a in "
     "(v_left, v_right))"):
        "the side speeds are combined with float parameters: the twist is float anyway",
    ("calibration/fits.py", "success=all(f.success for f in fits), message=fits[0].message,"):
        None,
})
_VIA_DYNAMIC = (GAP + " reached only through the dynamic fit (calibration/dynamic.py, "
                "which passes a robot), whose tests take seconds each and are left out of "
                "the selection")
EQUIVALENT_LINES.update({
    ("calibration/fits.py", 'inf["robot"] = robot'): _VIA_DYNAMIC,
    ("calibration/fits.py", "pred = model_twist(model, params, w.v_left, w.v_right, robot)"):
        _VIA_DYNAMIC,
    ("calibration/fits.py", "ok = fit.success if success is None else success"): _VIA_DYNAMIC,
    ("calibration/fits.py", "fixed=None, robust=True, info=None, robot=None, success=None,"):
        "every caller passes robust= itself: the default is never used",
    ("calibration/fits.py", "unc.pop(k, None)"):
        "a parameter at a bound has an uncertainty entry (every fitted name gets one two "
        "lines above), so pop finds it and the default is not needed",
    ("calibration/fits.py", "unc = {k: float(math.sqrt(fit.cov[i, i])) if fit.cov[i, i] >= 0 "
     "else math.inf"): GAP + " a negative variance (a broken covariance) or exactly 0: "
                       "robust_least_squares gives neither on the tests' data",
    ("calibration/fits.py", "n_downweighted=int(np.count_nonzero(fit.weight < 0.5)),"):
        "differs only for a robust weight of exactly 0.5 (measure zero)",
    ("calibration/fits.py", "if len(mov) < need:"): None,
    ("calibration/fits.py", "nfev=yaw.nfev + fwd.nfev, at_bound=np.r_[yaw.at_bound, "
     "fwd.at_bound])"): None,
    ("calibration/fits.py", "at_bound=np.concatenate([f.at_bound for f in fits]))"):
        "the linear fit has no bounds: its at_bound flags are all False, as no flags are",
    ("calibration/fits.py", "return Prediction(model, (yl * vr - yr * vl) / (yl - yr), -x * "
     "(vr - vl) / (yl - yr),"): GAP + " the name carried by the ICR model's Prediction is "
                                "not checked (its values are)",
    ("calibration/fits.py", "return predict(fitted, SteadyWindows(vl, vr, 0 * vl, 0 * vl, "
     "0 * vl), name=model)"):
        GAP + " the measured columns of these windows are zeros predict() does not "
        "read for the twist (0/v_l would make them NaN only at a side speed of 0, which no "
        "test passes), and the Prediction's name is not checked",
    ("calibration/fits.py", '", ".join(hit)'):
        GAP + " the separator of two parameters held at bounds at once; no test holds two",
    ("calibration/fits.py", "success=bool(ok and pred.n_failed == 0),"):
        GAP + " a fit whose solver fails or whose prediction fails somewhere: neither "
        "happens on the tests' data (the dynamic fit's failing windows are left out)",
    ("calibration/fits.py", "success=yaw.success and fwd.success, message=yaw.message,"):
        GAP + " both row fits succeed on every data set of the tests",
})
EQUIVALENT.update({
    ("calibration/fits.py", "nfev=yaw.nfev + fwd.nfev, at_bound=np.r_[yaw.at_bound, "
     "fwd.at_bound])", m): _UNUSED for m in (
        "nfev=None, at_bound=np.r_[yaw.at_bound, fwd.at_bound])",
        "nfev=yaw.nfev - fwd.nfev, at_bound=np.r_[yaw.at_bound, fwd.at_bound])")},
)
EQUIVALENT_LINES.update({
    ("kinematic/inverse.py", "i = np.clip(np.floor(p1).astype(int), 0, m.v1.size - 2)"):
        "q is projected onto the grid before it is evaluated, so p1 >= 0: the lower bound "
        "is idle",
    ("kinematic/inverse.py", "j = np.clip(np.floor(p2).astype(int), 0, m.v2.size - 2)"):
        "q is projected onto the grid before it is evaluated, so p2 >= 0: the lower bound "
        "is idle",
    ("kinematic/inverse.py", "within = np.ones(a.shape, dtype=bool) if v_max is None else "
     "peak <= v_max * (1 + 1e-12)"): None,
    ("kinematic/inverse.py", "q = np.stack(np.broadcast_arrays(*[np.asarray(g, dtype=float) "
     "for g in guess[:2]], a),"): None,
    ("kinematic/inverse.py", 'spin_speed = check_finite("spin_speed", spin_speed, '
     'positive=True)'):
        (GAP + " in the full run, before tests/test_mut_inverse.py checked the spin_speed "
         "messages; the fleet fix renumbered spin_multiplier's mutants since, so they were "
         "not re-run (test_request_messages_exactly targets them; the next full run will "
         "tell)"),
    ("kinematic/inverse.py", "axis=-1)[..., :2].copy()"):
        _MAP_START.replace("map_inverse's default start (the map's equivalent drive at its "
                           "largest spin point)", "the layout of a guess stacked along "
                           "another axis"),
})
EQUIVALENT.update({
    ("kinematic/inverse.py", "within = np.ones(a.shape, dtype=bool) if v_max is None else "
     "peak <= v_max * (1 + 1e-12)", "within = np.ones(a.shape, dtype=bool) if v_max is None "
     "else peak < v_max * (1 + 1e-12)"):
        "differs only for a peak speed of exactly v_max (1 + 1e-12) (measure zero)",
    **{("kinematic/inverse.py", "q = np.stack(np.broadcast_arrays(*[np.asarray(g, dtype=float) "
        "for g in guess[:2]], a),", m):
       ("without the request the start has the guess's shape, and the first Newton step "
        "broadcasts it against the request: the same iterates")
       for m in ("q = np.stack(np.broadcast_arrays(*[np.asarray(g, dtype=float) for g in "
                 "guess[:2]], None),",
                 "q = np.stack(np.broadcast_arrays(*[np.asarray(g, dtype=float) for g in "
                 "guess[:2]], ),")},
})
EQUIVALENT_LINES.update({
    ("kinematic/qkmap.py", "if np.max(np.abs(d - d.mean())) > 1e-6 * max(abs(d.mean()), "
     "1e-300) + 1e-12:"): GAP + " the evenly-spaced rule's bound itself (equality, or a "
     "2e-12 m/s shift of its absolute term): no axis of the tests lies within 2e-12 of it",
    ("kinematic/qkmap.py", "cell_ok = (c[:-1, :-1] & c[:-1, 1:] & c[1:, :-1] & c[1:, 1:])"):
        GAP + " marks the cell below-left of a hole as converged; the query (-0.05, 0.1) "
        "m/s added afterwards to test_a_hole_is_nan_or_an_error lies in that cell (not yet "
        "re-run)",
    ("kinematic/qkmap.py", "st = attach_stability(rob.chassis(), st, repair=False)"):
        (GAP + " repair=None is false as False is (the same call); the default "
         "repair=True repairs unstable points, and the maps by simulation of the tests "
         "have none"),
    ("kinematic/qkmap.py", "m1 = np.concatenate([self.v1, 0.5 * (self.v1[1:] + "
     "self.v1[:-1])])"): _SUBSET,
    ("kinematic/qkmap.py", "m2 = np.concatenate([self.v2, 0.5 * (self.v2[1:] + "
     "self.v2[:-1])])"): _SUBSET,
    ("kinematic/qkmap.py", 'Q1, Q2 = np.meshgrid(m1, m2, indexing="ij")'):
        "the direct solve and the interpolation get the same (transposed) points: the "
        "largest difference over them is the same",
    ("kinematic/qkmap.py", "got = self.twist(Q1, Q2, strict=False)"):
        "strict is only tested for truth: None is false as False is",
})
EQUIVALENT_LINES = {k: v for k, v in EQUIVALENT_LINES.items() if v}
EQUIVALENT.update({
    ("calibration/fits.py", "success=all(f.success for f in fits), message=fits[0].message,",
     "success=all(f.success for f in fits), message=fits[1].message,"):
        GAP + " which row's solver message the linear fit reports: the rows end with the "
                "same termination text on every data set of the tests",
    ("calibration/fits.py", "success=all(f.success for f in fits), message=fits[0].message,",
     "success=all(f.success for f in fits), message=fits[2].message,"):
        GAP + " which row's solver message the linear fit reports: the rows end with the "
                "same termination text on every data set of the tests",
})

#: kinematic/qkmap.py
_CACHE = ("a cache of the map's own arrays under another name (or none): the value is "
          "rebuilt on each call, the same")
_FALLBACK = ("a narrower fast path: a query it no longer takes falls through to the checked "
             "path, which does the same arithmetic (the same bits, _make_fast's docstring) "
             "and the same checks")
_UNREACHABLE_NAN = ("unreachable: twist refuses NaN and inf before (check_speed_pair, with "
                    "its own message), so no non-finite query gets here")
_ONE_POINT = ("only for a one-point axis (n = 1), where index -1 and the fraction's value "
              "select the same single node")
_EDGE_EQ = "differs only for a query exactly at the tolerance's bound (measure zero)"
EQUIVALENT_LINES.update({
    ("kinematic/qkmap.py", 'cache = self.__dict__.get("_lists")'): _CACHE,
    ("kinematic/qkmap.py", 'object.__setattr__(self, "_lists", cache)'): _CACHE,
    ("kinematic/qkmap.py", 'cache = self.__dict__.get("_table")'): _CACHE,
    ("kinematic/qkmap.py", 'object.__setattr__(self, "_table", cache)'): _CACHE,
    ("kinematic/qkmap.py", 'object.__setattr__(self, "_fast", None)'): _CACHE,
    ("kinematic/qkmap.py", "fast = fast_all"): _FALLBACK,
    ("kinematic/qkmap.py", 'raise InputError(f"v{axis + 1}", "must be finite")'):
        _UNREACHABLE_NAN,
    ("kinematic/qkmap.py", "q = np.asarray(q, dtype=float)"):
        "the query came through check_speed_pair, which returns float arrays",
    ("kinematic/qkmap.py", "q1 = np.ascontiguousarray(v1, dtype=float).reshape(-1)"):
        "the query came through check_speed_pair, which returns float arrays",
    ("kinematic/qkmap.py", "q2 = np.ascontiguousarray(v2, dtype=float).reshape(-1)"):
        "the query came through check_speed_pair, which returns float arrays",
    ("kinematic/qkmap.py", "np.array(self.converged, dtype=bool),"):
        "converged is a bool array already (__post_init__)",
    ("kinematic/qkmap.py", 'V1, V2 = np.meshgrid(a1, a2, indexing="ij", copy=False)   # the '
     'solver copies'): "copies of the same values: the solver reads them only",
    ("kinematic/qkmap.py", 'object.__setattr__(m, "interpolation_error", '
     'm.measure_error(rob))'): "measure_error(None) uses the map's robot, which is rob",
    ("kinematic/qkmap.py", "i1 = i + 1 if i + 1 < n1 else n1 - 1"): _ONE_POINT,
    ("kinematic/qkmap.py", "j1 = j + 1 if j + 1 < n2 else n2 - 1"): _ONE_POINT,
    ("kinematic/qkmap.py", "return 0, 0.0"): _ONE_POINT,
    ("kinematic/qkmap.py", "if q < lo - tol or q > hi + tol:"): _EDGE_EQ,
    ("kinematic/qkmap.py", "if np.any(q < lo - tol) or np.any(q > hi + tol):"): _EDGE_EQ,
    ("kinematic/qkmap.py", "if i > m1:"): "i == m1 is set to m1 either way",
    ("kinematic/qkmap.py", "if j > m2:"): "j == m2 is set to m2 either way",
})
_PATH = ("which query path answers (the cached float fast path, the scalar path, numpy, "
         "the compiled kernel): every path gives the same bits and the same errors (each is "
         "held against the independent interpolator in tests/test_mut_qkmap.py), so "
         "sending a query to another path changes no result, only its speed")
_UNUSED_CHECK = ("_twist_kernel calls _cell only to raise the numpy path's error: a query "
                 "for which this condition becomes true but _cell finds on the grid (or "
                 "'clip') is returned from, and the kernel's result is the same")
EQUIVALENT_LINES.update({
    **{("kinematic/qkmap.py", line): _PATH for line in (
        'if type(v1) is float and type(v2) is float and bounds == "error":',
        "fast = self._fast", "out = fast(v1, v2)",
        "elif fast is False and self._make_fast() is not None:", "out = self._fast(v1, v2)",
        "if type(v1) in (float, int) and type(v2) in (float, int) \\",
        "and abs(v1) <= MAX_SPEED and abs(v2) <= MAX_SPEED:    # False for NaN",
        'if bounds in ("error", "clip"):',
        'if choose_backend("auto", v1.size, "queries") == "numba":')},
    ("kinematic/qkmap.py", "if not (math.isfinite(qmin) and math.isfinite(qmax)) or ("):
        _UNREACHABLE_NAN,
    ("kinematic/qkmap.py", 'bounds == "error" and (qmin < lo - tol or qmax > hi + tol)):'):
        _UNUSED_CHECK,
    ("kinematic/qkmap.py", "k = int(np.flatnonzero(np.isnan(out[0]))[0])"):
        "the kernel sets all three quantities NaN at the same queries: the first NaN of "
        "V_S is the first of V_F",
    ("kinematic/qkmap.py", 'raise InputError(name, "must be finite")'):
        "unreachable: check_speeds (called first) refuses NaN and inf with its own message",
    ("kinematic/qkmap.py", "owned = _OWNED.get()        # build's own arrays: read-only, "
     "not copied"): "only whether build's own arrays are copied (a copy of the same values)",
    ("kinematic/qkmap.py", "token = _OWNED.set(True)        # st's arrays are the map's "
     "alone"): "only whether build's own arrays are copied (a copy of the same values)",
    ("kinematic/qkmap.py", "every = bool(conv.all())"):
        "a shortcut: with every False the finiteness check runs on x[conv], which is x "
        "when every point converged",
    ("kinematic/qkmap.py", "if not np.isfinite(x if every else x[conv]).all():"):
        "a shortcut: x[conv] is x when every point converged",
    ("kinematic/qkmap.py", "i = np.clip(np.floor(pos).astype(int), 0, n - 2)"):
        ("the query is clipped to [lo, hi] first, so pos >= 0 (the lower bound is idle), "
         "and at pos = n - 1 an index n - 1 with fraction 0 (no upper bound) picks the "
         "same node as n - 2 with fraction 1"),
    ("kinematic/qkmap.py", "i = min(max(math.floor(pos), 0), n - 2)"):
        ("at pos = n - 1 an index n - 1 with fraction 0 picks the same node as n - 2 with "
         "fraction 1 (the neighbour index is held at n - 1)"),
    ("kinematic/qkmap.py", "q = lo if q < lo else (hi if q > hi else q)"):
        "at q == lo (or hi) both branches give lo (hi)",
    ("kinematic/qkmap.py", "if n1 < 2 or n2 < 2:"):
        ("for a one-point axis the fast path's index is -1 and its neighbour 0: Python's "
         "negative indexing lands on the same node with weights 0 and 1 (the same value), "
         "and a two-point axis without a fast path falls back to the scalar path"),
    ("kinematic/qkmap.py", "bad = None if cell_ok.all() else set(np.flatnonzero("
     "~cell_ok.ravel()).tolist())"):
        "with every cell converged, the hole-aware fast path with an empty set of bad cells "
        "gives what fast_all gives",
    ("kinematic/qkmap.py", 'return (float("nan"),) * 3'): None,
    ("kinematic/qkmap.py", 'out[name] = float(d[ok].max()) if ok.any() else float("nan")'):
        None,
    ("kinematic/qkmap.py", 'unit = QUANTITIES[quantity][0] if quantity in QUANTITIES '
     'else ""'): "unreachable: table() refuses a quantity that is not in QUANTITIES",
    ("kinematic/qkmap.py", "if st.stable is None:      # every state of a map carries its "
     "local stability"): None,
    ("kinematic/qkmap.py", "return float((a[-1] - a[0]) / (a.size - 1)) if a.size > 1 "
     "else 1.0"): None,
    ("kinematic/qkmap.py", "j1 = np.minimum(j + 1, self.v2.size - 1)"): None,
    ("kinematic/qkmap.py", "k = np.argwhere(bad)[0] if bad.ndim else ()"):
        "for a 0-d query np.argwhere gives one empty index, the same () as the else",
})
EQUIVALENT.update({
    **{("kinematic/qkmap.py", "return float((a[-1] - a[0]) / (a.size - 1)) if a.size > 1 "
        "else 1.0", m): ("the step of a one-point axis is never used: every path returns "
                         "its single node before dividing by the step")
       for m in ("return float((a[-1] - a[0]) / (a.size - 1)) if (a.size > 1) or True "
                 "else 1.0",
                 "return float((a[-1] - a[0]) / (a.size - 1)) if a.size >= 1 else 1.0",
                 "return float((a[-1] - a[0]) / (a.size - 1)) if a.size > 1 else 2.0")},
    ("kinematic/qkmap.py", "j1 = np.minimum(j + 1, self.v2.size - 1)",
     "j1 = np.minimum(j + 1, self.v2.size + 1)"):
        "j is at most n2 - 2 (_cell), so j + 1 is below either bound",
    **{("kinematic/qkmap.py", "bad = q[(q < lo - tol) | (q > hi + tol)].ravel()[0]", m):
       "differs only for a query exactly at the tolerance's bound (measure zero)"
       for m in ("bad = q[(q <= lo - tol) | (q > hi + tol)].ravel()[0]",
                 "bad = q[(q < lo - tol) | (q >= hi + tol)].ravel()[0]")},
    ("kinematic/qkmap.py", "arr = (np.asarray if owned else np.array)(getattr(self, name), "
     "dtype=kind)", "arr = (np.asarray if (owned) and False else np.array)(getattr(self, "
     "name), dtype=kind)"): "only whether build's own arrays are copied (a copy of the same "
                            "values)",
    ("kinematic/qkmap.py", 'def build(cls, robot="utar", v1=None, v2=None, *, method: str = '
     '"solve",', 'def build(cls, robot="UTAR", v1=None, v2=None, *, method: str = "solve",'):
        "preset names are read without regard to case: 'UTAR' is the preset 'utar'",
    ("kinematic/qkmap.py", "st = attach_stability(rob.chassis(), st, repair=False)",
     "st = attach_stability(rob.chassis(), st, repair=True)"):
        GAP + " only for maps by simulation, whose states the tests find stable: nothing "
        "to repair",
})
EQUIVALENT_LINES = {k: v for k, v in EQUIVALENT_LINES.items() if v}
EQUIVALENT.update({
    ("kinematic/qkmap.py", 'return (float("nan"),) * 3', 'return (float("NAN"),) * 3'):
        'float() reads "NAN" as "nan": the same NaN',
    ("kinematic/qkmap.py", 'out[name] = float(d[ok].max()) if ok.any() else float("nan")',
     'out[name] = float(d[ok].max()) if ok.any() else float("NAN")'):
        'float() reads "NAN" as "nan": the same NaN',
    ("kinematic/qkmap.py", "if st.stable is None:      # every state of a map carries its "
     "local stability", "if st.stable is not None:      # every state of a map carries its "
     "local stability"): "attach_stability recomputes the stability the solver attached: "
                         "the same flags",
})
EQUIVALENT.update({
    ("calibration/fits.py", "DeprecationWarning, stacklevel=3)",
     "DeprecationWarning, stacklevel=4)"):
        GAP + " the warning's frame: test_info_view_keys_warnings_and_defaults checks that "
        "it is the caller's (tests/test_mut_fits.py) in a plain run, but under mutmut its "
        "trampoline adds a frame, so there the test checks only that it is not fits.py's",
})
EQUIVALENT.update({
    ("kinematic/inverse.py", "f3 = m.twist(-s, s, strict=False)[2]",
     "f3 = m.twist(-s, s, strict=None)[2]"):
        "SteadyStateMap.twist (and its scalar fast path) tests `if strict:`; None and False "
        "are both false",
    ("kinematic/inverse.py", "good = np.abs(det) > 1e-300", "good = np.abs(det) >= 1e-300"):
        "differs only for a determinant of exactly 1e-300 (measure zero)",
})
_NOT_RERUN = (GAP + " in this record only: spin_multiplier changed since the full run "
              "(its solve moved into _spin_chi), so --survivors kept the full run's verdict; "
              "applied by hand to the current code, each makes "
              "test_request_messages_exactly fail (the next full run counts it)")
EQUIVALENT.update({
    **{("kinematic/inverse.py", 'spin_speed = check_finite("spin_speed", spin_speed, '
        'positive=True)', m): _NOT_RERUN
       for m in ('spin_speed = check_finite(None, spin_speed, positive=True)',
                 'spin_speed = check_finite("spin_speed", spin_speed, positive=None)',
                 'spin_speed = check_finite("spin_speed", spin_speed, )',
                 'spin_speed = check_finite("XXspin_speedXX", spin_speed, positive=True)',
                 'spin_speed = check_finite("SPIN_SPEED", spin_speed, positive=True)',
                 'spin_speed = check_finite("spin_speed", spin_speed, positive=False)')},
    ("kinematic/inverse.py", "track = 2.0 * np.abs(chassis.y).mean(-1)",
     "track = 2.0 * np.abs(chassis.y).mean(None)"):
        GAP + " in _starts: one track over all the robots of a fleet instead of one per "
        "robot in the equivalent-drive start; the tests' fleets still reach their roots "
        "from it (not examined further this session: a fleet of two tracks and its "
        "iteration counts would tell)",
})
_PRED = "pred = model_twist(model, params, w.v_left, w.v_right, robot) if prediction is None \\"
_RESULT_TAIL = "message=message or fit.message, info=inf, robot=robot, at_bound=held)"
EQUIVALENT.update({
    # fit_result's robot and prediction are passed only by calibration/dynamic.py
    **{("calibration/fits.py", _PRED, _PRED.replace(a, b, 1)): _VIA_DYNAMIC
       for a, b in (("if prediction is None", "if (prediction is None) or True"),
                    ("w.v_right, robot)", "w.v_right, None)"),
                    ("w.v_right, robot)", "w.v_right, )"))},
    **{("calibration/fits.py", _RESULT_TAIL, _RESULT_TAIL.replace(a, b, 1)): _VIA_DYNAMIC
       for a, b in (("robot=robot, ", "robot=None, "), ("robot=robot, ", ""))},
})
_FAST_INSIDE = "and lo1 <= v1 <= hi1 and lo2 <= v2 <= hi2:          # False for NaN"
_AXIS_RULE = "if np.max(np.abs(d - d.mean())) > 1e-6 * max(abs(d.mean()), 1e-300) + 1e-12:"
EQUIVALENT.update({
    **{("kinematic/qkmap.py", _FAST_INSIDE, _FAST_INSIDE.replace(a, b, 1)): _FALLBACK
       for a, b in (("lo1 <= v1", "lo1 < v1"), ("v1 <= hi1", "v1 < hi1"),
                    ("lo2 <= v2", "lo2 < v2"), ("v2 <= hi2", "v2 < hi2"))},
    ("kinematic/qkmap.py", 'object.__setattr__(self, "_fast", fast)',
     'object.__setattr__(self, "_fast", None)'):
        "the flag only tells twist whether to build the fast path (`is False`): None and "
        "the function both say no, and the function is reached as the instance's twist",
    ("kinematic/qkmap.py", _AXIS_RULE, _AXIS_RULE.replace(") > 1e-6", ") >= 1e-6")):
        "differs only for an axis whose unevenness equals the bound exactly (measure zero)",
    ("kinematic/qkmap.py", "st = attach_stability(rob.chassis(), st, repair=False)",
     "st = attach_stability(rob.chassis(), st, repair=None)"):
        "attach_stability tests `if repair and ...`: None and False are both false",
})
_FAST_GUARD = "if not (lo1 <= v1 <= hi1 and lo2 <= v2 <= hi2):     # False for NaN"
EQUIVALENT.update({
    ("kinematic/qkmap.py", _FAST_GUARD, _FAST_GUARD.replace(a, b, 1)): _FALLBACK
    for a, b in (("lo1 <= v1", "lo1 < v1"), ("v1 <= hi1", "v1 < hi1"),
                 ("lo2 <= v2", "lo2 < v2"), ("v2 <= hi2", "v2 < hi2"))})


def _why(module: str, diff: str) -> str | None:
    key = _key(module, diff)
    return EQUIVALENT.get(key) or EQUIVALENT_LINES.get((module, key[1]))


def _key(module: str, diff: str) -> tuple[str, str, str]:
    minus = " / ".join(ln[1:].strip() for ln in diff.splitlines()
                       if ln.startswith("-"))
    plus = " / ".join(ln[1:].strip() for ln in diff.splitlines()
                      if ln.startswith("+"))
    return module, minus, plus


def run_module(module: str, *, jobs: int, names: list[str] | None = None,
               known: dict[str, str] | None = None, recheck: float | None = None,
               verify: dict[str, str] | None = None) -> dict:
    """Mutate one module; returns {'module', 'counts', 'survivors': [(name, diff, why)]}."""
    tests = MODULES[module]
    commit, source = _commit(), _source_hash(module)     # of the checkout copied below
    with tempfile.TemporaryDirectory(prefix="skidsteer-mutation-") as tmp:
        work = Path(tmp)
        _copy_checkout(work)
        (work / "setup.cfg").write_text(_config(module, tests))
        if names is None:
            _mutmut(work, "run", "--max-children", str(jobs))
        else:
            # mutmut makes every mutant first; run only the named ones
            _mutmut(work, "run", "--max-children", str(jobs), *names)
        codes = _results(work, module)
        if names is not None:
            codes = {k: v for k, v in codes.items()
                     if any(fnmatch.fnmatch(k, n) for n in names)}
        mismatched = []
        for name, old_diff in (verify or {}).items():
            # a mutant of a function changed since: the same mutant only if the same diff
            if name in codes and _diff(work, name) != old_diff:
                codes.pop(name)
                mismatched.append(name)
        # a second look, with every test of the selection, at the mutants mutmut did not
        # count as killed: see _recheck
        statuses = {name: _status(code) for name, code in codes.items()}
        again = [n for n, st in statuses.items() if st == "survived"
                 or st.startswith("suspicious") or st == "interrupted"]
        if again:
            budget = RECHECK_BUDGET.get(module, RECHECK_DEFAULT) if recheck is None \
                else recheck
            statuses.update(_recheck(work, tests, again, budget))
        counts: dict[str, int] = {}
        survivors = []
        for name in sorted(codes, key=_order):
            st = statuses[name]
            counts[st] = counts.get(st, 0) + 1
            if st in ("survived", "no tests") or st.startswith("suspicious"):
                diff = (known or {}).get(name) or _diff(work, name)
                why = _why(module, diff)
                survivors.append((name, st, diff, why))
    return {"module": module, "tests": tests, "counts": counts, "survivors": survivors,
            "commit": commit, "source": source, "mismatched": mismatched}


def _source_hash(module: str) -> str:
    """sha1 of the module's text: mutmut's mutant names are only stable while it holds."""
    import hashlib

    return hashlib.sha1((ROOT / "src" / "skidsteer" / module).read_bytes()).hexdigest()


def _function_sources(text: str) -> dict[str, str]:
    """mutmut's name of each top-level function and method (``x_name``,
    ``xǁClassǁname``) -> its source text."""
    import ast

    out = {}
    for node in ast.parse(text).body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            out[f"x_{node.name}"] = ast.get_source_segment(text, node)
        elif isinstance(node, ast.ClassDef):
            for sub in node.body:
                if isinstance(sub, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    out[f"x\u01c1{node.name}\u01c1{sub.name}"] = ast.get_source_segment(text,
                                                                                   sub)
    return out


def rerun_survivors(module: str, path: Path, *, jobs: int) -> dict:
    """Run again only the survivors of the last full run of ``module`` (after adding
    tests); the killed stay killed (tests were only added). mutmut numbers the mutants of
    each function on its own, so a survivor is re-run when its function's text is the
    same as in the commit of the full run; a survivor of a function changed since keeps
    its verdict (and a new function's mutants are not counted: run the module again)."""
    store = path.with_suffix(".json")
    old = json.loads(store.read_text()).get(module) if store.exists() else None
    if not old:
        raise SystemExit(f"{module}: no full run to re-run; run "
                         f"`python tools/mutation.py {module}`")
    rel = f"src/skidsteer/{module}"
    base = str(old.get("commit", "")).split(",")[0].rstrip("+")
    then = subprocess.run(["git", "show", f"{base}:{rel}"], cwd=ROOT, capture_output=True,
                          text=True)
    if then.returncode != 0:
        raise SystemExit(f"{module}: the full run's commit {base!r} is not in this repository")
    before, now_src = _function_sources(then.stdout), _function_sources(
        (ROOT / rel).read_text())

    def same(name: str) -> bool:
        fn = re.sub(r"__mutmut_\d+$", "", name.split(".")[-1])
        return fn in before and before.get(fn) == now_src.get(fn)

    # survivors of changed functions are run too, and kept only if their diff is the
    # full run's (mutmut numbers by position: an edit elsewhere in the function renumbers)
    names = [s[0] for s in old["survivors"]]
    verify = {s[0]: s[2] for s in old["survivors"] if not same(s[0])}
    # the diffs are known from the full run; the recheck there already had its turn
    r = run_module(module, jobs=jobs, names=names, recheck=45.0, verify=verify,
                   known={s[0]: s[2] for s in old["survivors"]}) if names else {
        "counts": {}, "survivors": [], "mismatched": []}
    bad = set(r["mismatched"])
    kept = [tuple(s) for s in old["survivors"] if s[0] in bad]
    counts = dict(old["counts"])
    for s in old["survivors"]:
        if s[0] not in bad:
            counts[s[1]] -= 1
    for st, n in r["counts"].items():
        counts[st] = counts.get(st, 0) + n
    counts = {k: v for k, v in counts.items() if v}
    now = _commit()
    return {**old, "tests": MODULES[module], "counts": counts, "survivors": sorted(
        [*r["survivors"], *kept], key=lambda s: _order(s[0])),
        "commit": f"{old.get('commit', '?')}, survivors {now}"}


#: pytest arguments of a recheck run (as mutmut's, see _config)
_PYTEST_ARGS = ["-o", "addopts=", "-p", "no:cacheprovider", "-p", "no:xdist", "-q", "-x"]


def _recheck(work: Path, tests: list[str], names: list[str],
             budget: float = 1200.0) -> dict[str, str]:
    """Run each named mutant against the whole test selection, in a fresh process.

    mutmut runs a mutant only with the tests that called its function during its stats
    run, and it records a call for the test that was running. A module-scoped fixture (a
    map, a fit built once) or a cache (``SteadyStateMap``'s fast path, built on first use)
    is built during the first test that needs it, so a mutant of the code that builds it
    is run with that one test only, although every test of the module uses what it builds:
    such mutants survive mutmut's run and are killed here. A worker ended by a signal
    (``interrupted``) gets its verdict here too. The time limit is ten times the clean
    run's (at least 60 s); a mutant that exceeds it hangs the tests: ``timeout`` (killed).
    After ``budget`` seconds the rest keep mutmut's verdict.
    """
    mutants = work / "mutants"

    def run(name: str, limit: float | None):
        env = dict(_env(), MUTANT_UNDER_TEST=name)
        return subprocess.run([sys.executable, "-m", "pytest", *_PYTEST_ARGS, *tests],
                              cwd=mutants, env=env, capture_output=True, text=True,
                              timeout=limit)

    import time

    t0 = time.monotonic()
    clean = run("", None)
    if clean.returncode != 0:
        sys.stderr.write(clean.stdout[-3000:])
        raise SystemExit("the clean recheck run failed")
    limit = max(60.0, 10 * (time.monotonic() - t0))
    out: dict[str, str] = {}
    for name in names:
        try:
            code = run(name, limit).returncode
        except subprocess.TimeoutExpired:
            out[name] = "timeout"
            continue
        # the clean run passed: any failure (a test, an import, a collection) is the
        # mutant's doing
        out[name] = "survived" if code == 0 else "killed"
        if time.monotonic() - t0 > budget:
            break
    return out


def _commit() -> str:
    """The checkout's commit (short), with ``+`` if the work tree had changes."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                              capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=ROOT, capture_output=True, text=True).stdout.strip()
    except OSError:
        return "?"
    return head + ("+" if dirty else "")


def _order(name: str):
    m = re.match(r"(.*)__mutmut_(\d+)$", name)
    return (m.group(1), int(m.group(2))) if m else (name, 0)


def killed(r: dict) -> int:
    return r["counts"].get("killed", 0) + r["counts"].get("timeout", 0)


def total(r: dict) -> int:
    return sum(r["counts"].values())


def write_doc(results: list[dict], path: Path) -> None:
    out = ["# Mutation testing", "",
           "Generated by `python tools/mutation.py` (mutmut; issue 24). Each core module is "
           "mutated on its own and only the test files that cover it are run. A mutant is "
           "*killed* when some test fails (or hangs: timeout); a *survivor* is listed below "
           "with why no test can tell it from the original. The score is killed / total: an "
           "equivalent survivor still counts against it. `commit` is the checkout the run "
           "used (`+`: with uncommitted changes; `?`: not recorded).", "",
           "A survivor is either *equivalent* (its explanation says why no test can tell it) "
           "or a *known gap* (explained as `Not killed:`, with the test it would need), or "
           "unexplained.", "",
           "| module | tests run | killed | total | score | equivalent | known gaps "
           "| unexplained | commit |",
           "|---|---|---:|---:|---:|---:|---:|---:|---|"]
    for r in results:
        if not r.get("counts"):
            continue
        n_gap = sum(1 for s in r["survivors"] if s[3] and s[3].startswith(GAP))
        n_eq = sum(1 for s in r["survivors"] if s[3] and not s[3].startswith(GAP))
        n_bad = sum(1 for s in r["survivors"] if not s[3])
        score = killed(r) / total(r) if total(r) else float("nan")
        shown = " ".join(repr(t) if " " in t else t for t in r["tests"]).replace("tests/", "")
        out.append(f"| `{r['module']}` | `{shown}`"
                   f" | {killed(r)} | {total(r)} | {score:.1%} | {n_eq} | {n_gap} | {n_bad} "
                   f"| {r.get('commit', '?')} |")
    for r in results:
        out += ["", f"## `{r['module']}`", ""]
        if r["module"] in NOTES:
            out += [NOTES[r["module"]], ""]
        if not r["survivors"]:
            out.append("No survivors.")
            continue
        for name, st, diff, why in r["survivors"]:
            out += [f"### `{name.split('.')[-1]}` ({st})", "", "```diff", diff, "```", "",
                    f"Why: {why}" if why else "Why: NOT EXPLAINED (a missing test?)", ""]
    path.write_text("\n".join(out).rstrip() + "\n")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("modules", nargs="*", help="modules under src/skidsteer (default: all)")
    ap.add_argument("--jobs", type=int, default=1, help="mutmut --max-children (default 1)")
    ap.add_argument("--ci", action="store_true", help="run the CI sample (CI_SAMPLE)")
    ap.add_argument("--only", action="append", default=[],
                    help="run only the mutants matching this fnmatch pattern (repeatable)")
    ap.add_argument("--survivors", action="store_true",
                    help="run only the survivors of the last full run (after adding tests)")
    ap.add_argument("--doc", default=str(ROOT / "doc" / "mutation.md"))
    args = ap.parse_args(argv)
    unknown = [m for m in args.modules if m not in MODULES]
    if unknown:
        ap.error(f"unknown module {unknown[0]!r}; known: {', '.join(MODULES)}")
    if args.ci or args.only:
        samples = CI_SAMPLE if args.ci else [((args.modules or [None])[0], args.only)]
        if samples[0][0] is None:
            ap.error("--only needs a module")
        failed = False
        for module, names in samples:
            r = run_module(module, jobs=args.jobs, names=names)
            bad = [s for s in r["survivors"] if not s[3]]
            print(f"{module}: {killed(r)} of {total(r)} selected mutants killed; "
                  f"{len(r['survivors']) - len(bad)} equivalent, {len(bad)} unexplained")
            for name, st, diff, _ in bad:
                print(f"{name} ({st}):\n{diff}")
            failed |= bool(bad)
        return 1 if failed else 0
    results = []
    for module in args.modules or list(MODULES):
        if args.survivors:
            r = rerun_survivors(module, Path(args.doc), jobs=args.jobs)
        else:
            r = run_module(module, jobs=args.jobs)
        print(f"{module}: {killed(r)} of {total(r)} killed, "
              f"{len(r['survivors'])} survivors", flush=True)
        results.append(r)
        _merge_into_doc(Path(args.doc), results)
    return 0


def _merge_into_doc(path: Path, results: list[dict]) -> None:
    """Write the doc from these results and the modules a previous run left in
    ``doc/mutation.json`` (so modules can be run one at a time)."""
    store = path.with_suffix(".json")
    old = json.loads(store.read_text()) if store.exists() else {}
    for r in results:
        old[r["module"]] = {**r, "survivors": [list(s) for s in r["survivors"]]}
    store.write_text(json.dumps(old, indent=1) + "\n")
    ordered = [old[m] for m in MODULES if m in old]
    for r in ordered:       # re-apply the explanations (they may have been added since)
        r["survivors"] = [(n, st, d, _why(r["module"], d))
                          for n, st, d, _ in r["survivors"]]
    write_doc(ordered, path)


if __name__ == "__main__":
    sys.exit(main())
