"""The chassis: a set of contact points, the only thing the physics reads of a robot.

A :class:`Chassis` holds, per contact point, a position relative to the centre of gravity
(m, body frame, ROS REP 103: x forward, y left), the side that drives it, its normal load
(N), friction coefficient and slip stiffness (N s/m), plus the robot's mass (kg) and yaw
inertia (kg m^2). A four-wheel robot gives four points; a six-wheel robot or a track made
of many points needs no new physics code, only another Chassis. Leading axes of the
arrays run over a batch ("fleet") of robots.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..base.errors import InputError
from .tyres import COMPILED_LAWS, LAW_CODES, TYRE_LAWS

__all__ = ["Chassis", "LEFT", "RIGHT", "POINT_FIELDS"]

#: Per-point arrays of a Chassis (last axis the contact points), in constructor order.
POINT_FIELDS = ("x", "y", "load", "friction", "slip_stiffness", "friction_lateral",
                "slip_stiffness_lateral", "transfer_x", "transfer_y", "rolling_resistance")


#: Side index of a contact point driven by the left motor (input ``v1``).
LEFT = 0


#: Side index of a contact point driven by the right motor (input ``v2``).
RIGHT = 1


@dataclass(frozen=True)
class Chassis:
    """Contact points of one robot or of a batch ("fleet") of robots.

    All arrays are read-only numpy arrays. The last axis runs over the ``n`` contact points;
    leading axes, if any, run over a batch of robots and broadcast against a batch of inputs.

    Attributes
    ----------
    x, y : ndarray, shape (..., n), m
        Contact point positions in the body frame relative to the centre of gravity
        (x forward, y left).
    side : ndarray of int, shape (n,)
        ``LEFT`` (0, driven at ``v1``) or ``RIGHT`` (1, driven at ``v2``) for each point.
    load : ndarray, shape (..., n), N
        Normal load ``W_i`` on each point.
    friction : ndarray, shape (..., n), dimensionless
        Friction coefficient ``mu0`` at each point.
    slip_stiffness : ndarray, shape (..., n), N s/m
        Slip stiffness ``C`` at each point.
    mass : ndarray, shape (...), kg
        Robot mass ``M``.
    yaw_inertia : ndarray, shape (...), kg m^2
        Yaw inertia ``J`` about the centre of gravity.
    friction_lateral, slip_stiffness_lateral : ndarray, shape (..., n), 1 and N s/m
        Lateral friction coefficient ``mu_y`` and slip stiffness ``C_y`` (default: the
        longitudinal ones). Read by the laws ``anisotropic`` and ``janosi-hanamoto``
        (:mod:`skidsteer.model.tyres`); ``coulomb`` ignores them.
    transfer_x, transfer_y : ndarray, shape (..., n), N/(m/s^2)
        Quasi-static load transfer per unit longitudinal and lateral acceleration
        (:func:`skidsteer.model.loads.transfer_coefficients`; default 0: no transfer).
    rolling_resistance : ndarray, shape (..., n), dimensionless
        Rolling-resistance coefficient ``c_rr >= 0`` of each point (default 0: none;
        :func:`skidsteer.model.tyres.rolling_force`).
    tyre_law : str
        One of :data:`skidsteer.model.tyres.TYRE_LAWS` (default ``"coulomb"``, eq. 2.4).
    """

    x: np.ndarray
    y: np.ndarray
    side: np.ndarray
    load: np.ndarray
    friction: np.ndarray
    slip_stiffness: np.ndarray
    mass: np.ndarray
    yaw_inertia: np.ndarray
    friction_lateral: np.ndarray | None = None
    slip_stiffness_lateral: np.ndarray | None = None
    transfer_x: np.ndarray | None = None
    transfer_y: np.ndarray | None = None
    rolling_resistance: np.ndarray | None = None
    tyre_law: str = "coulomb"

    def __post_init__(self) -> None:
        if self.tyre_law not in TYRE_LAWS:
            raise InputError("tyre_law", "must be one of " + ", ".join(TYRE_LAWS),
                             self.tyre_law)
        for lat, lon in (("friction_lateral", "friction"),
                         ("slip_stiffness_lateral", "slip_stiffness")):
            if getattr(self, lat) is None:
                object.__setattr__(self, lat, getattr(self, lon))
        for name in ("transfer_x", "transfer_y", "rolling_resistance"):
            if getattr(self, name) is None:
                object.__setattr__(self, name, 0.0)
        side = np.asarray(self.side)
        if side.ndim != 1 or side.size == 0 or not np.all((side == LEFT) | (side == RIGHT)):
            raise InputError("side", "must be a non-empty 1-D array of 0 (left) and 1 (right)",
                             side.tolist())
        n = side.size
        object.__setattr__(self, "side", _readonly(side.astype(np.intp)))
        for name in POINT_FIELDS:
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.ndim == 0:
                arr = np.full(n, float(arr))
            elif arr.shape[-1] != n:
                raise InputError(name, f"must be a scalar or have last axis of length {n} "
                                 "(one value per contact point)", arr.shape)
            _check_array(name, arr, positive=not name.startswith(("x", "y", "transfer",
                                                                   "rolling")))
            if name == "rolling_resistance" and not np.all(arr >= 0):
                raise InputError(name, "must be >= 0", arr.tolist() if arr.size < 8 else
                                 "array")
            object.__setattr__(self, name, _readonly(arr))
        for name in ("mass", "yaw_inertia"):
            arr = np.asarray(getattr(self, name), dtype=float)
            _check_array(name, arr, positive=True)
            object.__setattr__(self, name, _readonly(arr))
        try:
            bshape = np.broadcast_shapes(*(getattr(self, k).shape[:-1] for k in POINT_FIELDS),
                                         self.mass.shape, self.yaw_inertia.shape)
        except ValueError:
            raise InputError("chassis", "batch shapes of the arrays do not broadcast",
                             {k: getattr(self, k).shape for k in ("x", "load", "mass")}) from None
        object.__setattr__(self, "_batch_shape", bshape)     # the arrays are read-only
        transfer = bool(np.any(self.transfer_x != 0) or np.any(self.transfer_y != 0))
        object.__setattr__(self, "_transfer", transfer)
        rolling = bool(np.any(self.rolling_resistance != 0))
        object.__setattr__(self, "_rolling", rolling)
        object.__setattr__(self, "_coulomb", self.tyre_law == "coulomb" and not transfer
                           and not rolling)

    @property
    def n_points(self) -> int:
        """Number of contact points ``n``."""
        return int(self.side.size)

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """Shape of the robot batch (``()`` for one robot)."""
        return self._batch_shape

    @property
    def has_load_transfer(self) -> bool:
        """True if some transfer coefficient is non-zero (``load_transfer`` is on)."""
        return self._transfer

    @property
    def has_rolling_resistance(self) -> bool:
        """True if some point has a rolling-resistance coefficient ``c_rr > 0``."""
        return self._rolling

    @property
    def compiled(self) -> bool:
        """True if the compiled (numba) kernels implement this chassis's physics: every
        tyre law (:data:`~skidsteer.model.tyres.COMPILED_LAWS`), with rolling resistance and
        load transfer."""
        return self.tyre_law in COMPILED_LAWS

    @property
    def compiled_dynamics(self) -> bool:
        """True if the compiled time integrators implement this chassis's dynamics: as
        :attr:`compiled`, and no load transfer (in a transient its loads follow the actual
        accelerations, :func:`skidsteer.model.dynamics.transient_accelerations`, which only
        the numpy reference path computes)."""
        return self.compiled and not self._transfer

    @property
    def is_coulomb(self) -> bool:
        """True for the paper's model: the ``coulomb`` law and static loads. Such a chassis
        runs on the paper's code paths (eq. 2.4); any other on :mod:`skidsteer.model.tyres`."""
        return self._coulomb

    @property
    def law_code(self) -> int:
        """Saturation shape of the tyre law (:data:`skidsteer.model.tyres.LAW_CODES`)."""
        return LAW_CODES[self.tyre_law]

    def with_arrays(self, **arrays) -> "Chassis":
        """A copy with some arrays replaced (the tyre law and the other arrays kept)."""
        return dataclasses.replace(self, **arrays)

    @property
    def is_left(self) -> np.ndarray:
        """Boolean mask, shape (n,): True where the point is driven by the left side."""
        return self.side == LEFT

    def drive_speed(self, v_left, v_right) -> np.ndarray:
        """Circumferential speed ``v_i`` of each point, shape (..., n), m/s."""
        vl = np.asarray(v_left, dtype=float)[..., None]
        vr = np.asarray(v_right, dtype=float)[..., None]
        return np.where(self.is_left, vl, vr)

    def max_rate(self) -> np.ndarray:
        """Upper bound of the fastest decay rate of the linear friction regime, 1/s.

        ``sum(C_i)/M + sum(C_i (x_i^2 + y_i^2))/J``: the sum of the translational and the
        yaw rates (MODEL.md section 2, unsaturated law ``P = C u``). An explicit step must
        keep ``dt * max_rate`` of order 1 to be stable.
        """
        c = np.maximum(self.slip_stiffness, self.slip_stiffness_lateral)
        return (np.sum(c, axis=-1) / self.mass
                + np.sum(c * (self.x ** 2 + self.y ** 2), axis=-1) / self.yaw_inertia)

    @staticmethod
    def stack(chassis: "list[Chassis]") -> "Chassis":
        """Stack robots with the same contact layout into a fleet, batch shape (len,)."""
        if not chassis:
            raise InputError("chassis", "must hold at least one robot", [])
        side = chassis[0].side
        for i, c in enumerate(chassis):
            if c.batch_shape != () or not np.array_equal(c.side, side):
                raise InputError(f"chassis[{i}]", "must be one robot with the same sides as "
                                 "chassis[0]", c.side.tolist())
            if c.tyre_law != chassis[0].tyre_law:
                raise InputError(f"chassis[{i}]", "must have the tyre law of chassis[0]",
                                 c.tyre_law)
        kw = {k: np.stack([np.broadcast_to(getattr(c, k), getattr(chassis[0], k).shape)
                           for c in chassis])
              for k in POINT_FIELDS + ("mass", "yaw_inertia")}
        return Chassis(side=side, tyre_law=chassis[0].tyre_law, **kw)


def _readonly(arr: np.ndarray) -> np.ndarray:
    arr = np.array(arr, copy=True)
    arr.setflags(write=False)
    return arr


def _check_array(name: str, arr: np.ndarray, *, positive: bool) -> None:
    if not np.all(np.isfinite(arr)):
        raise InputError(name, "must be finite", arr.tolist() if arr.size < 8 else "array")
    if positive and not np.all(arr > 0):
        raise InputError(name, "must be > 0", arr.tolist() if arr.size < 8 else "array")
