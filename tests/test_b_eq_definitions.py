"""Every b_eq skidsteer prints has its definition beside it (issue 25, item 4): the
prediction at spin in place, the prediction at the data's side speeds, the equivalent fit
(*the* b_eq of a robot with logs), the dynamic fit's robot at spin in place, and the
effective separation forward_gain * b_eq. Values are computed here, never hard-coded."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

import skidsteer as ss
from skidsteer.kinematic.equivalent import B_EQ_DEFINITIONS, equivalent_drive

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def report():
    """An equivalent fit of U.T.A.R.'s own steady states (eq. 3.1) at 40 seeded side-speed
    pairs with 1 % noise on the yaw rate: a report with a robot, a prediction and a fit."""
    from skidsteer.calibration.calibrate import calibrate
    from skidsteer.calibration.windows import SteadyWindows

    rng = np.random.default_rng(11)
    vl, vr = rng.uniform(-0.5, 0.5, 40), rng.uniform(-0.5, 0.5, 40)
    st = ss.solve_steady_state("utar", vl, vr)
    w = SteadyWindows(vl, vr, st.V_F, st.V_S, st.yaw_rate * (1 + rng.normal(0, 0.01, 40)),
                      source="")
    return calibrate(w, ss.Robot.preset("utar"), models=("equivalent",))


def _line_with(text, definition):
    lines = [ln for ln in text.splitlines() if definition in ln]
    assert len(lines) == 1, (definition, text)
    return lines[0]


def _number_before(line):
    m = re.search(r"b_eq ([\d.]+) m|S = ([\d.]+) m", line)
    return float(m.group(1) or m.group(2))


def test_calibrate_text_labels_each_b_eq(report):
    text = report.text()
    line = _line_with(text, B_EQ_DEFINITIONS["data_speeds"])
    assert _number_before(line) == pytest.approx(report.predicted_b_eq(), abs=5e-5)
    assert "predicted from the dimensions:" not in text          # the old bare label
    line = _line_with(text, B_EQ_DEFINITIONS["spin"])
    assert _number_before(line) == pytest.approx(equivalent_drive("utar").b_eq, abs=5e-5)
    fit = report.fits["equivalent"].parameters
    line = _line_with(text, B_EQ_DEFINITIONS["fit"])
    assert _number_before(line) == pytest.approx(fit["b_eq"], abs=5e-5)
    line = _line_with(text, B_EQ_DEFINITIONS["effective_separation"])
    assert _number_before(line) == pytest.approx(fit["b_eq"] * fit["forward_gain"], abs=5e-5)


def test_yaml_effective_separation_says_what_it_is(report, tmp_path):
    from skidsteer.export.ros2 import ros2_control_yaml

    f = tmp_path / "fit.json"
    report.save(f, "equivalent")
    fit = json.loads(f.read_text())["parameters"]
    text = ros2_control_yaml(fit=str(f), wheel_radius=0.1)
    line = next(ln for ln in text.splitlines() if ln.startswith("# effective separation"))
    s = fit["forward_gain"] * fit["b_eq"]
    assert f"= {s:.4f} m = forward_gain * b_eq = {fit['forward_gain']:.4f} * " \
           f"{fit['b_eq']:.4f} m" in line
    assert "equivalent fit's" in line
    text = ros2_control_yaml(robot="utar", wheel_radius=0.1)
    line = next(ln for ln in text.splitlines() if ln.startswith("# effective separation"))
    assert f"{equivalent_drive('utar').b_eq:.4f} m" in line and "spin in place" in line


def test_readme_and_docs_name_the_b_eq():
    """README and doc/export.md say which b_eq is "the" number and define the others."""
    readme = (ROOT / "README.md").read_text()
    sec = readme[readme.index("### Which b_eq?"):]
    sec = " ".join(sec[:sec.index("\n## ")].split())
    for key in ("spin in place", "data's side speeds", "`equivalent` fit", "dynamic fit",
                "forward_gain * b_eq"):
        assert key in sec, key
    assert "**the** b_eq" in sec
    export = " ".join((ROOT / "doc" / "export.md").read_text().split())
    assert "## Which b_eq" in export and "**the** b_eq" in export
