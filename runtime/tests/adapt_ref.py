"""Reference of the online adaptation (the project's ONLINE spec), for the C runtime's
``ss_adapt_*`` (test_adapt.c) and for a cross-check with the Python package's
``OnlineCalibrator``.

``adapt_reference(cfg, rows)`` follows the spec line by line in numpy float64 scalars:

- ``cfg``: a dict of the 19 settings (:data:`FIELDS`; units as in skidsteer.h's
  ``ss_adapt_config``: b_prior, b_prior_sigma m; gain_prior, gain_prior_sigma 1; q_k
  1/(m^2 s); q_g 1/s; sigma_r rad/s; sigma_v, dv_min, v_min m/s; tau s; nis_threshold 1;
  current_base A; current_per_dv A/(m/s); current_yaw_min rad/s; steady_tol m/s;
  steady_time s; current_drift 1; current_threshold s);
- ``rows``: an array ``[n, 7]`` of ``v_l, v_r`` (m/s), ``yaw_rate`` (rad/s), ``dt`` (s),
  ``v_x`` (m/s; NaN: no forward measurement), ``i_l, i_r`` (A; NaN: no currents), or
  ``[n, 5]`` without the currents, or ``[n, 4]`` without ``v_x`` either;
- returns an array ``[n, 14]``: per row the status (0 ok, 2 not finite, 6 bad argument,
  as ``ss_status``) and the state after the row: ``k`` (1/m), ``P_k`` (1/m^2), ``g``,
  ``P_g``, ``m_r``, ``m_v``, ``t`` (s), ``n``, ``holds`` (0/1), ``c_i`` (s), ``dv_hold``
  (m/s), ``t_hold`` (s), ``flags`` (bits 1 yaw response, 2 forward speed, 4 turning
  resistance: the monitors over their thresholds). A refused row leaves the state as it
  was. A configuration that ``init`` refuses raises ``ValueError``
  (:func:`check_config` says why).

Outputs of the spec (b_eq = 1/k, sigma_b = sqrt(P_k)/k^2, gain = g, sigma_gain =
sqrt(P_g)) follow from the columns. Beyond the spec, as the C runtime does: dt <= 0 is a
bad argument (6), a non-finite input (v_x +-inf included) is "not finite" (2), and so is an
update whose new state would not be finite (overflow), which is then refused.

Usage: ``python adapt_ref.py OUT_DIR`` writes ``OUT_DIR/adapt.txt`` (seeded sequences,
including skipped updates, NaN v_x and bad inputs) for test_adapt.c.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

#: The configuration's fields, in ss_adapt_config's order.
FIELDS = ("b_prior", "b_prior_sigma", "gain_prior", "gain_prior_sigma", "q_k", "q_g",
          "sigma_r", "sigma_v", "dv_min", "v_min", "tau", "nis_threshold", "current_base",
          "current_per_dv", "current_yaw_min", "steady_tol", "steady_time", "current_drift",
          "current_threshold")
_POSITIVE = {"b_prior", "b_prior_sigma", "gain_prior", "gain_prior_sigma", "sigma_r",
             "sigma_v", "tau", "nis_threshold", "current_drift", "current_threshold"}
OK, NOT_FINITE, BAD_ARGUMENT = 0, 2, 6


def check_config(cfg: dict) -> str | None:
    """None if ``cfg`` is valid (every field finite; > 0 or >= 0 as the spec marks), else
    the reason."""
    for f in FIELDS:
        x = float(cfg[f])
        if not math.isfinite(x):
            return f"{f} must be finite"
        if f in _POSITIVE and not x > 0:
            return f"{f} must be > 0"
        if f not in _POSITIVE and not x >= 0:
            return f"{f} must be >= 0"
    if not float(cfg["current_drift"]) < 1:
        return "current_drift must be < 1"
    return None


def _turning_step(c, c_i, i_l, i_r, adv, yaw_rate, t_hold, dt):
    """Step 2's turning-resistance CUSUM: the new c_i (s)."""
    if (np.isnan(i_l) or np.isnan(i_r) or not c["current_per_dv"] > 0
            or not adv >= c["dv_min"] or not abs(yaw_rate) >= c["current_yaw_min"]
            or not t_hold >= c["steady_time"]):
        return c_i
    x = (abs(i_l) + abs(i_r) - c["current_base"]) / (c["current_per_dv"] * adv)
    if x < 0:
        x = np.float64(0.0)
    if x > 1:
        x = np.float64(1.0)
    c_i = c_i + dt * (c["current_drift"] - x)
    if c_i < 0:
        c_i = np.float64(0.0)
    return c_i


def adapt_reference(cfg: dict, rows) -> np.ndarray:
    """The spec's init then update per row; see the module docstring."""
    why = check_config(cfg)
    if why is not None:
        raise ValueError(why)
    c = {f: np.float64(cfg[f]) for f in FIELDS}
    rows = np.asarray(rows, dtype=np.float64)
    if rows.ndim != 2 or rows.shape[1] not in (4, 5, 7):
        raise ValueError("rows must be an array [n, 7] (v_l, v_r, yaw_rate, dt, v_x, i_l, "
                         "i_r), [n, 5] (no currents) or [n, 4] (no v_x)")
    one = np.float64(1.0)
    # init(cfg)
    k = one / c["b_prior"]
    sk = c["b_prior_sigma"] / (c["b_prior"] * c["b_prior"])
    P_k = sk * sk
    g = c["gain_prior"]
    P_g = c["gain_prior_sigma"] * c["gain_prior_sigma"]
    m_r = m_v = one
    t = np.float64(0.0)
    n = 0
    c_i = dv_hold = t_hold = np.float64(0.0)
    zero = np.float64(0.0)
    flags = (0 if m_r <= c["nis_threshold"] else 1) | (0 if m_v <= c["nis_threshold"] else 2)
    holds = flags == 0
    out = np.empty((rows.shape[0], 14))
    with np.errstate(all="ignore"):
        for i, row in enumerate(rows):
            v_l, v_r, yaw_rate, dt = (np.float64(x) for x in row[:4])
            v_x = np.float64(row[4]) if rows.shape[1] >= 5 else np.float64(np.nan)
            i_l, i_r = ((np.float64(row[5]), np.float64(row[6])) if rows.shape[1] == 7 else
                        (np.float64(np.nan), np.float64(np.nan)))
            status = OK
            # 0. inputs
            if not all(np.isfinite(x) for x in (v_l, v_r, yaw_rate, dt)):
                status = NOT_FINITE
            elif not dt > 0:
                status = BAD_ARGUMENT
            elif np.isinf(v_x) or np.isinf(i_l) or np.isinf(i_r):
                status = NOT_FINITE
            if status == OK:
                s_k, s_Pk, s_g, s_Pg, s_mr, s_mv, s_t = k, P_k, g, P_g, m_r, m_v, t
                s_ci, s_dh, s_th = c_i, dv_hold, t_hold
                # 1.
                s_Pk = s_Pk + c["q_k"] * dt
                s_Pg = s_Pg + c["q_g"] * dt
                s_t = s_t + dt
                a = dt / c["tau"]
                if a > 1:
                    a = one
                dv = v_r - v_l
                if abs(dv - s_dh) > c["steady_tol"]:
                    s_dh = dv
                    s_th = zero
                else:
                    s_th = s_th + dt
                # 2.
                adv = abs(dv)
                if adv >= c["dv_min"]:
                    e = yaw_rate - s_k * dv
                    S = dv * dv * s_Pk + c["sigma_r"] * c["sigma_r"]
                    K = s_Pk * dv / S
                    s_k = s_k + K * e
                    s_Pk = (one - K * dv) * s_Pk
                    s_mr = s_mr + a * (e * e / S - s_mr)
                s_ci = _turning_step(c, s_ci, i_l, i_r, adv, yaw_rate, s_th, dt)
                # 3.
                vm = np.float64(0.5) * (v_l + v_r)
                if not np.isnan(v_x) and abs(vm) >= c["v_min"]:
                    e = v_x - s_g * vm
                    S = vm * vm * s_Pg + c["sigma_v"] * c["sigma_v"]
                    K = s_Pg * vm / S
                    s_g = s_g + K * e
                    s_Pg = (one - K * vm) * s_Pg
                    s_mv = s_mv + a * (e * e / S - s_mv)
                # 4.
                s_flags = ((0 if s_mr <= c["nis_threshold"] else 1)
                           | (0 if s_mv <= c["nis_threshold"] else 2)
                           | (0 if s_ci <= c["current_threshold"] else 4))
                if all(np.isfinite(x) for x in (s_k, s_Pk, s_g, s_Pg, s_mr, s_mv, s_t, s_ci,
                                                s_dh, s_th)):
                    k, P_k, g, P_g, m_r, m_v, t = s_k, s_Pk, s_g, s_Pg, s_mr, s_mv, s_t
                    c_i, dv_hold, t_hold = s_ci, s_dh, s_th
                    n += 1
                    flags = s_flags
                    holds = flags == 0
                else:
                    status = NOT_FINITE
            out[i] = (status, k, P_k, g, P_g, m_r, m_v, t, n, holds, c_i, dv_hold, t_hold,
                      flags)
    return out


# ----- vectors for test_adapt.c ---------------------------------------------------------
def default_config(**kw) -> dict:
    """skidsteer.h's ss_adapt_config_default() (= Python's DEFAULT_ONLINE_CONFIG) with
    b_prior 0.8 m, b_prior_sigma 0.1 m."""
    cfg = {"b_prior": 0.8, "b_prior_sigma": 0.1, "gain_prior": 1.0, "gain_prior_sigma": 0.2,
           "q_k": 1e-6, "q_g": 1e-6, "sigma_r": 0.04, "sigma_v": 0.05, "dv_min": 0.05,
           "v_min": 0.05, "tau": 5.0, "nis_threshold": 4.5, "current_base": 0.0,
           "current_per_dv": 0.0, "current_yaw_min": 0.05, "steady_tol": 0.05,
           "steady_time": 0.5, "current_drift": 0.5, "current_threshold": 2.0}
    cfg.update(kw)
    return cfg


def drive(rng, n, b_true, gain_true, noise_r=0.03, noise_v=0.03, change_at=None,
          b_after=None, gain_after=None, turn_after=1.0):
    """Rows of a simulated drive (side speeds of slowly varying commands, the gyro and
    the forward speed the equivalent drive gives, with noise; motor currents 4 A plus
    60 A/(m/s) of |v_r - v_l|, times ``turn_after`` after the change, with noise), with
    skipped updates (|dv| < dv_min, |vm| < v_min), NaN v_x, NaN currents, and bad inputs
    sprinkled in."""
    rows = []
    for i in range(n):
        b, gn = (b_true, gain_true) if change_at is None or i < change_at else (b_after,
                                                                                 gain_after)
        turn = 1.0 if change_at is None or i < change_at else turn_after
        vl = 0.6 * math.sin(0.013 * i) + 0.1 * rng.normal()
        vr = 0.6 * math.sin(0.017 * i + 1.0) + 0.1 * rng.normal()
        if i % 37 == 5:
            vr = vl + 0.01                          # |dv| < dv_min: no yaw update
        if i % 41 == 7:
            vl, vr = -0.2, 0.21                     # |vm| < v_min: no gain update
        dt = float(rng.choice([0.005, 0.01, 0.02, 0.05, 0.5, 7.0]))   # 7 s: a = 1
        yaw = (vr - vl) / b + noise_r * rng.normal()
        vx = gn * 0.5 * (vl + vr) + noise_v * rng.normal()
        if i % 3 == 1:
            vx = math.nan                            # no forward measurement
        tc = 60.0 * turn * abs(vr - vl)
        il = 2.0 + 0.5 * tc + 0.5 * rng.normal()
        ir = -(2.0 + 0.5 * tc + 0.5 * rng.normal())  # a driver that reports signed currents
        if i % 29 == 3:
            il = math.nan                            # no current
        rows.append([vl, vr, yaw, dt, vx, il, ir])
    bad = [[math.nan, 0.1, 0.0, 0.01, 0.0, 1.0, 1.0], [0.1, math.inf, 0.0, 0.01, 0.0, 1.0, 1.0],
           [0.1, 0.2, -math.inf, 0.01, 0.0, 1.0, 1.0], [0.1, 0.2, 0.1, math.nan, 0.0, 1.0, 1.0],
           [0.1, 0.2, 0.1, 0.0, 0.0, 1.0, 1.0], [0.1, 0.2, 0.1, -0.01, 0.0, 1.0, 1.0],
           [0.1, 0.3, 0.1, 0.01, math.inf, 1.0, 1.0],
           [0.1, 0.3, 0.1, 0.01, -math.inf, 1.0, 1.0],
           [1e200, -1e200, 1e200, 1e200, 1e200, 1.0, 1.0],   # overflows: refused, state kept
           [0.1, 0.3, 0.1, 0.01, 0.2, math.inf, 1.0], [0.1, 0.3, 0.1, 0.01, 0.2, 1.0, -math.inf]]
    for j, r in enumerate(bad):
        rows.insert(10 + 17 * j, r)
    return np.array(rows)


def cases():
    """(name, cfg, rows) of the vectors: seeded drives under several configurations,
    including one whose ground changes (the monitor must flag it)."""
    rng = np.random.default_rng(2020)
    # sigma_r 0.05 rad/s covers the drives' gyro noise (0.03) at every dt, 7-s steps (a = 1,
    # a one-sample monitor) included: the single-ground drive must never flag
    out = [("drive", default_config(sigma_r=0.05), drive(rng, 1500, 0.9, 1.02)),
           ("no_process_noise", default_config(q_k=0.0, q_g=0.0, dv_min=0.0, v_min=0.0),
            drive(rng, 800, 0.7, 0.95)),
           ("fast_monitor", default_config(tau=0.01, nis_threshold=1.5, sigma_r=0.02),
            drive(rng, 800, 0.85, 1.0)[:, :5].copy()),
           ("ice", default_config(sigma_r=0.05), drive(rng, 2000, 0.8, 1.0, change_at=1000,
                                           b_after=1.2, gain_after=0.56))]
    out.append(("no_vx_column", default_config(b_prior=1.1, gain_prior=0.9),
                drive(rng, 300, 0.8, 1.0)[:, :4].copy()))
    # the turning-resistance monitor on (the drive's reference: 4 A straight, 60 A/(m/s));
    # its commands jump by about 0.14 m/s a row, so "steady" is 0.5 m/s for 0 s here; the
    # turning current drops to a tenth at row 1000 (ice) with the yaw response unchanged
    cur = dict(sigma_r=0.05, current_base=4.0, current_per_dv=60.0, steady_tol=0.5,
               steady_time=0.0)
    out.append(("turning", default_config(**cur), drive(rng, 2000, 0.8, 1.0, change_at=1000,
                                                        b_after=0.8, gain_after=1.0,
                                                        turn_after=0.1)))
    out.append(("turning_gated", default_config(**dict(cur, steady_tol=0.2, steady_time=0.02,
                                                       current_yaw_min=0.3)),
                drive(rng, 1200, 0.8, 1.0, change_at=600, b_after=0.8, gain_after=1.0,
                      turn_after=0.3)))
    return out


BAD_CONFIGS = [("b_prior nan", default_config(b_prior=math.nan)),
               ("b_prior 0", default_config(b_prior=0.0)),
               ("b_prior_sigma -1", default_config(b_prior_sigma=-1.0)),
               ("q_k -1e-9", default_config(q_k=-1e-9)),
               ("tau 0", default_config(tau=0.0)),
               ("sigma_v inf", default_config(sigma_v=math.inf)),
               ("dv_min -0.1", default_config(dv_min=-0.1)),
               ("nis_threshold 0", default_config(nis_threshold=0.0)),
               ("current_per_dv -1", default_config(current_per_dv=-1.0)),
               ("current_drift 1", default_config(current_drift=1.0)),
               ("current_threshold 0", default_config(current_threshold=0.0)),
               ("steady_time nan", default_config(steady_time=math.nan))]


def _g(x) -> str:
    return repr(float(x)) if math.isfinite(x) else ("nan" if math.isnan(x) else
                                                       ("inf" if x > 0 else "-inf"))


def write(out_dir) -> int:
    """Write adapt.txt: ``CFG NAME <19 settings> STATUS`` then ``ROW v_l v_r yaw_rate dt
    v_x i_l i_r STATUS k P_k g P_g m_r m_v t n holds c_i dv_hold t_hold flags`` (v_x,
    i_l, i_r ``nan`` when the case has no such column). Returns the number of rows."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    lines, n = [], 0
    for name, cfg in BAD_CONFIGS:
        lines.append(" ".join(["CFG", name.replace(" ", "_")] + [_g(cfg[f]) for f in FIELDS]
                              + [str(BAD_ARGUMENT)]))
    for name, cfg, rows in cases():
        ref = adapt_reference(cfg, rows)
        lines.append(" ".join(["CFG", name] + [_g(cfg[f]) for f in FIELDS] + [str(OK)]))
        for r, s in zip(rows, ref):
            vx = r[4] if rows.shape[1] >= 5 else math.nan
            cur = (r[5], r[6]) if rows.shape[1] == 7 else (math.nan, math.nan)
            lines.append(" ".join(["ROW", *(_g(x) for x in r[:4]), _g(vx), *(_g(x) for x in cur),
                                   str(int(s[0])), *(_g(x) for x in s[1:8]), str(int(s[8])),
                                   str(int(s[9])), *(_g(x) for x in s[10:13]),
                                   str(int(s[13]))]))
            n += 1
    (out / "adapt.txt").write_text("\n".join(lines) + "\n")
    return n


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: adapt_ref.py OUT_DIR")
    print(f"{write(sys.argv[1])} adaptation rows")
