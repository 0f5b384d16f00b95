"""Robust least squares for models with channels of residuals.

Robust fitting
--------------
Every fit is an M-estimate in three stages (:func:`robust_least_squares`): plain least
squares; a Huber fit (``f_scale = 1.345``, convex) on residuals divided by a robust scale
``sigma`` per channel (1.4826 x the median absolute residual); a Cauchy fit
(``f_scale = 2.385``, redescending, so gross outliers lose their influence) from the Huber
solution, with ``sigma`` re-estimated. Both constants give 95 % efficiency at Gaussian
noise. A window counts as an outlier when some channel's standardised residual exceeds
3 (its Cauchy weight is below 0.39).

Uncertainty
-----------
The reported covariance is the *block sandwich* (cluster-robust) covariance of the
M-estimate, the analytic form of a block bootstrap over windows:

``cov = c (J^T J)^-1 [sum_b g_b g_b^T] (J^T J)^-1 / mean(psi')^2``,  ``g_b = sum_{i in b}
psi(z_i) J_i``,  ``c = G/(G-1) m/(m-p)``,

with ``J`` the Jacobian of the standardised residuals ``z``, ``psi`` the loss's influence
function, ``m`` the number of residuals and ``b`` running over ``G`` blocks of consecutive
windows (default length ``round(N^(1/3))``, windows in recording order). Unlike Huber's
covariance for independent errors of a correct model (Huber 1981, "Robust Statistics",
sec. 7.6, the "H1" form, kept as ``cov_iid``), it stays valid when the model is not exactly
right (the residuals then depend on the manoeuvre: a model-form error) and when
neighbouring windows share errors (transients at window edges, localisation drift); it
estimates the scatter of the estimate over repeated recordings of the same kind of
manoeuvres (White 1980; Liang and Zeger 1986; for M-estimators Huber 1967).

Bounds
------
A parameter counts as *at a bound* when its estimate lies within a tenth of its standard
error (or 1e-6) of a bound of the search: the data then bound it from one side only.
``RobustFit.at_bound`` flags it; every fit then reports it held at the bound, without an
uncertainty (:func:`skidsteer.calibration.fits.fit_result`; the dynamic fit also refits the
other parameters with it held).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from .internal import MAD_TO_SIGMA, mad_sigma

__all__ = ["RobustFit", "robust_least_squares", "default_block", "HUBER_SCALE", "CAUCHY_SCALE", "OUTLIER_Z",
           "MAD_TO_SIGMA"]

HUBER_SCALE = 1.345     # Huber's constant for 95 % Gaussian efficiency
CAUCHY_SCALE = 2.385    # Cauchy constant for 95 % Gaussian efficiency
OUTLIER_Z = 3.0         # standardised residual beyond which a window is an outlier

@dataclass(frozen=True, kw_only=True)
class RobustFit:
    """Outcome of :func:`robust_least_squares`. Built by keyword only (13 fields).

    Attributes
    ----------
    x : ndarray (p,), the estimate;  x_ls : ndarray (p,), the plain least-squares estimate
    cov : ndarray (p, p), covariance of ``x``
    sigma : ndarray (C,), robust residual scale of each channel (channel units)
    z : ndarray (C, N), standardised residuals at ``x``
    weight : ndarray (N,), the smallest robust weight of each window over its channels
    outlier : ndarray (N,) bool, windows with some ``|z| > 3``
    jac : ndarray (C*N, p), Jacobian of the standardised residuals at ``x``
    success : bool;  message : str;  nfev : int
    cov_iid : ndarray (p, p), Huber's covariance for independent errors of a correct model
        (for comparison; ``cov`` is the block sandwich)
    at_bound : ndarray (p,) bool, estimates within 0.1 standard error (or 1e-6) of a bound
    """

    x: np.ndarray
    x_ls: np.ndarray
    cov: np.ndarray
    sigma: np.ndarray
    z: np.ndarray
    weight: np.ndarray
    outlier: np.ndarray
    jac: np.ndarray
    success: bool
    message: str
    nfev: int
    cov_iid: np.ndarray | None = None
    at_bound: np.ndarray | None = None


def robust_least_squares(resid: Callable[[np.ndarray], np.ndarray], x0, *, bounds=None,
                         robust: bool = True, diff_step: float = 1e-6,
                         jac: Callable[[np.ndarray], np.ndarray] | None = None,
                         block: int | None = None) -> RobustFit:
    """Robust fit of a model with channels of residuals (see module docstring).

    Parameters
    ----------
    resid : callable, ``resid(X)`` with ``X`` of shape (k, p) returns raw residuals
        (measured minus model, in each channel's unit) of shape (k, C, N).
    x0 : array (p,), start
    bounds : (lower, upper) arrays (p,), optional
    robust : bool
        False gives plain least squares (stage 1 only); its uncertainty is the classical
        ``s^2 (J^T J)^-1``.
    diff_step : float, central-difference step of the Jacobian, in parameter units
    jac : callable, optional; ``jac(x)`` returns the raw-residual Jacobian (C, N, p)
    block : int, optional, windows per block of the sandwich covariance (default
        ``round(N^(1/3))``; 1 treats windows as independent)
    """
    from scipy.optimize import least_squares

    x0 = np.asarray(x0, dtype=float)
    p = x0.size
    lo, hi = (np.full(p, -np.inf), np.full(p, np.inf)) if bounds is None else \
        (np.asarray(bounds[0], float), np.asarray(bounds[1], float))
    r0 = resid(x0[None])[0]
    n_ch, n = r0.shape
    # a floor for the robust scale: 1e-9 of the largest start residual of each channel
    floor = np.maximum(1e-12, 1e-9 * np.max(np.abs(r0), axis=-1))

    def raw_jac(x):
        if jac is not None:
            return jac(x)
        h = diff_step * np.maximum(1.0, np.abs(x))
        xs = np.concatenate([x + np.diag(h), x - np.diag(h)])
        rr = resid(xs)
        return np.moveaxis((rr[:p] - rr[p:]) / (2 * h[:, None, None]), 0, -1)

    def run(x_start, sigma, loss, f_scale):
        def fun(x):
            return (resid(x[None])[0] / sigma[:, None]).ravel()

        def fjac(x):
            return (raw_jac(x) / sigma[:, None, None]).reshape(n_ch * n, p)

        return least_squares(fun, np.clip(x_start, lo, hi), jac=fjac, bounds=(lo, hi),
                             loss=loss, f_scale=f_scale, x_scale="jac", method="trf")

    # plain least squares, each channel weighted by its RMS residual at the start
    ls = run(x0, np.maximum(np.sqrt(np.mean(r0 ** 2, axis=-1)), floor), "linear", 1.0)
    nfev = ls.nfev
    x_ls = ls.x
    r_ls = resid(x_ls[None])[0]
    if block is None:
        block = default_block(n)
    labels = np.arange(n) // max(int(block), 1)
    if not robust:
        dof = max(n - p / n_ch, 1.0)
        sigma = np.maximum(np.sqrt(np.sum(r_ls ** 2, axis=-1) / dof), floor)
        z = r_ls / sigma[:, None]
        J = (raw_jac(x_ls) / sigma[:, None, None]).reshape(n_ch * n, p)
        info = _pinv(J.T @ J)
        cov = _sandwich(info, J, z.ravel(), 1.0, labels, n_ch)
        return RobustFit(x=x_ls, x_ls=x_ls, cov=cov, sigma=sigma, z=z, weight=np.ones(n),
                         outlier=np.any(np.abs(z) > OUTLIER_Z, axis=0), jac=J,
                         success=bool(ls.success), message=f"least squares: {ls.message}",
                         nfev=nfev, cov_iid=info, at_bound=_at_bound(x_ls, cov, lo, hi))
    sigma = mad_sigma(r_ls, floor)
    hub = run(x_ls, sigma, "huber", HUBER_SCALE)
    sigma = mad_sigma(resid(hub.x[None])[0], floor)
    cau = run(hub.x, sigma, "cauchy", CAUCHY_SCALE)
    nfev += hub.nfev + cau.nfev
    x = cau.x
    r = resid(x[None])[0]
    z = r / sigma[:, None]
    J = (raw_jac(x) / sigma[:, None, None]).reshape(n_ch * n, p)
    u = (z / CAUCHY_SCALE).ravel()
    psi = z.ravel() / (1 + u * u)                      # Cauchy psi(z)
    dpsi = (1 - u * u) / (1 + u * u) ** 2              # psi'(z)
    m = psi.size
    mean_d = float(np.mean(dpsi))
    weight = (1 / (1 + (z / CAUCHY_SCALE) ** 2)).min(axis=0)
    ok = bool(ls.success and hub.success and cau.success)
    message = f"robust (Huber then Cauchy): {cau.message}"
    if mean_d > 0:
        info = _pinv(J.T @ J)
        k = 1 + (p / m) * float(np.var(dpsi)) / mean_d ** 2
        cov_iid = k * k * (np.sum(psi * psi) / max(m - p, 1)) / mean_d ** 2 * info
        cov = _sandwich(info, J, psi, mean_d, labels, n_ch)
    else:
        # most residuals lie beyond the Cauchy scale: the M-estimate's covariance formula
        # does not apply; report unknown (infinite) uncertainty and fail the fit
        cov = cov_iid = np.diag(np.full(p, np.inf))
        ok = False
        message = ("robust fit: mean psi' <= 0 (the residuals are dominated by outliers); "
                   "uncertainty unknown")
    return RobustFit(x=x, x_ls=x_ls, cov=cov, sigma=sigma, z=z, weight=weight,
                     outlier=np.any(np.abs(z) > OUTLIER_Z, axis=0), jac=J, success=ok,
                     message=message, nfev=nfev, cov_iid=cov_iid,
                     at_bound=_at_bound(x, cov, lo, hi))


def default_block(n: int) -> int:
    """Windows per block of the sandwich covariance and of block bootstraps: ``N^(1/3)``
    rounded (at least 1), the usual rate for blocks of dependent data (Kuensch 1989)."""
    return max(1, int(round(n ** (1 / 3))))


def _sandwich(info: np.ndarray, J: np.ndarray, psi: np.ndarray, mean_d: float,
              labels: np.ndarray, n_ch: int) -> np.ndarray:
    """Block sandwich covariance (module docstring). ``info`` is ``_pinv(J^T J)`` (with
    infinite variances for directions without information), ``J`` (C*N, p) and ``psi``
    (C*N,) are ordered channel-major, ``labels`` (N,) gives each window's block."""
    m, p = J.shape
    bad = ~np.isfinite(np.diag(info))
    fin = np.where(np.isfinite(info), info, 0.0)
    lab = np.tile(labels, n_ch)
    g_count = int(labels.max()) + 1 if labels.size else 1
    g = np.zeros((g_count, p))
    np.add.at(g, lab, psi[:, None] * J)
    meat = g.T @ g
    c = (g_count / max(g_count - 1, 1)) * (m / max(m - p, 1))
    cov = c * fin @ meat @ fin / mean_d ** 2
    cov[bad, :] = 0.0
    cov[:, bad] = 0.0
    cov[bad, bad] = np.inf
    return cov


def _at_bound(x: np.ndarray, cov: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Estimates within a tenth of their standard error (or 1e-6) of a bound."""
    se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    tol = np.maximum(np.where(np.isfinite(se), 0.1 * se, 0.0), 1e-6)
    return ((x - lo) <= tol) | ((hi - x) <= tol)


def _pinv(a: np.ndarray) -> np.ndarray:
    """Inverse of a symmetric information matrix ``J^T J``.

    Directions with (numerically) zero information give an infinite variance to every
    parameter that takes part in them, not a small one; the rest is the pseudo-inverse.
    """
    w, v = np.linalg.eigh(0.5 * (a + a.T))
    big = w.max() if w.size else 0.0
    good = w > 1e-12 * big if big > 0 else np.zeros(w.shape, dtype=bool)
    out = (v[:, good] / w[good]) @ v[:, good].T
    involved = np.any(np.abs(v[:, ~good]) > 1e-8, axis=1)
    out[involved, :] = np.where(np.eye(len(w), dtype=bool)[involved], np.inf, 0.0)
    out[:, involved] = np.where(np.eye(len(w), dtype=bool)[:, involved], np.inf, 0.0)
    return out
