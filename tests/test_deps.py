"""Optional packages (skidsteer.base.deps): a missing one is one line naming the extra that
installs it, exit status 2 on the command line; pyproject's extras hold each of them."""

import sys
from pathlib import Path

try:
    import tomllib
except ImportError:           # Python 3.10
    import tomli as tomllib

import pytest

from skidsteer.base.deps import EXTRAS, MissingDependency, require
from skidsteer.base.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).parent / "data" / "urdf"


def test_missing_package_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "xacro", None)          # import xacro -> ImportError
    with pytest.raises(MissingDependency) as e:
        require("xacro", "to expand husky.urdf.xacro")
    assert isinstance(e.value, InputError)
    assert (e.value.package, e.value.extra) == ("xacro", "urdf")
    assert str(e.value) == ("xacro: is needed to expand husky.urdf.xacro and is not "
                            "installed; pip install 'skidsteer[urdf]'")


def test_submodule_of_a_missing_package(monkeypatch):
    monkeypatch.setitem(sys.modules, "rosbags", None)
    # an earlier test of this worker may have imported the submodule itself: hide it too
    monkeypatch.setitem(sys.modules, "rosbags.highlevel", None)
    with pytest.raises(MissingDependency, match=r"pip install 'skidsteer\[ros\]'"):
        require("rosbags.highlevel", "to read ROS bags")


def test_an_unknown_module_is_not_dressed_up():
    with pytest.raises(ImportError):
        require("no_such_module_anywhere", "for a test")


def test_cli_prints_one_line_and_exits_2(monkeypatch, run_cli, tmp_path):
    monkeypatch.setitem(sys.modules, "xacro", None)
    status, out, err = run_cli("robot", "from-urdf", DATA / "husky.urdf.xacro",
                               "-o", tmp_path / "r.toml")
    assert status == 2 and out == ""
    assert err.strip().splitlines() == [
        "skidsteer: error: xacro: is needed to expand husky.urdf.xacro and is not "
        "installed; pip install 'skidsteer[urdf]'"]


def test_every_optional_package_is_in_its_extra():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    core = " ".join(project["dependencies"])
    extras = project["optional-dependencies"]
    for dist, extra in EXTRAS.values():
        assert any(r.startswith(dist) for r in extras[extra]), (dist, extra)
        assert dist not in core, f"{dist} is optional (extra [{extra}]), not a core dependency"
