"""File input and output: readers with clear errors, atomic writes.

Every file skidsteer writes goes through :func:`atomic_write`: the data is written to a
temporary file in the target's folder, flushed to disk, then renamed over the target, so an
interrupted run (Ctrl-C, a kill, a full disk) leaves either the old file or the complete new
one, never half of one. Only regular files are replaced (:func:`output_target`): a symlink
is followed and its target replaced; ``-``, ``/dev/stdout``, a character device or a FIFO
is written as a stream; anything else is refused. An output that is one of the command's
inputs is refused (:func:`check_not_input`).
"""

from __future__ import annotations

import contextlib
import os
import re
import stat
import sys
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import IO, Any

from .errors import InputError

__all__ = ["read_text", "read_json", "parse_json", "read_toml", "shipped_name",
           "output_target", "same_file", "check_not_input", "atomic_write", "atomic_open",
           "check_writable", "make_out_dir"]

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def read_text(path: str | Path, what: str = "file") -> str:
    """Read a UTF-8 text file; a missing, unreadable or binary file is an
    :class:`InputError` naming the path (``what`` names the kind of file expected)."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise InputError(str(p), "file not found") from None
    except IsADirectoryError:
        raise InputError(str(p), f"is a folder, not a {what}") from None
    except OSError as exc:
        raise InputError(str(p), f"cannot be read ({exc.strerror})") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(str(p), "is not UTF-8 text") from None


def read_json(path: str | Path, what: str = "JSON file") -> Any:
    """Read a JSON file with :func:`read_text` and :func:`parse_json`."""
    return parse_json(read_text(path, what), str(path))


#: Deepest nesting of arrays and objects accepted in a JSON file (skidsteer's own files
#: nest four deep); deeper is refused before Python's recursion limit is reached.
MAX_JSON_DEPTH = 64


def parse_json(text: str, where: str) -> Any:
    """Parse JSON text; malformed JSON, a key given twice in one object, or nesting deeper
    than :data:`MAX_JSON_DEPTH` is an :class:`InputError` naming ``where``."""
    import json

    depth = _json_depth(text)
    if depth > MAX_JSON_DEPTH:
        raise InputError(where, f"is nested too deeply ({depth} levels; at most "
                         f"{MAX_JSON_DEPTH})")

    def pairs(items: Iterable[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for key, value in items:
            if key in out:
                raise InputError(where, "has a key given twice in one object", key)
            out[key] = value
        return out

    try:
        return json.loads(text, object_pairs_hook=pairs)
    except json.JSONDecodeError as exc:
        raise InputError(where, f"is not a readable JSON file ({exc})") from None
    except RecursionError:    # pragma: no cover - the depth check comes first
        raise InputError(where, "is nested too deeply") from None


def _json_depth(text: str) -> int:
    """Largest nesting of ``[`` and ``{`` outside strings (a linear scan)."""
    import re

    # drop strings (with their escapes), then count brackets
    bare = re.sub(r'"(?:[^"\\]|\\.)*"', '""', text)
    depth = best = 0
    for m in re.finditer(r"[\[\]{}]", bare):
        if m.group() in "[{":
            depth += 1
            if depth > best:
                best = depth
        else:
            depth -= 1
    return best


def shipped_name(spec: object, names: Iterable[str], *, fold_case: bool = False) -> str | None:
    """The shipped name (a robot preset, a data set) that ``spec`` means, or None.

    An existing local path always wins over a shipped name: with a file or folder
    ``./husky`` present, ``husky`` means that file, not the preset. ``names`` is the
    collection of shipped names; ``fold_case`` compares them case-insensitively.
    """
    if not isinstance(spec, (str, os.PathLike)):
        return None
    text = os.fspath(spec)
    key = text.lower() if fold_case else text
    if key not in names:
        return None
    try:
        if os.path.lexists(text):
            return None
    except (OSError, ValueError):
        pass
    return key


def read_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file; a missing, unreadable or malformed file is an :class:`InputError`."""
    text = read_text(path)
    p = Path(path)
    try:
        data: dict[str, Any] = tomllib.loads(text)
        return data
    except tomllib.TOMLDecodeError as exc:
        raise InputError(str(p), f"is not valid TOML: {exc}") from None


#: Names of the process's own streams, written to through the open descriptor (so
#: ``-o /dev/stdout`` keeps a shell's redirection, ``>`` or ``>>``, as it is).
_FD_ALIAS = re.compile(r"(?:/dev/std(out|err)|/dev/fd/(\d+)|/proc/self/fd/(\d+))\Z")


def output_target(path: str | os.PathLike[str]) -> tuple[str, Any]:
    """What writing to ``path`` means: ``("file", real path)`` for a regular file (new or
    existing; a symlink is followed and its target is the file replaced), ``("fd", n)``
    for ``-`` (standard output) and ``/dev/stdout``, ``/dev/stderr``, ``/dev/fd/N``, or
    ``("stream", path)`` for a character device or a FIFO (written in place, never
    replaced). Anything else is refused with an :class:`InputError`: a path ending in
    ``/``, a folder, a block device, a socket. Nothing but a regular file is replaced.
    """
    text = os.fspath(path)
    if text == "-":
        return "fd", 1
    if not text:
        raise InputError("output", "is an empty path")
    if text.endswith("/") or (os.sep != "/" and text.endswith(os.sep)):
        raise InputError(text, "ends in '/': give a file name, not a folder")
    m = _FD_ALIAS.match(text)
    if m:
        return "fd", (1 if m.group(1) == "out" else 2) if m.group(1) else int(m.group(2)
                                                                                or m.group(3))
    try:
        st = os.stat(text)              # follows symlinks
    except (FileNotFoundError, NotADirectoryError):
        return "file", Path(os.path.realpath(text))   # new (or a dangling link's target)
    except OSError as exc:
        raise InputError(text, f"cannot be written ({exc.strerror})") from None
    if stat.S_ISREG(st.st_mode):
        return "file", Path(os.path.realpath(text))
    if stat.S_ISCHR(st.st_mode) or stat.S_ISFIFO(st.st_mode):
        return "stream", Path(text)
    if stat.S_ISDIR(st.st_mode):
        raise InputError(text, "is a folder; give a file name")
    raise InputError(text, "is not a regular file, a character device or a FIFO; it is "
                     "not replaced")


def check_writable(path: str | os.PathLike[str]) -> Path:
    """Check that ``path`` can be created or replaced (see :func:`output_target`); return
    it as a Path.

    Called before a long computation so that a bad output path fails at once.
    """
    kind, target = output_target(path)
    p = Path(path)
    if kind == "fd":
        return p
    if kind == "stream":
        if not os.access(target, os.W_OK):
            raise InputError(str(p), "cannot be written: permission denied")
        return p
    parent = target.parent
    if not parent.is_dir():
        shown = p.parent if str(p.parent) else Path(".")
        raise InputError(str(p), f"cannot be written: folder '{shown}' does not exist")
    if not os.access(parent, os.W_OK | os.X_OK) or (target.exists()
                                                     and not os.access(target, os.W_OK)):
        raise InputError(str(p), "cannot be written: permission denied")
    return p


def make_out_dir(out, what: str) -> Path:
    """Make the output folder ``out`` (a path) if missing, in an existing folder.

    The rule of every output (files and folders alike, doc/develop.md): it is created or
    replaced in an existing folder; a missing parent folder is an error, never created
    (a mistyped path fails at once instead of growing a tree)."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(str(out), f"is a file; give a folder for the {what}")
    parent = out.parent if str(out.parent) else Path(".")
    if not out.is_dir() and not parent.is_dir():
        raise InputError(str(out), f"cannot be written: folder '{parent}' does not exist")
    try:
        out.mkdir(exist_ok=True)
    except OSError as exc:
        raise InputError(str(out), f"cannot be created ({exc.strerror})") from None
    return out


def same_file(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> bool:
    """True if ``a`` and ``b`` are one file: the same real path (symlinks resolved) or the
    same device and inode (hard links)."""
    try:
        if os.path.realpath(a) == os.path.realpath(b):
            return True
        sa, sb = os.stat(a), os.stat(b)
    except (OSError, ValueError):
        return False
    return (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)


def check_not_input(output: str | os.PathLike[str], inputs: Iterable[object],
                    field: str = "output") -> None:
    """Refuse an output that is one of the ``inputs`` (existing paths; others are
    skipped) of the same command, before anything is read: writing it would destroy the
    input. Streams (``-``, devices, FIFOs) are not compared."""
    kind, target = output_target(output)
    if kind != "file":
        return
    for inp in inputs:
        if inp is None or not isinstance(inp, (str, os.PathLike)):
            continue
        try:
            exists = os.path.exists(inp)
        except (OSError, ValueError):
            continue
        if exists and same_file(target, inp):
            raise InputError(str(output), f"is also an input of this command ('{inp}'); "
                             "it would be overwritten. Give another output file")


class _Terminated(BaseException):
    """SIGTERM or SIGHUP during an atomic write in a process that had left them at their
    default action: raised so that the temporary file is removed, then the signal's
    default action (the process ends) is carried out."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


_DEFAULT_STOP = ("SIGTERM", "SIGHUP")


def _raise_terminated(signum, frame):
    raise _Terminated(signum)


@contextlib.contextmanager
def _clean_stop() -> Iterator[None]:
    """While writing: SIGTERM and SIGHUP that still have their default action (a plain
    Python process; the CLI installs its own handlers, which raise) raise
    :class:`_Terminated` instead of ending the process at once, so the ``finally`` of the
    write removes its temporary file; the signal is then re-sent with its default action
    restored, and the process ends as it would have. Only the main thread can set
    handlers: elsewhere nothing changes (and a SIGTERM there can leave the file)."""
    import signal
    import threading

    saved = {}
    if threading.current_thread() is threading.main_thread():
        for name in _DEFAULT_STOP:
            sig = getattr(signal, name, None)
            if sig is not None and signal.getsignal(sig) is signal.SIG_DFL:
                saved[sig] = signal.signal(sig, _raise_terminated)
    try:
        yield
    except _Terminated as exc:
        for sig, handler in saved.items():
            signal.signal(sig, handler)
        saved = {}
        os.kill(os.getpid(), exc.signum)      # the default action, now that we cleaned up
        raise                                  # (not reached where the signal ends us)
    finally:
        for sig, handler in saved.items():
            signal.signal(sig, handler)


@contextlib.contextmanager
def atomic_open(path: str | Path, mode: str = "w", **kwargs: Any) -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; on success rename it over ``path``.

    On any exception (including KeyboardInterrupt and the CLI's SIGTERM and SIGHUP) the
    temporary file is removed and ``path`` is left as it was. In a process that leaves
    SIGTERM and SIGHUP at their default action, they too remove it (main thread only;
    :func:`_clean_stop`) before the process ends. What ``path`` may be is
    :func:`output_target`'s: a regular file is replaced atomically (through a symlink,
    its target), ``-``, a character device or a FIFO is written as a stream.
    """
    if mode not in ("w", "wb"):
        raise InputError("mode", "must be 'w' or 'wb'", mode)
    p = check_writable(path)
    kind, target = output_target(path)
    if kind != "file":
        with _stream(kind, target, mode, kwargs) as fh:
            yield fh
        return
    with _clean_stop():
        yield from _write_replace(p, target, mode, kwargs)


def _write_replace(p, target, mode, kwargs):
    """The body of :func:`atomic_open` for a regular file (a generator: one yield)."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise InputError(str(p), f"cannot be written ({exc.strerror or exc})") from None
    try:
        if "b" not in mode:
            kwargs.setdefault("encoding", "utf-8")
            kwargs.setdefault("newline", "")
        with os.fdopen(fd, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        if target.exists():
            with contextlib.suppress(OSError):
                os.chmod(tmp, target.stat().st_mode & 0o7777)
        else:
            os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
    except OSError as exc:
        # a full disk, a quota, a vanished folder: name the target, not the temporary file
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if exc.filename not in (None, tmp, str(tmp)):
            raise
        raise InputError(str(p), f"cannot be written ({exc.strerror or exc}); the old "
                         "file, if any, is unchanged") from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


@contextlib.contextmanager
def _stream(kind: str, target: Any, mode: str, kwargs: dict[str, Any]) -> Iterator[IO[Any]]:
    """A stream output: a duplicate of descriptor ``target`` (kind ``fd``), or the device
    or FIFO opened for writing (kind ``stream``); flushed, closed, never renamed."""
    if "b" not in mode:
        kwargs.setdefault("encoding", "utf-8")
    if kind == "fd":
        if target in (1, 2):
            with contextlib.suppress(Exception):
                (sys.stdout if target == 1 else sys.stderr).flush()
        fh = os.fdopen(os.dup(target), mode, **kwargs)
    else:
        fh = open(target, mode, **kwargs)  # noqa: SIM115 - closed below
    try:
        yield fh
        fh.flush()
    except BrokenPipeError:
        raise InputError(str(target), "was closed by its reader") from None
    finally:
        with contextlib.suppress(OSError):
            fh.close()


def atomic_write(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` atomically; return the path."""
    with atomic_open(path, "wb" if isinstance(data, bytes) else "w") as fh:
        fh.write(data)
    return Path(path)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
