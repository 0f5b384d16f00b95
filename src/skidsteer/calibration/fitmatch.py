"""Does a fit belong to the data it is scored on? (``skidsteer predict``, issue 25.)

A fit JSON records its robot (name and dimensions), the wheel radius its logs were read
with and the SHA-256 of its data file (:mod:`skidsteer.calibration.provenance`). Before a
fit is evaluated on DATA, :func:`check_fit_matches_data` compares them with what is known of
DATA: its checksum (the same file: the evaluation is *in-sample*, not a test of the fit),
the robot DATA was recorded on (a shipped data set's, or one the caller names: a fit of
another robot is refused) and a shipped data set's wheel radius.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..base.errors import InputError

__all__ = ["FitMatch", "check_fit_matches_data"]


@dataclass(frozen=True)
class FitMatch:
    """What :func:`check_fit_matches_data` found.

    Attributes
    ----------
    in_sample : bool, DATA is the file the fit was made on (same SHA-256)
    data_sha256 : str or None, of DATA;  fit_sha256 : str or None, recorded in the fit
    fit_robot : str or None, the fit's robot name;  data_robot : str or None, DATA's robot
        (a shipped data set's), None if unknown
    notes : lines for the user (in-sample, an unknown robot)
    """

    in_sample: bool
    data_sha256: str | None
    fit_sha256: str | None
    fit_robot: str | None
    data_robot: str | None
    notes: list = field(default_factory=list)

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def check_fit_matches_data(doc: dict, data, windows=None, *, robot=None,
                           other_robot: bool = False, where: str = "fit") -> FitMatch:
    """Compare a fit document with the data it is about to be scored on.

    Parameters
    ----------
    doc : dict, the fit JSON (one fit or ``"model": "all"``)
    data : str, DATA as given (a path or a shipped data set name)
    windows : SteadyWindows or None, as loaded (its ``source`` is the file checksummed)
    robot : Robot, preset name or robot file, optional: the robot DATA was recorded on, where
        the caller knows it (``predict --robot``); a shipped data set's robot otherwise
    other_robot : bool, allow a fit of another robot than the shipped data set's (a note
        instead of an error)
    where : str, the fit's name in messages

    Raises
    ------
    InputError : the fit was made for another robot than the shipped data set's (unless
        ``other_robot``), or its wheel radius differs from the data set's.
    """
    from ..base.io import shipped_name
    from .logs import DATASETS, dataset_path
    from .provenance import sha256_of

    data_info = doc.get("data") or {}
    fit_sha = data_info.get("sha256")
    fit_rob = doc.get("robot") or {}
    fit_robot = fit_rob.get("name") if isinstance(fit_rob, dict) else None
    shipped = shipped_name(data, DATASETS)
    source = getattr(windows, "source", None) or (dataset_path(shipped) if shipped else data)
    data_sha = sha256_of(source) if source else None
    notes = []
    in_sample = bool(fit_sha) and fit_sha == data_sha
    if in_sample:
        notes.append(f"in-sample: {data} is the data {where} was fitted on (same SHA-256 "
                     f"{data_sha[:12]}...): the RMSE is not out-of-sample; score the fit on "
                     "other data, or use calibrate --cv")
    data_robot = None
    if robot is not None:
        from ..model.robot import Robot

        data_robot = Robot.load(robot).name
    elif shipped:
        from .prediction import dataset_robot

        data_robot = dataset_robot(shipped).name
    if data_robot is not None:
        if fit_robot is not None and fit_robot != data_robot:
            msg = (f"is a fit of {fit_robot!r}, but {data} was recorded on {data_robot!r}: a "
                   "calibration holds for its own robot")
            if not other_robot:
                raise InputError(where, msg, hint="give --other-robot to score it anyway")
            notes.append(f"{where} {msg} (scored anyway: --other-robot)")
    if shipped:
        r_fit, r_data = doc.get("wheel_radius"), DATASETS[shipped][1]
        if r_fit is not None and abs(float(r_fit) - r_data) > 1e-9 * r_data \
                and fit_robot == data_robot:
            notes.append(f"the fit's wheel radius {float(r_fit):g} m differs from {data}'s "
                         f"{r_data:g} m")
    if fit_robot is None:
        notes.append(f"{where} records no robot: it cannot be checked against {data}")
    return FitMatch(in_sample, data_sha, fit_sha, fit_robot, data_robot, notes)
