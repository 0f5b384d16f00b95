"""Import a robot from its URDF (or xacro) description: ``skidsteer robot from-urdf``.

What is read, all at the joints' zero positions:

- the **wheel joints**: ``continuous`` joints (or the joints you name) whose axis is
  lateral (along the base link's y axis within 25 degrees); named ``*wheel*`` if there are
  others. A wheel's side is the sign of its y (left positive), unless the joints are named
  with ``left_joints``/``right_joints``;
- each wheel's **contact point**: the x, y of its joint origin in the base link's frame,
  through any chain of links (a suspension, a rocker-bogie);
- the **wheel radius**: the ``<cylinder>`` (or ``<sphere>``) of the wheel link's collision
  (or visual) geometry; a mesh needs ``wheel_radius``;
- the **mass** (sum of every ``<inertial>``), the **centre of gravity** (their
  mass-weighted origin) and the **yaw inertia** about it: each link's inertia tensor
  rotated into the base frame, ``R I R^T``, plus ``m d^2`` with ``d`` the horizontal
  distance of its centre of mass from the COG (parallel-axis theorem);
- ``cog_height``: COG height above the lowest wheel's contact (wheel centre - radius).

Friction and slip stiffness are not in a URDF: the importer writes the presets'
assumptions (``mu0 = 0.61``, ``C = 83.33 N s/m per kg``, see :mod:`skidsteer.model.presets`)
for you to replace with a calibration. xacro files are expanded with the ``xacro``
package (pure Python, no ROS needed; ``$(find pkg)`` needs ROS and is refused).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from ..base.errors import InputError, check_finite

__all__ = ["read_urdf", "robot_from_urdf", "UrdfModel"]

_MU0 = 0.61
_C_PER_KG = 5000.0 / 60.0
_AXIS_COS = math.cos(math.radians(25.0))


def _floats(text, n, where):
    try:
        vals = [float(v) for v in (text or "").split()]
    except ValueError:
        raise InputError(where, f"must be {n} numbers", text) from None
    if len(vals) != n or not all(math.isfinite(v) for v in vals):
        raise InputError(where, f"must be {n} finite numbers", text)
    return np.array(vals)


def _rot(rpy):
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), \
        math.cos(y), math.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _origin(elem, where):
    o = None if elem is None else elem.find("origin")
    if o is None:
        return np.zeros(3), np.eye(3)
    xyz = _floats(o.get("xyz", "0 0 0"), 3, f"{where} origin xyz")
    rpy = _floats(o.get("rpy", "0 0 0"), 3, f"{where} origin rpy")
    return xyz, _rot(rpy)


def read_urdf(path) -> ET.Element:
    """The ``<robot>`` element of a URDF, or of a xacro file expanded with ``xacro``."""
    p = Path(path)
    if not p.is_file():
        raise InputError(str(p), "is not a file")
    if p.name.endswith(".xacro"):
        text = p.read_text(encoding="utf-8", errors="replace")
        if "$(find" in text:
            raise InputError(str(p), "uses $(find ...), which needs a ROS workspace; "
                             "expand it there (xacro FILE > robot.urdf) or include by "
                             "relative path")
        from ..base.deps import require

        xacro = require("xacro", f"to expand {p.name}")
        try:
            doc = xacro.process_file(str(p))
        except Exception as exc:       # xacro raises its own errors and others
            msg = " ".join(str(exc).split()) or type(exc).__name__
            raise InputError(str(p), f"xacro could not expand it: {msg}") from None
        root = ET.fromstring(doc.toxml())
    else:
        try:
            root = ET.parse(p).getroot()
        except ET.ParseError as exc:
            raise InputError(str(p), f"is not valid XML: {exc}") from None
    if root.tag != "robot":
        raise InputError(str(p), "is not a URDF (its root element is not <robot>)", root.tag)
    return root


class UrdfModel:
    """Links and joints of a URDF, with every link's pose in one frame (zero joints)."""

    def __init__(self, root: ET.Element, where: str = "urdf"):
        self.where = where
        self.name = root.get("name") or "robot"
        self.links = {l.get("name"): l for l in root.findall("link")}
        if not self.links:
            raise InputError(f"{where}: link", "is missing (the description has no <link>)")
        self.joints = {}
        for j in root.findall("joint"):
            name = j.get("name")
            parent, child = j.find("parent"), j.find("child")
            if parent is None or child is None:
                raise InputError(f"{where}: joint {name}", "needs <parent> and <child>")
            xyz, rot = _origin(j, f"{where}: joint {name}")
            ax = j.find("axis")
            axis = np.array([1.0, 0, 0]) if ax is None else _floats(
                ax.get("xyz", "1 0 0"), 3, f"{where}: joint {name} axis")
            self.joints[name] = dict(type=j.get("type"), parent=parent.get("link"),
                                     child=child.get("link"), xyz=xyz, rot=rot, axis=axis)
        self.parent_joint = {j["child"]: n for n, j in self.joints.items()}
        self.pose = {}
        for link in self.links:
            self._pose(link, set())

    def _pose(self, link, seen):
        if link in self.pose:
            return self.pose[link]
        if link in seen:
            raise InputError(f"{self.where}: link {link}", "is in a loop of joints")
        seen.add(link)
        jn = self.parent_joint.get(link)
        if jn is None:
            pose = (np.zeros(3), np.eye(3))
        else:
            j = self.joints[jn]
            if j["parent"] not in self.links:
                raise InputError(f"{self.where}: joint {jn}", "has an unknown parent link",
                                 j["parent"])
            pp, pr = self._pose(j["parent"], seen)
            pose = (pp + pr @ j["xyz"], pr @ j["rot"])
        self.pose[link] = pose
        return pose

    def in_frame(self, link, base):
        """Position (3,) and rotation (3, 3) of ``link`` in the frame of ``base``."""
        bp, br = self.pose[base]
        lp, lr = self.pose[link]
        return br.T @ (lp - bp), br.T @ lr

    def inertials(self, base):
        """``(mass, com (3,), inertia (3, 3))`` of every link with an ``<inertial>``, in
        the base frame (kg, m, kg m^2 about the link's own centre of mass)."""
        out = []
        for name, link in self.links.items():
            inert = link.find("inertial")
            if inert is None:
                continue
            where = f"{self.where}: link {name} inertial"
            m_el = inert.find("mass")
            if m_el is None:
                raise InputError(where, "has no <mass>")
            mass = check_finite(f"{where} mass", float(m_el.get("value", "nan")),
                                nonnegative=True)
            xyz, rot = _origin(inert, where)
            i_el = inert.find("inertia")
            comp = {k: 0.0 for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            if i_el is not None:
                for k in comp:
                    comp[k] = float(i_el.get(k, "0"))
            tensor = np.array([[comp["ixx"], comp["ixy"], comp["ixz"]],
                               [comp["ixy"], comp["iyy"], comp["iyz"]],
                               [comp["ixz"], comp["iyz"], comp["izz"]]])
            lp, lr = self.in_frame(name, base)
            r = lr @ rot
            out.append((mass, lp + lr @ xyz, r @ tensor @ r.T))
        return out

    def radius(self, link):
        """Radius (m) of the link's cylinder or sphere (collision, else visual), or None."""
        el = self.links.get(link)
        for tag in ("collision", "visual"):
            for part in el.findall(tag):
                g = part.find("geometry")
                if g is None:
                    continue
                for shape in ("cylinder", "sphere"):
                    s = g.find(shape)
                    if s is not None and s.get("radius") is not None:
                        return float(s.get("radius"))
        return None


def _wheel_joints(model, base, left, right):
    if left or right:
        if not (left and right):
            raise InputError("--left-joints" if not left else "--right-joints",
                             "is missing (name the wheel joints of both sides)")
        for n in list(left) + list(right):
            if n not in model.joints:
                raise InputError("--left-joints" if n in left else "--right-joints",
                                 "names no joint of the description", n,
                                 hint="joints: " + ", ".join(sorted(model.joints)))
        return [(n, "left") for n in left] + [(n, "right") for n in right]
    cands = []
    for n, j in model.joints.items():
        if j["type"] != "continuous":
            continue
        _p, r = model.in_frame(j["child"], base)
        a = r @ (j["axis"] / max(np.linalg.norm(j["axis"]), 1e-300))
        if abs(a[1]) >= _AXIS_COS:
            cands.append(n)
    named = [n for n in cands if "wheel" in n.lower()]
    cands = named or cands
    if not cands:
        raise InputError("--left-joints", "found no wheel joints (continuous joints with a "
                         "lateral axis); name them with --left-joints and --right-joints")
    out = []
    for n in cands:
        p, _r = model.in_frame(model.joints[n]["child"], base)
        out.append((n, "left" if p[1] > 0 else "right"))
    return out


def robot_from_urdf(path, *, base_link: str | None = None, left_joints=(), right_joints=(),
                    wheel_radius: float | None = None, name: str | None = None):
    """A :class:`~skidsteer.model.robot.Robot` from a URDF or xacro file (module docstring).

    Parameters
    ----------
    path : URDF (``.urdf``) or xacro (``.xacro``, ``.urdf.xacro``) file
    base_link : str, optional
        The body frame (default ``base_link``, else the root link).
    left_joints, right_joints : sequences of joint names, optional (guessed if empty)
    wheel_radius : float, m, optional
        Needed when the wheels' geometry is a mesh; overrides the cylinders otherwise.
    """
    from .robot import Robot

    where = str(path)
    model = UrdfModel(read_urdf(path), where)
    if base_link is None:
        base_link = "base_link" if "base_link" in model.links else next(
            l for l in model.links if l not in model.parent_joint)
    elif base_link not in model.links:
        raise InputError("--base-link", "names no link of the description", base_link,
                         hint="links: " + ", ".join(sorted(model.links)))
    joints = _wheel_joints(model, base_link, tuple(left_joints), tuple(right_joints))
    inert = model.inertials(base_link)
    mass = sum(m for m, _c, _i in inert)
    if not inert or mass <= 0:
        raise InputError(f"{where}: inertial", "is missing (no link has an <inertial> with "
                         "a mass)")
    cog = sum(m * c for m, c, _i in inert) / mass
    jz = sum(i[2, 2] + m * ((c[0] - cog[0]) ** 2 + (c[1] - cog[1]) ** 2)
             for m, c, i in inert)
    radii, wheels, zs = [], [], []
    for n, side in joints:
        child = model.joints[n]["child"]
        p, _r = model.in_frame(child, base_link)
        radii.append(model.radius(child))
        zs.append(p[2])
        wheels.append({"x": float(p[0] - cog[0]), "y": float(p[1] - cog[1]), "side": side})
    if wheel_radius is None:
        missing = [n for (n, _s), r in zip(joints, radii) if r is None]
        if missing:
            raise InputError("--wheel-radius", f"is needed: the wheel of joint {missing[0]} "
                             "has no cylinder or sphere geometry (a mesh?)")
        if max(radii) - min(radii) > 1e-6 * max(radii):
            raise InputError("--wheel-radius", "is needed: the wheels' cylinders differ",
                             sorted(set(radii)))
        wheel_radius = radii[0]
    wheel_radius = check_finite("--wheel-radius", wheel_radius, positive=True)
    ground = min(zs) - wheel_radius
    order = np.lexsort(([-w["y"] for w in wheels], [-w["x"] for w in wheels]))
    wheels = [wheels[i] for i in order]
    names = [joints[i] for i in order]
    c = round(_C_PER_KG * mass, 1)
    return Robot(name=name or model.name, mass=float(mass), yaw_inertia=float(jz),
                 friction=_MU0, slip_stiffness=c, wheels=wheels,
                 wheel_radius=float(wheel_radius), cog_height=float(cog[2] - ground),
                 left_joints=tuple(n for n, s in names if s == "left"),
                 right_joints=tuple(n for n, s in names if s == "right"),
                 source=f"imported from {where} (base link {base_link}); friction and slip "
                        "stiffness assumed as the presets' (mu0 0.61, C 83.33 N s/m per kg)")
