"""Nothing lost: output files are replaced atomically, and interrupted runs leave the old file.

The long run is a steady-state map by the paper's method (simulating each of 10201 points
from rest), which takes minutes; it is interrupted a few seconds in.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from skidsteer.base.errors import InputError
from skidsteer.base.io import atomic_open, atomic_write

OLD = "v1,v2,V_F,V_S,yaw_rate,converged,residual\nthe old file, which must survive\n"
LONG_MAP = ["map", "--method", "simulate", "--v1", "-0.5:0.5:0.01", "--v2", "-0.5:0.5:0.01",
            "--format", "csv"]


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def test_atomic_write_replaces_whole_file(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text(OLD)
    atomic_write(target, "new\n")
    assert target.read_text() == "new\n"
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("exc", [RuntimeError("disk on fire"), KeyboardInterrupt()])
def test_exception_mid_write_keeps_old_file(tmp_path, exc):
    target = tmp_path / "out.csv"
    target.write_text(OLD)
    with pytest.raises(type(exc)):
        with atomic_open(target) as fh:
            fh.write("half of a new fi")
            fh.flush()
            raise exc
    assert target.read_text() == OLD
    assert _leftovers(tmp_path) == []


def test_write_error_names_target_and_keeps_old_file(tmp_path):
    target = tmp_path / "out.csv"
    target.write_text(OLD)
    with pytest.raises(InputError, match="out.csv: cannot be written .*unchanged"):
        with atomic_open(target) as fh:
            fh.write("x")
            # what a full disk looks like to the writer: ENOSPC, no file name
            raise OSError(28, "No space left on device")
    assert target.read_text() == OLD
    assert _leftovers(tmp_path) == []


def test_kill_mid_write_keeps_old_file(tmp_path):
    """A SIGKILL in the middle of writing (no clean-up runs at all) leaves the old file."""
    target = tmp_path / "out.csv"
    target.write_text(OLD)
    script = textwrap.dedent(f"""
        import os, signal
        from skidsteer.base.io import atomic_open
        with atomic_open({str(target)!r}) as fh:
            fh.write("half of a new file")
            fh.flush()
            os.kill(os.getpid(), signal.SIGKILL)
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert target.read_text() == OLD
    # the killed writer could not remove its temporary file; it is hidden and named so
    left = _leftovers(tmp_path)
    assert len(left) == 1 and left[0].startswith(".out.csv.")


def _start_long_map(target: Path):
    env = dict(os.environ)
    return subprocess.Popen([sys.executable, "-m", "skidsteer", *LONG_MAP, "-o", str(target)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
                            cwd=str(target.parent))


def _handlers_installed(pid: int) -> bool | None:
    """True once skidsteer's handlers of SIGTERM and SIGHUP are installed in ``pid`` (its
    caught-signal mask, /proc/PID/status SigCgt); None where /proc cannot tell."""
    try:
        with open(f"/proc/{pid}/status") as fh:
            line = next(ln for ln in fh if ln.startswith("SigCgt:"))
    except (OSError, StopIteration):
        return None
    mask = int(line.split()[1], 16)
    return all(mask >> (sig - 1) & 1 for sig in (signal.SIGTERM, signal.SIGHUP))


def _wait_running(proc, seconds: float = 4.0, after: float = 1.5) -> None:
    """Wait until the command runs: its stop handlers installed (then ``after`` s more, into
    the long map), or ``seconds`` where /proc is not there to tell; it must not have
    ended meanwhile."""
    deadline = time.monotonic() + seconds
    ready_at = None
    while time.monotonic() < (deadline if ready_at is None else ready_at):
        assert proc.poll() is None, proc.communicate()
        if ready_at is None and _handlers_installed(proc.pid):
            ready_at = time.monotonic() + after
        time.sleep(0.05)
    assert proc.poll() is None, proc.communicate()


@pytest.mark.parametrize("sig,line", [
    (signal.SIGINT, "skidsteer: interrupted"),
    (signal.SIGTERM, "skidsteer: terminated (SIGTERM)"),
    (signal.SIGHUP, "skidsteer: hung up (SIGHUP)"),
])
def test_signal_during_long_map_keeps_old_file(tmp_path, sig, line):
    """SIGINT, SIGTERM and SIGHUP: temporary file removed, old file intact, one line,
    exit status 128 + the signal number."""
    target = tmp_path / "map.csv"
    target.write_text(OLD)
    proc = _start_long_map(target)
    _wait_running(proc)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    lines = err.decode().splitlines()
    assert proc.returncode == 128 + sig, err
    assert lines == [line], err
    assert target.read_text() == OLD
    assert _leftovers(tmp_path) == []


def test_sigkill_during_long_map_keeps_old_file(tmp_path):
    target = tmp_path / "map.csv"
    target.write_text(OLD)
    proc = _start_long_map(target)
    _wait_running(proc)
    proc.kill()
    proc.communicate(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    text = target.read_text()
    # either the old file, or the complete new one (header plus all 101 x 101 rows)
    assert text == OLD or (text.startswith("v1,v2,V_F") and text.count("\n") == 1 + 101 * 101)


def test_interrupted_map_then_complete_run_replaces_file(tmp_path, run_cli):
    """After an interrupted run, a complete one replaces the old file with the whole map."""
    target = tmp_path / "map.csv"
    target.write_text(OLD)
    status, _, err = run_cli("map", "--format", "csv", "-o", target)
    assert status == 0, err
    rows = target.read_text().splitlines()
    assert rows[0] == "v1,v2,V_F,V_S,yaw_rate,converged,residual,stable"
    assert len(rows) == 1 + 11 * 11           # the paper's 11 x 11 grid
    assert _leftovers(tmp_path) == []


def test_internal_error_is_one_line(monkeypatch, run_cli):
    """A bug (an unexpected exception) still prints one line, status 3, no traceback."""
    import skidsteer.model.robot

    def broken(spec):
        raise ZeroDivisionError("simulated bug")

    monkeypatch.setattr(skidsteer.model.robot.Robot, "load", classmethod(lambda cls, s: broken(s)))
    monkeypatch.delenv("SKIDSTEER_DEBUG", raising=False)
    status, _, err = run_cli("robot", "show", "utar")
    assert status == 3
    assert err.splitlines() == [err.strip()] and "ZeroDivisionError: simulated bug" in err
    assert "Traceback" not in err
