"""Built-in robots, each with the source of its numbers.

``utar`` is the paper's robot (MODEL.md, "The reference robot").
"""

from __future__ import annotations

from typing import Any

from .errors import InputError, suggest
from .robot import Robot

__all__ = ["PRESETS", "get_preset", "preset_names"]

#: name -> (parameters, source of the numbers)
PRESETS: dict[str, tuple[dict[str, Any], str]] = {
    "utar": (
        dict(name="U.T.A.R.", mass=60.0, yaw_inertia=2.0, track=0.5, wheelbase=0.4,
             cog_position=0.54, friction=0.61, slip_stiffness=5000.0),
        "Solc, Neuzil, Hrabec, Sembera, 'Kinematic model of a wheeled skid-steered robot', "
        "Brno University of Technology (MODEL.md, 'The reference robot'); J and C estimated "
        "there, mu0 measured.",
    ),
}


def preset_names() -> list[str]:
    """Names of the built-in robots."""
    return sorted(PRESETS)


def get_preset(name: str) -> Robot:
    """The built-in robot ``name`` (case-insensitive)."""
    key = str(name).lower()
    if key not in PRESETS:
        raise InputError("robot", "is not a preset", name,
                         hint=suggest(key, PRESETS) or "presets: " + ", ".join(preset_names()))
    params, source = PRESETS[key]
    return Robot(**params, source=source)
