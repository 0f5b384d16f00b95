"""Predictions of a skid-steer model at recorded side speeds, with no fitting.

:class:`Prediction` holds a model's body twist at each window; :func:`ideal_drive` is the
ideal differential drive (eq. 1.1), :func:`predict` the dynamic model's steady state
(eq. 3.1) from the robot's dimensions, and :func:`dataset_robot` the robot of a shipped data
set.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.errors import InputError, check_finite
from ..model.robot import Robot
from .logs import DATASET_CONTEXT, DATASETS
from .internal import CHANNELS
from .windows import SteadyWindows

__all__ = ["Prediction", "ideal_drive", "predict", "dataset_robot", "CHANNELS",
           "CHANNEL_UNITS", "PhysicsScore", "score_physics"]

#: The measured channels, their units.
CHANNEL_UNITS = {"v_x": "m/s", "v_y": "m/s", "yaw_rate": "rad/s"}


@dataclass(frozen=True)
class Prediction:
    """A model's body twist at each window; arrays of shape (N,).

    Attributes
    ----------
    name : label of the model
    v_x, v_y : m/s;  yaw_rate : rad/s  (NaN where not converged)
    converged : bool, False where the model could not be evaluated (steady-state solver)
    """

    name: str
    v_x: np.ndarray
    v_y: np.ndarray
    yaw_rate: np.ndarray
    converged: np.ndarray

    def channel(self, name: str) -> np.ndarray:
        return getattr(self, name)

    @property
    def n_failed(self) -> int:
        """Number of windows where the model did not converge."""
        return int(np.count_nonzero(~self.converged))

    def rmse(self, windows: SteadyWindows) -> dict[str, float]:
        """RMSE of ``v_x``, ``v_y`` (m/s) and ``yaw_rate`` (rad/s) over converged windows,
        with ``n`` the number of windows used."""
        ok = self.converged
        out: dict[str, float] = {}
        for c in CHANNELS:
            e = self.channel(c)[ok] - getattr(windows, c)[ok]
            out[c] = float(np.sqrt(np.mean(e * e))) if e.size else math.nan
        out["n"] = int(np.count_nonzero(ok))
        return out


def ideal_drive(windows: SteadyWindows, track: float) -> Prediction:
    """The ideal differential drive of track ``track`` (m) at the windows (eq. 1.1)."""
    b = check_finite("track", track, positive=True)
    vl, vr = windows.v_left, windows.v_right
    return Prediction("ideal diff drive", (vl + vr) / 2, np.zeros_like(vl), (vr - vl) / b,
                      np.ones(vl.shape, dtype=bool))


def predict(robot, windows: SteadyWindows, *, name: str = "prediction") -> Prediction:
    """The dynamic model's steady state (eq. 3.1) at the measured side speeds, no fitting.

    Parameters
    ----------
    robot : Robot, preset name or TOML path
    windows : SteadyWindows (side speeds in m/s)

    Points where the steady-state solver did not converge are NaN and flagged in
    ``converged``.
    """
    from ..solve.steady import solve_steady_state

    st = solve_steady_state(Robot.load(robot), windows.v_left, windows.v_right)
    return Prediction(name, st.V_F, st.V_S, st.yaw_rate, np.asarray(st.converged))


def dataset_robot(name: str) -> Robot:
    """A Robot for a shipped data set (:data:`skidsteer.calibration.logs.DATASETS`).

    Uses the preset of that robot if :mod:`skidsteer.model.presets` has one (``warthog``,
    ``husky``); otherwise builds one from the data set's vendor geometry and mass, with the
    COG at the geometric centre (``p = 0.5``), the paper's friction ``mu0 = 0.61``, a slip
    stiffness ``C = 5000 N s/m x M / 60 kg`` (U.T.A.R.'s saturation slip ``mu0 W / C``) and
    the yaw inertia of a uniform plate ``M (a^2 + b^2) / 12``. ``C`` and ``J`` barely
    change the steady state (MODEL.md, "The reference robot").
    """
    from ..model.presets import PRESETS

    if name not in DATASETS:
        raise InputError("dataset", "is not a shipped data set", name)
    preset = DATASET_CONTEXT[name][0]
    if preset in PRESETS:
        return Robot.preset(preset)
    _, _, _, track, wheelbase, mass = DATASETS[name]
    return Robot(name=f"{preset} ({name} data set geometry)", mass=mass,
                 yaw_inertia=mass * (track ** 2 + wheelbase ** 2) / 12, track=track,
                 wheelbase=wheelbase, cog_position=0.5, friction=0.61,
                 slip_stiffness=5000.0 * mass / 60.0,
                 source="skidsteer.calibration.logs.DATASETS vendor geometry; mu0 and C/M of U.T.A.R.")


@dataclass(frozen=True)
class PhysicsScore:
    """The physics of a robot (and terrain) scored against recorded windows, nothing fitted
    on them (issue 19). ``predictions`` in order: ideal drive (the robot's track), the
    vendor's odometry (track x multiplier, presets that ship one), the map (the steady state,
    eq. 3.1, at the measured side speeds), and the map's equivalent drive (``b_eq`` at spin
    in place, eq. 3.2). ``rmse[name]`` as :meth:`Prediction.rmse`; ``b_eq`` m."""

    robot: str
    terrain: str | None
    n_windows: int
    b_eq: float
    predictions: tuple
    rmse: dict

    def to_dict(self) -> dict:
        return {"robot": self.robot, "terrain": self.terrain, "n_windows": self.n_windows,
                "b_eq_spin": self.b_eq, "rmse": self.rmse}

    def text(self) -> str:
        head = (f"robot {self.robot}" + (f" on terrain {self.terrain}" if self.terrain else "")
                + f": {self.n_windows} moving windows, nothing fitted on them")
        lines = [head, "RMSE            v_x (m/s)  v_y (m/s)  yaw rate (rad/s)  model"]
        for p in self.predictions:
            r = self.rmse[p.name]
            lines.append(f"                {r['v_x']:9.4f}  {r['v_y']:9.4f}  {r['yaw_rate']:16.4f}"
                         f"  {p.name}" + (f" ({p.n_failed} not converged)" if p.n_failed
                                          else ""))
        r0 = self.rmse["zero v_y"]
        lines.append(f"                {'':9}  {r0:9.4f}  {'':16}  predicting v_y = 0")
        return "\n".join(lines) + "\n"



def score_physics(robot, windows: SteadyWindows, *, terrain=None,
                  vendor: str | None = None) -> PhysicsScore:
    """Score the physics of ``robot`` (with ``terrain`` applied, if given) on ``windows``:
    the map and its equivalent drive beside the ideal drive and the vendor's multiplier
    (``vendor`` a preset name of :data:`skidsteer.model.presets.VENDOR_ODOMETRY`; default:
    ``robot`` itself when it is such a name). Uses the moving windows; nothing is fitted.
    """
    from ..model.presets import VENDOR_ODOMETRY
    from ..solve.steady import solve_steady_state

    if vendor is None and isinstance(robot, str):
        vendor = robot.lower()
    rob = Robot.load(robot)
    if terrain is not None:
        from ..model.terrain import apply_terrain

        rob = apply_terrain(rob, terrain)
    w = windows.moving()
    if len(w) == 0:
        raise InputError("data", "has no moving windows (all side speeds zero)")
    preds = [ideal_drive(w, rob.track)]
    preds[0] = dataclasses_replace(preds[0], name=f"ideal drive (b = {rob.track:.3f} m)")
    if vendor in VENDOR_ODOMETRY:
        sep, mult, _ = VENDOR_ODOMETRY[vendor]
        preds.append(dataclasses_replace(ideal_drive(w, sep * mult),
                                         name=f"vendor odometry ({sep:g} m x {mult:g})"))
    preds.append(predict(rob, w, name="map (steady state, eq. 3.1)"))
    st = solve_steady_state(rob, -0.25, 0.25)
    if not bool(st.converged):
        raise InputError("robot", "has no converged steady state at spin in place")
    b_eq = 0.5 / float(st.yaw_rate)
    preds.append(dataclasses_replace(ideal_drive(w, b_eq),
                                     name=f"its equivalent drive (b_eq = {b_eq:.3f} m)"))
    rmse = {p.name: p.rmse(w) for p in preds}
    rmse["zero v_y"] = float(np.sqrt(np.mean(w.v_y ** 2)))
    return PhysicsScore(robot=rob.name, terrain=rob.terrain, n_windows=len(w), b_eq=b_eq,
                        predictions=tuple(preds), rmse=rmse)


def dataclasses_replace(obj, **kw):
    import dataclasses

    return dataclasses.replace(obj, **kw)
