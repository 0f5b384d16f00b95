"""Helpers shared by the kinematic models and the layers above (internal: not part of the
public API, no compatibility promise); here so that no module imports another's private
names."""

from __future__ import annotations

from ..base.errors import InputError

__all__ = ["twist_of"]


def twist_of(model, v1, v2, bounds):
    """``model.twist(v1, v2)`` (m/s, rad/s) of a DiffDrive or a SteadyStateMap (``bounds``:
    what a map does outside its grid), refusing other objects with an InputError."""
    from .qkmap import SteadyStateMap

    if isinstance(model, SteadyStateMap):
        return model.twist(v1, v2, bounds=bounds)
    if not hasattr(model, "twist"):
        raise InputError("model", "must have a twist(v1, v2) method (DiffDrive or "
                         "SteadyStateMap)", type(model).__name__)
    return model.twist(v1, v2)
