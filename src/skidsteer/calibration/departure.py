"""Do new data still follow a fit, within its uncertainty? Each twist channel judged.

:func:`judge_departure` (called by ``skidsteer predict``) compares a fit JSON with new
windows three ways:

1. **parameters**: the equivalent drive refitted on the new windows (``b_eq`` from the yaw
   rate, eq. 3.2; ``forward_gain`` from ``v_x``, eq. 1.1) against the fit's values, with
   ``z = (new - old) / sqrt(sigma_old^2 + sigma_new^2)``; a change beyond
   :data:`Z_MOVED` sigma *and* :data:`REL_MOVED` (5 %) says that quantity moved (the ice
   case: ``forward_gain`` 0.56 against 1.02, ``chi`` 2.14 against 1.55);
2. **v_y**: the robust 1-sigma (1.4826 MAD) of the new ``v_y`` residual against the fit's
   residual 1-sigma (its twist covariance, robust too): beyond :data:`VY_RATIO` times, the
   robot side-slips as it did not;
3. **coverage**: the fraction of new windows within the fit's 1-sigma twist covariance per
   channel (:func:`skidsteer.calibration.covariance.coverage`; 68 % expected).

One warning line per quantity that moved, naming it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.kinds import ModelKind
from .covariance import TwistCovariance, coverage
from .fits import fit_equivalent, model_twist
from .gyroinfo import GainSource
from .windows import SteadyWindows

__all__ = ["Departure", "judge_departure", "Z_MOVED", "REL_MOVED", "VY_RATIO"]

#: z beyond which a parameter of the new data differs from the fit's.
Z_MOVED = 3.0
#: Relative change below which a difference is not called a departure (even if significant).
REL_MOVED = 0.05
#: New v_y RMS over the fit's v_y 1-sigma beyond which v_y departs.
VY_RATIO = 2.0


@dataclass(frozen=True)
class Departure:
    """Outcome of :func:`judge_departure`.

    Attributes
    ----------
    changes : dict quantity -> {old, old_sigma, new, new_sigma, z, relative, moved}
    coverage : dict channel -> fraction within 1 sigma (and ``n``), or None (no covariance)
    warnings : list of str, one per quantity that moved
    """

    changes: dict
    coverage: dict | None
    warnings: list

    def to_dict(self) -> dict:
        from .internal import clean_json

        return clean_json({"changes": self.changes, "coverage": self.coverage,
                       "warnings": self.warnings})

    def text(self) -> str:
        lines = ["departure from the fit (new data refitted; z = difference / combined sigma):"]
        for q, c in self.changes.items():
            if "new" in c:
                lines.append(f"  {q:<14} fit {c['old']:.4g} +- {c['old_sigma']:.2g}, data "
                             f"{c['new']:.4g} +- {c['new_sigma']:.2g}: z {c['z']:+.1f} "
                             f"({100 * c['relative']:+.1f} %)"
                             + ("  MOVED" if c["moved"] else ""))
            else:
                lines.append(f"  {q:<14} residual 1-sigma {c['rms']:.3g} m/s against the fit's "
                             f"1-sigma {c['fit_sigma']:.3g} m/s" + ("  MOVED" if c["moved"]
                                                                    else ""))
        if self.coverage is not None:
            cv = self.coverage

            def pc(x):
                return "n/a" if x is None or not math.isfinite(x) else f"{100 * x:.0f} %"

            lines.append(f"  1-sigma coverage of the fit's twist covariance on these data: "
                         f"v_x {pc(cv['v_x'])}, v_y {pc(cv['v_y'])}, yaw rate "
                         f"{pc(cv['yaw_rate'])} (68 % expected; {cv['n']} windows)")
        return "\n".join(lines)


def _z(old, so, new, sn):
    se = math.hypot(so or 0.0, sn or 0.0)
    return (new - old) / se if se > 0 else (math.inf if new != old else 0.0)


def judge_departure(fit: dict, head: dict, windows: SteadyWindows) -> Departure:
    """Judge new ``windows`` against a fit (module docstring).

    Parameters
    ----------
    fit : the fit's dict (``model``, ``parameters``, ``uncertainty``) of a fit JSON
    head : the document's shared keys (``track``, ``twist_covariance``, ``gyro``)
    windows : SteadyWindows (m/s, rad/s), the new data
    """
    w = windows.moving()
    changes: dict = {}
    warnings: list = []
    params = fit.get("parameters", {})
    unc = fit.get("uncertainty", {}) or {}
    has_vx = w.gyro is None or w.gyro.twist_measured
    old_gyro = head.get("gyro")             # the fit JSON's record (GyroInfo.to_dict)
    old_vx = not old_gyro or old_gyro.get("forward_gain") == GainSource.POSE
    if fit.get("model") == ModelKind.EQUIVALENT and len(w) >= 2 and \
            np.max(np.abs(w.v_right - w.v_left)) >= 1e-3:
        new = fit_equivalent(w)
        what = {"b_eq": "yaw rate (b_eq, chi)", "forward_gain": "v_x (forward gain)"}
        for q in ("b_eq", "forward_gain"):
            if q == "forward_gain" and not (has_vx and old_vx):
                continue
            if q not in params or params[q] is None:
                continue
            old, so = float(params[q]), unc.get(q)
            nv, sn = new.parameters[q], new.uncertainty.get(q)
            z = _z(old, so, nv, sn)
            rel = nv / old - 1 if old else math.inf
            moved = abs(z) > Z_MOVED and abs(rel) > REL_MOVED
            changes[q] = {"old": old, "old_sigma": so, "new": nv, "new_sigma": sn, "z": z,
                          "relative": rel, "moved": moved}
            if moved:
                warnings.append(f"the data depart from the fit beyond its uncertainty: "
                                f"{what[q]} moved, {q} {nv:.4g} against the fit's {old:.4g} "
                                f"({100 * rel:+.0f} %, {z:+.1f} sigma)")
    cov = None
    if isinstance(head.get("twist_covariance"), dict):
        cov = TwistCovariance.from_dict(head["twist_covariance"])
    if has_vx and cov is not None and np.isfinite(cov.overall[1]) and cov.overall[1] > 0 \
            and len(w):
        pred = model_twist(fit["model"], params, w.v_left, w.v_right, None) \
            if fit.get("model") != ModelKind.DYNAMIC else None
        if pred is not None:
            # robust (1.4826 MAD), like the covariance it is compared with
            rms = float(1.4826 * np.median(np.abs(w.v_y - pred.v_y)))
            moved = rms > VY_RATIO * cov.overall[1]
            changes["v_y"] = {"rms": rms, "fit_sigma": float(cov.overall[1]), "moved": moved}
            if moved:
                warnings.append(f"the data depart from the fit beyond its uncertainty: v_y "
                                f"moved (side slip 1-sigma {rms:.3g} m/s against the fit's "
                                f"1-sigma {cov.overall[1]:.3g} m/s)")
    cvg = None
    if cov is not None and fit.get("model") != ModelKind.DYNAMIC and len(w):
        cvg = coverage(w, lambda vl, vr: model_twist(fit["model"], params, vl, vr, None), cov)
        if not has_vx:
            cvg["v_x"] = cvg["v_y"] = math.nan
    return Departure(changes, cvg, warnings)
