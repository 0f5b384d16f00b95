"""skidsteer: how skid-steered wheeled robots really move.

The models of Solc, Neuzil, Hrabec and Sembera (Brno University of Technology), as restated
in MODEL.md: the ideal differential drive, the dynamic model with a regularised Coulomb
friction law, and the quasi-kinematic (steady-state) model with its equivalent
differential drive. SI units; frames as ROS REP 103.
"""

from .errors import InputError, SkidsteerError
from .robot import Chassis, Robot
from .inputs import Schedule, as_inputs
from .dynamics import (body_accelerations, contact_state, derivative, friction_gain,
                       friction_power, generalized_forces)
from .simulate import Trajectory, simulate, simulate_batch

__version__ = "0.1.0"

__all__ = ["InputError", "SkidsteerError", "Robot", "Chassis", "Schedule", "as_inputs",
           "body_accelerations", "contact_state", "derivative", "friction_gain",
           "friction_power", "generalized_forces", "Trajectory", "simulate", "simulate_batch"]
