"""Test configuration: import the package from this checkout's src/ folder."""

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
if str(SRC) not in sys.path:
    sys.path.insert(0, str(SRC))
os.environ["PYTHONPATH"] = str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", "")
os.environ.setdefault("MPLBACKEND", "Agg")

import pytest  # noqa: E402


@pytest.fixture(scope="session")
def utar():
    from skidsteer import Robot

    return Robot.preset("utar")


@pytest.fixture
def run_cli(capsys):
    """Run ``skidsteer ARGS`` in this process; return (status, stdout, stderr)."""
    from skidsteer.cli import main

    def run(*args):
        status = main([str(a) for a in args])
        out = capsys.readouterr()
        return status, out.out, out.err

    return run
