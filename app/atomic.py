"""Atomic writes: a file appears under its final name complete, or not at all.

Every writer in Mien goes through ``atomic_path``: the data are written to a temporary
file in the same folder (``.NAME.mien-HOST-PID-XXXXXXXX.SUFFIX``), flushed, checked, and
renamed over the target, so an error, a full disk or a kill never leaves a half-written file
and never destroys the previous version of the user's file.

* The file gets the mode a normal write would (0666 less the umask: 0644 usually), not
  the private 0600 of ``mkstemp``.
* A writer may pass ``verify(tmp)``: it runs before the rename and raises if the file is
  broken (an MP4 whose encoder failed at the end), so the old file stays.
* Only where a file may be (``app.outputs.check_target``): a read-only target, a folder, a
  device, a named pipe or a socket in the target's place is refused in one line.
* Temporary files a killed process left behind are removed by the next write to the same
  target, and by a batch into the same folder (``sweep_folder``): at once when the name says
  its writer ran on this machine (the same host and process namespace) and that process is
  gone, else once they are ``STALE_AFTER`` seconds old (a writer on another machine sharing
  the folder cannot be asked).  Only names of this pattern are touched.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import re
import secrets
import shutil
import stat
import time
from pathlib import Path
from typing import Callable

from app.outputs import check_target

TEMP_MARK = "mien-"
STALE_AFTER = 3600.0        # seconds: a temporary file this old belongs to no running writer
_LEGACY_TEMP = re.compile(r"[a-z0-9_]{8}")      # names mkstemp gave in earlier versions
# The part after ``.NAME.``: ``mien-`` + (this machine's tag, the writer's pid: since 2026-12) + 8 hex.
_TEMP_MIDDLE = re.compile(r"(?:old\.)?mien-(?:(?P<host>[0-9a-f]{6})-(?P<pid>\d{1,10})-)?[0-9a-f]{8}")
_ANY_TEMP = re.compile(r"\.(?P<base>.+?)\.(?P<middle>(?:old\.)?mien-(?:[0-9a-f]{6}-\d{1,10}-)?[0-9a-f]{8})"
                       r"(?:\.[^.]*)?")


@functools.lru_cache(maxsize=1)
def machine_tag() -> str:
    """Six hex digits naming this machine and process namespace: the host name, and on Linux
    the pid namespace (containers on one host may share a name but not their process ids)."""
    import socket                # here: 2.5 ms of every command's start-up, needed only by a write

    try:
        namespace = os.readlink("/proc/self/ns/pid")
    except OSError:
        namespace = ""
    return hashlib.sha1(f"{socket.gethostname()}/{namespace}".encode()).hexdigest()[:6]


def temp_name(target: Path, suffix: str = "") -> str:
    stem = target.stem if suffix else target.name
    return f".{stem}.{TEMP_MARK}{machine_tag()}-{os.getpid()}-{secrets.token_hex(4)}{suffix}"


def _is_temp_of(name: str, target: Path, suffix: str) -> bool:
    stem = target.stem if suffix else target.name
    prefix = f".{stem}."
    if not name.startswith(prefix) or not name.endswith(suffix):
        return False
    middle = name[len(prefix):len(name) - len(suffix)] if suffix else name[len(prefix):]
    middle = middle[len("old."):] if middle.startswith("old.") else middle
    return middle.startswith(TEMP_MARK) or bool(_LEGACY_TEMP.fullmatch(middle))


def _writer_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True                     # someone else's process, or cannot tell: assume it writes
    return True


def _abandoned(name: str, info: os.stat_result, now: float) -> bool:
    """Whether the temporary file ``name`` belongs to no writer any more: its writer's process on
    this machine is gone, or (any writer, anywhere) it is older than ``STALE_AFTER``."""
    found = _TEMP_MIDDLE.search(name)
    if found and found.group("pid") and found.group("host") == machine_tag():
        return not _writer_alive(int(found.group("pid")))
    return now - info.st_mtime >= STALE_AFTER


def _remove(entry: Path, now: float) -> int:
    try:
        info = entry.lstat()
        if not _abandoned(entry.name, info, now):
            return 0
        if stat.S_ISDIR(info.st_mode):
            shutil.rmtree(entry)
        else:
            entry.unlink()
        return 1
    except OSError:
        return 0


def _entries(folder: Path) -> list[Path]:
    try:
        return list(folder.iterdir())
    except OSError:
        return []


def sweep_stale_temps(target: Path, suffix: str = "", now: float | None = None) -> int:
    """Remove this target's abandoned temporary files and folders; returns how many."""
    folder = target.parent if str(target.parent) else Path(".")
    now = time.time() if now is None else now
    return sum(_remove(entry, now) for entry in _entries(folder) if _is_temp_of(entry.name, target, suffix))


def sweep_folder(folder: str | os.PathLike, now: float | None = None) -> int:
    """Remove every abandoned temporary file and folder of Mien's pattern in ``folder`` (a batch
    run skips outputs that exist, so their writes would never sweep them); returns how many."""
    now = time.time() if now is None else now
    return sum(_remove(entry, now) for entry in _entries(Path(folder)) if _ANY_TEMP.fullmatch(entry.name))


def _create_private(folder: Path, name: str) -> Path:
    """Create an empty file with the mode a normal write gets (the umask decides)."""
    path = folder / name
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    os.close(fd)
    return path


@contextlib.contextmanager
def atomic_path(target: str | os.PathLike, suffix: str | None = None, verify: Callable | None = None):
    """Yield a temporary path next to ``target``; rename it to ``target`` on success.

    ``suffix`` defaults to the target's own suffix, so writers that choose a format by
    extension (OpenCV, NumPy) see the right one.  ``verify(tmp)`` raises if the written file
    is not right; nothing is renamed then.
    """
    target = Path(target)
    suffix = suffix or target.suffix
    check_target(target)
    folder = target.parent if str(target.parent) else Path(".")
    sweep_stale_temps(target, suffix)
    tmp = _create_private(folder, temp_name(target, suffix))
    try:
        yield tmp
        if not tmp.exists() or tmp.stat().st_size == 0:
            raise OSError(f"writing {target} produced no data")
        if verify is not None:
            verify(tmp)
        check_target(target)                # again: a long export gives time to put a pipe there
        os.replace(tmp, target)
    except OSError as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if str(target) in str(exc):
            raise
        raise OSError(f"cannot write {target}: {exc.strerror or exc}") from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_text(target: str | os.PathLike, text: str) -> None:
    write_bytes(target, text.encode("utf-8"))


def write_bytes(target: str | os.PathLike, data: bytes) -> None:
    with atomic_path(target) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
