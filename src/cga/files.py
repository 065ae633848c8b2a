"""Files: a user's text file read safely, and results written safely.

:func:`read_text_file` reads what a user passes in (a program, settings, a layout,
a task) as UTF-8, refusing huge and binary files with one line naming the file.
Results are written with a temporary file in the same folder, fsync, ``os.replace``,
then fsync of the folder.

A reader never sees a half-written file, and a crash (even ``kill -9`` or a power
cut) leaves the previous version, or nothing, in place, never a torn one.  Files get
the mode a plain ``open`` would give them (0666 less the umask), as other tools' do,
though the temporary file is made private (0600) until it is complete.  A crash
between the write and the replace can leave a temporary file ``.NAME.*.tmp``;
:func:`remove_stray_temporaries` clears them when a run resumes.
"""

from __future__ import annotations

import errno
import json
import os
import signal
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

from cga.errors import InputError

__all__ = ["atomic_write_text", "atomic_write_bytes", "atomic_write_with", "append_line", "remove_stray_temporaries",
           "fsync_folder", "read_record", "read_text_file", "MAX_FILE_BYTES"]


#: A user's files (programs, settings, layouts, tasks) are small; anything larger is refused before it is parsed.
MAX_FILE_BYTES = 1 << 20


def read_text_file(path: str | Path, limit: int = MAX_FILE_BYTES) -> str:
    """Read a user's text file as UTF-8 (a BOM is allowed), refusing huge or binary files."""
    p = Path(path)
    try:
        with p.open("rb") as fh:
            raw = fh.read(limit + 1)
    except IsADirectoryError:
        raise InputError(str(path) or "''", "", "is a folder, not a file") from None
    except OSError as exc:
        raise InputError(str(path), "", exc.strerror or "cannot be read") from None
    if len(raw) > limit:
        raise InputError(str(path), "", f"larger than {limit} bytes; not a file of this kind")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise InputError(str(path), f"line {line}", "not UTF-8 text") from None
    if "\x00" in text:
        line = text[: text.index("\x00")].count("\n") + 1
        raise InputError(str(path), f"line {line}", "contains a NUL byte; not a text file")
    return text


def fsync_folder(folder: Path) -> None:
    """Make a rename in ``folder`` durable."""
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def remove_stray_temporaries(folder: str | Path) -> int:
    """Delete the temporary files an interrupted atomic write left in ``folder``; how many."""
    n = 0
    for p in Path(folder).glob(".*.tmp"):
        p.unlink(missing_ok=True)
        n += 1
    return n


def _file_mode() -> int:
    """0666 less the process's umask: the mode of a new file.

    Linux reports the umask in ``/proc/self/status``; elsewhere it is read by setting
    it and setting it back (which a thread creating a file at that instant would see).
    """
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return 0o666 & ~int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


#: Fault injection for the tests: a whole number k; the process stops itself (SIGSTOP)
#: inside its k-th atomic write, between writing the temporary file and renaming it,
#: so that the test's kill lands there for certain, without a window to wait for.
FAULT_STOP_IN_WRITE = "CGA_FAULT_STOP_IN_WRITE"

#: The atomic writes this process has made (what :data:`FAULT_STOP_IN_WRITE` counts).
_writes = 0


def _fault_stop() -> None:
    """Stop this process here if :data:`FAULT_STOP_IN_WRITE` names this write."""
    global _writes
    _writes += 1
    stop = os.environ.get(FAULT_STOP_IN_WRITE)
    if stop and _writes == int(stop):
        os.kill(os.getpid(), signal.SIGSTOP)


def atomic_write_with(path: str | Path, write: Callable[[IO[bytes]], object]) -> None:
    """Create ``path`` atomically from what ``write`` puts into a binary file object.

    Raises:
        OSError: naming ``path`` (a full disk, a read-only folder, ...); the old
            file, if any, is intact and no temporary file is left.
    """
    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, str(target.parent)) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fchmod(fh.fileno(), _file_mode())
            os.fsync(fh.fileno())
        _fault_stop()
        os.replace(tmp, target)
        fsync_folder(target.parent)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError) and exc.filename in (None, "", tmp):  # name the target, not the temporary
            raise OSError(exc.errno, exc.strerror, str(target)) from None
        raise


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    atomic_write_with(path, lambda fh: fh.write(data))


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    atomic_write_bytes(path, text.encode("utf-8"))


def append_line(path: str | Path, text: str) -> None:
    """Append whole lines ``text`` to ``path`` in one ``write`` (``O_APPEND``).

    A kill cannot split one write to a local file, so a reader (``tail -f``) or a
    kill sees whole lines only.  For logs that are also rewritten atomically when a
    run resumes or finishes (a power cut may still tear the last line).

    Raises:
        OSError: naming ``path``, when the line could not be written whole.
    """
    target = Path(path)
    data = text.encode("utf-8")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(target, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)  # less the umask
        try:
            written = os.write(fd, data)
        finally:
            os.close(fd)
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, str(target)) from None
    if written != len(data):
        raise OSError(errno.ENOSPC, "the line was not written whole", str(target))


def read_record(path: Path, fmt: str, version: int, what: str) -> dict[str, Any]:
    """A JSON record cga wrote (``{"format": fmt, "version": version, ...}``), read back.

    Raises:
        InputError: naming ``path`` and the key, for a file that is not such a
            record or is of another version.
    """
    where = str(path)
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        raise InputError(where, "", f"not a readable {what} ({str(exc)[:60]})") from None
    if not isinstance(data, dict) or data.get("format") != fmt:
        raise InputError(where, "key 'format'", f"not a cga {what}")
    if data.get("version") != version:
        raise InputError(where, "key 'version'", f"{what} format version {data.get('version')!r} "
                                                 f"is not supported (expected {version})")
    return data


#: Exit status of a command whose standard output was closed by its reader (128 + SIGPIPE).
CLOSED_STDOUT = 141


def stdout_closed() -> int:
    """After a ``BrokenPipeError``: the reader of standard output quit (``cga decode P |
    head``).  Points standard output at the null device, so that the interpreter's last
    flush says nothing more, and returns :data:`CLOSED_STDOUT`."""
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return CLOSED_STDOUT
