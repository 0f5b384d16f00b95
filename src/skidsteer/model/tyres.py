"""Tyre laws beyond the paper's: the contact force of one point as a function of its slip.

Every law here writes the force as a *gain* times the slip, so that it has no 0/0 at zero
slip (MODEL.md section 2: ``P/u`` instead of ``P`` and ``s/u``). With the longitudinal and
lateral friction coefficients ``mu_x, mu_y`` and slip stiffnesses ``C_x, C_y`` of a point
with normal load ``W``:

    kappa = (C_y mu_x) / (C_x mu_y),   rho = C_y / C_x
    u_a   = sqrt(s^2 + (kappa v^S)^2)              effective slip speed, m/s
    z     = C_x u_a / (mu_x W)                     normalised slip, dimensionless
    k     = C_x h(z)                               gain, N s/m
    F     = k s,    S = -rho k v^S                 forces (eq. 2.5 with the gains)

The normalised slip is ``z = |(C_x s / (mu_x W), C_y v^S / (mu_y W))|``: the linear forces
measured in units of the friction limits. The shape ``h`` saturates the force:

``coulomb`` (the paper's law, eq. 2.4), ``h(z) = 1 / max(1, z)``: linear ``(C_x s, -C_y v^S)``
    up to the limit, then on the friction ellipse ``(F / mu_x W)^2 + (S / mu_y W)^2 = 1``.
    With ``mu_y = mu_x`` and ``C_y = C_x`` it is eq. 2.4 operation for operation
    (``k = mu W / max(u, mu W / C)``), so the law named ``anisotropic`` with equal values
    gives exactly the forces of ``coulomb``.

``janosi-hanamoto``, ``h(z) = (1 - exp(-z)) / z``: the force magnitude grows as
    ``mu W (1 - exp(-C u / (mu W)))``, the exponential shear law of Janosi and Hanamoto,
    "The analytical determination of drawbar pull as a function of slip for tracked
    vehicles in deformable soils", Proc. 1st Int. Conf. on Terrain-Vehicle Systems, Turin,
    1961, in the rate form used for skid steering on firm ground by Wong and Chiang,
    "A general theory for skid steering of tracked vehicles on firm ground", Proc. IMechE
    Part D 215 (2001), with the shear displacement replaced by the slip speed over a time
    constant: slope ``C`` at zero slip, ``mu W`` asymptotically, smooth everywhere
    (``h(0) = 1``; evaluated by its series below ``z = 0.01``). It saturates more slowly
    than ``coulomb``: at ``z = 1`` it gives 63 % of the limit.

``friction-ellipse`` (issue 19), the anisotropic law made sound when sliding: linear
    ``F = C_x s``, ``S = -C_y v^S`` up to the friction ellipse, and beyond it the force of
    sliding friction, opposite to the slip velocity with the ellipse's magnitude in that
    direction. With the sliding gain
    ``k_sat = mu_x W / sqrt(s^2 + (mu_x/mu_y)^2 (v^S)^2)`` (then
    ``k_sat (s, v^S)`` lies on the ellipse), each component takes the smaller gain:
    ``F = min(C_x, k_sat) s``, ``S = -min(C_y, k_sat) v^S``. The force never leaves the
    ellipse, is continuous, dissipates, and once both components slide it is exactly
    antiparallel to the slip, as Coulomb friction must be (the ``anisotropic`` law above
    instead leans the sliding force towards the stiffer axis when ``C_y != C_x``). With
    ``C_y = C_x`` it equals ``anisotropic``. The ellipse is the classical anisotropic
    Coulomb limit (Goyal, Ruina, Papadopoulos, "Planar sliding with dry friction", Wear
    143 (1991)); different longitudinal and lateral resistance of wheels in skid steering:
    Kozlowski and Pazderski, "Modeling and control of a 4-wheel skid-steering mobile robot",
    Int. J. Appl. Math. Comput. Sci. 14 (2004). The compiled engine runs it too
    (``solve/_laws.friction_ellipse``).

**Rolling (motion) resistance** (any law, ``rolling_resistance`` ``c_rr`` >= 0, default 0):
a force ``F_rr = -c_rr W v^F / sqrt((v^F)^2 + eps^2)`` at each point, opposite to the
contact's forward ground velocity ``v^F = V_F - y phi'`` (eq. 2.2), regularised below
``eps = 0.05 m/s`` (:data:`ROLLING_EPS`), added to ``F``. The driving force must overcome
it, so straight running needs a drive slip ``s = c_rr W / C`` and the forward gain
``V_F / ((v1+v2)/2)`` drops below 1. The constant-coefficient law is the textbook model
(J. Y. Wong, "Theory of Ground Vehicles", 4th ed., Wiley 2008, section 1.2, Table 1.1).
The compiled engine adds it to any law (``solve/_laws.rolling``).

The gain's derivatives, for the exact Jacobian of the steady solver: ``dk/du_a`` and
``dk/dW`` (:func:`gain_and_derivatives`). ``friction power = -sum(F s - S v^S) =
-sum k (s^2 + rho (v^S)^2) <= 0`` for every law (``k >= 0``, ``rho > 0``).
"""

from __future__ import annotations

import numpy as np

__all__ = ["TYRE_LAWS", "LAW_CODES", "COMPILED_LAWS", "ROLLING_EPS", "gain_and_derivatives",
           "shape", "effective_loads", "contact_forces", "force_partials", "rolling_force",
           "ellipse_gains"]

#: Names of the tyre laws, as written in a robot file's ``tyre_law``.
TYRE_LAWS = ("coulomb", "anisotropic", "janosi-hanamoto", "friction-ellipse")

#: Integer code of each law's saturation shape (used by the compiled kernels):
#: 0 the Coulomb limit, 1 the Janosi-Hanamoto exponential, 2 the friction ellipse with
#: sliding along the slip.
LAW_CODES = {"coulomb": 0, "anisotropic": 0, "janosi-hanamoto": 1, "friction-ellipse": 2}

#: Laws the compiled kernels implement (all of them; with rolling resistance too).
COMPILED_LAWS = TYRE_LAWS

#: Regularisation speed of the rolling resistance, m/s.
ROLLING_EPS = 0.05

_SERIES_Z = 0.01


def shape(code: int, z):
    """``h(z)`` and ``h'(z)`` of saturation shape ``code`` (dimensionless), arrays like z."""
    z = np.asarray(z, dtype=float)
    if code == 0:
        sat = z > 1.0
        zs = np.where(sat, z, 1.0)
        return np.where(sat, 1.0 / zs, 1.0), np.where(sat, -1.0 / (zs * zs), 0.0)
    small = z < _SERIES_Z
    zb = np.where(small, 1.0, z)
    em1 = np.expm1(-zb)
    h = np.where(small, 1 - z / 2 + z ** 2 / 6 - z ** 3 / 24 + z ** 4 / 120 - z ** 5 / 720,
                 -em1 / zb)
    # h'(z) = (exp(-z) (1 + z) - 1) / z^2 = (expm1(-z) (1 + z) + z) / z^2
    dh = np.where(small, -0.5 + z / 3 - z ** 2 / 8 + z ** 3 / 30 - z ** 4 / 144
                  + z ** 5 / 840, (em1 * (1 + zb) + zb) / (zb * zb))
    return h, dh


def gain_and_derivatives(code: int, u_a, load, mu_x, c_x):
    """Gain ``k`` (N s/m) and its derivatives ``dk/du_a`` (N s^2/m^2), ``dk/dW`` (s/m).

    ``u_a`` the effective slip speed (m/s), ``load`` W (N); arrays that broadcast.
    The Coulomb shape is evaluated as eq. 2.4, ``k = mu W / max(u, mu W / C)``.
    """
    muw = mu_x * load
    if code == 0:
        k = muw / np.maximum(u_a, muw / c_x)
        sat = u_a * c_x > muw
        us = np.where(sat, u_a, 1.0)
        dk_du = np.where(sat, -k / us, 0.0)
        dk_dw = np.where(sat, k / load, 0.0)
        return k, dk_du, dk_dw
    z = c_x * u_a / muw
    h, dh = shape(code, z)
    k = c_x * h
    return k, c_x * dh * c_x / muw, -c_x * dh * z / load


def effective_loads(chassis, V_F, V_S, yaw_rate, accel=None):
    """Normal loads with quasi-static load transfer, and where they are not floored.

    ``W_i = W0_i + T^x_i a_x + T^y_i a_y`` (:mod:`skidsteer.model.loads`) with the body's
    accelerations ``accel = (a_x, a_y)`` (m/s^2) when given (in a transient: the sum of
    the forces over M, :func:`skidsteer.model.dynamics.transient_accelerations`), else the
    steady-motion ones ``a_x = -phi' V_S``, ``a_y = phi' V_F`` (eq. 2.7 with zero
    derivatives; exact in a steady state). A point the transfer would lift keeps
    ``1e-9 W0_i`` (it carries no force; the model does not describe tipping over).

    Returns ``(W, active)``, shape (..., n): N, and True where ``W`` is not floored.
    """
    vf = np.asarray(V_F, dtype=float)[..., None]
    vs = np.asarray(V_S, dtype=float)[..., None]
    r = np.asarray(yaw_rate, dtype=float)[..., None]
    if accel is None:
        ax, ay = -r * vs, r * vf
    else:
        ax = np.asarray(accel[0], dtype=float)[..., None]
        ay = np.asarray(accel[1], dtype=float)[..., None]
    w = chassis.load + chassis.transfer_x * ax + chassis.transfer_y * ay
    floor = 1e-9 * chassis.load
    active = w > floor
    return np.where(active, w, floor), active


def rolling_force(c_rr, load, forward):
    """Rolling resistance ``F_rr`` (N) and its partials ``dF_rr/ds`` (N s/m, with the side
    speed held: ``dv^F = -ds``) and ``dF_rr/dW`` (1); arrays like ``forward`` (m/s)."""
    root = np.sqrt(forward * forward + ROLLING_EPS ** 2)
    unit = forward / root
    f = -c_rr * load * unit
    df_ds = c_rr * load * ROLLING_EPS ** 2 / root ** 3
    return f, df_ds, -c_rr * unit


def ellipse_gains(slip, lateral, load, mu_x, mu_y, c_x, c_y):
    """Gains ``(k_x, k_y)`` (N s/m) of the ``friction-ellipse`` law and what the partials
    need: ``(k_x, k_y, k_sat, sat_x, sat_y, u_e, q)`` with ``q = mu_x / mu_y`` and
    ``u_e = sqrt(s^2 + q^2 (v^S)^2)`` (m/s). ``k_sat`` is floored at ``max(C_x, C_y)``
    (where it is larger both components are linear), so it is finite at zero slip."""
    q = mu_x / mu_y
    u_e = np.hypot(slip, q * lateral)
    muw = mu_x * load
    cmax = np.maximum(c_x, c_y)
    k_sat = muw / np.maximum(u_e, muw / cmax)
    sat_x = k_sat < c_x
    sat_y = k_sat < c_y
    return (np.where(sat_x, k_sat, c_x), np.where(sat_y, k_sat, c_y), k_sat, sat_x, sat_y,
            u_e, q)


def contact_forces(chassis, slip, lateral, load, forward=None):
    """Forces of the chassis's law at given slips and loads (module docstring).

    ``forward`` (m/s): the contact points' forward ground velocity ``v^F``, needed when the
    chassis has rolling resistance. Returns ``(u, k, F, S, extra)`` with
    ``u = hypot(s, v^S)`` (m/s), the longitudinal gain ``k`` (N s/m), the forces ``F, S``
    (N) and ``extra``, what :func:`force_partials` needs.
    """
    mux, cx = chassis.friction, chassis.slip_stiffness
    muy, cy = chassis.friction_lateral, chassis.slip_stiffness_lateral
    if chassis.law_code == 2:
        kx, ky, k_sat, sat_x, sat_y, u_e, q = ellipse_gains(slip, lateral, load, mux, muy,
                                                            cx, cy)
        F = kx * slip
        S = -ky * lateral
        extra = ("ellipse", kx, ky, k_sat, sat_x, sat_y, u_e, q, load)
        k = kx
    else:
        kappa = (cy * mux) / (cx * muy)
        rho = cy / cx
        u_a = np.hypot(slip, kappa * lateral)
        k, dk_du, dk_dw = gain_and_derivatives(chassis.law_code, u_a, load, mux, cx)
        F = k * slip
        S = -(rho * k) * lateral
        extra = (u_a, kappa, rho, dk_du, dk_dw)
    if chassis.has_rolling_resistance:
        f_rr, drr_ds, drr_dw = rolling_force(chassis.rolling_resistance, load, forward)
        F = F + f_rr
        extra = extra + (drr_ds, drr_dw)
    return np.hypot(slip, lateral), k, F, S, extra


def _ellipse_partials(slip, lateral, extra):
    _, kx, ky, k_sat, sat_x, sat_y, u_e, q, load = extra[:9]
    pos = u_e > 0
    ue2 = np.where(pos, u_e * u_e, 1.0)
    dks_ds = np.where(pos, -k_sat * slip / ue2, 0.0)
    dks_dl = np.where(pos, -k_sat * q * q * lateral / ue2, 0.0)
    dks_dw = k_sat / load
    fs = kx + np.where(sat_x, slip * dks_ds, 0.0)
    fl = np.where(sat_x, slip * dks_dl, 0.0)
    ss_ = -np.where(sat_y, lateral * dks_ds, 0.0)
    sl = -(ky + np.where(sat_y, lateral * dks_dl, 0.0))
    fw = np.where(sat_x, slip * dks_dw, 0.0)
    sw = -np.where(sat_y, lateral * dks_dw, 0.0)
    return fs, fl, ss_, sl, fw, sw


def force_partials(slip, lateral, k, extra):
    """Partial derivatives of ``F`` and ``S`` by ``s``, ``v^S`` and ``W``, shape (..., n).

    ``du_a/ds = s/u_a``, ``du_a/dv^S = kappa^2 v^S / u_a`` (zero at ``u_a = 0``, where the
    product with the slip vanishes anyway): returns ``(dF/ds, dF/dv^S, dS/ds, dS/dv^S,
    dF/dW, dS/dW)`` in N s/m and 1 (forces per newton of load). The rolling resistance's
    partials (side speeds held, so ``dv^F = -ds``) are added to ``dF/ds`` and ``dF/dW``.
    """
    if isinstance(extra[0], str):               # friction-ellipse
        out = list(_ellipse_partials(slip, lateral, extra))
        rest = extra[9:]
    else:
        u_a, kappa, rho, dk_du, dk_dw = extra[:5]
        pos = u_a > 0
        ua = np.where(pos, u_a, 1.0)
        es = np.where(pos, slip / ua, 0.0)
        el = np.where(pos, lateral / ua, 0.0) * kappa * kappa
        fs = k + dk_du * slip * es
        fl = dk_du * slip * el
        ss_ = -rho * dk_du * lateral * es
        sl = -rho * (k + dk_du * lateral * el)
        out = [fs, fl, ss_, sl, dk_dw * slip, -rho * dk_dw * lateral]
        rest = extra[5:]
    if rest:
        out[0] = out[0] + rest[0]
        out[4] = out[4] + rest[1]
    return tuple(out)
