"""The record of a gyro calibration: :class:`GyroInfo`, held by
:attr:`SteadyWindows.gyro <skidsteer.calibration.windows.SteadyWindows>` when the windows'
yaw rate is a gyro's, and :class:`GainSource`, where the forward gain came from.

Made by :func:`skidsteer.calibration.gyro.gyro_windows` (a gyro stream: sign, time offset,
bias, forward gain) and :func:`skidsteer.calibration.gyro.window_gyro` (window means of a
gyro column: sign and bias; no time offset). The fit JSON stores it under ``gyro``
(:meth:`GyroInfo.to_dict`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..base.kinds import TextEnum

__all__ = ["GyroInfo", "GainSource"]


class GainSource(TextEnum):
    """Where the forward gain of a gyro calibration came from (a ``str`` enum: each member
    equals its text, as written in the fit JSON)."""

    POSE = "pose"               # v_x measured by a pose (GNSS, lidar) in the log
    DISTANCE = "distance"       # a measured straight run (``distance``, m)
    HELD = "held at 1"          # no distance known: the gain is held at 1


@dataclass(frozen=True)
class GyroInfo:
    """How a gyro became the windows' yaw rate (module docstring).

    Attributes
    ----------
    sign : +1 or -1, the sign applied to the gyro (-1: it read clockwise positive)
    sign_detected : +1 or -1, the sign estimated from the data (before any override)
    correlation : dimensionless, the normalised correlation of ``v_r - v_l`` and the gyro
        at the offset found (NaN when it cannot be computed)
    bias_rad_s : rad/s, the gyro bias removed (0 when there was no standstill)
    bias_sigma_rad_s : rad/s, its standard error (NaN when unknown)
    standstill_s : s, the standstill time the bias came from (gyro streams)
    forward_gain : :class:`GainSource`, where the forward gain came from
    offset_s : s, the time offset applied (positive: the gyro lags the encoders); None for
        window means, which cannot see it (``offset_note`` says so)
    offset_estimated_s : s, the offset estimated from the data (before any override)
    offset_note : why no offset was estimated, or None
    standstill_windows : windows at rest the bias came from (window means), or None
    pose_lag_s : s, how far the log's pose yaw rate lags the gyro, or None (no pose)
    pose_correlation : dimensionless, the correlation at that lag, or None
    distance_m : m, the measured straight run (``forward_gain`` ``distance``), or None
    distance_gain : dimensionless, ``distance_m / wheel_distance_m``, or None
    wheel_distance_m : m, the distance the wheels' mean speed integrates to, or None
    """

    sign: int
    sign_detected: int
    correlation: float
    bias_rad_s: float
    bias_sigma_rad_s: float
    standstill_s: float = 0.0
    forward_gain: GainSource = GainSource.HELD
    offset_s: float | None = None
    offset_estimated_s: float | None = None
    offset_note: str | None = None
    standstill_windows: int | None = None
    pose_lag_s: float | None = None
    pose_correlation: float | None = None
    distance_m: float | None = None
    distance_gain: float | None = None
    wheel_distance_m: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "forward_gain", GainSource(self.forward_gain))

    @property
    def twist_measured(self) -> bool:
        """True if the log had a pose, so ``v_x`` and ``v_y`` are measured (else ``v_x`` is
        the gain times the mean side speed and ``v_y`` is 0: not data)."""
        return self.forward_gain == GainSource.POSE

    def to_dict(self) -> dict:
        """The fit JSON's ``gyro`` record: the fields that are set (None left out), plain
        values (``forward_gain`` as its text)."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
               if getattr(self, f.name) is not None}
        out["forward_gain"] = str(self.forward_gain)
        return out
