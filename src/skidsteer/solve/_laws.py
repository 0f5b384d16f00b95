"""Tyre laws of the compiled engine (:mod:`skidsteer.solve._engine`): one small force
function per law, and :func:`forces`, which the engine calls at every contact point.

Imports numba at its top and, of the package, only the rolling resistance's
regularisation speed ``ROLLING_EPS`` (m/s) of :mod:`skidsteer.model.tyres` (the kernels
compile it in as a constant; :mod:`._cache` keys them on that file too). Each law
transcribes its numpy reference in :mod:`skidsteer.model.tyres` /
:mod:`skidsteer.model.dynamics` and agrees with it to rounding.

A law is a function ``law(s, lat, w, prm)`` of one contact point:

- ``s`` the longitudinal slip speed ``v_i - (V_F - y_i phi')`` and ``lat`` the lateral
  speed ``V_S + x_i phi'`` (m/s; eqs. 2.2, 2.3), ``w`` the normal load (N; with load
  transfer, already moved and floored by the engine);
- ``prm`` the point's law parameters, a tuple: the columns of the packed contact array
  (:data:`COLUMNS`) from :data:`P_MU` on, ``prm[j]`` being column ``P_MU + j``;

and returns ``(F, S, dF/ds, dF/dlat, dS/ds, dS/dlat, dF/dW, dS/dW)`` (N; N s/m; 1). The
engine does the kinematics, the load-transfer chain rule, the sums of eq. 3.1 or 2.7, the
Newton iteration and the stability test; a law only gives forces.

Adding a law: write its function here, give it the next code in :data:`LAWS` and add its
branch to :func:`forces` (doc/performance.md, "Adding a tyre law to the engine").
"""

from __future__ import annotations

import math

from numba import njit

from ..model.tyres import ROLLING_EPS  # m/s, the numpy reference's (a kernel constant)

__all__ = ["LAWS", "COLUMNS", "P_MU", "P_ROLLING", "ROLLING_EPS", "forces", "paper_coulomb",
           "coulomb_limit", "janosi_hanamoto", "friction_ellipse", "rolling"]

#: Columns of the packed contact array (K, n, len(COLUMNS)) the engine reads: position
#: (m), side (0 left, 1 right), static load W0 (N), load-transfer coefficients (N/(m/s^2)),
#: then the law's parameters.
COLUMNS = ("x", "y", "side", "load", "transfer_x", "transfer_y",
           "friction", "slip_stiffness", "kappa", "rho", "friction_load", "inv_slip_sat",
           "friction_ratio", "slip_stiffness_lateral", "rolling_resistance")
#: First law parameter column: ``friction`` mu0, ``slip_stiffness`` C (N s/m), ``kappa``
#: and ``rho`` (the anisotropy ratios of ``tyres.contact_forces``), ``friction_load``
#: mu0 W0 (N), ``inv_slip_sat`` C / (mu0 W0) (s/m), ``friction_ratio`` mu_x / mu_y and
#: ``slip_stiffness_lateral`` C_y (N s/m) (the friction ellipse's). The last column,
#: :data:`P_ROLLING`, the rolling-resistance coefficient ``c_rr`` (1), is read by the
#: engine (:func:`rolling`), not by a law.
P_MU = 6
#: Column of the rolling-resistance coefficient ``c_rr`` (dimensionless).
P_ROLLING = 14

#: Engine law codes: name -> code (the branch of :func:`forces`).
LAWS = {"paper": 0, "coulomb-limit": 1, "janosi-hanamoto": 2, "friction-ellipse": 3}

_opts = {"cache": True, "inline": "always", "error_model": "numpy"}


@njit(**_opts)
def paper_coulomb(s, lat, w, prm):
    """The paper's law (eq. 2.4): ``P = min(C u, mu0 W)`` along the slip direction,
    ``F = (P/u) s``, ``S = -(P/u) lat`` (eq. 2.5), at the static load (the engine uses it
    only without load transfer, so ``w`` is ``W0``): ``prm[4] = mu0 W0`` (N),
    ``prm[5] = C / (mu0 W0)`` (s/m), precomputed."""
    mw = prm[4]
    iu = prm[5]                                  # 1 / saturation slip
    u = math.sqrt(s * s + lat * lat)            # eq. 2.3
    sat = u * iu > 1.0                          # u > mu0 W / C: saturated
    inv = 1.0 / u if sat else iu                # 1 / max(u, usat)
    k = mw * inv                                # P/u
    g = -k * inv * inv if sat else 0.0          # d(P/u)/du / u
    gs = g * s
    kw = prm[0] * inv if sat else 0.0             # d(P/u)/dW
    return (k * s, -k * lat, k + gs * s, gs * lat, -gs * lat, -(k + g * lat * lat),
            kw * s, -kw * lat)


@njit(**_opts)
def _gain(shape, ua, w, mux, cx):
    """Gain ``k`` (N s/m), ``dk/du_a`` and ``dk/dW`` of a saturation shape, as
    ``tyres.gain_and_derivatives`` (0 the Coulomb limit, 1 Janosi-Hanamoto)."""
    muw = mux * w
    if shape == 0:
        k = muw / max(ua, muw / cx)
        if ua * cx > muw:
            return k, -k / ua, k / w
        return k, 0.0, 0.0
    z = cx * ua / muw
    if z < 0.01:
        h = 1 - z / 2 + z ** 2 / 6 - z ** 3 / 24 + z ** 4 / 120 - z ** 5 / 720
        dh = -0.5 + z / 3 - z ** 2 / 8 + z ** 3 / 30 - z ** 4 / 144 + z ** 5 / 840
    else:
        em1 = math.expm1(-z)
        h = -em1 / z
        dh = (em1 * (1 + z) + z) / (z * z)
    return cx * h, cx * dh * cx / muw, -cx * dh * z / w


@njit(**_opts)
def _anisotropic(shape, s, lat, w, prm):
    """Forces of a gain law on the effective slip ``u_a = hypot(s, kappa lat)``:
    ``F = k s``, ``S = -rho k lat`` (``tyres.contact_forces``, ``tyres.force_partials``);
    ``prm[0..3] = mu_x, C_x, kappa, rho``."""
    kap, rho = prm[2], prm[3]
    kl = kap * lat
    ua = math.sqrt(s * s + kl * kl)
    k, dku, dkw = _gain(shape, ua, w, prm[0], prm[1])
    if ua > 0:
        es = s / ua
        el = lat / ua * kap * kap
    else:
        es = 0.0
        el = 0.0
    return (k * s, -(rho * k) * lat, k + dku * s * es, dku * s * el, -rho * dku * lat * es,
            -rho * (k + dku * lat * el), dkw * s, -rho * dkw * lat)


@njit(**_opts)
def coulomb_limit(s, lat, w, prm):
    """The Coulomb limit on the anisotropic effective slip (``coulomb``/``anisotropic``
    laws with other lateral parameters, or with load transfer)."""
    return _anisotropic(0, s, lat, w, prm)


@njit(**_opts)
def janosi_hanamoto(s, lat, w, prm):
    """The Janosi-Hanamoto exponential ``k = C (1 - exp(-z))/z``, ``z = C u_a/(mu W)``."""
    return _anisotropic(1, s, lat, w, prm)


@njit(**_opts)
def friction_ellipse(s, lat, w, prm):
    """The ``friction-ellipse`` law (``tyres.ellipse_gains``, ``tyres._ellipse_partials``):
    ``F = min(C_x, k_sat) s``, ``S = -min(C_y, k_sat) lat`` with the sliding gain
    ``k_sat = mu_x W / max(u_e, mu_x W / max(C_x, C_y))``,
    ``u_e = sqrt(s^2 + (q lat)^2)``, ``q = mu_x / mu_y``; ``prm[0], prm[1]`` mu_x, C_x,
    ``prm[6]`` q, ``prm[7]`` C_y (N s/m)."""
    mux, cx, q, cy = prm[0], prm[1], prm[6], prm[7]
    ql = q * lat
    u_e = math.sqrt(s * s + ql * ql)
    muw = mux * w
    k_sat = muw / max(u_e, muw / max(cx, cy))
    sat_x = k_sat < cx
    sat_y = k_sat < cy
    kx = k_sat if sat_x else cx
    ky = k_sat if sat_y else cy
    if u_e > 0:
        ue2 = u_e * u_e
        dks_ds = -k_sat * s / ue2
        dks_dl = -k_sat * q * q * lat / ue2
    else:
        dks_ds = 0.0
        dks_dl = 0.0
    dks_dw = k_sat / w
    fs = kx + (s * dks_ds if sat_x else 0.0)
    fl = s * dks_dl if sat_x else 0.0
    ss_ = -(lat * dks_ds if sat_y else 0.0)
    sl = -(ky + (lat * dks_dl if sat_y else 0.0))
    fw = s * dks_dw if sat_x else 0.0
    sw = -(lat * dks_dw if sat_y else 0.0)
    return kx * s, -ky * lat, fs, fl, ss_, sl, fw, sw


@njit(**_opts)
def rolling(c_rr, w, forward):
    """Rolling resistance at one contact point (``tyres.rolling_force``): ``(F_rr,
    dF_rr/ds, dF_rr/dW)`` (N, N s/m, 1) for the coefficient ``c_rr`` (1), the normal load
    ``w`` (N) and the point's forward ground velocity ``forward = V_F - y phi'`` (m/s;
    ``dF_rr/ds`` with the side speeds held, ``d forward = -ds``). The engine adds it to
    ``F`` of any law where ``c_rr != 0``."""
    root = math.sqrt(forward * forward + ROLLING_EPS ** 2)
    unit = forward / root
    return -c_rr * w * unit, c_rr * w * ROLLING_EPS ** 2 / root ** 3, -c_rr * unit


@njit(**_opts)
def forces(law, s, lat, w, prm):
    """The forces of law ``law`` (a code of :data:`LAWS`) at one contact point."""
    if law == 0:
        return paper_coulomb(s, lat, w, prm)
    if law == 1:
        return coulomb_limit(s, lat, w, prm)
    if law == 2:
        return janosi_hanamoto(s, lat, w, prm)
    return friction_ellipse(s, lat, w, prm)
