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
           "check_writable"]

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


@contextlib.contextmanager
def atomic_open(path: str | Path, mode: str = "w", **kwargs: Any) -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; on success rename it over ``path``.

    On any exception (including KeyboardInterrupt and the CLI's SIGTERM and SIGHUP) the
    temporary file is removed and ``path`` is left as it was. What ``path`` may be is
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
