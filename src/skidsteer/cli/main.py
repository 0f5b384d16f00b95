"""The ``skidsteer`` command. Each subcommand parses its options and calls one library
function; heavy modules (numpy, scipy, matplotlib) are imported inside the subcommands so
that ``skidsteer --help`` starts fast.

Errors in the input print one line, ``skidsteer: error: ...``, and exit with status 2;
that line is then the only one on stderr (warnings are shown, one line each, only when the
command ends without an error). Every string shown is made printable (no control
characters or line breaks from user input). SIGINT, SIGTERM and SIGHUP stop a run cleanly
(temporary files removed) with one line and status 128 + the signal number.
"""

from __future__ import annotations

import importlib
import sys

import click

__all__ = ["main", "cli"]

#: name -> "module:attribute" of the click command, loaded when it is run or listed.
COMMANDS = {
    "robot": "skidsteer.cli.robot:robot",
    "map": "skidsteer.cli.core:map_cmd",
    "simulate": "skidsteer.cli.core:simulate_cmd",
    "verify": "skidsteer.cli.core:verify_cmd",
    "equivalent": "skidsteer.cli.core:equivalent_cmd",
    "calibrate": "skidsteer.cli.calibrate:calibrate",
    "predict": "skidsteer.cli.predict:predict",
    "protocol": "skidsteer.cli.protocol:protocol",
    "export": "skidsteer.cli.export:export",
    "report": "skidsteer.cli.report:report_cmd",
    "track": "skidsteer.cli.track:track",
    "deadreckon": "skidsteer.cli.track:deadreckon",
}


class LazyGroup(click.Group):
    """A group whose commands live in other modules (which import only click at the top)."""

    def list_commands(self, ctx):
        return sorted(COMMANDS)

    def get_command(self, ctx, name):
        target = COMMANDS.get(name)
        if target is None:
            return None
        module, attr = target.split(":")
        return _guarded(getattr(importlib.import_module(module), attr))

    def resolve_command(self, ctx, args):
        name = args[0] if args else ""
        if name and not name.startswith("-") and name not in COMMANDS:
            from ..base.errors import suggest

            hint = suggest(name, COMMANDS)
            raise click.UsageError(f"no such command '{name}'" + (f"; {hint}" if hint else
                                   "; commands: " + ", ".join(sorted(COMMANDS))))
        return super().resolve_command(ctx, args)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="skidsteer", prog_name="skidsteer")
def cli():
    """Models of skid-steered wheeled robots: differential drive, dynamic model with
    Coulomb wheel-ground friction, and the quasi-kinematic steady-state map.

    SI units; frames as ROS REP 103 (x forward, y left, yaw counter-clockwise positive).
    ROBOT options take a preset name (utar, husky, jackal, warthog, pioneer3at, osr,
    bunker) or a path to a robot TOML file (see `skidsteer robot template`).
    """


#: Parameters of the commands that name outputs: files (``output``, ``plot``) and
#: folders (``out_dir``). Every other string parameter that names an existing path is an
#: input, and no output may be one of them (:func:`_check_paths`).
OUTPUT_PARAMS = ("output", "plot", "out_dir")
#: Signals that stop a run cleanly (temporary files removed, one line, 128 + signal).
_STOP_SIGNALS = {"SIGINT": "interrupted", "SIGTERM": "terminated", "SIGHUP": "hung up"}


def _guarded(cmd):
    """``cmd`` (and its subcommands) with :func:`_check_paths` run on the parsed
    parameters before the command's own code, which reads its inputs."""
    if isinstance(cmd, click.Group):
        for sub in cmd.commands.values():
            _guarded(sub)
    elif cmd.callback is not None and not getattr(cmd.callback, "_skidsteer_guard", False):
        inner = cmd.callback

        def run(*args, **params):
            _check_paths(params)
            return inner(*args, **params)

        run._skidsteer_guard = True
        run.__doc__, run.__name__ = inner.__doc__, inner.__name__
        cmd.callback = run
    return cmd


def _check_paths(params: dict) -> None:
    """Refuse (exit 2, before anything is read) an output that resolves to one of the
    command's inputs: the same real path or the same file by device and inode."""
    import os

    from ..base.io import check_not_input, same_file

    inputs = [v for k, v in params.items()
              if k not in OUTPUT_PARAMS and isinstance(v, str) and v and v != "-"]
    for key in OUTPUT_PARAMS:
        out = params.get(key)
        if not isinstance(out, str) or not out:
            continue
        if key == "out_dir":          # a folder: it may end in '/', it is never replaced
            for inp in inputs:
                if os.path.exists(inp) and os.path.exists(out) and same_file(out, inp):
                    from ..base.errors import InputError

                    raise InputError(out, f"is also an input of this command ('{inp}')")
        else:
            check_not_input(out, inputs)


def _one_line(message: object) -> str:
    from ..base.errors import printable

    return printable(" ".join(str(message).split()))


def _error(message: str) -> int:
    click.echo(f"skidsteer: error: {_one_line(message)}", err=True)
    return 2


#: Warnings of the running command, shown (one line each) when it ends without an error,
#: so that an error is always the only line on stderr. None outside :func:`main`.
_PENDING: list[str] | None = None


def warning(message: str) -> None:
    """Queue a one-line ``skidsteer: warning: ...`` (printed at once outside :func:`main`)."""
    line = f"skidsteer: warning: {_one_line(message)}"
    if _PENDING is None:
        click.echo(line, err=True)
    elif line not in _PENDING:
        _PENDING.append(line)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """Python warnings at the CLI boundary: numpy's floating-point warnings never reach
    the terminal (the solvers check their results and flag failed points); any other
    warning becomes one queued line."""
    text = str(message)
    if issubclass(category, RuntimeWarning) or "numpy" in str(filename):
        return
    warning(f"{text} ({category.__name__})")


class _Interrupted(BaseException):
    """A stop signal (SIGINT, SIGTERM, SIGHUP), raised instead of KeyboardInterrupt so that
    click does not print a blank line before our one-line message (atomic writes remove
    their temporary file on any BaseException)."""

    def __init__(self, signum: int = 2):
        super().__init__(signum)
        self.signum = signum


def _on_signal(signum, frame):
    import signal

    for name in _STOP_SIGNALS:      # the clean-up that follows is not interrupted again
        if hasattr(signal, name):
            signal.signal(getattr(signal, name), signal.SIG_IGN)
    raise _Interrupted(signum)


def main(argv=None) -> int:
    """Run the command line; return the exit status (0 ok, 1 numerical failure, 2 bad
    input, 3 internal error (a bug), 128 + n stopped by signal n: 130 SIGINT (Ctrl-C),
    143 SIGTERM, 129 SIGHUP)."""
    global _PENDING
    import signal
    import warnings

    previous = _install_signal_handlers()
    _PENDING = []
    ok = False
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always")
            warnings.showwarning = _show_warning
            rv = cli.main(args=argv, prog_name="skidsteer", standalone_mode=False)
        ok = True
    except click.exceptions.Exit as exc:
        ok = exc.exit_code == 0
        return exc.exit_code
    except BaseException as exc:  # noqa: BLE001 - each kind has its status; others re-raised
        return _exit_status(exc)
    finally:
        pending, _PENDING = _PENDING, None
        if ok:
            for line in pending or ():
                click.echo(line, err=True)
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return rv if isinstance(rv, int) else 0


def _install_signal_handlers() -> dict:
    """Stop signals turned into :class:`_Interrupted` (main thread only); returns the
    handlers they replaced, by signal, to restore."""
    import signal
    import threading

    previous = {}
    if threading.current_thread() is threading.main_thread():
        for name in _STOP_SIGNALS:
            if hasattr(signal, name):
                sig = getattr(signal, name)
                previous[sig] = signal.signal(sig, _on_signal)
    return previous


def _exit_status(exc: BaseException) -> int:
    """The exit status of a command that raised ``exc``, after its one line on standard
    error (see :func:`main`); what is not ours to handle (SystemExit, ...) is re-raised."""
    import signal

    from ..base.errors import SkidsteerError, SolverError

    if isinstance(exc, click.ClickException):
        return _error(exc.format_message())
    if isinstance(exc, _Interrupted):
        name = signal.Signals(exc.signum).name
        what = _STOP_SIGNALS.get(name, "stopped")
        click.echo("skidsteer: interrupted" if exc.signum == signal.SIGINT
                   else f"skidsteer: {what} ({name})", err=True)
        return 128 + exc.signum
    if isinstance(exc, (click.Abort, KeyboardInterrupt)):
        click.echo("skidsteer: interrupted", err=True)
        return 130
    if isinstance(exc, SolverError):   # a numerical failure, not bad input
        click.echo(f"skidsteer: solver failed: {_one_line(exc)}", err=True)
        return 1
    if isinstance(exc, SkidsteerError):
        return _error(str(exc))
    if isinstance(exc, OSError):
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        return _error(f"{where}{exc.strerror or exc}")
    if isinstance(exc, MemoryError):
        return _error("out of memory; use a smaller grid, batch or duration")
    if not isinstance(exc, Exception):
        raise exc
    import os

    if os.environ.get("SKIDSTEER_DEBUG"):       # a bug: one line, unless debugging
        raise exc
    text = _one_line(f"{type(exc).__name__}: {exc}")
    click.echo(f"skidsteer: internal error: {text} (a bug; please report it, run with "
               "SKIDSTEER_DEBUG=1 for the traceback)", err=True)
    return 3


def entry() -> None:  # console-script entry point
    sys.exit(main())


if __name__ == "__main__":  # pragma: no cover
    entry()
