"""`skidsteer export c --fit` (issue 25, item 3): the fit schema and limits of
`export ros2-control`, the same default model (equivalent), --model, and a map grid sized to
the speeds of the fit's data (or a warning when commands fall outside it)."""

import json
import re

import numpy as np
import pytest

import skidsteer as ss
from skidsteer.kinematic.equivalent import B_EQ_DEFINITIONS


@pytest.fixture
def export_c_cli(run_cli):
    """`skidsteer export c`, wired into the export group as the wiring line does."""
    from skidsteer.cli.export import export
    from skidsteer.cli.export_c import export_c

    added = "c" not in export.commands
    export.add_command(export_c)
    yield run_cli
    if added:
        export.commands.pop("c", None)


def _all_doc(speed_range=None):
    """A multi-fit document as `calibrate -o` writes it (keys of doc/calibration.md): an
    equivalent and a dynamic fit of the Warthog preset."""
    rob = ss.Robot.preset("warthog")
    data = {"source": "w.csv", "sha256": "0" * 64}
    if speed_range is not None:
        data["speed_range"] = speed_range
    eq = {"model": "equivalent", "parameters": {"b_eq": 1.762, "forward_gain": 1.0166,
                                                "chi": 1.5505, "track": rob.track}}
    dyn = {"model": "dynamic", "parameters": {"wheelbase": 0.898, "cog_position": 0.51,
                                              "friction": 2.0, "track": rob.track}}
    return {"model": "all", "fits": {"dynamic": dyn, "equivalent": eq},
            "robot": rob.to_dict(), "data": data, "track": rob.track}


def _header(out, name="robot"):
    return (out / f"{name}_map.h").read_text()


def _grid(text):
    """((lo, hi, n) of v1, (lo, hi, n) of v2) from the header's Grid comment."""
    m = re.search(r"Grid: v_left \(v1\) (\S+) \.\. (\S+) m/s, (\d+) points; "
                  r"v_right \(v2\) (\S+) \.\. (\S+) m/s, (\d+) points", text)
    g = [float(x) for x in m.groups()]
    return tuple(g[:3]), tuple(g[3:])


def test_all_fit_picks_the_ros2_control_model(export_c_cli, tmp_path):
    """Default: the equivalent fit, the one `export ros2-control` takes (FIT_PREFERENCE) and
    `calibrate --cv` recommends; its b_eq and forward_gain, no map. The dynamic fit is listed
    first in the document, so an order-dependent pick would fail."""
    from skidsteer.export.fitdoc import read_fit_document, select_fit

    f = tmp_path / "fit.json"
    doc = _all_doc()
    f.write_text(json.dumps(doc))
    ros2 = select_fit(read_fit_document(f), None, "ros2-control")
    assert ros2["model"] == "equivalent"
    status, _, err = export_c_cli("export", "c", "--fit", f, "-o", tmp_path / "c")
    assert status == 0, err
    text = _header(tmp_path / "c")
    assert "#define ROBOT_HAS_MAP 0" in text
    assert f"#define ROBOT_B_EQ ((ss_real){doc['fits']['equivalent']['parameters']['b_eq']!r})" \
        in text
    assert B_EQ_DEFINITIONS["fit"] in text       # its definition beside it
    assert "b_eq 1.7620 m (the equivalent fit's" in err


@pytest.mark.parametrize("bad, needle", [
    (1e-300, "parameters.b_eq: must be between 0.001 and 1000 m"),   # FIT_LIMITS["b_eq"]
    ("0.9", "must be a finite real number"),                          # strict schema
    (True, "must be a finite real number"),
])
def test_bad_fit_refused_like_ros2_control(export_c_cli, tmp_path, bad, needle):
    doc = _all_doc()
    doc["fits"]["equivalent"]["parameters"]["b_eq"] = bad
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(doc))
    for args in (["export", "c", "--fit", f, "-o", tmp_path / "c"],
                 ["export", "ros2-control", "--fit", f]):
        status, _, err = export_c_cli(*args)
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert status == 2 and len(lines) == 1, (args, err)
        assert lines[0].startswith("skidsteer: error: ") and needle in lines[0], err
        assert str(f) in lines[0]
    assert not (tmp_path / "c").exists()


def test_model_option(export_c_cli, tmp_path):
    """--model picks a fit; a model the C runtime cannot hold, or --model without --fit, is
    one error line."""
    doc = _all_doc()
    del doc["fits"]["equivalent"]
    f = tmp_path / "fit.json"
    f.write_text(json.dumps(doc))
    status, _, err = export_c_cli("export", "c", "--fit", f, "--model", "equivalent",
                                  "-o", tmp_path / "c")
    assert status == 2 and "model: is not a fit in" in err and "fits: dynamic" in err
    status, _, err = export_c_cli("export", "c", "--robot", "utar", "--model", "dynamic",
                                  "-o", tmp_path / "c")
    assert status == 2 and "--model: applies only to --fit" in err
    status, _, err = export_c_cli("export", "c", "--fit", f, "--model", "icr",
                                  "-o", tmp_path / "c")
    assert status == 2 and "--model" in err


def test_dynamic_grid_sized_to_the_data(export_c_cli, tmp_path):
    """--model dynamic: the map's axes cover the side speeds the fit records (data.
    speed_range, written by calibrate), not the default +-0.5 m/s."""
    rng = {"v_left": [-0.62, 0.71], "v_right": [-0.58, 0.66]}
    f = tmp_path / "fit.json"
    f.write_text(json.dumps(_all_doc(rng)))
    status, _, err = export_c_cli("export", "c", "--fit", f, "--model", "dynamic",
                                  "-o", tmp_path / "c")
    assert status == 0, err
    assert "map grid sized to the fit's data" in err
    text = _header(tmp_path / "c")
    for lo, hi, n in _grid(text):
        assert lo <= -0.62 and hi >= 0.71 and n <= 41
    assert B_EQ_DEFINITIONS["fitted_robot_spin"] in text


def test_narrow_grid_or_unknown_speeds_warn(export_c_cli, tmp_path):
    """A grid given with --v1/--v2 that misses the data's speeds, or a fit that does not
    record them, is warned about (commands there return SS_OUTSIDE)."""
    rng = {"v_left": [-4.0, 4.05], "v_right": [-3.99, 4.07]}     # the Warthog's windows
    f = tmp_path / "fit.json"
    f.write_text(json.dumps(_all_doc(rng)))
    status, _, err = export_c_cli("export", "c", "--fit", f, "--model", "dynamic",
                                  "--v1", "-0.5:0.5:0.5", "--v2", "-0.5:0.5:0.5",
                                  "-o", tmp_path / "c")
    assert status == 0, err
    assert "beyond the map's grid" in err and "SS_OUTSIDE" in err
    f.write_text(json.dumps(_all_doc(None)))
    status, _, err = export_c_cli("export", "c", "--fit", f, "--model", "dynamic",
                                  "--v1", "-0.5:0.5:0.5", "-o", tmp_path / "d")
    assert status == 0, err
    assert "does not record its data's side speeds" in err


def test_data_axis_covers_warthog_speeds():
    """The Warthog's 200 windows reach 4.07 m/s (warthog_asphalt_steady.csv): the axis
    covers them with at most 41 points and includes 0."""
    from skidsteer.cli.export_c import data_axis

    ax = data_axis(-4.003, 4.066)
    assert ax[0] <= -4.003 and ax[-1] >= 4.066 and ax.size <= 41
    assert np.any(ax == 0.0)
    assert np.allclose(np.diff(ax), np.diff(ax)[0])
    small = data_axis(-0.1, 0.2)        # never smaller than the default grid
    assert small[0] <= -0.5 and small[-1] >= 0.5


def test_calibrate_records_speed_range():
    """calibrate -o writes data.speed_range, the min and max of each side's speed (m/s)
    over the fitted windows; export c reads it."""
    from skidsteer.calibration.calibrate import calibrate
    from skidsteer.calibration.windows import SteadyWindows

    rng = np.random.default_rng(3)
    vl, vr = rng.uniform(-1.5, 1.5, 30), rng.uniform(-1.5, 1.5, 30)
    b = 0.6
    w = SteadyWindows(vl, vr, (vl + vr) / 2, np.zeros(30), (vr - vl) / b, source="")
    doc = calibrate(w, None, models=("equivalent",)).to_dict()
    assert doc["data"]["speed_range"] == {"v_left": [vl.min(), vl.max()],
                                          "v_right": [vr.min(), vr.max()]}
