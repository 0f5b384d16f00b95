"""Running gear of any skid-steered chassis: lists of wheels and tracks, and their contact
points (body frame, from the centre of gravity; ROS REP 103: x forward, y left).

A **wheel** is one contact point. A **track** is its ground run from ``x_rear`` to
``x_front`` at lateral position ``y``, cut into ``contact_points`` equal pieces with one
point at the middle of each (the midpoint rule for the integral of the friction forces
along the run). Its friction forces are smooth along the run, so the error of the
midpoint rule falls as ``1/n^2`` (measured: the error quarters per doubling from about
32 points on), and is about ``0.1 (L/B)^2 / n^2`` of ``b_eq`` at spin in place for a ground
run ``L`` and a track width ``B`` (both laws; doc/robots.md has the table). The default,
:func:`default_track_points` ``= max(12, ceil(11 L / B))``, keeps it within 0.1 % when the
ground run is centred on the centre of gravity and within 0.2 % when it is not (measured
0.11-0.16 % at offsets up to ``L/6``, the most the equal-stiffness loads allow;
``tests/test_tyres_track.py``, ``tests/test_terrain.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base.errors import InputError, check_finite, check_int

__all__ = ["Wheel", "Track", "DEFAULT_TRACK_POINTS", "SIDES", "layout_points",
           "check_layout", "default_track_points", "with_default_points", "MAX_COORDINATE",
           "MAX_CONTACT_POINTS", "MIN_GEAR_WIDTH"]

#: Largest contact-point coordinate |x|, |y| accepted, m (from the COG): the robot
#: limits allow a track and wheelbase up to 1 km (``ROBOT_LIMITS``), so no point of a
#: valid robot lies farther than 500 m from its COG. Checked before any arithmetic (at
#: 1e200 the load solve's SVD fails, at 1e308 LAPACK does not return).
MAX_COORDINATE = 500.0
#: Most contact points of one robot (wheels plus track points), before any is made.
MAX_CONTACT_POINTS = 10_000
#: Least distance between the mean y of the left and of the right running gear, m
#: (``ROBOT_LIMITS["track"]``'s lower bound); closer, a track's default point count
#: ``11 L / B`` would explode (two tracks at the same y ask for 1e10 points).
MIN_GEAR_WIDTH = 1e-3

#: Side names in robot files, and their side index (0 left, driven at v1; 1 right, v2).
SIDES = {"left": 0, "right": 1}

#: Fewest contact points of a track when the robot file does not say (doc/robots.md).
DEFAULT_TRACK_POINTS = 12


def default_track_points(length: float, width: float) -> int:
    """Contact points for a ground run ``length`` (m) of tracks ``width`` (m) apart that
    put ``b_eq`` within 0.1 % of the converged value (0.2 % for a ground run off the centre
    of gravity): ``max(12, ceil(11 L / B))``."""
    return max(DEFAULT_TRACK_POINTS, int(np.ceil(11.0 * length / max(width, 1e-9) - 1e-9)))

#: Two wheels closer than this (m) are the same contact point: an error.
MIN_WHEEL_DISTANCE = 0.01


def _coordinate(field: str, value) -> float:
    v = check_finite(field, value)
    if abs(v) > MAX_COORDINATE:
        raise InputError(field, f"must be within +-{MAX_COORDINATE:g} m of the centre of "
                         "gravity", v)
    return v


def _side(field: str, value) -> str:
    if value not in SIDES:
        raise InputError(field, "must be 'left' or 'right'", value)
    return value


@dataclass(frozen=True)
class Wheel:
    """One wheel: contact point ``x, y`` (m, from the COG), ``side`` ('left'/'right'),
    optional normal load ``load`` (N; default: the equal-stiffness distribution)."""

    x: float
    y: float
    side: str
    load: float | None = None

    def check(self, field: str) -> "Wheel":
        x = _coordinate(f"{field}.x", self.x)
        y = _coordinate(f"{field}.y", self.y)
        load = None if self.load is None else check_finite(f"{field}.load", self.load,
                                                           positive=True)
        return Wheel(x, y, _side(f"{field}.side", self.side), load)

    def to_dict(self) -> dict:
        d = {"x": self.x, "y": self.y, "side": self.side}
        if self.load is not None:
            d["load"] = self.load
        return d


@dataclass(frozen=True)
class Track:
    """One track: ground run from ``x_rear`` to ``x_front`` (m, from the COG) at ``y`` (m),
    ``side``, ``contact_points`` (default :data:`DEFAULT_TRACK_POINTS`, or the number of
    ``loads``), optional per-point loads ``loads`` (N, rear to front)."""

    side: str
    x_front: float
    x_rear: float
    y: float
    contact_points: int | None = None
    loads: tuple[float, ...] | None = None

    def check(self, field: str) -> "Track":
        xf = _coordinate(f"{field}.x_front", self.x_front)
        xr = _coordinate(f"{field}.x_rear", self.x_rear)
        if not xf > xr:
            raise InputError(f"{field}.x_front", "must be greater than x_rear (the front "
                             "end of the ground run ahead of its rear end)", xf)
        y = _coordinate(f"{field}.y", self.y)
        loads = None
        if self.loads is not None:
            if isinstance(self.loads, (str, bytes)) or not hasattr(self.loads, "__len__"):
                raise InputError(f"{field}.loads", "must be a list of loads (N)", self.loads)
            loads = tuple(check_finite(f"{field}.loads", v, positive=True) for v in self.loads)
        n = self.contact_points
        if n is None and loads is not None:
            n = len(loads)
        if n is None:       # set by the robot from the track width (default_track_points)
            return Track(_side(f"{field}.side", self.side), xf, xr, y, None, None)
        n = check_int(f"{field}.contact_points", n, minimum=1, maximum=MAX_CONTACT_POINTS)
        if loads is not None and len(loads) != n:
            raise InputError(f"{field}.loads", f"must hold one load per contact point "
                             f"({n})", len(loads))
        return Track(_side(f"{field}.side", self.side), xf, xr, y, n, loads)

    @property
    def length(self) -> float:
        """Length of the ground run, m."""
        return self.x_front - self.x_rear

    def points_x(self) -> np.ndarray:
        """x of the contact points (m), rear to front: midpoints of equal pieces."""
        n = self.contact_points or DEFAULT_TRACK_POINTS
        return self.x_rear + (np.arange(n) + 0.5) * (self.length / n)

    def to_dict(self) -> dict:
        d = {"side": self.side, "x_front": self.x_front, "x_rear": self.x_rear, "y": self.y,
             "contact_points": self.contact_points}
        if self.loads is not None:
            d["loads"] = list(self.loads)
        return d


def layout_points(wheels, tracks):
    """Contact points of wheels and tracks, in that order.

    Returns ``(x, y, side, stiffness, loads)``: arrays of shape (n,) (m, m, 0/1, relative
    spring stiffness: 1 per wheel, ``1/contact_points`` per track point) and the given
    loads (N) or None when none is given.
    """
    xs, ys, sides, ks, loads = [], [], [], [], []
    for w in wheels:
        xs.append(w.x)
        ys.append(w.y)
        sides.append(SIDES[w.side])
        ks.append(1.0)
        loads.append(w.load)
    for t in tracks:
        px = t.points_x()
        xs.extend(px.tolist())
        ys.extend([t.y] * px.size)
        sides.extend([SIDES[t.side]] * px.size)
        ks.extend([1.0 / px.size] * px.size)
        loads.extend(list(t.loads) if t.loads is not None else [None] * px.size)
    given = [v is not None for v in loads]
    if any(given) and not all(given):
        raise InputError("load", "give a load for every wheel and track point, or none (the "
                         "equal-stiffness distribution then computes them all)",
                         f"{sum(given)} of {len(given)} given")
    return (np.array(xs, float), np.array(ys, float), np.array(sides, np.intp),
            np.array(ks, float), np.array(loads, float) if all(given) and given else None)


def check_layout(wheels, tracks) -> None:
    """Refuse a layout with an empty side, too many contact points, or two wheels at the
    same place (in linear time: wheels hashed into cells of MIN_WHEEL_DISTANCE)."""
    sides = {w.side for w in wheels} | {t.side for t in tracks}
    for s in SIDES:
        if s not in sides:
            raise InputError("wheel", f"the {s} side has no wheel or track (a skid-steered "
                             "robot drives on both sides)")
    given = len(wheels) + sum(t.contact_points or DEFAULT_TRACK_POINTS for t in tracks)
    if given > MAX_CONTACT_POINTS:
        raise InputError("wheel", f"the robot has {given} contact points; at most "
                         f"{MAX_CONTACT_POINTS}", given)
    cells: dict[tuple[int, int], list[int]] = {}
    h = MIN_WHEEL_DISTANCE
    for i, a in enumerate(wheels):
        cx, cy = int(np.floor(a.x / h)), int(np.floor(a.y / h))
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for j in cells.get((cx + dx, cy + dy), ()):
                    b = wheels[j]
                    if np.hypot(a.x - b.x, a.y - b.y) < MIN_WHEEL_DISTANCE:
                        raise InputError(f"wheel[{i}]", f"overlaps wheel[{j}] (contact "
                                         f"points closer than {MIN_WHEEL_DISTANCE} m)",
                                         (a.x, a.y))
        cells.setdefault((cx, cy), []).append(i)


def with_default_points(wheels, tracks):
    """The tracks, each with its ``contact_points`` set (:func:`default_track_points` of
    the distance between the mean y of the left and the right running gear)."""
    if all(t.contact_points is not None for t in tracks):
        return tuple(tracks)
    ys = {0: [], 1: []}
    for w in wheels:
        ys[SIDES[w.side]].append(w.y)
    for t in tracks:
        ys[SIDES[t.side]].append(t.y)
    width = abs(np.mean(ys[0]) - np.mean(ys[1])) if ys[0] and ys[1] else 1.0
    if not width >= MIN_GEAR_WIDTH:
        raise InputError("track", f"the left and right running gear must lie at least "
                         f"{MIN_GEAR_WIDTH:g} m apart (mean y of each side)", float(width))
    out = tuple(t if t.contact_points is not None else
                Track(t.side, t.x_front, t.x_rear, t.y,
                      default_track_points(t.length, width), None) for t in tracks)
    total = len(wheels) + sum(t.contact_points for t in out)
    if total > MAX_CONTACT_POINTS:
        raise InputError("track", f"needs {total} contact points (11 L / B per track, "
                         f"doc/robots.md); at most {MAX_CONTACT_POINTS}: set contact_points",
                         total)
    return out
