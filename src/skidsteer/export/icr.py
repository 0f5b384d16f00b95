"""The instantaneous-centre-of-rotation (ICR) model of a robot or a fit, as plain data
(``skidsteer export icr`` writes it as JSON).

Mandow et al. (IROS 2007) describe a skid-steered robot by three ICRs in the body frame:
those of the left and right side (``y_icr_left``, ``y_icr_right``) and of the body
(``x_icr``). From the side speeds ``v_left``, ``v_right`` (m/s)::

    yaw_rate = (v_right - v_left) / (y_icr_left - y_icr_right)
    v_x = (y_icr_left v_right - y_icr_right v_left) / (y_icr_left - y_icr_right)
    v_y = -x_icr (v_right - v_left) / (y_icr_left - y_icr_right)

From a robot the ICRs are those of its steady state at spin in place (MODEL.md sec. 3);
from a fit, an ``icr`` fit's parameters, or another fit evaluated at spin in place. Every
fit value passes :data:`skidsteer.export.fitdoc.FIT_LIMITS`. See doc/export.md.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..base.kinds import ModelKind
from ..base.errors import InputError, check_finite, check_range
from ..model.robot import ROBOT_KEYS, Robot
from .fitdoc import (fit_param, fit_robot, fit_track, linear_coefficients, read_fit_document,
                     select_fit, where_of)

__all__ = ["icr_model", "ICR_EQUATIONS"]

#: The model's equations, as written into the JSON.
ICR_EQUATIONS = {
    "yaw_rate": "(v_right - v_left) / (y_icr_left - y_icr_right)",
    "v_x": "(y_icr_left * v_right - y_icr_right * v_left) / (y_icr_left - y_icr_right)",
    "v_y": "-x_icr * (v_right - v_left) / (y_icr_left - y_icr_right)",
}


def icr_model(robot=None, fit=None, *, model: str | None = None,
              spin_speed: float = 0.25) -> dict[str, Any]:
    """The instantaneous-centre-of-rotation model (Mandow et al., IROS 2007), as plain data.

    From a robot: the ICRs of its steady state at spin in place
    (``v_left = -spin_speed``, ``v_right = +spin_speed``, m/s;
    :func:`skidsteer.kinematic.equivalent.instantaneous_centres`), and their range over the map
    ``[-0.5, 0.5]^2`` m/s (points with ``|v_right - v_left| >= 0.05`` m/s). From a fit: an
    ``icr`` fit's parameters as they are; other fits evaluated at spin in place.

    Returns
    -------
    dict with ``parameters`` ``y_icr_left``, ``y_icr_right``, ``x_icr``, ``b_icr`` (m, body
    frame, x forward, y left), with ``alpha_left``, ``alpha_right`` (side efficiency
    factors ``(b/2)/|y_icr|``, Pentzer et al. 2014) when the track is known, the
    ``equations`` of the model, ``units``, ``source``.
    """
    from ..kinematic.equivalent import instantaneous_centres
    from ..solve.steady import solve_steady_state

    spin_speed = check_finite("spin_speed", spin_speed, positive=True)
    if (robot is None) == (fit is None):
        raise InputError("robot/fit", "give exactly one of a robot and a fit")
    out: dict[str, Any] = {"model": "icr",
                           "reference": "Mandow et al., 'Experimental kinematics for wheeled "
                                        "skid-steer mobile robots', IROS 2007"}
    spread = None
    if robot is not None:
        rob = Robot.load(robot)
        st = solve_steady_state(rob, -spin_speed, spin_speed).check()
        icr = instantaneous_centres(st.V_F, st.V_S, st.yaw_rate, -spin_speed, spin_speed)
        yl, yr, x = float(icr.y_left), float(icr.y_right), float(icr.x)
        track, name = rob.track, rob.name
        source = (f"prediction from the dimensions of {rob.name} (MODEL.md sec. 3): steady "
                  f"state at spin in place, v_left = -{spin_speed:g}, v_right = "
                  f"+{spin_speed:g} m/s")
        ax = np.linspace(-0.5, 0.5, 21)
        v1, v2 = (a.ravel() for a in np.meshgrid(ax, ax, indexing="ij"))
        sel = np.abs(v2 - v1) >= 0.05
        grid = solve_steady_state(rob, v1[sel], v2[sel]).check()
        gi = instantaneous_centres(grid.V_F, grid.V_S, grid.yaw_rate, v1[sel], v2[sel])
        spread = {k: [float(np.min(v)), float(np.max(v))]
                  for k, v in (("y_icr_left", gi.y_left), ("y_icr_right", gi.y_right),
                               ("x_icr", gi.x))}
        frame = "body frame, origin at the centre of gravity"
    else:
        doc = select_fit(read_fit_document(fit), model, "icr")
        rob = fit_robot(doc)
        track = fit_track(doc)
        name = None if rob is None else rob.name
        frame = "body frame, origin at the reference point of the ground truth"
        if doc.get("model") == ModelKind.ICR:
            yl, yr = fit_param(doc, "y_icr_left"), fit_param(doc, "y_icr_right")
            x = fit_param(doc, "x_icr", required=False) or 0.0
            source = f"icr fit {where_of(doc)}"
        elif doc.get("model") == ModelKind.DYNAMIC:
            if rob is None:
                raise InputError(where_of(doc), "is a dynamic fit without its robot")
            fitted = rob.replace(**{k: fit_param(doc, k) for k in ROBOT_KEYS[1:]
                                    if k in (doc.get("parameters") or {})})
            inner = icr_model(fitted, spin_speed=spin_speed)
            inner["source"] = f"dynamic fit {where_of(doc)}: " + inner["source"]
            return inner
        else:
            a, c, d, e, f, g, _ = linear_coefficients(doc)
            vl, vr = -spin_speed, spin_speed
            icr = instantaneous_centres(a * vl + c * vr, f * vl + g * vr, d * vl + e * vr, vl, vr)
            yl, yr, x = float(icr.y_left), float(icr.y_right), float(icr.x)
            source = (f"{doc.get('model', 'equivalent')} fit {where_of(doc)}, evaluated at "
                      f"spin in place (v = +-{spin_speed:g} m/s)")
    for key, value in (("y_icr_left", yl), ("y_icr_right", yr), ("x_icr", x)):
        check_range(key, value, 0.0, 1e3, "m", magnitude=True)   # FIT_LIMITS' lengths
    if not yl - yr > 0:
        raise InputError("b_icr", "must be > 0 (y_icr_left > y_icr_right: a turning robot)",
                         yl - yr)
    params = {"y_icr_left": yl, "y_icr_right": yr, "x_icr": x, "b_icr": yl - yr}
    units = {"y_icr_left": "m", "y_icr_right": "m", "x_icr": "m", "b_icr": "m"}
    if track is not None:
        params["track"] = track
        params["alpha_left"] = track / 2 / abs(yl)
        params["alpha_right"] = track / 2 / abs(yr)
        units.update(track="m", alpha_left="1", alpha_right="1")
    out.update(parameters=params, units=units, equations=dict(ICR_EQUATIONS),
               frame=f"{frame}; x forward, y left (ROS REP 103); side speeds in m/s",
               robot=name, source=source)
    if spread is not None:
        out["range_over_map"] = spread
    return out
