"""The kinds of model, as one vocabulary: fitted models (calibration, fit files, export) and
the models :func:`skidsteer.kinematic.models.simulate_model` runs.

:class:`ModelKind` is a ``str`` enum: each member equals its text (``ModelKind.ICR ==
"icr"``), prints as it (``f"{ModelKind.ICR}"`` is ``icr``) and is written to JSON as it, so
fit files and command-line text are the same as with plain strings.
"""

from __future__ import annotations

from enum import Enum

__all__ = ["ModelKind", "FIT_KINDS", "SimModel", "OdometryKind", "TextEnum"]


class TextEnum(str, Enum):
    """A ``str`` enum whose members print, format and compare as their text (the base of
    every kind here and of :class:`skidsteer.calibration.gyroinfo.GainSource`)."""

    def __str__(self) -> str:     # "icr", not "ModelKind.ICR", on every Python version
        return str(self.value)

    def __repr__(self) -> str:    # ModelKind.ICR, as written in code (signatures, help)
        return f"{type(self).__name__}.{self.name}"

    def __format__(self, spec: str) -> str:
        return format(str(self.value), spec)


class ModelKind(TextEnum):
    """A calibration model (skidsteer.calibration.fits, .dynamic) or a multi-fit document."""

    EQUIVALENT = "equivalent"     # equivalent differential drive (eq. 3.2)
    ICR = "icr"                   # constant instantaneous centres (Mandow et al. 2007)
    LINEAR = "linear"             # 3 x 2 matrix (Anousaki and Kyriakopoulos 2007)
    DYNAMIC = "dynamic"           # the robot's parameters in the dynamic model
    ALL = "all"                   # a document holding several fits


#: The single-fit kinds, in the order calibrate fits them.
FIT_KINDS = (ModelKind.EQUIVALENT, ModelKind.ICR, ModelKind.LINEAR, ModelKind.DYNAMIC)


class SimModel(TextEnum):
    """A model of the robot that :func:`skidsteer.kinematic.models.simulate_model` runs."""

    DYNAMIC = "dynamic"           # MODEL.md section 2, adaptive integration
    QUASI = "quasi"               # the quasi-kinematic map, section 3
    DIFF = "diff"                 # the ideal differential drive, section 1


class OdometryKind(TextEnum):
    """An odometry model of :func:`skidsteer.kinematic.odometry.odometry_models`, and a way
    of using a kinematic model for control (:data:`skidsteer.control.tracking.WAYS`)."""

    DIFF = "diff"                 # the ideal differential drive, track b (section 1)
    MULTIPLIER = "multiplier"     # the differential drive of track chi b (eq. 3.2)
    QUASI = "quasi"               # the quasi-kinematic map (section 3)
