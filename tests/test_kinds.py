"""ModelKind (skidsteer.base.kinds): a str enum that reads and writes as its text."""

import json

from skidsteer.base.kinds import FIT_KINDS, ModelKind


def test_model_kind_is_its_text():
    assert ModelKind.ICR == "icr" and "icr" == ModelKind.ICR
    assert f"{ModelKind.DYNAMIC}" == "dynamic" and str(ModelKind.ALL) == "all"
    assert json.dumps({"model": ModelKind.LINEAR}) == '{"model": "linear"}'
    assert ModelKind("equivalent") is ModelKind.EQUIVALENT
    assert [str(k) for k in FIT_KINDS] == ["equivalent", "icr", "linear", "dynamic"]


def test_fit_kinds_are_calibrates_models():
    # the kinds calibrate fits, in its order (skidsteer.calibration.calibrate.MODELS)
    from skidsteer.calibration.calibrate import MODELS

    assert tuple(MODELS) == FIT_KINDS
