"""skidsteer: how skid-steered wheeled robots really move.

The models of Solc, Neuzil, Hrabec and Sembera (Brno University of Technology), as restated
in MODEL.md: the ideal differential drive, the dynamic model with a regularised Coulomb
friction law, and the quasi-kinematic (steady-state) model with its equivalent
differential drive. SI units; frames as ROS REP 103.

Examples
--------
>>> import skidsteer as ss
>>> st = ss.solve_steady_state("utar", -0.12, 0.12)     # the paper's experiment 1
>>> round(float(st.yaw_rate), 2)
0.3

The public names are loaded on first use (PEP 562): ``import skidsteer`` and the command
line (``skidsteer --help``) do not import numpy until something needs it.
"""

from __future__ import annotations

import importlib
import sys
import types

__version__ = "0.1.0"

#: public name -> submodule that defines it
_EXPORTS = {
    "InputError": "errors", "SkidsteerError": "errors", "SolverError": "errors",
    "Chassis": "robot", "Robot": "robot",
    "Schedule": "inputs", "as_inputs": "inputs",
    "body_accelerations": "dynamics", "contact_state": "dynamics", "derivative": "dynamics",
    "friction_gain": "dynamics", "friction_power": "dynamics",
    "generalized_forces": "dynamics",
    "Trajectory": "simulate", "simulate": "simulate", "simulate_batch": "simulate",
    "simulate_model": "simulate",
    "SteadyState": "steady", "solve_steady_state": "steady",
    "steady_state_by_simulation": "steady",
    "DiffDrive": "kinematics", "integrate_twist": "kinematics",
    "kinematic_simulate": "kinematics",
    "SteadyStateMap": "qkmap",
    "EquivalentDrive": "equivalent", "equivalent_drive": "equivalent",
    "instantaneous_centres": "equivalent",
    "inverse_steady_state": "inverse", "map_inverse": "inverse",
    "odometry": "odometry", "simulate_closed_loop": "closedloop",
    "load_log": "logs", "SteadyWindows": "logs",
    "calibrate": "calibrate",
}

__all__ = list(_EXPORTS)


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        try:
            return importlib.import_module(f".{name}", __name__)      # a submodule
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
            raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))


class _Package(types.ModuleType):
    """Keeps a public function whose name is also a submodule's (``skidsteer.simulate``):
    importing the submodule must not replace the function, as with eager imports."""

    def __setattr__(self, name, value):
        if isinstance(value, types.ModuleType) and _EXPORTS.get(name) == name:
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
