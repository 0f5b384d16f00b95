"""Help texts and messages a new user reads first (issue 25, item 7): every preset listed,
every subcommand named in its group's summary, whole column lists, one output-folder rule."""

import re

import pytest

from skidsteer.model.presets import preset_names


def test_preset_list_is_every_preset():
    from skidsteer.cli.core import PRESET_LIST

    assert sorted(PRESET_LIST.split(", ")) == preset_names()


@pytest.mark.parametrize("args", [("map", "--help"), ("export", "c", "--help"),
                                  ("export", "ros2-control", "--help"),
                                  ("calibrate", "--help"), ("report", "--help"), ("--help",)])
def test_help_lists_every_preset(run_cli, args):
    status, out, _ = run_cli(*args)
    assert status == 0
    text = " ".join(out.split())
    for name in preset_names():
        assert re.search(rf"\b{name}\b", text), (args, name)


def test_group_summaries_name_their_commands(run_cli):
    """A group's description names each of its commands (robot from-urdf, export c)."""
    _, out, _ = run_cli("robot", "--help")
    assert "URDF" in out.split("Options:")[0]
    _, out, _ = run_cli("export", "--help")
    assert "C99" in out.split("Options:")[0] and "export c" in out.split("Options:")[0]


def test_missing_column_message_lists_every_column(run_cli, tmp_path):
    cols = ["window", "calib_step", "wheel_left_rad_s", "wheel_right_rad_s", "v_left",
            "v_right", "v_y", "yaw_rate", "yaw_rate_imu", "cmd_left_rad_s", "cmd_right_rad_s",
            "v_y_pose", "yaw_rate_pose", "n_icp_updates", "used_in_fit"]
    f = tmp_path / "d.csv"      # the DRIVE steady columns without v_x and v_x_pose: no twist
    f.write_text(",".join(cols) + "\n" + ",".join(["1"] * len(cols)) + "\n")
    status, _, err = run_cli("calibrate", f, "--yaw-source", "pose")
    assert status == 2
    line = err.strip()
    assert "has no pose or body twist (v_x, v_y, yaw_rate" in line and "..." not in line
    assert f"it has {len(cols)}: " in line
    for c in cols:
        assert c in line


@pytest.mark.parametrize("args", [("map", "-o", "{d}/x.csv"),
                                  ("export", "c", "--robot", "utar", "-o", "{d}/c"),
                                  ("verify", "--out", "{d}/v"),
                                  ("report", "--out", "{d}/r")])
def test_one_rule_for_missing_parent_folders(run_cli, tmp_path, args):
    """Outputs are made in an existing folder; a missing parent is refused, never made
    (doc/develop.md)."""
    d = tmp_path / "missing" / "deeper"
    status, _, err = run_cli(*[a.format(d=d) for a in args])
    assert status == 2 and "does not exist" in err, err
    assert not (tmp_path / "missing").exists()
