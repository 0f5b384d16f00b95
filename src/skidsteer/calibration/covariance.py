"""An honest twist covariance from a fit's residuals, for odometry and state estimation.

:func:`twist_covariance` takes the residuals ``measured - fitted`` of ``v_x``, ``v_y`` (m/s)
and the yaw rate (rad/s) of a fit on its windows and gives their 1-sigma per bin of
curvature ratio (:func:`~skidsteer.calibration.adequacy.curvature_ratio`, edges
:data:`~skidsteer.calibration.adequacy.K_EDGES`) and of speed (below/above the median of
the faster side), as a :class:`TwistCovariance`. Each sigma is robust: ``1.4826 MAD`` of the
bin's residuals about zero, so that a few localisation jumps do not inflate it and about 68 %
of new windows fall within it when the residuals are near Gaussian (tests/
test_covariance.py measures 60-75 % on held-out halves of the DRIVE sets).

Exports:

- ``diff_drive_controller``'s ``twist_covariance_diagonal`` (``[vx, vy, vz, wx, wy, wz]``,
  m^2/s^2 and rad^2/s^2: the overall variance of each channel, since the controller has
  one constant; unobserved axes, and channels the log did not measure, 1e6) and
  ``pose_covariance_diagonal`` (``[x, y, z, roll, pitch, yaw]``: the twist variance
  accumulated over 1 s, m^2 and rad^2, unobserved axes 1e6) via
  :meth:`TwistCovariance.ros2_diagonals`
  (:func:`skidsteer.export.ros2.ros2_control_params` writes them when the fit has one);
- a ``robot_localization`` EKF snippet that fuses the odometry twist (``vx, vy, vyaw``) and
  the gyro (:func:`robot_localization_yaml`).

:func:`coverage` gives the fraction of (new) windows within 1 sigma per channel: what
``skidsteer predict`` reports.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.errors import InputError
from .adequacy import K_EDGES, curvature_ratio
from .windows import SteadyWindows

__all__ = ["TwistCovariance", "twist_covariance", "coverage", "robot_localization_yaml",
           "UNOBSERVED_VARIANCE", "MIN_BIN_COV"]

CHANNELS = ("v_x", "v_y", "yaw_rate")
#: Variance written for axes a planar odometry does not observe (z, roll, pitch).
UNOBSERVED_VARIANCE = 1e6
#: Fewest windows of a bin whose sigma is used (smaller bins use the overall sigma).
MIN_BIN_COV = 8


def _robust_sigma(r: np.ndarray) -> float:
    # 1.4826 MAD about zero: residuals of a fit are centred by construction
    return float(1.4826 * np.median(np.abs(r))) if r.size and np.all(np.isfinite(r)) \
        else math.nan


@dataclass(frozen=True)
class TwistCovariance:
    """Residual 1-sigma of the body twist per manoeuvre bin.

    Attributes
    ----------
    k_edges : tuple, curvature-ratio bin edges (dimensionless)
    speed_edges : tuple, m/s, edges of the faster side's speed
    sigma : array (K, S, 3): 1-sigma of ``v_x``, ``v_y`` (m/s), yaw rate (rad/s) per bin
        (the overall sigma where a bin has fewer than :data:`MIN_BIN_COV` windows)
    count : array (K, S), windows per bin
    overall : array (3,), the overall 1-sigma (m/s, m/s, rad/s)
    model : str, the fit the residuals are of
    """

    k_edges: tuple
    speed_edges: tuple
    sigma: np.ndarray
    count: np.ndarray
    overall: np.ndarray
    model: str = "equivalent"

    def sigma_at(self, v_left, v_right) -> np.ndarray:
        """1-sigma (N, 3) of ``v_x``, ``v_y`` (m/s), yaw rate (rad/s) at side speeds (m/s)."""
        vl, vr = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (v_left, v_right))
        w = SteadyWindows(vl, vr, 0 * vl, 0 * vl, 0 * vl)
        i = np.clip(np.searchsorted(self.k_edges, curvature_ratio(w), side="right") - 1, 0,
                    len(self.k_edges) - 2)
        sp = np.maximum(np.abs(vl), np.abs(vr))
        j = np.clip(np.searchsorted(self.speed_edges, sp, side="right") - 1, 0,
                    len(self.speed_edges) - 2)
        return self.sigma[i, j]

    def ros2_diagonals(self) -> dict[str, list[float]]:
        """``twist_covariance_diagonal`` and ``pose_covariance_diagonal`` for
        ``diff_drive_controller`` (module docstring; SI units squared)."""
        u = UNOBSERVED_VARIANCE
        top = np.array([self.overall[c] ** 2 if np.isfinite(self.overall[c]) else u
                        for c in range(3)])
        twist = [float(top[0]), float(top[1]), u, u, u, float(top[2])]
        pose = [float(top[0]), float(top[1]), u, u, u, float(top[2])]   # x 1 s^2
        return {"twist_covariance_diagonal": twist, "pose_covariance_diagonal": pose}

    def to_dict(self) -> dict:
        return {"model": self.model, "k_edges": [None if math.isinf(x) else x
                                                 for x in self.k_edges],
                "speed_edges": [None if math.isinf(x) else x for x in self.speed_edges],
                "sigma": self.sigma.tolist(), "count": self.count.tolist(),
                "overall": self.overall.tolist(), "channels": list(CHANNELS),
                "units": ["m/s", "m/s", "rad/s"], **self.ros2_diagonals()}

    @classmethod
    def from_dict(cls, d: dict) -> "TwistCovariance":
        """Read :meth:`to_dict` back (a fit JSON's ``twist_covariance``)."""
        try:
            ke = tuple(math.inf if x is None else float(x) for x in d["k_edges"])
            se = tuple(math.inf if x is None else float(x) for x in d["speed_edges"])
            sig = np.array([[[math.nan if x is None else x for x in c] for c in r]
                            for r in d["sigma"]], dtype=float)
            cnt = np.asarray(d["count"], dtype=int)
            ov = np.asarray(d["overall"], dtype=float)
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError("twist_covariance", f"is not a twist covariance ({exc})") from None
        if sig.shape != (len(ke) - 1, len(se) - 1, 3) or np.any(np.isinf(sig)) \
                or np.any(sig < 0):
            raise InputError("twist_covariance", "sigma must be finite, >= 0 and of shape "
                             f"({len(ke) - 1}, {len(se) - 1}, 3)", list(sig.shape))
        return cls(ke, se, sig, cnt, ov, str(d.get("model", "equivalent")))

    def text(self) -> str:
        lines = ["twist covariance (1-sigma of the fit's residuals per bin: v_x, v_y m/s, "
                 "yaw rate rad/s)"]
        for i in range(len(self.k_edges) - 1):
            for j in range(len(self.speed_edges) - 1):
                s = self.sigma[i, j]
                lines.append(f"  curvature ratio {self.k_edges[i]:g}-{self.k_edges[i + 1]:g}, "
                             f"speed {self.speed_edges[j]:g}-{self.speed_edges[j + 1]:g} m/s "
                             f"({int(self.count[i, j])} windows): {s[0]:.3g}, {s[1]:.3g}, "
                             f"{s[2]:.3g}")
        d = self.ros2_diagonals()["twist_covariance_diagonal"]
        lines.append(f"  diff_drive_controller twist_covariance_diagonal: [{d[0]:.3g}, "
                     f"{d[1]:.3g}, 1e6, 1e6, 1e6, {d[5]:.3g}]")
        return "\n".join(lines)


def twist_covariance(windows: SteadyWindows, fit) -> TwistCovariance:
    """The residual covariance of ``fit`` (a FitResult) on its ``windows`` (module
    docstring). A channel the data do not have (a gyro log without pose has no ``v_x``,
    ``v_y``) gets sigma NaN -> reported, never exported as a number: see
    :meth:`TwistCovariance.ros2_diagonals`."""
    w = windows.moving()
    if len(w) < 4:
        raise InputError("windows", "need at least 4 moving windows for a covariance", len(w))
    pred = fit.predict(w.v_left, w.v_right)
    res = np.stack([getattr(w, c) - getattr(pred, c) for c in CHANNELS], axis=-1)
    if w.gyro is not None and not w.gyro.twist_measured:
        res[:, :2] = np.nan          # no measured v_x, v_y: unknown, not zero
    k = curvature_ratio(w)
    sp = np.maximum(np.abs(w.v_left), np.abs(w.v_right))
    s_edges = (0.0, float(np.median(sp)), math.inf)
    ke = K_EDGES
    overall = np.array([_robust_sigma(res[:, c]) for c in range(3)])
    sig = np.empty((len(ke) - 1, 2, 3))
    cnt = np.zeros((len(ke) - 1, 2), dtype=int)
    for i in range(len(ke) - 1):
        for j in range(2):
            m = (k >= ke[i]) & (k < ke[i + 1]) & (sp >= s_edges[j]) & (sp < s_edges[j + 1])
            cnt[i, j] = int(m.sum())
            sig[i, j] = ([_robust_sigma(res[m, c]) for c in range(3)]
                         if cnt[i, j] >= MIN_BIN_COV else overall)
    return TwistCovariance(tuple(ke), s_edges, sig, cnt, overall, fit.model)


def coverage(windows: SteadyWindows, predict, cov: TwistCovariance) -> dict[str, float]:
    """Fraction of the moving ``windows`` whose residual is within 1 sigma, per channel.

    Parameters
    ----------
    windows : SteadyWindows (m/s, rad/s), new data
    predict : callable ``(v_left, v_right) -> Prediction`` (a fit's ``predict``)
    cov : TwistCovariance of that fit

    Returns ``{"v_x": f, "v_y": f, "yaw_rate": f, "n": N}`` (f in 0..1; 0.68 expected).
    """
    w = windows.moving()
    pred = predict(w.v_left, w.v_right)
    s = cov.sigma_at(w.v_left, w.v_right)
    out = {}
    for c, name in enumerate(CHANNELS):
        r = np.abs(getattr(w, name) - getattr(pred, name))
        ok = np.isfinite(s[:, c])
        out[name] = float(np.mean(r[ok] <= s[ok, c])) if np.any(ok) else math.nan
    out["n"] = len(w)
    return out


def robot_localization_yaml(cov: TwistCovariance | None = None, *,
                            odom_topic: str = "/diff_drive_controller/odom",
                            imu_topic: str = "/imu/data", frequency: float = 30.0) -> str:
    """A ``robot_localization`` ``ekf_node`` snippet that fuses the wheel odometry's body
    twist (``vx``, ``vy``, ``vyaw``; the covariance comes in the Odometry messages from
    ``diff_drive_controller``'s ``twist_covariance_diagonal``) and the gyro's yaw rate
    (``imu0``, relative: the gyro bias is then the filter's). ``cov`` adds a comment with
    the variances. Text (YAML)."""
    lines = ["# robot_localization ekf_node: wheel odometry twist + gyro (skidsteer export)"]
    if cov is not None:
        d = cov.ros2_diagonals()["twist_covariance_diagonal"]
        lines.append(f"# odometry twist variances from the fit's residuals: vx {d[0]:.3g} "
                     f"m^2/s^2, vy {d[1]:.3g} m^2/s^2, vyaw {d[5]:.3g} rad^2/s^2 (set them as "
                     "twist_covariance_diagonal of diff_drive_controller)")
    lines += [
        "ekf_filter_node:",
        "  ros__parameters:",
        f"    frequency: {frequency:g}",
        "    two_d_mode: true",
        "    publish_tf: true",
        "    odom_frame: odom",
        "    base_link_frame: base_link",
        "    world_frame: odom",
        f"    odom0: {odom_topic}",
        "    # x, y, z, roll, pitch, yaw, vx, vy, vz, vroll, vpitch, vyaw, ax, ay, az",
        "    odom0_config: [false, false, false, false, false, false,",
        "                   true, true, false, false, false, true,",
        "                   false, false, false]",
        "    odom0_differential: false",
        f"    imu0: {imu_topic}",
        "    imu0_config: [false, false, false, false, false, false,",
        "                  false, false, false, false, false, true,",
        "                  false, false, false]",
        "    imu0_differential: false",
        "    imu0_remove_gravitational_acceleration: true",
    ]
    return "\n".join(lines) + "\n"
