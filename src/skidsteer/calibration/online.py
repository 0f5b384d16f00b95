"""Online adaptation of the equivalent drive from encoders and gyro, with a consistency monitor.

:class:`OnlineCalibrator` implements the one algorithm that the C runtime's ``ss_adapt_*``
implements too (the project's online-adaptation specification; both agree to rounding):
two scalar Kalman filters with random-walk process noise,

- ``k = 1/b_eq`` (1/m), the yaw-rate gain per side-speed difference: measurement
  ``yaw_rate = k (v_r - v_l)`` (eq. 3.2), and
- the forward gain ``g`` (1): measurement ``v_x = g (v_l + v_r)/2`` (eq. 1.1 with a gain),

plus a monitor: the exponential average (time constant ``tau``) of each filter's normalised
innovation squared (NIS, expected value 1 while the model holds). When either average
exceeds ``nis_threshold`` the calibration "no longer holds" (``holds`` is False): the ground
has changed (asphalt to ice) or the prior was wrong.

Optionally, from the motor currents (A, per side), a third monitor of the **turning
resistance**: the current a turn draws beyond straight driving, per unit side-speed
difference, against the reference of the robot's own calibration run
(:func:`current_reference`): ``x = (|i_l| + |i_r| - current_base) / (current_per_dv |dv|)``
clipped to [0, 1] (about 1 on the reference ground, about 0 on ice, whose lateral friction
resists turning about ten times less), tested by a one-sided CUSUM ``c_i`` (s) over the
updates that turn steadily (``|dv| >= dv_min``, ``|yaw_rate| >= current_yaw_min``, ``dv``
within ``steady_tol`` for ``steady_time``). ``current_per_dv = 0`` (the default) turns it off.

Every update, in this order (the specification's steps 0-4)::

    0. refuse non-finite v_l, v_r, yaw_rate, dt, dt <= 0, or an infinite v_x, i_l or i_r
       (NaN v_x = none; NaN i_l or i_r = no currents)
    1. P_k += q_k dt;  P_g += q_g dt;  t += dt;  n += 1;  a = min(dt/tau, 1)
       dv = v_r - v_l; if |dv - dv_hold| > steady_tol: dv_hold = dv, t_hold = 0
                       else: t_hold += dt
    2. if |dv| >= dv_min:
         e = yaw_rate - k dv;  S = dv^2 P_k + sigma_r^2;  K = P_k dv / S
         k += K e;  P_k = (1 - K dv) P_k;  m_r += a (e^2/S - m_r)
       if currents given and current_per_dv > 0 and |dv| >= dv_min and
          |yaw_rate| >= current_yaw_min and t_hold >= steady_time:
         x = (|i_l| + |i_r| - current_base) / (current_per_dv |dv|);  x = min(max(x, 0), 1)
         c_i = max(0, c_i + dt (current_drift - x))
    3. vm = (v_l + v_r)/2; if v_x given and |vm| >= v_min:
         e = v_x - g vm;  S = vm^2 P_g + sigma_v^2;  K = P_g vm / S
         g += K e;  P_g = (1 - K vm) P_g;  m_v += a (e^2/S - m_v)
    4. holds = m_r <= nis_threshold and m_v <= nis_threshold and c_i <= current_threshold

The default configuration values are in one place, :data:`DEFAULT_ONLINE_CONFIG`
(doc/calibration.md explains each choice); the prior comes from the physics prediction
(:func:`prior_from_robot`: the equivalent drive of the robot's steady-state map) or from a
batch fit (:func:`prior_from_fit`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..base.errors import InputError, check_finite

__all__ = ["OnlineConfig", "OnlineState", "OnlineCalibrator", "DEFAULT_ONLINE_CONFIG",
           "prior_from_fit", "prior_from_robot", "run_online", "residual_sigma",
           "current_reference", "MONITORS"]

#: The monitors' names, in the order of :attr:`OnlineCalibrator.flagged` (and of the C
#: runtime's ``SS_ADAPT_FLAG_*`` bits 1, 2, 4).
MONITORS = ("yaw response", "forward speed", "turning resistance")


@dataclass(frozen=True)
class OnlineConfig:
    """Configuration of :class:`OnlineCalibrator` (all finite; units per field).

    Attributes
    ----------
    b_prior : m (> 0), prior equivalent track (physics prediction or a batch fit)
    b_prior_sigma : m (> 0), its 1-sigma
    gain_prior : 1 (> 0), prior forward gain;  gain_prior_sigma : 1 (> 0), its 1-sigma
    q_k : 1/(m^2 s) (>= 0), random-walk variance rate of ``k = 1/b_eq``
    q_g : 1/s (>= 0), random-walk variance rate of the forward gain
    sigma_r : rad/s (> 0), yaw-rate measurement + model noise per update
    sigma_v : m/s (> 0), forward-speed measurement + model noise per update
    dv_min : m/s (>= 0), updates with ``|v_r - v_l| < dv_min`` carry no yaw information
    v_min : m/s (>= 0), updates with ``|(v_l + v_r)/2| < v_min`` carry no gain information
    tau : s (> 0), time constant of the monitor's exponential average
    nis_threshold : 1 (> 0), monitor level above which the calibration no longer holds
    current_base : A (>= 0), reference ``|i_l| + |i_r|`` driving straight (both sides)
    current_per_dv : A/(m/s) (>= 0), reference turning current per ``|v_r - v_l|``;
        0 (the default) turns the turning-resistance monitor off (:func:`current_reference`
        sets both from a calibration run)
    current_yaw_min : rad/s (>= 0), the current monitor uses only updates turning at least
        this fast by the gyro
    steady_tol : m/s (>= 0), ``v_r - v_l`` counts as steady while within this of its value
        when it last moved further
    steady_time : s (>= 0), ... for at least this long (the current monitor's gate)
    current_drift : 1 (> 0, < 1), CUSUM drift: ``x`` below it counts towards a flag
    current_threshold : s (> 0), CUSUM level above which the turning resistance no
        longer holds (at ``x = 0`` it is reached after ``current_threshold/current_drift``
        s of steady turning)

    The defaults (:data:`DEFAULT_ONLINE_CONFIG`) were tuned on simulated 50 Hz protocol
    runs of the Husky (dynamic model, gyro noise 0.02 rad/s at 100 Hz, encoder noise 0.01
    m/s; tests/test_online.py): ``sigma_r`` 0.04 rad/s covers noise plus the transients
    after each change of command; ``q_k`` 1e-6 1/(m^2 s) lets ``k`` drift by 0.008 1/m a
    minute (about 1 % of a Husky's), slow enough that a terrain change shows in the
    innovations before the filter follows it; ``tau`` 5 s averages the short transients
    away; ``nis_threshold`` 4.5 is 1.25 times the largest monitor level in 10 minutes of
    one terrain. For a slower stream or another robot set ``sigma_r`` near the RMS
    yaw-rate residual of a batch fit at that rate (:func:`residual_sigma`).

    The current monitor's defaults were measured on real Husky logs (doc/calibration.md,
    tests/test_online.py): the BorealTC asphalt-to-ice splice is flagged 8.3 s after it;
    52 s of asphalt peak at 0.05 of ``current_threshold``, 646 s of wet grass at 0.72.
    """

    b_prior: float = 0.8
    b_prior_sigma: float = 0.2
    gain_prior: float = 1.0
    gain_prior_sigma: float = 0.2
    q_k: float = 1e-6
    q_g: float = 1e-6
    sigma_r: float = 0.04
    sigma_v: float = 0.05
    dv_min: float = 0.05
    v_min: float = 0.05
    tau: float = 5.0
    nis_threshold: float = 4.5
    current_base: float = 0.0
    current_per_dv: float = 0.0
    current_yaw_min: float = 0.05
    steady_tol: float = 0.05
    steady_time: float = 0.5
    current_drift: float = 0.5
    current_threshold: float = 2.0

    def __post_init__(self) -> None:
        for name in ("b_prior", "b_prior_sigma", "gain_prior", "gain_prior_sigma", "sigma_r",
                     "sigma_v", "tau", "nis_threshold", "current_drift", "current_threshold"):
            object.__setattr__(self, name, check_finite(f"online config {name}",
                                                        getattr(self, name), positive=True))
        for name in ("q_k", "q_g", "dv_min", "v_min", "current_base", "current_per_dv",
                     "current_yaw_min", "steady_tol", "steady_time"):
            object.__setattr__(self, name, check_finite(f"online config {name}",
                                                        getattr(self, name), nonnegative=True))
        if not self.current_drift < 1:
            raise InputError("online config current_drift", "must be < 1 (x is clipped to "
                             "[0, 1])", self.current_drift)

    def replace(self, **changes) -> "OnlineConfig":
        """A copy with ``changes`` (validated)."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


#: The default configuration, the single source of the default values (the C runtime's
#: ``ss_adapt_default_config`` is synchronised with it).
DEFAULT_ONLINE_CONFIG = OnlineConfig()


@dataclass
class OnlineState:
    """The filter state (mutable): ``k`` 1/m, ``P_k`` 1/m^2, ``g`` 1, ``P_g`` 1, monitor
    levels ``m_r``, ``m_v`` (1), time ``t`` s, update count ``n``; the turning-resistance
    CUSUM ``c_i`` (s), the held side-speed difference ``dv_hold`` (m/s) and how long it
    has held ``t_hold`` (s)."""

    k: float
    P_k: float
    g: float
    P_g: float
    m_r: float
    m_v: float
    t: float
    n: int
    c_i: float = 0.0
    dv_hold: float = 0.0
    t_hold: float = 0.0


class OnlineCalibrator:
    """Recursive ``b_eq`` and forward gain from encoders and gyro (module docstring).

    Parameters
    ----------
    config : OnlineConfig, optional (default :data:`DEFAULT_ONLINE_CONFIG`); or keyword
        overrides of it (``OnlineCalibrator(b_prior=1.02, b_prior_sigma=0.05)``)

    Example
    -------
    >>> cal = OnlineCalibrator(b_prior=0.8)
    >>> cal.update(v_left=0.2, v_right=0.4, yaw_rate=0.25, dt=0.01)
    True
    """

    def __init__(self, config: OnlineConfig | None = None, **overrides) -> None:
        cfg = DEFAULT_ONLINE_CONFIG if config is None else config
        if not isinstance(cfg, OnlineConfig):
            raise InputError("config", "must be an OnlineConfig", type(cfg).__name__)
        self.config = cfg.replace(**overrides) if overrides else cfg
        self.reset()

    def reset(self) -> None:
        """Back to the prior (the specification's ``init``)."""
        c = self.config
        sk = c.b_prior_sigma / (c.b_prior * c.b_prior)   # sigma of k = 1/b, first order
        self.state = OnlineState(k=1.0 / c.b_prior, P_k=sk * sk, g=c.gain_prior,
                                 P_g=c.gain_prior_sigma * c.gain_prior_sigma, m_r=1.0, m_v=1.0,
                                 t=0.0, n=0, c_i=0.0, dv_hold=0.0, t_hold=0.0)

    def update(self, v_left: float, v_right: float, yaw_rate: float, dt: float,
               v_x: float = math.nan, i_left: float = math.nan,
               i_right: float = math.nan) -> bool:
        """One update from side speeds ``v_left``, ``v_right`` (m/s), the gyro ``yaw_rate``
        (rad/s, bias and sign corrected) over ``dt`` (s), and optionally the forward speed
        ``v_x`` (m/s; NaN = none) and the motor currents ``i_left``, ``i_right`` (A per
        side, their magnitudes are used; NaN = none). Returns :attr:`holds`. An
        InputError (state unchanged) for a non-finite input, ``dt <= 0`` or an infinite
        ``v_x``, ``i_left`` or ``i_right``."""
        vals = (float(v_left), float(v_right), float(yaw_rate), float(dt))
        for name, v in zip(("v_left", "v_right", "yaw_rate", "dt"), vals):
            if not math.isfinite(v):
                raise InputError(name, "must be finite", v)
        v_l, v_r, r, dt = vals
        if not dt > 0:
            raise InputError("dt", "must be > 0", dt)
        vx = float(v_x)
        if math.isinf(vx):
            raise InputError("v_x", "must be finite or NaN (no forward measurement)", vx)
        il, ir = float(i_left), float(i_right)
        for name, v in (("i_left", il), ("i_right", ir)):
            if math.isinf(v):
                raise InputError(name, "must be finite or NaN (no current)", v)
        c, s = self.config, self.state
        k, P_k, g, P_g, m_r, m_v, t = s.k, s.P_k, s.g, s.P_g, s.m_r, s.m_v, s.t
        c_i, dv_hold, t_hold = s.c_i, s.dv_hold, s.t_hold
        # step 1
        P_k = P_k + c.q_k * dt
        P_g = P_g + c.q_g * dt
        t = t + dt
        a = min(dt / c.tau, 1.0)
        dv = v_r - v_l
        if abs(dv - dv_hold) > c.steady_tol:
            dv_hold = dv
            t_hold = 0.0
        else:
            t_hold = t_hold + dt
        # step 2
        adv = abs(dv)
        if adv >= c.dv_min:
            e = r - k * dv
            S = dv * dv * P_k + c.sigma_r * c.sigma_r
            K = P_k * dv / S
            k = k + K * e
            P_k = (1.0 - K * dv) * P_k
            m_r = m_r + a * (e * e / S - m_r)
        if (not math.isnan(il) and not math.isnan(ir) and c.current_per_dv > 0
                and adv >= c.dv_min and abs(r) >= c.current_yaw_min
                and t_hold >= c.steady_time):
            x = (abs(il) + abs(ir) - c.current_base) / (c.current_per_dv * adv)
            x = min(max(x, 0.0), 1.0)
            c_i = max(0.0, c_i + dt * (c.current_drift - x))
        # step 3
        vm = 0.5 * (v_l + v_r)
        if not math.isnan(vx) and abs(vm) >= c.v_min:
            e = vx - g * vm
            S = vm * vm * P_g + c.sigma_v * c.sigma_v
            K = P_g * vm / S
            g = g + K * e
            P_g = (1.0 - K * vm) * P_g
            m_v = m_v + a * (e * e / S - m_v)
        new = (k, P_k, g, P_g, m_r, m_v, t, c_i, dv_hold, t_hold)
        if not all(math.isfinite(x) for x in new):
            # as the C runtime's SS_NOT_FINITE: the update is refused, the state kept
            raise InputError("update", "the new state would not be finite (inputs too large)",
                             (v_l, v_r, r, dt))
        s.k, s.P_k, s.g, s.P_g, s.m_r, s.m_v, s.t, s.c_i, s.dv_hold, s.t_hold = new
        s.n = s.n + 1
        return self.holds

    # ----- outputs ------------------------------------------------------------------
    @property
    def b_eq(self) -> float:
        """Equivalent track ``1/k``, m."""
        return 1.0 / self.state.k

    @property
    def sigma_b(self) -> float:
        """1-sigma of ``b_eq``, m (first order: ``sqrt(P_k)/k^2``)."""
        return math.sqrt(self.state.P_k) / (self.state.k * self.state.k)

    @property
    def gain(self) -> float:
        """Forward gain, 1."""
        return self.state.g

    @property
    def sigma_gain(self) -> float:
        """1-sigma of the forward gain, 1."""
        return math.sqrt(self.state.P_g)

    @property
    def holds(self) -> bool:
        """False while a monitor is over its threshold (spec step 4): ``m_r`` or ``m_v``
        over ``nis_threshold``, or ``c_i`` over ``current_threshold``."""
        return not self.flagged

    @property
    def flagged(self) -> tuple:
        """The monitors over their threshold now, named as in :data:`MONITORS`: "yaw
        response" (``m_r``), "forward speed" (``m_v``), "turning resistance" (``c_i``);
        empty while the calibration holds."""
        c, s = self.config, self.state
        over = (not s.m_r <= c.nis_threshold, not s.m_v <= c.nis_threshold,
                not s.c_i <= c.current_threshold)
        return tuple(name for name, o in zip(MONITORS, over) if o)

    @property
    def c_i(self) -> float:
        """The turning-resistance CUSUM, s (0 while the currents match the reference)."""
        return self.state.c_i

    @property
    def m_r(self) -> float:
        return self.state.m_r

    @property
    def m_v(self) -> float:
        return self.state.m_v

    @property
    def t(self) -> float:
        return self.state.t

    @property
    def n(self) -> int:
        return self.state.n

    def __repr__(self) -> str:
        return (f"OnlineCalibrator(b_eq={self.b_eq:.4g} +- {self.sigma_b:.2g} m, gain="
                f"{self.gain:.4g} +- {self.sigma_gain:.2g}, holds={self.holds}, t={self.t:g} s)")


def run_online(calibrator: OnlineCalibrator, t, v_left, v_right, yaw_rate, v_x=None,
               i_left=None, i_right=None) -> dict:
    """Feed a recorded stream to ``calibrator``, one update per sample after the first.

    Parameters
    ----------
    t : array (T,), s, strictly increasing;  v_left, v_right : arrays (T,), m/s
    yaw_rate : array (T,), rad/s (gyro, sign and bias corrected)
    v_x : array (T,), m/s, optional (NaN where unknown)
    i_left, i_right : arrays (T,), A, optional (motor current per side; NaN where unknown)

    Returns a dict of arrays (T-1,) after each update: ``t`` (s), ``b_eq``, ``sigma_b`` (m),
    ``gain``, ``sigma_gain``, ``m_r``, ``m_v``, ``c_i`` (s), ``holds``, and
    ``turning`` (bool: the turning-resistance monitor over its threshold).
    """
    t = np.asarray(t, dtype=float)
    cols = [np.asarray(a, dtype=float) for a in (v_left, v_right, yaw_rate)]
    vx = np.full(t.shape, np.nan) if v_x is None else np.asarray(v_x, dtype=float)
    il = np.full(t.shape, np.nan) if i_left is None else np.asarray(i_left, dtype=float)
    ir = np.full(t.shape, np.nan) if i_right is None else np.asarray(i_right, dtype=float)
    n = t.size - 1
    out = {k: np.empty(n) for k in ("t", "b_eq", "sigma_b", "gain", "sigma_gain", "m_r",
                                    "m_v", "c_i")}
    out["holds"] = np.empty(n, dtype=bool)
    out["turning"] = np.empty(n, dtype=bool)
    for i in range(n):
        calibrator.update(cols[0][i + 1], cols[1][i + 1], cols[2][i + 1], t[i + 1] - t[i],
                          vx[i + 1], il[i + 1], ir[i + 1])
        out["t"][i] = t[i + 1]
        out["b_eq"][i] = calibrator.b_eq
        out["sigma_b"][i] = calibrator.sigma_b
        out["gain"][i] = calibrator.gain
        out["sigma_gain"][i] = calibrator.sigma_gain
        out["m_r"][i] = calibrator.m_r
        out["m_v"][i] = calibrator.m_v
        out["c_i"][i] = calibrator.c_i
        out["holds"][i] = calibrator.holds
        out["turning"][i] = "turning resistance" in calibrator.flagged
    return out


def current_reference(v_left, v_right, yaw_rate, i_left, i_right, *,
                      config: OnlineConfig | None = None, straight_dv: float = 0.02,
                      straight_v: float = 0.1, min_samples: int = 10,
                      min_current: float = 0.5) -> OnlineConfig:
    """The turning-resistance reference of a calibration run on the ground to monitor.

    ``current_base`` (A) is the median ``|i_l| + |i_r|`` over the straight samples
    (``|v_r - v_l| < straight_dv`` m/s, ``|v_l + v_r|/2 >= straight_v`` m/s);
    ``current_per_dv`` (A/(m/s)) the median of ``(|i_l| + |i_r| - current_base) /
    |v_r - v_l|`` over the turning samples the monitor would use (``|v_r - v_l| >=
    dv_min``, ``|yaw_rate| >= current_yaw_min``: medians, robust to the spikes of the
    currents). Arrays (T,): side speeds m/s, yaw rate rad/s, currents A.

    Returns ``config`` (default :data:`DEFAULT_ONLINE_CONFIG`) with both set. An
    InputError when there are fewer than ``min_samples`` straight or turning samples, or
    when a turn at ``dv_min`` would draw less than ``min_current`` (A) beyond straight
    driving: a ground that hardly resists turning (ice: 0 A/(m/s) in the BorealTC run)
    leaves no turning current whose loss could be detected.
    """
    base = DEFAULT_ONLINE_CONFIG if config is None else config
    vl, vr, y, il, ir = (np.asarray(a, dtype=float) for a in (v_left, v_right, yaw_rate,
                                                               i_left, i_right))
    if not (vl.shape == vr.shape == y.shape == il.shape == ir.shape) or vl.ndim != 1:
        raise InputError("v_left, v_right, yaw_rate, i_left, i_right",
                         "must be 1-D arrays of one length", [a.shape for a in (vl, y, il)])
    ok = np.isfinite(vl) & np.isfinite(vr) & np.isfinite(y) & np.isfinite(il) & np.isfinite(ir)
    dv = vr - vl
    s = np.abs(il) + np.abs(ir)
    straight = ok & (np.abs(dv) < straight_dv) & (np.abs(vl + vr) / 2 >= straight_v)
    turning = ok & (np.abs(dv) >= base.dv_min) & (np.abs(y) >= base.current_yaw_min)
    if np.count_nonzero(straight) < min_samples:
        raise InputError("v_left, v_right", f"have fewer than {min_samples} straight samples",
                         int(straight.sum()))
    if np.count_nonzero(turning) < min_samples:
        raise InputError("v_left, v_right, yaw_rate",
                         f"have fewer than {min_samples} turning samples", int(turning.sum()))
    i0 = float(np.median(s[straight]))
    kd = float(np.median((s[turning] - i0) / np.abs(dv[turning])))
    if not kd * max(base.dv_min, 1e-3) >= min_current:
        raise InputError("i_left, i_right", "carry no turning current to monitor (the "
                         "ground hardly resists turning): turning part per |v_r - v_l|",
                         f"{kd:.3g} A/(m/s)")
    return base.replace(current_base=i0, current_per_dv=kd)


def residual_sigma(v_left, v_right, yaw_rate, b_eq: float, *, dv_min: float | None = None
                   ) -> float:
    """RMS yaw-rate residual ``yaw_rate - (v_r - v_l)/b_eq`` (rad/s) over the samples
    with ``|v_r - v_l| >= dv_min`` (m/s; default the default config's): a value for
    ``sigma_r`` at the rate of the samples given (arrays (T,), m/s, rad/s)."""
    vl, vr, y = (np.asarray(a, dtype=float) for a in (v_left, v_right, yaw_rate))
    b = check_finite("b_eq", b_eq, positive=True)
    dmin = DEFAULT_ONLINE_CONFIG.dv_min if dv_min is None else dv_min
    d = vr - vl
    m = np.abs(d) >= dmin
    if np.count_nonzero(m) < 2:
        raise InputError("v_left, v_right", "have fewer than 2 turning samples", int(m.sum()))
    return float(np.sqrt(np.mean((y[m] - d[m] / b) ** 2)))


def prior_from_fit(fit, *, inflate: float = 1.0, config: OnlineConfig | None = None
                   ) -> OnlineConfig:
    """An :class:`OnlineConfig` whose prior is a batch equivalent fit.

    Parameters
    ----------
    fit : a FitResult of the ``equivalent`` model, or a fit JSON dict (``parameters``,
        ``uncertainty``)
    inflate : float (>= 1), factor on the fit's 1-sigma (a prior for another day)
    config : the configuration to start from (default :data:`DEFAULT_ONLINE_CONFIG`)
    """
    params = fit["parameters"] if isinstance(fit, dict) else fit.parameters
    unc = fit["uncertainty"] if isinstance(fit, dict) else fit.uncertainty
    if "b_eq" not in params:
        raise InputError("fit", "is not an equivalent fit (no b_eq)")
    inflate = check_finite("inflate", inflate, positive=True)
    b = check_finite("b_eq", params["b_eq"], positive=True)
    sb = unc.get("b_eq") or 0.05 * b
    g = params.get("forward_gain", 1.0)
    sg = unc.get("forward_gain") or 0.05
    base = DEFAULT_ONLINE_CONFIG if config is None else config
    return base.replace(b_prior=b, b_prior_sigma=max(inflate * sb, 1e-3 * b), gain_prior=g,
                        gain_prior_sigma=max(inflate * sg, 1e-3))


def prior_from_robot(robot, *, speed: float = 0.5, sigma_rel: float = 0.15,
                     config: OnlineConfig | None = None) -> OnlineConfig:
    """An :class:`OnlineConfig` whose prior is the physics prediction of ``robot``.

    The prior ``b_eq`` is the least-squares equivalent track of the robot's steady states
    (eq. 3.2 over a sweep of curvatures at ``speed`` m/s, :func:`skidsteer.kinematic.
    equivalent.equivalent_drive` of its map) with a relative 1-sigma ``sigma_rel`` (the
    model's own error on real ground: chi of the DRIVE sets differs from the prediction
    by 5-15 %); the forward gain prior is the map's, with the same relative sigma.
    """
    from ..model.robot import Robot
    from .prediction import predict
    from .windows import SteadyWindows

    rob = Robot.load(robot)
    speed = check_finite("speed", speed, positive=True)
    sigma_rel = check_finite("sigma_rel", sigma_rel, positive=True)
    ratio = np.linspace(-1.0, 1.0, 9)
    ratio = ratio[np.abs(ratio) > 0.05]
    vl = speed * (1 - ratio)
    vr = speed * (1 + ratio)
    w = SteadyWindows(vl, vr, 0 * vl, 0 * vl, 0 * vl)
    p = predict(rob, w)
    ok = p.converged & np.isfinite(p.yaw_rate)
    if np.count_nonzero(ok) < 2:
        raise InputError("robot", "steady state did not converge: no physics prior",
                         rob.name)
    d = (vr - vl)[ok]
    k = float(d @ p.yaw_rate[ok] / (d @ d))
    s = (vl + vr)[ok] / 2
    g = float(s @ p.v_x[ok] / (s @ s))
    if not k > 0 or not g > 0:
        raise InputError("robot", "predicts no usable equivalent drive", rob.name)
    base = DEFAULT_ONLINE_CONFIG if config is None else config
    b = 1.0 / k
    return base.replace(b_prior=b, b_prior_sigma=sigma_rel * b, gain_prior=g,
                        gain_prior_sigma=sigma_rel * g)
