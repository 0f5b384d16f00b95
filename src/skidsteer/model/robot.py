"""Robot parameters (a frozen, validated dataclass) and the chassis they build.

A :class:`Robot` holds the paper's parameters (MODEL.md, "The reference robot"). The physics
never reads a Robot directly: it reads a :class:`Chassis`, a set of contact points, each with
a position relative to the centre of gravity, a driven side and a normal load. A four-wheel
robot gives four points; a six-wheel robot or a track made of many points needs no new
physics code, only another Chassis.

Units are SI throughout; frames follow ROS REP 103 (x forward, y left, z up).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..base.errors import InputError, suggest
from .chassis import LEFT, RIGHT, Chassis
from .robotfile import (PAPER_KEYS, ROBOT_KEYS, ROBOT_LIMITS, ROBOT_TEMPLATE, V2_KEYS,
                        TEMPLATE_KINDS)

__all__ = ["Robot", "Chassis", "as_chassis", "get_preset", "ROBOT_KEYS", "PAPER_KEYS",
           "V2_KEYS", "ROBOT_LIMITS", "ROBOT_TEMPLATE", "TEMPLATE_KINDS", "robot_template",
           "LEFT", "RIGHT"]


@dataclass(frozen=True)
class Robot:
    """Parameters of a skid-steered robot (MODEL.md, "The robot"; doc/robots.md).

    The paper's four-wheel robot is given by ``track``, ``wheelbase`` and ``cog_position``;
    any other chassis by ``wheels`` and/or ``tracks`` (which then set ``track``,
    ``wheelbase`` and ``cog_position`` as derived, descriptive values).

    Parameters
    ----------
    name : str
        A label.
    mass : float, kg
        Mass ``M`` (> 0).
    yaw_inertia : float, kg m^2
        Yaw inertia ``J`` about the centre of gravity (> 0).
    track : float, m
        Track ``b``, wheel centre to wheel centre (> 0). With wheel/track lists: the
        distance between the mean lateral positions of the left and right contact points.
    wheelbase : float, m
        Wheelbase ``a`` (> 0). With lists: from the rearmost to the foremost contact.
    cog_position : float
        ``p`` in (0, 1): the front axle is ``p*a`` ahead of the centre of gravity,
        the rear axle ``(1-p)*a`` behind it. With lists: foremost contact x over ``a``.
    friction : float
        Friction coefficient ``mu0`` (> 0); the longitudinal ``mu_x`` of other laws.
    slip_stiffness : float, N s/m
        Tyre slip stiffness ``C`` (> 0); the longitudinal ``C_x`` of other laws. Per wheel;
        a track's is spread evenly over its contact points (``C / contact_points`` each).
    gravity : float, m/s^2
        Gravitational acceleration ``g`` (> 0), default 9.81.
    wheels : sequence of :class:`~skidsteer.model.layout.Wheel` (or dicts), optional
    tracks : sequence of :class:`~skidsteer.model.layout.Track` (or dicts), optional
    tyre_law : str
        ``"coulomb"`` (default, eq. 2.4), ``"anisotropic"`` or ``"janosi-hanamoto"``
        (:mod:`skidsteer.model.tyres`).
    friction_lateral, slip_stiffness_lateral : float, optional (1, N s/m)
        ``mu_y`` and ``C_y`` of the other laws (default: ``friction``, ``slip_stiffness``).
    load_transfer : bool
        Quasi-static load transfer from the steady-motion accelerations (needs
        ``cog_height``; off by default, as in the paper). See :mod:`skidsteer.model.loads`.
    cog_height : float, m, optional
        Height of the centre of gravity above the ground.
    wheel_radius : float, m, optional
        Used by calibration from bags and by the exports.
    left_joints, right_joints : sequence of str, optional
        Names of the wheel joints of each side (ROS), for bags and exports.
    max_wheel_speed : float, m/s, optional
        Circumferential wheel-speed limit.
    rolling_resistance : float
        Rolling-resistance coefficient ``c_rr >= 0`` (default 0, as in the paper):
        a force ``c_rr W_i`` against each contact's forward motion
        (:func:`skidsteer.model.tyres.rolling_force`).
    actuator_lag : float, s
        Time constant ``tau >= 0`` of a first-order lag between commanded and actual side
        speeds (default 0: none). Steady states ignore it; it shapes the window averages
        after a command change (:func:`skidsteer.model.inputs.lagged_window_mean`).
    terrain : str, optional
        Name (or TOML path) of the terrain whose parameters were applied
        (:mod:`skidsteer.model.terrain`); a robot file's ``terrain = "..."`` applies them.

    Examples
    --------
    >>> from skidsteer import Robot
    >>> r = Robot.preset("utar")
    >>> r.wheel_loads().round(2).tolist()
    [135.38, 135.38, 158.92, 158.92]
    """

    name: str
    mass: float
    yaw_inertia: float
    track: float | None = None
    wheelbase: float | None = None
    cog_position: float | None = None
    friction: float | None = None
    slip_stiffness: float | None = None
    gravity: float = 9.81
    wheels: tuple = ()
    tracks: tuple = ()
    tyre_law: str = "coulomb"
    friction_lateral: float | None = None
    slip_stiffness_lateral: float | None = None
    load_transfer: bool = False
    cog_height: float | None = None
    wheel_radius: float | None = None
    left_joints: tuple | None = None
    right_joints: tuple | None = None
    max_wheel_speed: float | None = None
    rolling_resistance: float = 0.0
    actuator_lag: float = 0.0
    terrain: str | None = None
    source: str = field(default="", compare=False, repr=False)

    def __post_init__(self) -> None:
        from .robotfile import check_robot

        check_robot(self)

    # ----- construction -------------------------------------------------------------
    @classmethod
    def from_dict(cls, data: dict[str, Any], *, source: str = "") -> "Robot":
        """Build a robot from a mapping with the keys of a robot file (:data:`ROBOT_KEYS`).

        Unknown keys are errors that suggest the nearest valid key; missing keys are
        errors; values are checked as in the constructor.
        """
        from .robotfile import robot_kwargs

        kw = robot_kwargs(data)
        terrain = kw.pop("terrain", None)
        if terrain is None:
            return cls(**kw, source=source)
        from .terrain import apply_terrain, get_terrain

        ter = get_terrain(terrain)
        given = {k: kw.pop(k) for k in list(kw) if k in ter.ROBOT_FIELDS}
        kw.setdefault("friction", ter.friction)
        kw.setdefault("slip_stiffness", 1.0)     # replaced by the terrain's just below
        rob = apply_terrain(cls(**kw, source=source), ter)
        return rob.replace(**given) if given else rob

    @classmethod
    def from_toml(cls, path: str | Path) -> "Robot":
        """Read a robot TOML file (see :data:`ROBOT_TEMPLATE` and doc/robots.md)."""
        from ..base.io import read_toml

        data = read_toml(path)
        try:
            return cls.from_dict(data, source=str(path))
        except InputError as exc:
            raise InputError(f"{path}: {exc.field}", exc.rule, exc.value, hint=exc.hint) from None

    @classmethod
    def preset(cls, name: str) -> "Robot":
        """A built-in robot by name (see :func:`skidsteer.model.presets.preset_names`)."""
        return get_preset(name)

    @classmethod
    def load(cls, spec: "str | Path | Robot") -> "Robot":
        """A preset name, a path to a TOML file, or a Robot (returned as it is)."""
        if isinstance(spec, Robot):
            return spec
        from ..base.io import shipped_name
        from .presets import PRESETS

        text = str(spec)
        if shipped_name(text, PRESETS, fold_case=True) is not None:  # a local file wins
            return cls.preset(text)
        path = Path(text)
        if path.suffix.lower() == ".toml" or path.exists():
            return cls.from_toml(path)
        raise InputError("robot", "is neither a preset nor a TOML file", text,
                         hint=suggest(text.lower(), PRESETS) or
                         "presets: " + ", ".join(sorted(PRESETS)))

    @property
    def has_layout(self) -> bool:
        """True if the chassis is given by wheel/track lists (not the eight keys)."""
        return bool(self.wheels or self.tracks)

    def replace(self, **changes: Any) -> "Robot":
        """A copy with some parameters changed (validated again)."""
        names = [f.name for f in dataclasses.fields(self)]
        for key in changes:
            if key not in names:
                raise InputError(key, "is not a robot key", hint=suggest(key, names)
                                 or "valid keys: " + ", ".join(ROBOT_KEYS))
        if self.has_layout:
            geo = {k: changes.pop(k) for k in ("track", "wheelbase", "cog_position")
                   if k in changes}
            if geo and "wheels" not in changes and "tracks" not in changes:
                changes.update(self._moved_layout(**geo))
            elif geo:
                raise InputError(next(iter(geo)), "cannot change with the wheel/track lists "
                                 "at once")
            changes = {"track": None, "wheelbase": None, "cog_position": None, **changes}
        return dataclasses.replace(self, **changes)

    def _moved_layout(self, track=None, wheelbase=None, cog_position=None):
        """Wheels and tracks with the derived geometry changed: x scaled about the
        foremost contact by ``wheelbase / a`` and shifted so that it lies at
        ``cog_position * wheelbase``; y scaled by ``track / b`` about the midline between
        the sides. Given loads are kept (and checked again)."""
        from .robotfile import check_finite

        a0, b0, p0 = self.wheelbase, self.track, self.cog_position
        a1 = a0 if wheelbase is None else check_finite("wheelbase", wheelbase, positive=True)
        p1 = p0 if cog_position is None else check_finite("cog_position", cog_position)
        b1 = b0 if track is None else check_finite("track", track, positive=True)
        front = p0 * a0
        sides = self.contact_sides()
        ys = self.contact_positions()[:, 1]
        mid = 0.5 * (ys[sides == LEFT].mean() + ys[sides == RIGHT].mean())

        def mx(x):
            return p1 * a1 - (front - x) * (a1 / a0)

        def my(y):
            return mid + (y - mid) * (b1 / b0)

        wheels = [dataclasses.replace(w, x=mx(w.x), y=my(w.y)) for w in self.wheels]
        tracks = [dataclasses.replace(t, x_front=mx(t.x_front), x_rear=mx(t.x_rear),
                                      y=my(t.y)) for t in self.tracks]
        return {"wheels": tuple(wheels), "tracks": tuple(tracks)}

    def to_dict(self) -> dict[str, Any]:
        """The robot as a plain dict with the keys of a robot file (:meth:`from_dict`
        reads it back). A paper robot with no optional key gives exactly the keys of
        :data:`PAPER_KEYS`."""
        from .robotfile import robot_dict

        return robot_dict(self)

    def to_toml(self) -> str:
        """The robot as TOML text that :meth:`from_toml` reads back."""
        from .robotfile import robot_toml

        return robot_toml(self)

    # ----- derived quantities -------------------------------------------------------
    def contact_positions(self) -> np.ndarray:
        """Contact points relative to the COG, shape (n, 2), m (MODEL.md, "The robot").

        For the paper's robot the rows are wheels 1 front-left, 2 front-right,
        3 rear-right, 4 rear-left; otherwise the wheels, then the tracks' points.
        """
        if self.has_layout:
            return np.stack([self._layout[0], self._layout[1]], axis=-1)
        a, b, p = self.wheelbase, self.track, self.cog_position
        return np.array([[p * a, b / 2], [p * a, -b / 2],
                         [-(1 - p) * a, -b / 2], [-(1 - p) * a, b / 2]])

    def contact_sides(self) -> np.ndarray:
        """Side of each contact point, shape (n,): 0 left, 1 right."""
        if self.has_layout:
            return self._layout[2]
        return np.array([LEFT, RIGHT, RIGHT, LEFT])

    def wheel_loads(self) -> np.ndarray:
        """Static normal loads ``W_i`` of the contact points, shape (n,), N (no transfer).

        The paper's robot: front wheels ``M g (1-p)/2``, rear ``M g p/2``; a wheel/track
        list: the given loads or the equal-stiffness distribution (MODEL.md notes)."""
        if self.has_layout:
            return self._layout[4].copy()
        mg, p = self.mass * self.gravity, self.cog_position
        front, rear = mg * (1 - p) / 2, mg * p / 2
        return np.array([front, front, rear, rear])

    def axle_loads(self) -> tuple[float, float]:
        """Front and rear axle loads, N (with lists: loads ahead of / behind the COG)."""
        w = self.wheel_loads()
        if self.has_layout:
            x = self.contact_positions()[:, 0]
            return float(w[x > 0].sum()), float(w[x <= 0].sum())
        return float(w[0] + w[1]), float(w[2] + w[3])

    def axles(self, tol: float = 0.01) -> list[dict]:
        """Wheels grouped into axles, front to rear: each ``{"x": m (mean x from the COG),
        "load": N (sum), "wheels": [contact indices]}``. Wheels whose x differ by at most
        ``tol`` (m) share an axle; a track is not an axle (its points are left out), so a
        tracked robot has none. Four wheels: the front and the rear axle."""
        if not self.has_layout:
            w = self.wheel_loads()
            a, p = self.wheelbase, self.cog_position
            return [{"x": float(p * a), "load": float(w[0] + w[1]), "wheels": [0, 1]},
                    {"x": float(-(1 - p) * a), "load": float(w[2] + w[3]), "wheels": [2, 3]}]
        n = len(self.wheels)
        x, w = self.contact_positions()[:n, 0], self.wheel_loads()[:n]
        out: list[dict] = []
        for i in np.argsort(-x, kind="stable"):
            if out and abs(out[-1]["x_last"] - x[i]) <= tol:
                out[-1]["wheels"].append(int(i))
                out[-1]["x_last"] = x[i]
            else:
                out.append({"wheels": [int(i)], "x_last": x[i]})
        return [{"x": float(np.mean(x[g["wheels"]])), "load": float(w[g["wheels"]].sum()),
                 "wheels": sorted(g["wheels"])} for g in out]

    def chassis(self) -> Chassis:
        """The contact points of this robot as a :class:`Chassis`."""
        pos = self.contact_positions()
        kw = {}
        if self.tyre_law != "coulomb":
            kw = dict(tyre_law=self.tyre_law, friction_lateral=self.friction_lateral,
                      slip_stiffness_lateral=self.slip_stiffness_lateral)
        if self.rolling_resistance:
            kw["rolling_resistance"] = self.rolling_resistance
        if self.load_transfer:
            from .loads import transfer_coefficients

            stiff = self._layout[3] if self.has_layout else None
            kw["transfer_x"], kw["transfer_y"] = transfer_coefficients(
                pos[:, 0], pos[:, 1], self.mass, self.cog_height, stiff)
        c = self.slip_stiffness
        if self.has_layout:
            # C is per wheel, and per track spread over its points (stiffness weights)
            stiff = self._layout[3]
            c = c * stiff
            if "slip_stiffness_lateral" in kw and kw["slip_stiffness_lateral"] is not None:
                kw["slip_stiffness_lateral"] = kw["slip_stiffness_lateral"] * stiff
            elif "slip_stiffness_lateral" in kw:
                kw["slip_stiffness_lateral"] = c
        return Chassis(x=pos[:, 0], y=pos[:, 1], side=self.contact_sides(),
                       load=self.wheel_loads(), friction=self.friction,
                       slip_stiffness=c, mass=self.mass,
                       yaw_inertia=self.yaw_inertia, **kw)

    def linear_time_constant(self) -> float:
        """``M / sum(C_i)``, s: the translational time constant of the unsaturated regime,
        summed over the contact points (``M/(4C)`` for four wheels; a track's stiffness is
        spread over its points, so its points add up to the track's ``C``)."""
        return self.mass / float(np.sum(self.chassis().slip_stiffness))

    def saturation_slip(self) -> np.ndarray:
        """Slip speed at which each point's friction saturates, ``mu0 W_i / C_i``, m/s."""
        ch = self.chassis()
        return ch.friction * ch.load / ch.slip_stiffness

    def describe(self) -> dict[str, Any]:
        """Parameters and derived quantities, as plain data (for ``robot show``)."""
        pos = self.contact_positions()
        loads = self.wheel_loads()
        sides = self.contact_sides()
        front, rear = self.axle_loads()
        if self.has_layout:
            names = [f"{i + 1}" for i in range(len(self.wheels))]
            for j, t in enumerate(self.tracks):
                names += [f"track {j + 1} pt {k + 1}" for k in range(t.contact_points)]
        else:
            names = ["1 front-left", "2 front-right", "3 rear-right", "4 rear-left"]
        params = self.to_dict()
        if isinstance(params.get("track"), list):       # [[track]] tables
            params["tracks"] = params.pop("track")
        for k in ("track", "wheelbase", "cog_position"):    # derived for lists
            params[k] = getattr(self, k)
        sat = self.saturation_slip()
        return {
            "parameters": params,
            "wheels": [{"wheel": names[i], "x": float(pos[i, 0]), "y": float(pos[i, 1]),
                        "side": "left" if sides[i] == LEFT else "right",
                        "load": float(loads[i]), "saturation_slip": float(sat[i])}
                       for i in range(len(loads))],
            "front_axle_load": front,
            "rear_axle_load": rear,
            "axles": [{"x": ax["x"], "load": ax["load"],
                       "wheels": [names[i] for i in ax["wheels"]]} for ax in self.axles()],
            "weight": self.mass * self.gravity,
            "linear_time_constant": self.linear_time_constant(),
            "max_rate": float(self.chassis().max_rate()),
        }


def robot_template(kind: str = "four-wheel") -> str:
    """A commented robot file of ``kind`` (one of :data:`TEMPLATE_KINDS`)."""
    from .presets import PRESETS
    from .robotfile import FILE_HEADER, KEY_COMMENTS, OPTIONAL_BLOCK, robot_toml

    if kind not in TEMPLATE_KINDS:
        raise InputError("--kind", "must be one of " + ", ".join(TEMPLATE_KINDS), kind,
                         hint=suggest(kind, TEMPLATE_KINDS))

    def key_of(line):
        return line.lstrip("# ").split("=")[0].strip() if "=" in line else None

    def optional_left(text):    # the optional keys not already set above
        given = {key_of(ln) for ln in text.splitlines() if not ln.startswith("#")} - {None}
        return "".join(ln + "\n" for ln in OPTIONAL_BLOCK.split("\n")[:-1]
                       if not (ln.startswith("# ") and key_of(ln) in given))

    if kind == "four-wheel":
        return ROBOT_TEMPLATE + optional_left(ROBOT_TEMPLATE)
    preset = "osr" if kind == "six-wheel" else "bunker"
    rob = Robot.from_dict(PRESETS[preset][0])
    note = {"six-wheel": "# Six wheels, three a side (the NASA JPL Open Source Rover; see "
                         "`skidsteer robot show osr`).\n# Each [[wheel]]: contact point x, y "
                         "(m), side; optional load (N) - give all loads or none\n# (none: "
                         "the equal-stiffness distribution, MODEL.md notes).\n",
            "tracked": "# Two tracks (the AgileX Bunker; see `skidsteer robot show bunker`)."
                       "\n# Each [[track]]: side, ground run x_rear..x_front and y (m), "
                       "contact_points\n# (default 12: b_eq within 0.1 %, 0.2 % off the "
                       "COG), optional loads "
                       "(N, one per point, rear to front).\n"}[kind]
    lines = []
    for ln in robot_toml(rob).splitlines():
        k = key_of(ln)
        comment = KEY_COMMENTS.get(k) if k and not ln.startswith("[") else None
        lines.append(f"{ln:<24} # {comment}" if comment and len(ln) < 60 else
                     (f"# {k}: {comment}\n{ln}" if comment else ln))
    text = "\n".join(lines) + "\n"
    cut = text.index("\n[[")
    return FILE_HEADER + note + text[:cut + 1] + optional_left(text) + text[cut:]


def get_preset(name: str) -> Robot:
    """The built-in robot ``name`` (case-insensitive); see :mod:`skidsteer.model.presets`."""
    from .presets import PRESETS, preset_names

    key = str(name).lower()
    if key not in PRESETS:
        raise InputError("robot", "is not a preset", name,
                         hint=suggest(key, PRESETS) or "presets: " + ", ".join(preset_names()))
    params, source = PRESETS[key]
    return Robot.from_dict(params, source=source)


def as_chassis(robot) -> Chassis:
    """A Chassis from a Robot, a preset name, a TOML path, or a Chassis."""
    if isinstance(robot, Chassis):
        return robot
    return Robot.load(robot).chassis()
