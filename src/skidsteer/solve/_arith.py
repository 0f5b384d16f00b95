"""Arithmetic written once and run three ways: on Python floats (a control loop's scalar
query), on numpy arrays (the reference paths) and compiled by numba (the kernels of
:mod:`skidsteer.solve._engine`, which wrap these functions with ``njit``).

Only operators, ``abs`` and ``np.maximum``/``np.sqrt`` appear (and, in
:func:`spectral_bound`, ``np.where``, which the engine replaces by a branch), so the same
expression gives the same bits in all three. Imports nothing of the package (a kernel imports it).
"""

from __future__ import annotations

import numpy as np

__all__ = ["bilinear_cell3", "bilinear_slopes", "hurwitz_stable", "spectral_bound",
           "STABILITY_MARGIN"]

#: Tolerance of the stability test, relative: a state is stable when every eigenvalue of
#: the linearised eq. 2.7 has a real part below ``STABILITY_MARGIN * rho`` (1/s), ``rho``
#: the spectral radius (estimated from the characteristic polynomial, within a factor 3).
#: Rounding in the Jacobian (entries of size C/M) moves an eigenvalue that is exactly zero
#: by about 1e-12 of the largest; a real instability of eq. 2.7 shows up as a growth rate
#: of 1e-3 or more of the fastest rate (measured: 0.1 1/s against 0.5..40 1/s).
STABILITY_MARGIN = 1e-9


def bilinear_cell3(c00, c01, c10, c11, fi, fj):
    """Bilinear interpolation inside one cell (section 3's map) of the map's three
    quantities at once: the corners ``c00`` (i, j), ``c01`` (i, j+1), ``c10`` (i+1, j),
    ``c11`` (i+1, j+1) are each a triple ``(V_F, V_S, yaw_rate)`` (m/s, m/s, rad/s; floats
    or arrays), weighted by the fractions ``fi``, ``fj`` in [0, 1] of the query along v1
    and v2. Returns the triple ``(V_F, V_S, yaw_rate)``.

    The one bilinear interpolation of the package: the scalar and numpy queries, the
    compiled kernel and the map's inverse all call it. Each quantity is
    ``w00 f00 + w01 f01 + w10 f10 + w11 f11`` with the weights ``w00 = (1 - fi)(1 - fj)``,
    ``w01 = (1 - fi) fj``, ``w10 = fi (1 - fj)``, ``w11 = fi fj`` formed once."""
    f00, s00, r00 = c00
    f01, s01, r01 = c01
    f10, s10, r10 = c10
    f11, s11, r11 = c11
    gi = 1 - fi
    gj = 1 - fj
    w00 = gi * gj
    w01 = gi * fj
    w10 = fi * gj
    w11 = fi * fj
    return (w00 * f00 + w01 * f01 + w10 * f10 + w11 * f11,
            w00 * s00 + w01 * s01 + w10 * s10 + w11 * s11,
            w00 * r00 + w01 * r01 + w10 * r10 + w11 * r11)



def bilinear_slopes(f00, f01, f10, f11, fi, fj, step1, step2):
    """Derivatives ``(d/dv1, d/dv2)`` of one quantity of :func:`bilinear_cell3` in the
    cell (corner values ``f00`` .. ``f11`` of that quantity; steps in m/s: units of the
    values per m/s)."""
    return (((1 - fj) * (f10 - f00) + fj * (f11 - f01)) / step1,
            ((1 - fi) * (f01 - f00) + fi * (f11 - f10)) / step2)


def spectral_bound(c2, c1, c0):
    """``rho = max(|c2|, |c1|^1/2, |c0|^1/3)`` for the monic cubic
    ``l^3 + c2 l^2 + c1 l + c0`` (between a third of the largest modulus of its roots and
    three times it; units of ``c2``).

    The cube root (a ``pow`` call, the dearest operation of the stability test) is taken
    only where it can be the largest term, ``|c0| > max(|c2|, |c1|^1/2)^3``; elsewhere
    ``rho`` is that maximum (equal to the three-term maximum up to the rounding of the
    cube root). Here both sides are evaluated (arrays); the compiled engine runs a scalar
    twin with a branch (``_engine._spectral_bound_scalar``), same values."""
    m = np.maximum(abs(c2), np.sqrt(abs(c1)))
    t = abs(c0)
    return np.maximum(m, np.where(t > m * m * m, t, 0.0) ** (1.0 / 3.0))


def hurwitz_stable(j00, j01, j02, j10, j11, j12, j20, j21, j22, mass, yaw_inertia):
    """Local stability of a steady state from the Jacobian ``J = dR/dq`` of eq. 3.1 (rows
    N, N, N m; columns per m/s, m/s, rad/s), without eigenvalues.

    The linearised eq. 2.7 is ``dq' = A dq`` with ``A = diag(M, M, J_z)^-1 J`` (1/s;
    ``mass`` kg, ``yaw_inertia`` kg m^2). Its characteristic polynomial
    ``l^3 + c2 l^2 + c1 l + c0`` has ``c2 = -tr A``, ``c1`` the sum of the principal 2x2
    minors and ``c0 = -det A``. Every root has a real part below ``sigma`` exactly when the
    shifted polynomial ``p(mu + sigma)`` has all roots in the left half plane, which for a
    cubic ``mu^3 + b2 mu^2 + b1 mu + b0`` is the Routh-Hurwitz test ``b2 > 0``, ``b0 > 0``,
    ``b2 b1 > b0``. ``sigma = STABILITY_MARGIN * rho``, ``rho = max(|c2|, |c1|^1/2,
    |c0|^1/3)`` (:func:`spectral_bound`: between a third of the spectral radius and three
    times it). A non-finite entry gives False.
    """
    im = 1.0 / mass
    ij = 1.0 / yaw_inertia
    a00, a01, a02 = j00 * im, j01 * im, j02 * im
    a10, a11, a12 = j10 * im, j11 * im, j12 * im
    a20, a21, a22 = j20 * ij, j21 * ij, j22 * ij
    m00 = a11 * a22 - a12 * a21
    det = a00 * m00 + a01 * (a12 * a20 - a10 * a22) + a02 * (a10 * a21 - a11 * a20)
    c2 = -(a00 + a11 + a22)
    c1 = (a00 * a11 - a01 * a10) + (a00 * a22 - a02 * a20) + m00
    c0 = -det
    sg = STABILITY_MARGIN * spectral_bound(c2, c1, c0)
    b2 = c2 + 3.0 * sg
    b1 = c1 + (2.0 * c2 + 3.0 * sg) * sg
    b0 = c0 + (c1 + (c2 + sg) * sg) * sg
    return (b2 > 0.0) & (b0 > 0.0) & (b2 * b1 > b0)
