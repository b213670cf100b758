"""Atomic writes: a file appears under its final name complete, or not at all.

Every writer in Mien goes through ``atomic_path``: the data are written to a temporary
file in the same folder (``.NAME.mien-XXXXXXXX.SUFFIX``), flushed, checked, and renamed
over the target, so an error, a full disk or a kill never leaves a half-written file and
never destroys the previous version of the user's file.

* The file gets the mode a normal write would (0666 less the umask: 0644 usually), not
  the private 0600 of ``mkstemp``.
* A writer may pass ``verify(tmp)``: it runs before the rename and raises if the file is
  broken (an MP4 whose encoder failed at the end), so the old file stays.
* A read-only target, or a folder in the target's place, is refused in one line.
* Temporary files a killed process left next to the target, older than ``STALE_AFTER``
  seconds, are removed (only names of this pattern for this target).
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
import shutil
import stat
import time
from pathlib import Path
from typing import Callable

TEMP_MARK = "mien-"
STALE_AFTER = 3600.0        # seconds: a temporary file this old belongs to no running writer
_LEGACY_TEMP = re.compile(r"[a-z0-9_]{8}")      # names mkstemp gave in earlier versions


def temp_name(target: Path, suffix: str = "") -> str:
    return f".{target.stem if suffix else target.name}.{TEMP_MARK}{secrets.token_hex(4)}{suffix}"


def _is_temp_of(name: str, target: Path, suffix: str) -> bool:
    stem = target.stem if suffix else target.name
    prefix = f".{stem}."
    if not name.startswith(prefix) or not name.endswith(suffix):
        return False
    middle = name[len(prefix):len(name) - len(suffix)] if suffix else name[len(prefix):]
    middle = middle[len("old."):] if middle.startswith("old.") else middle
    return middle.startswith(TEMP_MARK) or bool(_LEGACY_TEMP.fullmatch(middle))


def sweep_stale_temps(target: Path, suffix: str = "", now: float | None = None) -> int:
    """Remove this target's leftover temporary files and folders older than ``STALE_AFTER``."""
    folder = target.parent if str(target.parent) else Path(".")
    now = time.time() if now is None else now
    removed = 0
    try:
        entries = list(folder.iterdir())
    except OSError:
        return 0
    for entry in entries:
        if not _is_temp_of(entry.name, target, suffix):
            continue
        try:
            info = entry.lstat()
            if now - info.st_mtime < STALE_AFTER:
                continue
            if stat.S_ISDIR(info.st_mode):
                shutil.rmtree(entry)
            else:
                entry.unlink()
            removed += 1
        except OSError:
            continue
    return removed


def check_target(target: Path, folder_ok: bool = False) -> None:
    """One line if ``target`` cannot be replaced: its folder missing or read-only, the target
    read-only, or a folder where a file goes."""
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise OSError(f"cannot write {target}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise OSError(f"cannot write {target}: folder {folder} is not writable")
    if target.is_dir() and not folder_ok:
        raise OSError(f"cannot write {target}: it is a folder")
    if target.exists() and not target.is_dir() and _read_only(target):
        raise OSError(f"{target} is read-only: not replaced (make it writable or choose another name)")


def _read_only(path: Path) -> bool:
    """Not writable by us, or marked read-only for everyone (0444: root could write it, but the
    owner said not to)."""
    return not os.access(path, os.W_OK) or not (path.stat().st_mode & 0o222)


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
