"""Terrains: named sets of ground parameters, each number with its provenance.

A terrain is a property of the ground, not of the robot: one parameter set per ground type,
applied to any robot (the Husky and the Warthog share ``asphalt``). The shipped terrains are
TOML files in ``skidsteer/model/terrains/``; a user's own terrain is a TOML file of the same
form (doc/robots.md, "Terrains"):

    name = "my-lawn"
    friction = 0.55                # mu_x, longitudinal friction coefficient
    friction_lateral = 0.7         # mu_y, lateral friction coefficient
    rolling_resistance = 0.08      # c_rr, rolling/motion resistance coefficient
    slip_stiffness_per_load = 34.0 # C per wheel over its mean static load, s/m
    # optional: lateral_stiffness_ratio = 1.0 (C_y / C_x), description, [source] table

Applying a terrain to a robot (:func:`apply_terrain`) sets ``tyre_law =
"friction-ellipse"`` (:mod:`skidsteer.model.tyres`), ``friction``, ``friction_lateral``,
``rolling_resistance``, and the slip stiffness per wheel or track
``C = slip_stiffness_per_load x M g / n`` (``n`` wheels plus tracks), ``C_y = ratio x C``.
U.T.A.R.'s ``C = 5000 N s/m`` at 60 kg on four wheels is 33.98 s/m.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from ..base.errors import InputError, suggest

__all__ = ["Terrain", "TERRAIN_FIELDS", "TERRAIN_LIMITS", "terrain_names", "get_terrain",
           "read_terrain", "apply_terrain"]

_DIR = Path(__file__).resolve().parent / "terrains"

#: Parameter -> (lower, upper, lower bound included): the accepted ranges.
TERRAIN_LIMITS = {
    "friction": (0.01, 5.0, False),
    "friction_lateral": (0.01, 5.0, False),
    "rolling_resistance": (0.0, 0.5, True),
    "slip_stiffness_per_load": (0.01, 1e4, False),
    "lateral_stiffness_ratio": (0.01, 100.0, False),
}

#: Required numeric parameters of a terrain file.
TERRAIN_FIELDS = ("friction", "friction_lateral", "rolling_resistance",
                  "slip_stiffness_per_load")

_KEYS = ("name", "description") + TERRAIN_FIELDS + ("lateral_stiffness_ratio", "source")


@dataclass(frozen=True)
class Terrain:
    """Ground parameters (module docstring); ``source`` maps a parameter to its provenance.

    Attributes: ``friction`` mu_x (1), ``friction_lateral`` mu_y (1), ``rolling_resistance``
    c_rr (1), ``slip_stiffness_per_load`` (s/m), ``lateral_stiffness_ratio`` C_y/C_x (1).
    """

    name: str
    friction: float
    friction_lateral: float
    rolling_resistance: float
    slip_stiffness_per_load: float
    lateral_stiffness_ratio: float = 1.0
    description: str = ""
    source: dict = field(default_factory=dict, compare=False)

    #: Robot parameters a terrain sets.
    ROBOT_FIELDS = ("tyre_law", "friction", "friction_lateral", "slip_stiffness",
                    "slip_stiffness_lateral", "rolling_resistance")

    def __post_init__(self) -> None:
        for key in TERRAIN_FIELDS + ("lateral_stiffness_ratio",):
            check_terrain_value(key, getattr(self, key))
            object.__setattr__(self, key, float(getattr(self, key)))

    def replace(self, **changes) -> "Terrain":
        """A copy with some parameters changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def to_toml(self) -> str:
        """The terrain as TOML text that :func:`read_terrain` reads back."""
        lines = [f'name = "{self.name}"']
        if self.description:
            lines.append(f'description = "{self.description}"')
        for k in TERRAIN_FIELDS + ("lateral_stiffness_ratio",):
            lines.append(f"{k} = {getattr(self, k)!r}")
        if self.source:
            lines += ["", "[source]"] + [f'{k} = "{v}"' for k, v in self.source.items()]
        return "\n".join(lines) + "\n"


def check_terrain_value(key: str, value, where: str = "") -> float:
    """``value`` as a float if it lies in ``TERRAIN_LIMITS[key]``, else InputError."""
    lo, hi, closed = TERRAIN_LIMITS[key]
    rule = f"must be a number in {'[' if closed else '('}{lo:g}, {hi:g}]"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(where + key, rule, value)
    v = float(value)
    if not (v >= lo if closed else v > lo) or not v <= hi:
        raise InputError(where + key, rule, value)
    return v


def terrain_names() -> list[str]:
    """Names of the shipped terrains."""
    return sorted(p.stem for p in _DIR.glob("*.toml"))


def _from_table(data, where: str) -> Terrain:
    if not isinstance(data, dict):
        raise InputError(where.rstrip(": ") or "terrain", "must be a table of keys")
    for k in data:
        if k not in _KEYS:
            raise InputError(where + k, "is not a terrain key",
                             hint=suggest(k, _KEYS) or "keys: " + ", ".join(_KEYS))
    for k in ("name",) + TERRAIN_FIELDS:
        if k not in data:
            raise InputError(where + k, "is missing (required terrain key)")
    kw = {k: check_terrain_value(k, data[k], where) for k in TERRAIN_FIELDS}
    if "lateral_stiffness_ratio" in data:
        kw["lateral_stiffness_ratio"] = check_terrain_value(
            "lateral_stiffness_ratio", data["lateral_stiffness_ratio"], where)
    src = data.get("source", {})
    if not isinstance(src, dict):
        raise InputError(where + "source", "must be a table: parameter = provenance")
    return Terrain(name=str(data["name"]), description=str(data.get("description", "")),
                   source={str(k): str(v) for k, v in src.items()}, **kw)


def read_terrain(path) -> Terrain:
    """Read a terrain TOML file (module docstring); errors name the file and the field."""
    from ..base.io import read_toml

    return _from_table(read_toml(path), f"{path}: ")


def get_terrain(spec) -> Terrain:
    """A shipped terrain by name (case-insensitive), a TOML path, or a Terrain."""
    if isinstance(spec, Terrain):
        return spec
    text = str(spec)
    key = text.lower()
    if key in terrain_names() and not (Path(text).suffix == ".toml" and Path(text).exists()):
        return read_terrain(_DIR / f"{key}.toml")
    if Path(text).suffix.lower() == ".toml" or Path(text).exists():
        return read_terrain(text)
    raise InputError("terrain", "is neither a known terrain nor a TOML file", text,
                     hint="known terrains: " + ", ".join(terrain_names()))


def apply_terrain(robot, terrain):
    """``robot`` (a :class:`~skidsteer.model.robot.Robot`) with the terrain's parameters
    (module docstring); its ``terrain`` records the terrain's name."""
    ter = get_terrain(terrain)
    n = max(1, len(robot.wheels) + len(robot.tracks)) if robot.has_layout else 4
    c = ter.slip_stiffness_per_load * robot.mass * robot.gravity / n
    return robot.replace(tyre_law="friction-ellipse", friction=ter.friction,
                         friction_lateral=ter.friction_lateral,
                         slip_stiffness=c, slip_stiffness_lateral=c * ter.lateral_stiffness_ratio,
                         rolling_resistance=ter.rolling_resistance,
                         terrain=str(terrain) if not isinstance(terrain, type(ter)) else ter.name)
