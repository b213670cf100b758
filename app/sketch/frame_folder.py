"""Frame folders: what a folder holds, whether frames may go into it, and writing them.

An export of PNG or SVG frames goes into a folder.  It never destroys what it did not write:

* a new or empty folder, or one holding only frames of the same kind (an earlier export),
  is built under a temporary name and swapped in whole (``frame_0000.png`` …);
* a folder holding anything else -- frames of the other kind, or files of the user's -- is
  refused in one line, unless the caller says ``overwrite`` (the CLI's ``--overwrite``, the
  editor after asking): then the new frames are moved in one by one beside what is there,
  the earlier frames *of this kind* beyond the new count are removed (they belonged to the
  animation being replaced), and nothing else is touched.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from app.atomic import check_target, sweep_stale_temps, temp_name
from app.wording import counted

FRAME_NAME = "frame_{:04d}.{}"
FRAME_KINDS = ("png", "svg")
_FRAME_FILE = re.compile(r"frame_(\d{4,})\.(png|svg)$")


def frame_index(name: str, kind: str) -> int | None:
    """The number of a frame file of ``kind`` (``frame_0012.png`` -> 12), else None."""
    m = _FRAME_FILE.match(name)
    return int(m.group(1)) if m and m.group(2) == kind else None


@dataclass(frozen=True)
class FolderContents:
    """What a folder holds: its frame files by kind, and every other name in it."""

    frames: tuple[tuple[str, int], ...] = ()      # (kind, count) for each kind present
    others: tuple[str, ...] = ()

    @staticmethod
    def of(folder: str | os.PathLike) -> "FolderContents":
        folder = Path(folder)
        if not folder.is_dir():
            return FolderContents()
        counts: dict[str, int] = {}
        others = []
        for entry in sorted(os.listdir(folder)):
            m = _FRAME_FILE.match(entry)
            if m and (folder / entry).is_file():
                counts[m.group(2)] = counts.get(m.group(2), 0) + 1
            else:
                others.append(entry)
        return FolderContents(tuple(sorted(counts.items())), tuple(others))

    @property
    def empty(self) -> bool:
        return not self.frames and not self.others

    def only(self, kind: str) -> bool:
        """Nothing but frames of ``kind`` (or nothing at all)."""
        return not self.others and all(k == kind for k, _ in self.frames)

    def count(self, kind: str) -> int:
        return dict(self.frames).get(kind, 0)

    def describe(self) -> str:
        """"48 PNG frames and 2 other files (notes.txt, cover.jpg)"."""
        parts = [counted(n, f"{kind.upper()} frame") for kind, n in self.frames]
        if self.others:
            shown = ", ".join(self.others[:3]) + (", …" if len(self.others) > 3 else "")
            parts.append(f"{counted(len(self.others), 'other file')} ({shown})")
        return " and ".join(parts) if parts else "nothing"


def check_frame_folder(target: str | os.PathLike, kind: str, overwrite: bool = False) -> FolderContents:
    """What ``target`` holds, if ``kind`` frames may be written there; else one line (OSError)."""
    target = Path(target)
    if kind not in FRAME_KINDS:
        raise ValueError(f"unknown frame format {kind!r} (png or svg)")
    if target.exists() and not target.is_dir():
        raise OSError(f"cannot write frames to {target}: it exists and is not a folder")
    contents = FolderContents.of(target)
    if contents.only(kind) or overwrite:
        return contents
    raise OSError(f"cannot write {kind.upper()} frames to {target}: it holds {contents.describe()}; choose a "
                  f"new or empty folder, or --overwrite to put the {kind.upper()} frames beside them "
                  "(nothing else is deleted)")


def _split(target: str | os.PathLike) -> tuple[Path, Path]:
    """``(target without a trailing slash, the folder it goes in)``."""
    target = Path(str(target).rstrip("/\\") or ".")
    return target, (target.parent if str(target.parent) else Path("."))


@contextlib.contextmanager
def atomic_folder(target: str | os.PathLike, kind: str = "png", overwrite: bool = False):
    """Yield an empty temporary folder next to ``target``; on success its frames become ``target``'s.

    Swapped in whole when ``target`` held nothing but ``kind`` frames; merged frame by frame
    (``overwrite``) when it held anything else -- see the module's docstring.
    """
    target, parent = _split(target)
    check_target(target, folder_ok=True)
    contents = check_frame_folder(target, kind, overwrite)
    sweep_stale_temps(target)
    tmp = parent / temp_name(target)
    tmp.mkdir()
    try:
        yield tmp
        if not target.exists():
            os.replace(tmp, target)
        elif contents.only(kind):
            old = parent / temp_name(target.with_name(target.name + ".old"))
            old.mkdir()
            os.replace(target, old / "previous")
            os.replace(tmp, target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            _merge(tmp, target, kind)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _merge(tmp: Path, target: Path, kind: str) -> None:
    """Move the new ``kind`` frames into ``target``; drop its older ``kind`` frames past them."""
    new = sorted(os.listdir(tmp))
    for name in new:
        os.replace(tmp / name, target / name)
    keep = set(new)
    for name in os.listdir(target):
        if frame_index(name, kind) is not None and name not in keep:
            with contextlib.suppress(OSError):
                os.unlink(target / name)
    shutil.rmtree(tmp, ignore_errors=True)


def write_frame_folder(frames: Iterable, folder: str | os.PathLike, progress: Callable | None = None,
                       kind: str | None = None, overwrite: bool = False) -> int:
    """Frames as ``frame_0000.png`` (BGR/BGRA arrays) or ``frame_0000.svg`` (SVG texts); returns the count.

    ``kind`` ("png" or "svg") is what the frames are; by default the folder's name cannot
    say, so PNG unless the frames are texts -- callers that know pass it.
    """
    import itertools

    import cv2

    frames = iter(frames)
    first = next(frames, None)
    if first is None:
        raise ValueError("no frames to write")
    kind = kind or ("svg" if isinstance(first, str) else "png")
    count = 0
    with atomic_folder(folder, kind, overwrite) as tmp:
        for i, frame in enumerate(itertools.chain([first], frames)):
            if isinstance(frame, str) != (kind == "svg"):
                raise ValueError(f"frame {i} is not a {kind.upper()} frame")
            if kind == "svg":
                (tmp / FRAME_NAME.format(i, "svg")).write_text(frame, encoding="utf-8")
            elif not cv2.imwrite(str(tmp / FRAME_NAME.format(i, "png")), frame):
                raise OSError(f"could not encode frame {i} as PNG")
            count = i + 1
            if progress is not None:
                progress(count)
    return count
