"""One entry point for every model of the robot: :func:`simulate_model`.

The dynamic model (MODEL.md section 2), the quasi-kinematic map (section 3) and the ideal
differential drive (section 1), driven by the same inputs and returning the same
:class:`~skidsteer.solve.trajectory.Trajectory`.
"""

from __future__ import annotations

import numpy as np

from ..base.errors import InputError
from ..base.kinds import SimModel
from ..model.inputs import Schedule, as_inputs
from ..model.robot import Robot
from ..solve.simulate import simulate
from ..solve.trajectory import Trajectory

__all__ = ["simulate_model"]


def simulate_model(robot, inputs, duration: float, *, model: str = "dynamic",
                   sample_dt: float = 0.01, steady_map=None) -> Trajectory:
    """Simulate from rest with one of the three models.

    Parameters
    ----------
    robot : Robot, preset or TOML path
    inputs : pair (v1, v2), Schedule or callable; m/s
    duration, sample_dt : float, s
    model : :class:`~skidsteer.base.kinds.SimModel` or its text: ``"dynamic"`` (section 2,
        adaptive), ``"quasi"`` (section 3) or ``"diff"`` (section 1, ideal differential drive)
    steady_map : SteadyStateMap, optional
        Map for ``"quasi"``. Default: for constant inputs, a one-point map at exactly
        ``(v1, v2)`` (no interpolation); otherwise the map on the paper's grid widened to
        cover the inputs, step 0.05 m/s.
    """
    from ..kinematic.diffdrive import DiffDrive, kinematic_simulate
    from ..kinematic.qkmap import SteadyStateMap

    rob = Robot.load(robot)
    if model == SimModel.DYNAMIC:
        return simulate(rob, inputs, duration, sample_dt=sample_dt)
    if model == SimModel.DIFF:
        return kinematic_simulate(DiffDrive(rob.track), inputs, duration, dt=sample_dt)
    if model != SimModel.QUASI:
        raise InputError("model", "must be 'dynamic', 'quasi' or 'diff'", model)
    inp = as_inputs(inputs)
    if steady_map is None:
        from ..model.inputs import Constant

        if isinstance(inp, Constant) and np.ndim(inp.v1) == 0:
            steady_map = SteadyStateMap.build(rob, [inp.v1], [inp.v2])
        else:
            vmax = 0.5
            if isinstance(inp, Schedule):
                vmax = max(vmax, float(np.max(np.abs(inp.v1))), float(np.max(np.abs(inp.v2))))
            n = int(np.ceil(vmax / 0.05))
            axis = np.round(np.linspace(-n * 0.05, n * 0.05, 2 * n + 1), 12)
            steady_map = SteadyStateMap.build(rob, axis, axis)
    return steady_map.simulate(inp, duration, dt=sample_dt)
