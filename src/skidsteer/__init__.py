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

__version__ = "0.1.0"

#: public name -> submodule that defines it (layers from the bottom up; doc/develop.md)
_EXPORTS = {
    # base
    "InputError": "base.errors", "SkidsteerError": "base.errors",
    "SolverError": "base.errors", "ModelKind": "base.kinds", "SimModel": "base.kinds",
    # model
    "Chassis": "model.chassis", "Robot": "model.robot",
    "Schedule": "model.inputs", "as_inputs": "model.inputs",
    "body_accelerations": "model.dynamics", "contact_state": "model.dynamics",
    "derivative": "model.dynamics", "friction_gain": "model.dynamics",
    "friction_power": "model.dynamics", "generalized_forces": "model.dynamics",
    "Wheel": "model.layout", "Track": "model.layout", "robot_template": "model.robot",
    "equal_stiffness_loads": "model.loads", "TYRE_LAWS": "model.tyres",
    "robot_from_urdf": "model.urdf",
    "Terrain": "model.terrain", "get_terrain": "model.terrain",
    "apply_terrain": "model.terrain", "terrain_names": "model.terrain",
    "lagged_inputs": "model.inputs", "lagged_window_mean": "model.inputs",
    "transient_accelerations": "model.dynamics",
    # solve
    "Trajectory": "solve.trajectory", "simulate": "solve.simulate",
    "simulate_batch": "solve.simulate",
    "SteadyState": "solve.steady", "solve_steady_state": "solve.steady",
    "steady_state_by_simulation": "solve.by_simulation",
    "warm_up": "solve.warmup",
    # kinematic
    "DiffDrive": "kinematic.diffdrive", "integrate_twist": "kinematic.diffdrive",
    "kinematic_simulate": "kinematic.diffdrive",
    "SteadyStateMap": "kinematic.qkmap",
    "EquivalentDrive": "kinematic.equivalent", "equivalent_drive": "kinematic.equivalent",
    "instantaneous_centres": "kinematic.equivalent",
    "inverse_steady_state": "kinematic.inverse", "map_inverse": "kinematic.inverse",
    "odometry": "kinematic.odometry", "Odometer": "kinematic.odometry",
    "dead_reckoning": "kinematic.odometry",
    "simulate_model": "kinematic.models",
    # calibration
    "load_log": "calibration.logs", "load_steady_csv": "calibration.logs",
    "WindowOptions": "calibration.windows",
    "SteadyWindows": "calibration.windows",
    "calibrate": "calibration.calibrate", "CalibrationReport": "calibration.calibrate",
    "read_fit": "calibration.calibrate",
    "FitResult": "calibration.fits", "fit_equivalent": "calibration.fits",
    "fit_icr": "calibration.fits", "fit_linear": "calibration.fits",
    "fit_dynamic": "calibration.dynamic",
    "Prediction": "calibration.prediction", "predict": "calibration.prediction",
    "ideal_drive": "calibration.prediction", "dataset_robot": "calibration.prediction",
    "score_physics": "calibration.prediction", "PhysicsScore": "calibration.prediction",
    "robust_least_squares": "calibration.robust",
    "plot_calibration": "calibration.figure",
    "GyroLog": "calibration.gyro", "gyro_windows": "calibration.gyro",
    "GyroInfo": "calibration.gyroinfo", "GainSource": "calibration.gyroinfo",
    "load_gyro_csv": "calibration.logs",
    "OnlineCalibrator": "calibration.online", "OnlineConfig": "calibration.online",
    "DEFAULT_ONLINE_CONFIG": "calibration.online", "run_online": "calibration.online",
    "prior_from_fit": "calibration.online", "prior_from_robot": "calibration.online",
    "current_reference": "calibration.online",
    "Protocol": "calibration.protocol", "make_protocol": "calibration.protocol",
    "simulate_protocol": "calibration.protocol",
    "TwistCovariance": "calibration.covariance", "twist_covariance": "calibration.covariance",
    "robot_localization_yaml": "calibration.covariance",
    "judge_departure": "calibration.departure",
    # export
    "ros2_control_params": "export.ros2", "ros2_control_yaml": "export.ros2",
    "icr_model": "export.icr", "drive_mapping": "export.ros2",
    "fitted_robot": "export.fitdoc",
    # control
    "simulate_closed_loop": "control.closedloop",
    "simulate_closed_loops": "control.closedloop",
    "track_path": "control.tracking",
    # report
    "run_verification": "report.verify", "build_report": "report.build",
    "compare_models": "report.build", "manoeuvre_schedule": "report.build",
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
