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
"""

from .errors import InputError, SkidsteerError
from .robot import Chassis, Robot
from .inputs import Schedule, as_inputs
from .dynamics import (body_accelerations, contact_state, derivative, friction_gain,
                       friction_power, generalized_forces)
from .simulate import Trajectory, simulate, simulate_batch, simulate_model
from .steady import SolverError, SteadyState, solve_steady_state, steady_state_by_simulation
from .kinematics import DiffDrive, integrate_twist, kinematic_simulate
from .qkmap import SteadyStateMap
from .equivalent import EquivalentDrive, equivalent_drive, instantaneous_centres

__version__ = "0.1.0"

__all__ = ["InputError", "SkidsteerError", "SolverError", "Robot", "Chassis", "Schedule",
           "as_inputs", "body_accelerations", "contact_state", "derivative", "friction_gain",
           "friction_power", "generalized_forces", "Trajectory", "simulate", "simulate_batch",
           "simulate_model", "SteadyState", "solve_steady_state", "steady_state_by_simulation",
           "DiffDrive", "integrate_twist", "kinematic_simulate", "SteadyStateMap",
           "EquivalentDrive", "equivalent_drive", "instantaneous_centres"]
