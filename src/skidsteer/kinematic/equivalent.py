"""The equivalent differential drive and instantaneous centres of rotation (MODEL.md sec. 3).

For side speeds with ``v1 != v2`` the skid-steered robot turns like an ideal differential
drive of track ``b_eq = (v2 - v1) / f3`` (eq. 3.2). ``chi = b_eq / b`` is what ROS
``diff_drive_controller`` calls ``wheel_separation_multiplier``.

*The* b_eq of a robot, "b_eq at spin in place", is eq. 3.2 at ``v1 = -SPIN_SPEED``,
``v2 = +SPIN_SPEED`` with :data:`SPIN_SPEED` = 0.25 m/s (MODEL.md, "Notes"); every command,
the report and the README print it with :func:`format_b_eq`: b_eq to the millimetre, chi
to three decimals, and the spin speed.

The instantaneous centres of rotation (ICR) follow Mandow et al., "Experimental kinematics
for wheeled skid-steer mobile robots", IROS 2007: in the body frame (origin at the COG), the
body's ICR is at ``(-V_S/phi', V_F/phi')``; the left and right sides' ICRs share its x and
lie at ``y = (V_F - v1)/phi'`` and ``y = (V_F - v2)/phi'``. For an ideal differential drive
they lie at ``+b/2`` and ``-b/2``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base.errors import MAX_SPEED, InputError, check_finite, check_int
from ..model.robot import Robot
from ..solve.steady import solve_steady_state

__all__ = ["SPIN_SPEED", "format_b_eq", "EquivalentDrive", "equivalent_drive", "ICR",
           "instantaneous_centres", "linear_friction_b_eq", "B_EQ_DEFINITIONS"]

#: Side speed of "b_eq at spin in place", m/s: ``v1 = -SPIN_SPEED, v2 = +SPIN_SPEED``.
SPIN_SPEED = 0.25


def format_b_eq(b_eq: float, chi: float, spin_speed: float = SPIN_SPEED) -> str:
    """The one way b_eq at spin in place is printed: ``b_eq`` (m) to the millimetre, ``chi``
    to three decimals, with the spin speed (m/s).

    >>> format_b_eq(0.80628, 1.61256)
    'b_eq = 0.806 m (chi = 1.613) at spin in place, v1 = -0.25, v2 = +0.25 m/s'
    """
    return (f"b_eq = {b_eq:.3f} m (chi = {chi:.3f}) at spin in place, "
            f"v1 = -{spin_speed:g}, v2 = +{spin_speed:g} m/s")


#: The b_eq values skidsteer prints, each with the definition printed beside it (issue 25).
#: ``fit`` is *the* b_eq of a robot with logs (measured; what ``export ros2-control`` and
#: ``export c`` use); ``spin`` is the prediction from the dimensions alone (MODEL.md,
#: "Notes"). The others are labelled variants, never printed bare.
B_EQ_DEFINITIONS = {
    "spin": "predicted from the dimensions at spin in place (eq. 3.2 at v1 = -0.25, "
            "v2 = +0.25 m/s)",
    "data_speeds": "predicted from the dimensions at the data's side speeds (eq. 3.2, least "
                   "squares over the predicted yaw rates of the fitted windows)",
    "fit": "the equivalent fit's (eq. 3.2 fitted to the measured yaw rates): the b_eq of "
           "this robot",
    "fitted_robot_spin": "the dynamic fit's robot at spin in place (eq. 3.2 at v1 = -0.25, "
                         "v2 = +0.25 m/s); not the equivalent fit's b_eq",
    "effective_separation": "effective separation S = forward_gain * b_eq, what "
                            "diff_drive_controller divides by (it scales the side speeds "
                            "by forward_gain)",
    "linear_friction": "limit of eq. 3.2 as the side speeds go to 0 (every contact below its "
                       "saturation slip, P = C u)",
}


def linear_friction_b_eq(robot) -> float:
    """b_eq (m) in the linear friction regime: the limit of eq. 3.2 as ``v2 = -v1 -> 0``.

    With every contact point below its saturation slip, eq. 2.4 is ``P_i = C_i u_i``
    (lateral ``C_y,i`` for the anisotropic laws) and the steady state (eq. 3.1, centripetal
    terms of order ``M phi'^2 / C`` dropped) is linear in ``(V_F, V_S, phi')``: the
    longitudinal and lateral force balances and the yaw moment about the COG, solved here
    from the contact points. For equal stiffnesses this is ``b + 4 <(x - x_c)^2> / b`` with
    ``x_c`` the points' mean x: ``b + a^2/b`` for four wheels (any p), ``b + 8 d^2/(3 b)``
    for six wheels at ``x = d, 0, -d`` (doc/robots.md).

    Parameters
    ----------
    robot : Robot, preset name, TOML path or Chassis (unbatched)
    """
    from ..model.robot import as_chassis

    ch = as_chassis(robot)
    if ch.batch_shape:
        raise InputError("robot", "must be one robot, not a batch", ch.batch_shape)
    x, y = np.asarray(ch.x, float), np.asarray(ch.y, float)
    c = np.asarray(ch.slip_stiffness, float)
    cy = c if ch.is_coulomb or ch.slip_stiffness_lateral is None \
        else np.asarray(ch.slip_stiffness_lateral, float)
    d = np.where(ch.is_left, -1.0, 1.0)             # v1 = -1, v2 = +1 (m/s, scaled out)
    # F_i = C (d_i - V_F + y_i r), S_i = -C_y (V_S + x_i r); unknowns (V_F, V_S, r)
    a = np.array([[-c.sum(), 0.0, (c * y).sum()],
                  [0.0, -cy.sum(), -(cy * x).sum()],
                  [(c * y).sum(), -(cy * x).sum(), -(cy * x * x).sum() - (c * y * y).sum()]])
    rhs = np.array([-(c * d).sum(), 0.0, (c * y * d).sum()])
    r = float(np.linalg.solve(a, rhs)[2])
    if not r > 0:
        raise InputError("robot", "does not turn left when v2 > v1 in the linear friction "
                         "regime", r)
    return 2.0 / r


@dataclass(frozen=True)
class ICR:
    """Instantaneous centres of rotation in the body frame (m), arrays of one shape.

    ``x`` is shared by the body, left and right ICRs; ``y_body``, ``y_left``, ``y_right``
    are their lateral positions. Straight motion (yaw rate 0) puts them at infinity
    (``inf``); at rest they are undefined (NaN), and ``defined`` is False there.
    """

    x: np.ndarray
    y_body: np.ndarray
    y_left: np.ndarray
    y_right: np.ndarray
    defined: np.ndarray


def instantaneous_centres(V_F, V_S, yaw_rate, v1, v2, *, eps: float = 1e-12) -> ICR:
    """ICRs from a twist (m/s, m/s, rad/s) and the side speeds (m/s); see module docstring."""
    vf, vs, r, a1, a2 = np.broadcast_arrays(*(np.asarray(a, dtype=float)
                                              for a in (V_F, V_S, yaw_rate, v1, v2)))
    turning = np.abs(r) > eps
    safe = np.where(turning, r, 1.0)

    def centre(num):
        far = np.where(np.abs(num) > eps, np.copysign(np.inf, num), np.nan)
        return np.where(turning, num / safe, far)

    moving = turning | (np.abs(vf) > eps) | (np.abs(vs) > eps)
    return ICR(x=centre(-vs), y_body=centre(vf), y_left=centre(vf - a1),
               y_right=centre(vf - a2), defined=moving)


@dataclass(frozen=True)
class EquivalentDrive:
    """Equivalent differential drive of a robot.

    Attributes
    ----------
    track : m, the robot's geometric track ``b``
    spin_speed : m/s, side speed of the spin-in-place evaluation (``v1 = -v2 = -spin_speed``)
    b_eq, chi : m and dimensionless, at spin in place
    b_eq_min, b_eq_max, b_eq_median : m, over the map points with ``|v2 - v1| >= min_diff``
    chi_min, chi_max : dimensionless, the same over the map
    icr_left, icr_right : m, lateral position of the side ICRs at spin in place
    n_points : int, map points in the spread
    v_max : m/s, the map runs over ``[-v_max, v_max]^2``;  min_diff : m/s
    """

    track: float
    spin_speed: float
    b_eq: float
    chi: float
    b_eq_min: float
    b_eq_max: float
    b_eq_median: float
    chi_min: float
    chi_max: float
    icr_left: float
    icr_right: float
    n_points: int
    v_max: float = 0.5
    min_diff: float = 0.05

    #: Unit of each field of :meth:`to_dict` ("1": dimensionless, "count": a number).
    UNITS = {"track": "m", "spin_speed": "m/s", "b_eq": "m", "chi": "1", "b_eq_min": "m",
             "b_eq_max": "m", "b_eq_median": "m", "chi_min": "1", "chi_max": "1",
             "icr_left": "m", "icr_right": "m", "n_points": "count", "v_max": "m/s",
             "min_diff": "m/s"}

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}

    def text(self) -> str:
        """b_eq at spin in place as :func:`format_b_eq` prints it."""
        return format_b_eq(self.b_eq, self.chi, self.spin_speed)


def equivalent_drive(robot, *, spin_speed: float = SPIN_SPEED, v_max: float = 0.5,
                     n: int = 21, min_diff: float = 0.05) -> EquivalentDrive:
    """Effective track and multiplier at spin in place and across a map.

    Parameters
    ----------
    robot : Robot, preset name or TOML path
    spin_speed : float, m/s
        Spin in place is evaluated at ``v1 = -spin_speed, v2 = +spin_speed``; the default
        :data:`SPIN_SPEED` is the definition of "b_eq at spin in place".
    v_max, n : float (m/s), int
        The map for the spread runs over ``[-v_max, v_max]^2`` with ``n`` points per axis.
    min_diff : float, m/s
        Points with ``|v2 - v1| < min_diff`` are left out of the spread (b_eq is 0/0 on the
        diagonal v1 = v2).
    """
    rob = Robot.load(robot)
    spin_speed = check_finite("spin_speed", spin_speed, positive=True)
    v_max = check_finite("v_max", v_max, positive=True)
    min_diff = check_finite("min_diff", min_diff, positive=True)
    n = check_int("n", n, minimum=2)
    for name, v in (("spin_speed", spin_speed), ("v_max", v_max)):
        if v > MAX_SPEED:
            raise InputError(name, f"must be at most {MAX_SPEED:g} m/s", v)
    from ..base.grid import check_grid_size

    check_grid_size(n, n)
    spin = solve_steady_state(rob, -spin_speed, spin_speed).check()
    b_eq = float(2 * spin_speed / spin.yaw_rate)
    icr = instantaneous_centres(spin.V_F, spin.V_S, spin.yaw_rate, -spin_speed, spin_speed)
    ax = np.linspace(-v_max, v_max, n)
    V1, V2 = np.meshgrid(ax, ax, indexing="ij")
    st = solve_steady_state(rob, V1, V2).check()
    diff = V2 - V1
    sel = np.abs(diff) >= min_diff
    beq = diff[sel] / st.yaw_rate[sel]
    return EquivalentDrive(track=rob.track, spin_speed=spin_speed, b_eq=b_eq,
                           chi=b_eq / rob.track, b_eq_min=float(beq.min()),
                           b_eq_max=float(beq.max()), b_eq_median=float(np.median(beq)),
                           chi_min=float(beq.min() / rob.track),
                           chi_max=float(beq.max() / rob.track),
                           icr_left=float(icr.y_left), icr_right=float(icr.y_right),
                           n_points=int(sel.sum()), v_max=v_max, min_diff=min_diff)
