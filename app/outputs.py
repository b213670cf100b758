"""Where Mien may write: an output goes only where a file (or a frame folder) may be.

Every writer renames its finished file over the target (``app.atomic``), and a rename
replaces whatever has that name: a character device (``--json /dev/full`` as root, as in a
container, replaced the system's device), a named pipe, a socket -- or the very file the
command reads (``mien sketch p.png -o p.png``).  ``check_target`` refuses each of these in
one line; the commands call it (through ``check_outputs``) with their inputs before any
work, and ``atomic_path`` calls it again, without the inputs, at the moment of writing.

The input itself is recognised by identity, not by name: two paths are the same file when
their device and inode numbers are (``os.stat`` follows symbolic links, and a hard link has
the inode of its file), so ``-o ./link-to-p.png`` is refused as surely as ``-o p.png``.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Iterable, Mapping

# What ``stat`` says a path is, for the one-line refusal (anything else but a regular file or a
# folder: a device or pipe of an unknown kind).
_NOT_A_FILE = ((stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
               (stat.S_ISFIFO, "a named pipe"), (stat.S_ISSOCK, "a socket"))


def _kind(mode: int) -> str | None:
    """What a path of this mode is when it is neither a regular file nor a folder, else None."""
    for test, name in _NOT_A_FILE:
        if test(mode):
            return name
    return None if stat.S_ISREG(mode) or stat.S_ISDIR(mode) else "not a regular file"


def _stat(path: Path) -> os.stat_result | None:
    """``os.stat`` (through symbolic links), or None when there is nothing (readable) there."""
    try:
        return os.stat(path)
    except (OSError, ValueError):
        return None


def _same_file(a: os.stat_result, b: os.stat_result) -> bool:
    return (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino)


def check_target(target: str | os.PathLike, folder_ok: bool = False, inputs: Iterable = ()) -> None:
    """One line (``OSError``) unless a file may be written at ``target``.

    Refused: its folder missing or not writable; a folder where a file goes (``folder_ok``:
    a frame folder may be one); a device, a named pipe or a socket; a read-only file; one of
    ``inputs`` (the same file by device and inode, through symbolic and hard links).  What a
    frame folder may hold is ``app.sketch.export.check_output_folder``'s to say.
    """
    target = Path(target)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        what = "is a file, not a folder" if folder.exists() else "does not exist"
        raise OSError(f"cannot write {target}: folder {folder} {what}")
    if not os.access(folder, os.W_OK):
        raise OSError(f"cannot write {target}: folder {folder} is not writable")
    found = _stat(target)
    if found is None:
        return                                          # a new name: nothing there to lose
    kind = _kind(found.st_mode)
    if kind is not None:
        raise OSError(f"cannot write {target}: it is {kind}, not a file (Mien writes only files: "
                      "choose a file name)")
    if stat.S_ISDIR(found.st_mode):
        if not folder_ok:
            raise OSError(f"cannot write {target}: it is a folder")
        return
    for given in inputs:
        if given is not None and (source := _stat(Path(given))) is not None and _same_file(found, source):
            same = "" if Path(given) == target else f" {given}"
            raise OSError(f"cannot write {target}: it is the input{same} (writing it would replace what is "
                          "read: choose another name)")
    if not os.access(target, os.W_OK) or not (found.st_mode & 0o222):
        # Not writable by us, or marked read-only for everyone (0444: root could write it, but
        # the owner said not to).
        raise OSError(f"{target} is read-only: not replaced (make it writable or choose another name)")


def check_outputs(outputs: Mapping[str, object] | Iterable, inputs: Iterable = ()) -> None:
    """``check_target`` for each output a command will write (None: not asked for), against
    every input, and no two outputs the same file; before any work.

    ``outputs`` maps an option's name (for the message) to its path, or is a list of paths.
    """
    named = outputs.items() if isinstance(outputs, Mapping) else ((None, path) for path in outputs)
    named = [(option, Path(path)) for option, path in named if path is not None and str(path) != ""]
    given = [Path(p) for p in inputs if p is not None and str(p) != ""]
    seen: dict = {}
    for option, path in named:
        check_target(path, inputs=given)
        key = _identity(path)
        if key in seen:
            first_option, first = seen[key]
            raise OSError(f"cannot write {path}{_as(option)}: {first}{_as(first_option)} is the same file "
                          "(two outputs would overwrite each other)")
        seen[key] = (option, path)


def _identity(path: Path):
    """What makes two output names one file: device and inode of an existing one, else the
    resolved path (case-folded: on a case-insensitive disk ``A.json`` is ``a.json``)."""
    found = _stat(path)
    if found is not None:
        return found.st_dev, found.st_ino
    try:
        return str(path.resolve()).casefold()
    except (OSError, RuntimeError):
        return str(path).casefold()


def _as(option: str | None) -> str:
    return f" ({option})" if option else ""
