"""Issue 11, "nothing lost, nothing injected": one table of cases per class, CLI and library.

Classes: 1 outputs, 2 injection, 3 shadowed local files, 4 plausibility of every number,
5 file schemas, 6 one stderr line, 7 library checks as strict as simulate's, 8 grid specs
honoured exactly, 9 stability of steady states (the sweep is in test_stability.py),
10 the inverse at high yaw rates; issue 21: 11 a description is data (xacro runs no code,
reads nothing outside), 12 atomic_open under SIGTERM. Exit-2 CLI cases of classes 1, 4
and 5 are also in test_bad_input.CLI_CASES.
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import threading
from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest

from helpers import GOOD_ROBOT
from skidsteer.base.errors import InputError

STEADY_CSV = "v_left,v_right,v_x,v_y,yaw_rate\n" + "".join(
    f"{a},{b},{(a + b) / 2 * 0.98},0.0,{(b - a) / 0.9}\n"
    for a, b in ((0.2, 0.4), (0.4, 0.2), (-0.3, 0.3), (0.3, -0.3), (0.5, 0.5), (0.1, 0.6),
                 (0.6, 0.1), (-0.2, 0.5)))


def icr_model(*args, **kw):
    """skidsteer.export.icr.icr_model (imported when called, so that this module also
    loads where the export package is laid out differently)."""
    try:
        from skidsteer.export.icr import icr_model as f
    except ImportError:       # the layout before issue 10 (to run this corpus against it)
        from skidsteer.export.ros2 import icr_model as f
    return f(*args, **kw)


def _cli(*args, cwd=None, stdin=None):
    """Run the real command in a subprocess (needed where the file descriptors matter)."""
    proc = subprocess.run([sys.executable, "-m", "skidsteer", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=120)
    return proc.returncode, proc.stdout, proc.stderr


# ----- 1. outputs ---------------------------------------------------------------------
def _fifo_reader(path, box):
    with open(path) as fh:
        box.append(fh.read())


OUTPUT_KINDS = ["regular-new", "regular-existing", "symlink", "dangling-symlink", "fifo",
                "dev-null", "dash", "dev-stdout", "socket", "folder", "trailing-slash"]


def _output_of_kind(kind, tmp_path, ctx: dict):
    """The ``-o`` argument of one output kind, made in ``tmp_path``; a FIFO's reader thread
    and its box, or a bound socket, go into ``ctx``."""
    target = tmp_path / "out.toml"
    if kind == "regular-existing":
        target.write_text("old\n")
    if kind in ("regular-new", "regular-existing"):
        return target
    if kind in ("symlink", "dangling-symlink"):
        real = tmp_path / "real.toml"
        if kind == "symlink":
            real.write_text("old\n")
        out = tmp_path / "link.toml"
        out.symlink_to(real)
        return out
    if kind == "fifo":
        out = tmp_path / "fifo"
        os.mkfifo(out)
        ctx["box"] = []
        ctx["thread"] = threading.Thread(target=_fifo_reader, args=(out, ctx["box"]),
                                         daemon=True)
        ctx["thread"].start()
        return out
    if kind == "dev-null":
        # a private null device: a build that replaced devices would replace this one,
        # not the system's /dev/null (the test runs as root in CI)
        if os.geteuid() != 0:
            pytest.skip("mknod needs root")
        out = tmp_path / "null"
        os.mknod(out, 0o666 | __import__("stat").S_IFCHR, os.makedev(1, 3))
        return out
    if kind == "socket":
        out = tmp_path / "sock"
        ctx["socket"] = socket.socket(socket.AF_UNIX)
        ctx["socket"].bind(str(out))
        return out
    # the descriptor's own name for dev-stdout (a build that renamed over it would fail on
    # /proc, not replace /dev/stdout); /dev/stdout itself is checked by
    # test_stdout_names_are_streams
    return {"dash": "-", "dev-stdout": "/proc/self/fd/1", "folder": tmp_path}.get(
        kind, f"{tmp_path}/new/")


def _check_refused(kind, out, err, tmp_path, ctx: dict):
    """A socket, a folder, a path ending in / : refused (exit 2, one line), left alone."""
    assert err.startswith("skidsteer: error: ")
    if kind == "socket":
        import stat
        assert stat.S_ISSOCK(os.lstat(out).st_mode)      # not replaced
        ctx["socket"].close()
    if kind == "trailing-slash":
        assert not (tmp_path / "new").exists()


def _check_written(kind, out, stdout, tmp_path, ctx: dict):
    """The robot file went where the kind says: replaced, through the link, or streamed."""
    if kind in ("regular-new", "regular-existing"):
        assert (tmp_path / "out.toml").read_text().startswith("# skidsteer robot file")
    elif kind in ("symlink", "dangling-symlink"):
        assert out.is_symlink()                              # the link is kept ...
        assert (tmp_path / "real.toml").read_text().startswith("# skidsteer robot file")
    elif kind == "fifo":
        ctx["thread"].join(30)
        assert ctx["box"] and ctx["box"][0].startswith("# skidsteer robot file")
        assert out.is_fifo()
    elif kind == "dev-null":
        assert out.is_char_device()
    else:                                                    # '-' and /dev/stdout
        assert stdout.startswith("# skidsteer robot file")


@pytest.mark.parametrize("kind", OUTPUT_KINDS)
def test_output_kinds(kind, tmp_path):
    """Regular files are replaced atomically, a symlink's target is replaced (the link
    kept), streams are written in place, everything else is refused (exit 2, one line)."""
    ctx: dict = {}
    out = _output_of_kind(kind, tmp_path, ctx)
    status, stdout, err = _cli("robot", "template", "-o", out)
    if kind in ("socket", "folder", "trailing-slash"):
        assert status == 2 and len(err.splitlines()) == 1, err
        _check_refused(kind, out, err, tmp_path, ctx)
        return
    assert status == 0, err
    _check_written(kind, out, stdout, tmp_path, ctx)
    assert not list(tmp_path.glob(".*.tmp"))


def test_stdout_names_are_streams():
    from skidsteer.base.io import output_target

    assert output_target("-") == ("fd", 1)
    assert output_target("/dev/stdout") == ("fd", 1)
    assert output_target("/dev/stderr") == ("fd", 2)
    assert output_target("/dev/fd/5") == ("fd", 5)
    assert output_target("/dev/null") == ("stream", Path("/dev/null"))


OUTPUT_IS_INPUT = [
    ("map-robot", ["map", "--robot", "{r}", "-o", "{r}"]),
    ("map-robot-hardlink", ["map", "--robot", "{r}", "-o", "{hard}"]),
    ("map-robot-symlink", ["map", "--robot", "{r}", "-o", "{link}"]),
    ("map-robot-dotted", ["map", "--robot", "{r}", "-o", "{dotted}"]),
    ("calibrate-data", ["calibrate", "{d}", "-o", "{d}"]),
    ("calibrate-data-plot", ["calibrate", "{d}", "--plot", "{d}"]),
    ("export-fit", ["export", "ros2-control", "--fit", "{f}", "--wheel-radius", "0.1",
                    "-o", "{f}"]),
    ("export-icr-fit", ["export", "icr", "--fit", "{f}", "-o", "{f}"]),
    ("simulate-robot", ["simulate", "--robot", "{r}", "--v1", "0.1", "--v2", "0",
                        "-o", "{r}"]),
]


@pytest.mark.parametrize("cid,args", OUTPUT_IS_INPUT, ids=[c[0] for c in OUTPUT_IS_INPUT])
def test_output_that_is_an_input_is_refused(cid, args, tmp_path, run_cli):
    r, d, f = tmp_path / "r.toml", tmp_path / "d.csv", tmp_path / "f.json"
    r.write_text(GOOD_ROBOT)
    d.write_text(STEADY_CSV)
    f.write_text(json.dumps({"model": "equivalent", "parameters": {"b_eq": 0.8}}))
    os.link(r, tmp_path / "hard.toml")
    (tmp_path / "link.toml").symlink_to(r)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    names = {"r": r, "d": d, "f": f, "hard": tmp_path / "hard.toml",
             "link": tmp_path / "link.toml", "dotted": tmp_path / "." / "r.toml"}
    status, out, err = run_cli(*[a.format(**names) for a in args])
    assert status == 2 and len(err.splitlines()) == 1, err
    assert "is also an input of this command" in err
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before


def test_bad_robot_creates_no_output_folder(tmp_path, run_cli):
    (tmp_path / "r.toml").write_text(GOOD_ROBOT.replace("mass = 60.0", "mass = -1.0"))
    for cmd in (["verify"], ["report", "-q"]):
        status, _, err = run_cli(*cmd, "--robot", tmp_path / "r.toml", "--out",
                                 tmp_path / "DIR")
        assert status == 2 and "mass: must be > 0" in err
        assert not (tmp_path / "DIR").exists()


# ----- 2. injection -------------------------------------------------------------------
NAMES = ["a\nfoo: bar", "x # not a comment", "key: value", "q\"uote's", "c */ end",
         "</script><b>", "ctl\x1b[31m\x07", "naïve 日本語", "sep\u2028line", "a\rfoo: bar",
         "nel\x85foo: x", "tab\there"]


@pytest.mark.parametrize("name", NAMES, ids=[repr(n) for n in NAMES])
def test_names_parse_back_exactly(name, tmp_path):
    """Every exported file parses back to exactly the expected keys and values."""
    from skidsteer import Robot
    from skidsteer.export.ros2 import ros2_control_params, ros2_control_yaml
    from skidsteer.kinematic.qkmap import SteadyStateMap

    yaml = pytest.importorskip("yaml")     # PyYAML reads the ROS 2 file back (this test only)
    rob = Robot.preset("utar").replace(name=name)
    opts = dict(wheel_radius=0.1, left_wheels=[name + "L"], right_wheels=[name + "R"])
    # ROS 2 YAML (the robot name is in a comment, the joint names are values)
    text = ros2_control_yaml(rob, **opts)
    back = yaml.safe_load(text)
    assert back == ros2_control_params(rob, **opts)
    assert list(back) == ["diff_drive_controller"]
    assert back["diff_drive_controller"]["ros__parameters"]["left_wheel_names"] == [name + "L"]
    # ... and from a fit whose file name carries the string
    fit = tmp_path / f"fit {name.replace('/', '_')}.json"
    fit.write_text(json.dumps({"model": "equivalent", "parameters": {"b_eq": 0.8},
                               "robot": rob.to_dict()}))
    back = yaml.safe_load(ros2_control_yaml(fit=fit, **opts))
    assert list(back) == ["diff_drive_controller"]
    # ICR JSON
    assert json.loads(json.dumps(icr_model(rob)))["robot"] == name
    # map JSON and robot TOML round trips
    m = SteadyStateMap.build(rob, [0.0, 0.1], [0.0, 0.1])
    m.save(tmp_path / "m.json")
    assert SteadyStateMap.load(tmp_path / "m.json").robot.name == name
    assert Robot.from_toml(_write(tmp_path / "r.toml", rob.to_toml())).name == name


def _write(p, text):
    p.write_text(text, encoding="utf-8")
    return p


@pytest.mark.parametrize("name", NAMES, ids=[repr(n) for n in NAMES])
def test_names_reach_the_terminal_printable(name, tmp_path, run_cli):
    from skidsteer import Robot

    r = _write(tmp_path / "r.toml", Robot.preset("utar").replace(name=name).to_toml())
    for args in (("robot", "show", r), ("equivalent", "--robot", r),
                 ("map", "--robot", r, "--v1", "0", "--v2", "0")):
        status, out, err = run_cli(*args)
        assert status == 0, err
        assert all(ch.isprintable() or ch == "\n" for ch in out + err), repr(out)
    # a file name with control characters in an error line
    status, _, err = run_cli("robot", "show", str(tmp_path / (name.replace("/", "_")
                                                                 + ".toml")))
    assert status == 2 and len(err.splitlines()) == 1
    assert all(ch.isprintable() for ch in err.rstrip("\n")), repr(err)


def test_controller_name_must_be_a_node_name():
    from skidsteer.export.ros2 import ros2_control_params

    for bad in ("a\nfoo", "a: b", "1abc", "x#y", ""):
        with pytest.raises(InputError, match="controller_name: must be a ROS 2 node name"):
            ros2_control_params("husky", controller_name=bad)


# ----- 3. a local path wins over a shipped name ---------------------------------------
def test_local_file_wins_over_preset(tmp_path, monkeypatch, run_cli):
    from skidsteer import Robot

    monkeypatch.chdir(tmp_path)
    Path("husky").write_text(GOOD_ROBOT.replace("test robot", "my local husky"))
    assert Robot.load("husky").name == "my local husky"
    status, out, _ = run_cli("robot", "show", "husky")
    assert status == 0 and "my local husky" in out
    Path("husky").unlink()
    assert Robot.load("husky").name.startswith("Clearpath Husky")


def test_local_file_wins_over_data_set(tmp_path, monkeypatch, run_cli):
    from skidsteer.calibration.logs import load_log

    monkeypatch.chdir(tmp_path)
    Path("warthog_asphalt").write_text(STEADY_CSV)
    assert load_log("warthog_asphalt").v_left.size == 8       # the local file's 8 rows
    status, out, err = run_cli("calibrate", "warthog_asphalt", "--model", "equivalent",
                               "--format", "json")
    assert status == 0, err
    assert json.loads(out)["data"]["n_windows"] == 8           # not the shipped 198


# ----- 4. every number within the plausibility limits ----------------------------------
def _fit(tmp_path, **params):
    p = tmp_path / "fit.json"
    p.write_text(json.dumps({"model": "equivalent", "parameters": params}))
    return p


def _lib4():
    from skidsteer import simulate, simulate_batch
    from skidsteer.calibration.windows import SteadyWindows
    from skidsteer.export.ros2 import drive_mapping
    from skidsteer.kinematic.inverse import inverse_steady_state

    return [
        ("state0-speed", lambda: simulate("utar", (0.1, 0.1), 1.0,
                                          state0=[0, 0, 0, 1e300, 0, 0]), "within"),
        ("state0-yaw-rate", lambda: simulate("utar", (0.1, 0.1), 1.0,
                                             state0=[0, 0, 0, 0, 0, 1e300]), "within"),
        ("state0-batch", lambda: simulate_batch("utar", (0.1, 0.1), 0.1,
                                                state0=[0, 0, 0, 0, 2e3, 0]), "within"),
        ("state0-position", lambda: simulate("utar", (0.1, 0.1), 0.1,
                                             state0=[1e300, 0, 0, 0, 0, 0]), "within"),
        ("log-speed", lambda: SteadyWindows([1e300], [0.1], [0.1], [0], [0]), "within"),
        ("log-yaw-rate", lambda: SteadyWindows([0.1], [0.1], [0.1], [0], [1e300]),
         "within"),
        ("fit-b_eq-tiny", lambda: drive_mapping(fit={"parameters": {"b_eq": 1e-300}}),
         "b_eq: must be between"),
        ("fit-b_eq-huge", lambda: drive_mapping(fit={"parameters": {"b_eq": 1.5e300}}),
         "b_eq: must be between"),
        ("fit-track-tiny", lambda: drive_mapping(fit={"parameters": {"chi": 1.5,
                                                                      "track": 1e-300}}),
         "track: must be between"),
        ("fit-gain-huge", lambda: drive_mapping(fit={"parameters": {
            "b_eq": 1.0, "forward_gain": 1e300}}), "forward_gain: must be between"),
        ("fit-icr-huge", lambda: icr_model(fit={"model": "icr", "parameters": {
            "y_icr_left": 1e300, "y_icr_right": -0.5}}), "y_icr_left"),
        ("inverse-speed", lambda: inverse_steady_state("utar", 1e300, 0.1), "V_F: must be"),
        ("inverse-yaw", lambda: inverse_steady_state("utar", 0.1, 1e300), "yaw_rate: must"),
    ]


LIB4 = _lib4()


@pytest.mark.parametrize("cid,func,match", LIB4, ids=[c[0] for c in LIB4])
def test_numbers_within_limits(cid, func, match):
    with pytest.raises(InputError, match=match):
        func()


def test_map_file_values_within_limits(tmp_path):
    from skidsteer.kinematic.qkmap import SteadyStateMap

    p = tmp_path / "m.csv"
    p.write_text("v1,v2,V_F,V_S,yaw_rate,converged\n0,0,1e300,0,0,1\n")
    with pytest.raises(InputError, match="V_F: must be within"):
        SteadyStateMap.load(p)


# ----- 5. one schema per file kind -----------------------------------------------------
def _map_json(tmp_path, **change):
    from skidsteer.kinematic.qkmap import SteadyStateMap

    d = SteadyStateMap.build("utar", [0.0, 0.1], [0.0, 0.1]).to_dict()
    d.update(change)
    p = tmp_path / "m.json"
    p.write_text(json.dumps(d) if not isinstance(change.get("_raw"), str) else change["_raw"])
    return p


MAP_CSV = "v1,v2,V_F,V_S,yaw_rate,converged\n0,0,0,0,0,1\n0,1,1,0,1,1\n1,0,1,0,-1,1\n1,1,1,0,0,1\n"
SCHEMA_CASES = [
    ("map-json-converged-string", "json", {"converged": [["false", True], [True, True]]},
     "converged.0.0: must be true or false"),
    ("map-json-converged-int", "json", {"converged": [[0, 1], [1, 1]]},
     "converged.0.0: must be true or false"),
    ("map-json-value-string", "json", {"V_F": [["0.1", 0.0], [0.0, 0.0]]},
     "V_F.0.0: must be a finite real number"),
    ("map-json-null-converged", "json", {"yaw_rate": [[None, 0.0], [0.0, 0.0]]},
     "is null at a converged point"),
    ("map-json-method", "json", {"method": 3}, "method: must be one of"),
    ("map-json-v1-missing", "json", {"v1": None}, "v1: "),
    ("map-json-ragged", "json", {"V_S": [[0.0], [0.0, 0.0]]}, "V_S"),
    ("map-csv-duplicate-row", "csv", MAP_CSV.replace("1,1,1,0,0,1\n", "0,1,1,0,1,1\n"),
     "repeats the point v1=0, v2=1"),
    ("map-csv-inf", "csv", MAP_CSV.replace("0,1,1,0,1,1", "0,1,inf,0,1,1"),
     "V_F: must be finite"),
    ("map-csv-nan", "csv", MAP_CSV.replace("0,1,1,0,1,1", "0,1,nan,0,1,1"),
     "V_F: must be finite"),
    ("map-csv-converged-yes", "csv", MAP_CSV.replace("0,1,1,0,1,1", "0,1,1,0,1,yes"),
     "converged: must be 0 or 1"),
    ("map-csv-empty-converged", "csv", MAP_CSV.replace("0,1,1,0,1,1", "0,1,,0,1,1"),
     "V_F: is empty"),
    ("map-csv-extra-value", "csv", MAP_CSV.replace("0,1,1,0,1,1", "0,1,1,0,1,1,7,8"),
     "more values than columns"),
]


@pytest.mark.parametrize("cid,kind,change,match", SCHEMA_CASES,
                         ids=[c[0] for c in SCHEMA_CASES])
def test_map_file_schema(cid, kind, change, match, tmp_path):
    from skidsteer.kinematic.qkmap import SteadyStateMap

    if kind == "json":
        p = _map_json(tmp_path, **change)
    else:
        p = _write(tmp_path / "m.csv", change)
    with pytest.raises(InputError, match=match):
        SteadyStateMap.load(p)


def test_deep_json_is_a_clear_error(tmp_path, run_cli):
    from skidsteer.kinematic.qkmap import SteadyStateMap

    deep = '{"format": "skidsteer.SteadyStateMap", "v1": ' + "[" * 100000 + "]" * 100000 + "}"
    with pytest.raises(InputError, match="nested too deeply"):
        SteadyStateMap.load(_write(tmp_path / "m.json", deep))
    f = _write(tmp_path / "f.json", '{"parameters": ' + "[" * 100000 + "]" * 100000 + "}")
    status, _, err = run_cli("export", "icr", "--fit", f)
    assert status == 2 and "nested too deeply" in err and len(err.splitlines()) == 1


FIT_SCHEMA = [
    ("parameters-list", {"parameters": [1, 2]}, "no 'parameters' object"),
    ("parameters-string", {"parameters": "b_eq=1"}, "no 'parameters' object"),
    ("value-string", {"parameters": {"b_eq": "0.8"}}, "parameters.b_eq: must be a finite"),
    ("value-bool", {"parameters": {"b_eq": True}}, "parameters.b_eq: must be a finite"),
    ("value-list", {"parameters": {"b_eq": [0.8]}}, "parameters.b_eq: must be a finite"),
    ("value-nan", {"parameters": {"b_eq": float("nan")}}, "must be a finite"),
    ("model-number", {"model": 5, "parameters": {"b_eq": 0.8}}, "model: must be one of"),
    ("fits-list", {"model": "all", "fits": [1]}, "has model 'all' but no fits"),
    ("fit-entry-string", {"model": "all", "fits": {"icr": "x"}}, "fits.icr: must be a JSON"),
    ("fit-entry-params-list", {"model": "all", "fits": {"icr": {"parameters": []}}},
     "fits.icr.parameters: must be a JSON object"),
    ("robot-string", {"parameters": {"b_eq": 0.8}, "robot": "husky"}, "robot: must be a JSON"),
    ("track-string", {"parameters": {"b_eq": 0.8}, "track": "1.0"}, "track: must be a finite"),
]


@pytest.mark.parametrize("cid,doc,match", FIT_SCHEMA, ids=[c[0] for c in FIT_SCHEMA])
def test_fit_schema(cid, doc, match, tmp_path, run_cli):
    from skidsteer.export.ros2 import drive_mapping

    with pytest.raises(InputError, match=match):
        drive_mapping(fit=doc)
    p = tmp_path / "f.json"
    p.write_text(json.dumps(doc))
    status, out, err = run_cli("export", "ros2-control", "--fit", p, "--wheel-radius", "0.1")
    assert status == 2 and len(err.splitlines()) == 1 and match in err, err


def test_fit_duplicate_key_refused(tmp_path):
    from skidsteer.export.ros2 import drive_mapping

    p = _write(tmp_path / "f.json", '{"parameters": {"b_eq": 0.8, "b_eq": 1e-300}}')
    with pytest.raises(InputError, match="has a key given twice"):
        drive_mapping(fit=p)


# ----- 6. one line per error, one line per warning, no numpy warnings -------------------
ONE_LINE = [
    ("identical-windows", "v_left,v_right,v_x,v_y,yaw_rate\n" + "0.3,0.5,0.4,0,0.4\n" * 3),
    ("one-window", "v_left,v_right,v_x,v_y,yaw_rate\n0.3,0.5,0.4,0,0.4\n"),
    ("straight-only", "v_left,v_right,v_x,v_y,yaw_rate\n" + "".join(
        f"{v},{v},{v},0,0\n" for v in (0.1, 0.2, 0.3, 0.4))),
    ("huge-values", "v_left,v_right,v_x,v_y,yaw_rate\n1e300,1e300,1e300,0,0\n0.1,0.2,0.1,0,0.1\n"),
]


@pytest.mark.parametrize("cid,csv", ONE_LINE, ids=[c[0] for c in ONE_LINE])
def test_stderr_lines_are_ours_and_one_per_message(cid, csv, tmp_path):
    p = _write(tmp_path / "d.csv", csv)
    status, _, err = _cli("calibrate", p)
    lines = err.splitlines()
    assert all(ln.startswith("skidsteer: ") for ln in lines), err
    assert "Warning" not in err and "warn(" not in err
    if status == 2:
        assert len(lines) == 1 and lines[0].startswith("skidsteer: error: "), err
    assert len(lines) == len(set(lines))


def test_warning_before_an_error_is_not_shown(tmp_path, run_cli):
    # calibrate without --robot warns ("no prediction") after reading the log, then the fit
    # needs 3 moving windows: the error is the only line (in process, as the library's
    # users call main)
    p = _write(tmp_path / "d.csv", ONE_LINE[1][1])
    status, _, err = run_cli("calibrate", p)
    assert status == 2 and len(err.splitlines()) == 1, err
    assert "needs at least 3 moving windows" in err
    status, _, err = run_cli("calibrate", _write(tmp_path / "e.csv", STEADY_CSV))
    assert status == 0 and err.splitlines() == [
        "skidsteer: warning: no --robot: no prediction from dimensions and no dynamic fit"]


# ----- 7. the library checks as simulate does -------------------------------------------
def _lib7():
    from skidsteer import simulate
    from skidsteer.kinematic.diffdrive import DiffDrive
    from skidsteer.kinematic.inverse import inverse_steady_state, map_inverse
    from skidsteer.kinematic.qkmap import SteadyStateMap
    from skidsteer.solve.by_simulation import steady_state_by_simulation
    from skidsteer.solve.steady import solve_steady_state

    m = SteadyStateMap.build("utar", [0.0, 0.1], [0.0, 0.1])
    cases = []
    for label, bad in (("complex", 0.1 + 0.2j), ("bool", True), ("string", "0.1"),
                       ("bool-in-list", [0.1, True])):
        cases += [
            (f"steady-{label}", lambda b=bad: solve_steady_state("utar", b, 0.1), "v1: must"),
            (f"by-simulation-{label}", lambda b=bad: steady_state_by_simulation("utar", 0.1, b),
             "v2: must"),
            (f"map-build-{label}", lambda b=bad: SteadyStateMap.build("utar", [0.0, b],
                                                                      [0.0, 0.1]), "v1: must"),
            (f"map-twist-{label}", lambda b=bad: m.twist(b, 0.05), "v1: must"),
            (f"inverse-{label}", lambda b=bad: inverse_steady_state("utar", b, 0.1),
             "V_F: must"),
            (f"map-inverse-{label}", lambda b=bad: map_inverse(m, 0.05, b), "yaw_rate: must"),
            (f"diffdrive-{label}", lambda b=bad: DiffDrive(0.5).twist(b, 0.0), "v1: must"),
            (f"simulate-state0-{label}", lambda b=bad: simulate(
                "utar", (0.1, 0.1), 0.1, state0=[0, 0, 0, b, 0, 0] if not isinstance(b, list)
                else [0, 0, 0, 0, 0, True]), "state0: must"),
        ]
    return cases


LIB7 = _lib7()


@pytest.mark.parametrize("cid,func,match", LIB7, ids=[c[0] for c in LIB7])
def test_library_refuses_what_simulate_refuses(cid, func, match):
    with pytest.raises(InputError, match=match):
        func()


# ----- 8. grid specs honoured exactly or refused -----------------------------------------
GRID_EXACT = ["1e-13:2.1e-12:1e-12", "0:0.3:0.1", "-0.5:0.5:0.1", "0.1:0.7:0.2",
              "-3:3:0.375", "-1000:1000:0.25", "0.123456789:0.123456799:1e-9",
              "999.9999999:1000:1e-7", "0:1e-300:1e-301", "0.30000000000000004:1:0.1",
              "999.99999999:1000:1e-11"]
GRID_REFUSED = [("999.9999999999:1000:1e-13", "are the same double"),
                ("1:1.000000000000001:1e-17", "are the same double")]


@pytest.mark.parametrize("spec", GRID_EXACT)
def test_grid_spec_is_honoured_exactly(spec, run_cli):
    from skidsteer.base.grid import parse_range

    # reference: the decimal values START + k STEP <= STOP, each as the nearest double
    start, stop, step = (Decimal(p) for p in spec.split(":"))
    want, k = [], 0
    while start + k * step <= stop:
        want.append(float(start + k * step))
        k += 1
    assert parse_range(spec, max_points=10 ** 6).tolist() == want


@pytest.mark.parametrize("spec,why", GRID_REFUSED)
def test_grid_spec_refused_with_reason(spec, why, run_cli):
    status, _, err = run_cli("map", "--v1", spec, "--v2", "0")
    assert status == 2 and why in err and len(err.splitlines()) == 1


def test_grid_cli_rows_are_the_asked_values(run_cli):
    status, out, _ = run_cli("map", "--v1", "1e-13:2.1e-12:1e-12", "--v2", "0", "--format",
                             "csv")
    assert status == 0
    assert [float(r.split(",")[0]) for r in out.splitlines()[1:]] == [1e-13, 1.1e-12, 2.1e-12]


# ----- 10. the inverse at high yaw rates -------------------------------------------------
def test_inverse_finds_high_yaw_rate_twists(utar):
    """Every twist the forward model reaches with side speeds within +-4 m/s at
    |yaw rate| 3.5..4 rad/s is found again (round trip through eq. 3.1)."""
    from skidsteer.kinematic.inverse import inverse_steady_state
    from skidsteer.solve.steady import solve_steady_state

    a = np.linspace(-4, 4, 41)
    V1, V2 = np.meshgrid(a, a, indexing="ij")
    st = solve_steady_state(utar, V1, V2)
    sel = st.converged & (np.abs(st.yaw_rate) >= 3.5) & (np.abs(st.yaw_rate) <= 4.0)
    assert sel.sum() > 100
    inv = inverse_steady_state(utar, st.V_F[sel], st.yaw_rate[sel])
    assert inv.converged.all(), inv.message
    fwd = solve_steady_state(utar, inv.v1, inv.v2)
    np.testing.assert_allclose(fwd.V_F, st.V_F[sel], atol=1e-8)
    np.testing.assert_allclose(fwd.yaw_rate, st.yaw_rate[sel], atol=1e-8)


def test_inverse_proven_infeasible_is_not_not_found(utar):
    from skidsteer.kinematic.inverse import inverse_steady_state

    # 5 m/s at 3 rad/s needs M r V_F = 900 N > mu0 M g = 359 N (eq. 3.1, eq. 2.4)
    inv = inverse_steady_state(utar, [5.0, 0.1], [3.0, 0.2])
    assert inv.infeasible.tolist() == [True, False]
    assert "1 proven infeasible" in inv.message and "not solved" not in inv.message


# ----- 11. a description is data: importing a xacro file runs none of its code (issue 21) --
# Each hostile description has a control beside it that must import. A case is
# (id, files {name: text}, extra kwargs, expected refusal regex or None for a control).
_XH = '<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="{name}">{body}</robot>'
_WHEELS = "".join(
    f'<link name="{n}"><collision><geometry><cylinder radius="0.1" length="0.05"/>'
    f'</geometry></collision><inertial><mass value="1"/></inertial></link>'
    f'<joint name="{n}_joint" type="continuous"><parent link="base_link"/>'
    f'<child link="{n}"/><origin xyz="{x} {y} 0"/><axis xyz="0 1 0"/></joint>'
    for n, x, y in (("fl_wheel", 0.2, 0.25), ("fr_wheel", 0.2, -0.25),
                    ("rl_wheel", -0.2, 0.25), ("rr_wheel", -0.2, -0.25)))
_BODY = ('<link name="base_link"><inertial><mass value="20"/><inertia izz="1"/></inertial>'
         '</link>' + _WHEELS)
#: The payload of issue 21, verbatim: xacro's own eval runs it (touch PWNED).
PWN = ("${[[c for c in y.__class__.__base__.__subclasses__() if c.__name__=='_wrap_close']"
       "[0].__init__.__globals__['system']('touch PWNED') for y in [()]][0]}")


def _xacro(name="r", body=_BODY, head=""):
    return _XH.format(name=name, body=head + body)


XACRO_CASES = [
    ("exec-payload", {"r.urdf.xacro": _xacro(name=PWN)}, {}, r"which the importer does not "
     r"run.*xacro FILE > robot\.urdf"),
    ("exec-control", {"r.urdf.xacro": _xacro(name="r${1+2}")}, {}, None),
    ("dunder-import", {"r.urdf.xacro": _xacro(name="${__import__('os').getcwd()}")}, {},
     "does not run"),
    ("python-namespace", {"r.urdf.xacro": _xacro(name="${python.str(1)}")}, {},
     "does not run"),
    ("lambda", {"r.urdf.xacro": _xacro(name="${(lambda: 1)()}")}, {}, "does not run"),
    ("math-control", {"r.urdf.xacro": _xacro(
        name="r${int(round(degrees(pi) + math.sqrt(4) + radians(0)))}")}, {}, None),
    ("deep-unary", {"r.urdf.xacro": _xacro(name="${" + "-" * 30000 + "1}")}, {},
     "is nested too deep"),
    ("deep-sum", {"r.urdf.xacro": _xacro(name="${" + "1+" * 30000 + "1}")}, {},
     "is nested too deep"),
    ("huge-power", {"r.urdf.xacro": _xacro(name="${10**10**10}")}, {}, "exponent beyond"),
    ("power-control", {"r.urdf.xacro": _xacro(name="r${2**10}")}, {}, None),
    ("load-yaml", {"r.urdf.xacro": _xacro(name="${xacro.load_yaml('secret.txt')}"),
                   "secret.txt": "TOKEN-CONTENT"}, {}, "does not run"),
    ("yaml-control", {"r.urdf.xacro": _xacro(
        head='<xacro:property name="n" value="robot"/><link name="${n}_extra"/>')}, {},
     None),
    ("env", {"r.urdf.xacro": _xacro(name="$(env SKIDSTEER_TEST_TOKEN)")}, {},
     r"substitution \$\(env SKIDSTEER_TEST_TOKEN\) is not run"),
    ("optenv-control", {"r.urdf.xacro": _xacro(name="$(optenv SKIDSTEER_TEST_TOKEN dflt)")},
     {}, None),
    ("eval-substitution", {"r.urdf.xacro": _xacro(name="$(eval 1+1)")}, {}, "is not run"),
    ("message-esc", {"r.urdf.xacro": _xacro(name="${xacro.message('\\x1b[2J')}")}, {},
     "does not run"),
    ("include-outside", {"d/r.urdf.xacro": _xacro(
        body='<xacro:include filename="../outside.xacro"/>' + _BODY),
        "outside.xacro": _xacro(body="")}, {}, "reads outside the description's folder"),
    ("include-absolute", {"r.urdf.xacro": _xacro(
        body='<xacro:include filename="/etc/hostname"/>' + _BODY)}, {},
     "reads outside the description's folder"),
    ("include-glob-outside", {"d/r.urdf.xacro": _xacro(
        body='<xacro:include filename="/etc/*.conf"/>' + _BODY)}, {},
     "lists files outside the description's folder"),
    ("include-glob-control", {"d/r.urdf.xacro": _xacro(
        body='<xacro:include filename="parts/*.xacro"/><xacro:part/>' + _BODY),
        "d/parts/a.xacro": _xacro(body='<xacro:macro name="part"><link name="x"/>'
                                       '</xacro:macro>')}, {}, None),
    ("include-symlink-outside", {"d/r.urdf.xacro": _xacro(
        body='<xacro:include filename="link.xacro"/>' + _BODY),
        "outside.xacro": _xacro(body='<link name="x"/>')}, {"symlink": ("d/link.xacro",
                                                                       "outside.xacro")},
     "reads outside the description's folder"),
    ("include-control", {"d/r.urdf.xacro": _xacro(
        body='<xacro:include filename="inside.xacro"/><xacro:part/>' + _BODY),
        "d/inside.xacro": _xacro(body='<xacro:macro name="part"><link name="x"/>'
                                      '</xacro:macro>')}, {}, None),
    ("find-missing", {"r.urdf.xacro": _xacro(
        body='<xacro:include filename="$(find pkg)/x.xacro"/>' + _BODY)}, {},
     r"\$\(find pkg\) needs the package's folder: pass --package pkg=DIR"),
    ("find-in-included-file", {"r.urdf.xacro": _xacro(
        body='<xacro:include filename="inc.xacro"/>' + _BODY),
        "inc.xacro": _xacro(body='<xacro:include filename="$(find other)/x.xacro"/>')}, {},
     r"pass --package other=DIR"),
    ("find-in-false-if-control", {"r.urdf.xacro": _xacro(
        body='<xacro:if value="false"><xacro:include filename="$(find pkg)/x.xacro"/>'
             '</xacro:if>' + _BODY)}, {}, None),
    ("find-package-control", {"r.urdf.xacro": _xacro(
        body='<xacro:include filename="$(find pkg)/x.xacro"/>' + _BODY),
        "pkg/x.xacro": _xacro(body='<link name="extra"/>')}, {"packages": {"pkg": "pkg"}},
     None),
    ("arg-missing", {"r.urdf.xacro": _xacro(name="$(arg robot_name)")}, {},
     r"\$\(arg robot_name\) has no value.*--arg robot_name=VALUE"),
    ("arg-control", {"r.urdf.xacro": _xacro(name="$(arg robot_name)")},
     {"args": {"robot_name": "given"}}, None),
    ("macro-recursion", {"r.urdf.xacro": _xacro(
        body='<xacro:macro name="m"><xacro:m/></xacro:macro><xacro:m/>' + _BODY)}, {},
     "too deep"),
    ("string-doubling", {"r.urdf.xacro": _xacro(head="".join(
        f'<xacro:property name="s{i + 1}" value="${{s{i} + s{i}}}"/>' for i in range(20))
        .replace("${s0 + s0}", "xxxxxxxxxx") + '<link name="${s20}"/>')}, {},
     "longer than 100000 characters"),
    ("macro-doubling", {"r.urdf.xacro": _xacro(body="".join(
        f'<xacro:macro name="m{i}"><xacro:m{i - 1}/><xacro:m{i - 1}/></xacro:macro>'
        for i in range(1, 30)) + '<xacro:macro name="m0"><link name="l" a="${1}"/>'
        '</xacro:macro><xacro:m29/>' + _BODY)}, {}, r"more than 2000 macro calls"),
    ("include-repeated", {"r.urdf.xacro": _xacro(
        body='<xacro:include filename="big.xacro"/>' * 60 + _BODY),
        "big.xacro": _xacro(body="<!-- " + "x" * 1_000_000 + " -->")}, {},
     r"exceed 50000000 bytes together"),
    ("macro-twice-control", {"r.urdf.xacro": _xacro(
        body='<xacro:macro name="m" params="n"><link name="${n}"/></xacro:macro>'
             '<xacro:m n="a"/><xacro:m n="b"/>' + _BODY)}, {}, None),
    ("doctype-entities", {"r.urdf.xacro": '<!DOCTYPE r [<!ENTITY a "aaaa">]>' + _xacro()},
     {}, "DOCTYPE"),
]


def _write_files(tmp_path, files):
    for name, text in files.items():
        p = tmp_path / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, encoding="utf-8")
    main = next(n for n in files if n.endswith("r.urdf.xacro"))
    return tmp_path / main


@pytest.mark.parametrize("cid, files, kw, match", XACRO_CASES,
                         ids=[c[0] for c in XACRO_CASES])
def test_xacro_runs_no_code_and_reads_nothing_outside(cid, files, kw, match, tmp_path,
                                                      monkeypatch):
    from skidsteer.model.urdf import robot_from_urdf

    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("SKIDSTEER_TEST_TOKEN", "ENV-SECRET")
    path = _write_files(tmp_path, files)
    if "symlink" in kw:
        link, target = kw["symlink"]
        (tmp_path / link).symlink_to(tmp_path / target)
        kw = {k: v for k, v in kw.items() if k != "symlink"}
    if "packages" in kw:
        kw = dict(kw, packages={k: tmp_path / v for k, v in kw["packages"].items()})
    if match is None:
        rob = robot_from_urdf(path, **kw)
        assert len(rob.wheels) == 4 and rob.mass == pytest.approx(24.0, abs=1e-12)
        text = rob.to_toml() + rob.name
        assert "ENV-SECRET" not in text and "TOKEN-CONTENT" not in text
        if cid == "exec-control":
            assert rob.name == "r3"
        if cid == "math-control":      # 180 + 2 + 0 (degrees(pi) = 180)
            assert rob.name == "r182"
        if cid == "optenv-control":    # the default: the environment is never read
            assert rob.name == "dflt"
        if cid == "arg-control":
            assert rob.name == "given"
    else:
        with pytest.raises(InputError, match=match) as exc:
            robot_from_urdf(path, **kw)
        text = str(exc.value)
        assert "\n" not in text and "\x1b" not in text
        assert "ENV-SECRET" not in text and "TOKEN-CONTENT" not in text
    assert not (tmp_path / "PWNED").exists()


def test_xacro_exec_payload_cli_creates_no_file(tmp_path):
    """The payload of issue 21 through the real command, in a subprocess: exit 2, one
    line, and no file PWNED in the working folder."""
    (tmp_path / "r.urdf.xacro").write_text(_xacro(name=PWN))
    status, out, err = _cli("robot", "from-urdf", "r.urdf.xacro", "-o", "out.toml",
                            cwd=tmp_path)
    assert status == 2 and len(err.splitlines()) == 1, err
    assert not (tmp_path / "PWNED").exists() and not (tmp_path / "out.toml").exists()


def test_xacro_warnings_are_one_printable_line_each(tmp_path, run_cli):
    """xacro's warning (an unknown attribute) becomes one 'skidsteer: warning:' line, not
    xacro's three lines (message, 'when processing file', location)."""
    p = tmp_path / "r.urdf.xacro"
    p.write_text(_xacro(head='<xacro:property name="n" value="1" bogus="2"/>'))
    status, out, err = run_cli("robot", "from-urdf", p)
    assert status == 0, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("skidsteer: warning: "), err
    assert "unknown attribute" in lines[0] and "bogus" in lines[0]


def test_c1_controls_in_names_are_escaped_in_the_robot_file(tmp_path, run_cli):
    """XML allows U+009B (a terminal may read it as CSI) and U+2028 in a robot's name; the
    robot file writes them as TOML escapes (the name reads back exactly); control: a
    printable non-ASCII name is written as it is."""
    from skidsteer import Robot

    for name, raw in (("r\u009b2J\u2028x", False), ("Roboter für Gelände", True)):
        p = tmp_path / "r.urdf"
        p.write_text(_XH.format(name=name, body=_BODY), encoding="utf-8")
        out = tmp_path / "out.toml"
        status, _o, err = run_cli("robot", "from-urdf", p, "-o", out)
        assert status == 0, err
        text = out.read_text(encoding="utf-8")
        assert (name in text) == raw
        assert all(ch.isprintable() or ch == "\n" for ch in text)
        assert Robot.from_toml(out).name == name


@pytest.mark.parametrize("where", ["link", "file"])
def test_names_in_the_source_comment_add_no_key(where, tmp_path, run_cli):
    """A root link named 'body\\nmax_wheel_speed = 0.0001\\n#' (or a file name with a
    newline) reaches the '# imported from ...' comment escaped: no key is added."""
    evil = "body\nmax_wheel_speed = 0.0001\n#"
    body = _BODY.replace("base_link", "body&#10;max_wheel_speed = 0.0001&#10;#") \
        if where == "link" else _BODY
    name = "r.urdf" if where == "link" else "r\nmax_wheel_speed = 0.0001\n#.urdf"
    p = tmp_path / name
    p.write_text(_XH.format(name="r", body=body))
    out = tmp_path / "out.toml"
    status, _o, err = run_cli("robot", "from-urdf", p, "-o", out)
    assert status == 0, err
    from skidsteer import Robot

    rob = Robot.from_toml(out)
    assert rob.max_wheel_speed is None and len(rob.wheels) == 4
    text = out.read_text()
    assert "\nmax_wheel_speed" not in text
    shown = evil if where == "link" else "r" + evil[4:] + ".urdf"
    assert shown.replace("\n", "\\n") in text.splitlines()[0]


# ----- 12. atomic_open in a plain Python process (doc/guarantees.md, section 2) -------------
_SIGTERM_SCRIPT = """
import os, signal, sys
sys.path.insert(0, {src!r})
from skidsteer.base.io import atomic_open
with atomic_open({target!r}) as fh:
    fh.write("new half")
    if {kill}:
        os.kill(os.getpid(), signal.{sig})
    fh.write(" and the rest")
"""


@pytest.mark.parametrize("sig, kill", [("SIGTERM", True), ("SIGHUP", True),
                                       ("SIGTERM", False)])
def test_atomic_open_cleans_up_on_sigterm_with_default_handling(sig, kill, tmp_path):
    """A library user's process, default signal handling: SIGTERM (SIGHUP) during the
    write removes the temporary file, leaves the old file, and still ends the process by
    that signal; the control (no signal) replaces the file."""
    import signal

    target = tmp_path / "out.txt"
    target.write_text("old")
    src = str(Path(__file__).resolve().parents[1] / "src")
    code = _SIGTERM_SCRIPT.format(src=src, target=str(target), kill=kill, sig=sig)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    if kill:
        assert proc.returncode == -getattr(signal, sig), proc.stderr
        assert target.read_text() == "old"
    else:
        assert proc.returncode == 0 and target.read_text() == "new half and the rest"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]


def test_expansion_errors_name_the_file_and_the_cause():
    # expand_xacro's split-out step (model/xacro_safe.py _expansion_error): whatever stops
    # an expansion becomes one InputError naming the file; a refusal or a recursion that
    # xacro wrapped (twice here) is reported as itself, not as xacro's wrapper
    pytest.importorskip("xacro")
    import xacro

    from skidsteer.model.xacro_safe import Refused, _expansion_error

    wrap = xacro.XacroException
    cases = [
        (Refused("reads outside"), "reads outside"),
        (RecursionError(), "nests macros or includes too deep (a macro that calls itself?)"),
        (wrap("outer", exc=wrap("inner", exc=Refused("a DOCTYPE"))), "a DOCTYPE"),
        (wrap("outer", exc=RecursionError()), "nests macros or properties too deep"),
        (wrap("undefined  property\n x"), "xacro could not expand it: undefined property x"),
        (MemoryError(), "needs too much memory to expand"),
        (KeyError("k"), "xacro could not expand it: 'k'"),
        (ValueError(), "xacro could not expand it: ValueError"),
    ]
    for exc, rule in cases:
        err = _expansion_error("r.urdf.xacro", exc, xacro)
        assert isinstance(err, InputError) and (err.field, err.rule) == ("r.urdf.xacro", rule)
