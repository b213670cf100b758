"""Reading and writing Mien's ``.npz`` files (pairs archives, models) with one-line errors.

An ``.npz`` is a zip of ``.npy`` arrays.  ``open_npz`` reads an array only when it is asked
for, and only after its size is known from the zip directory (what the member inflates to)
and from the ``.npy`` header (shape and type): a 3 MB file whose member would inflate to
3 GB is refused without inflating a byte of it, and an array nobody asks for is never read.
Pickled objects are never loaded.
"""

from __future__ import annotations

import contextlib
import math
import zipfile
from pathlib import Path

import numpy as np

from app.atomic import atomic_path
from app.limits import MAX_NPZ_INFLATION, MAX_NPZ_MEMBER_BYTES, MAX_NPZ_MEMBERS, NPZ_INFLATION_FLOOR

_PIECE = 1 << 22          # bytes inflated per read
_HEADER_READERS = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}


def save_npz(path: str | Path, arrays: dict) -> None:
    """Write ``arrays`` compressed, atomically (nothing half-written under the final name)."""
    with atomic_path(path, suffix=".npz") as tmp:
        np.savez_compressed(tmp, **arrays)


class NpzMembers:
    """The arrays of an open ``.npz``, read on demand (``name in members``, ``members[name]``).

    Every read checks the member's size first; a failure is a ``ValueError`` naming the
    member (``open_npz`` adds the file's name).
    """

    def __init__(self, archive: zipfile.ZipFile, file_bytes: int):
        self._archive = archive
        self._file_bytes = file_bytes
        self._infos = {info.filename[:-4]: info for info in archive.infolist() if info.filename.endswith(".npy")}
        self.files = list(self._infos)

    def __contains__(self, name) -> bool:
        return name in self._infos

    def __iter__(self):
        return iter(self.files)

    def keys(self):
        return list(self.files)

    def __getitem__(self, name: str) -> np.ndarray:
        info = self._infos.get(name)
        if info is None:
            raise KeyError(name)
        self._check_inflated_size(name, info)
        with self._archive.open(info) as member:
            shape, fortran, dtype = _read_header(member, name)
            count = math.prod(shape)
            nbytes = count * dtype.itemsize
            if member.tell() + nbytes != info.file_size:
                raise ValueError(f"array {name!r} is damaged (its header says {nbytes} bytes, the archive "
                                 f"holds {info.file_size - member.tell()})")
            flat = np.empty(count, dtype)
            if nbytes and _read_into(member, flat.view(np.uint8)) != nbytes:
                raise ValueError(f"array {name!r} is cut short")
        return flat.reshape(shape[::-1]).transpose() if fortran else flat.reshape(shape)

    def _check_inflated_size(self, name: str, info: zipfile.ZipInfo) -> None:
        """The zip directory's word on the member's size bounds what inflating it may produce
        (``zipfile`` stops there), so it is checked before any byte is inflated."""
        inflated, packed = info.file_size, info.compress_size
        if packed > self._file_bytes:
            raise ValueError(f"array {name!r} claims {packed} compressed bytes, more than the whole file")
        if inflated > MAX_NPZ_MEMBER_BYTES:
            raise ValueError(f"array {name!r} would take {inflated / 2 ** 20:.0f} MB; Mien reads arrays of at "
                             f"most {MAX_NPZ_MEMBER_BYTES / 2 ** 20:.0f} MB")
        if inflated > NPZ_INFLATION_FLOOR and inflated > MAX_NPZ_INFLATION * max(packed, 1):
            raise ValueError(f"array {name!r} would inflate {inflated // max(packed, 1)} times (from "
                             f"{packed} to {inflated} bytes): not an array Mien wrote")


def _read_header(member, name: str):
    """(shape, Fortran order, dtype) from an ``.npy`` header; objects (pickles) refused."""
    try:
        version = np.lib.format.read_magic(member)
        reader = _HEADER_READERS.get(version)
        if reader is None:
            raise ValueError(f"format {version}")
        shape, fortran, dtype = reader(member)
    except ValueError:
        raise ValueError(f"array {name!r} has no .npy header Mien reads") from None
    if any(side < 0 for side in shape):
        raise ValueError(f"array {name!r} has a negative size in its header")
    if dtype.hasobject:
        raise ValueError(f"array {name!r} holds Python objects, which Mien never loads")
    return shape, fortran, dtype


def _read_into(member, buffer: np.ndarray) -> int:
    """Fill ``buffer`` (bytes) from ``member`` a piece at a time (one read of it all would
    hold the data twice); how many bytes it got."""
    view, done = memoryview(buffer), 0
    while done < len(view):
        piece = member.read(min(_PIECE, len(view) - done))
        if not piece:
            break
        view[done:done + len(piece)] = piece
        done += len(piece)
    return done


@contextlib.contextmanager
def open_npz(path: str | Path, what: str, required=()):
    """Open an ``.npz`` of kind ``what`` as ``NpzMembers``; every failure is a ``ValueError``
    naming the file.  ``required`` names must be present."""
    from app.images import require_regular_file

    path = Path(path)
    article = "an" if what[:1] in "aeiou" else "a"
    require_regular_file(path, f"{article} {what}")
    if not zipfile.is_zipfile(path):
        raise ValueError(f"{path}: not {article} {what} (.npz)")
    try:
        with zipfile.ZipFile(path) as archive:
            if len(archive.infolist()) > MAX_NPZ_MEMBERS:
                raise ValueError(f"not {article} {what} (over {MAX_NPZ_MEMBERS} arrays)")
            data = NpzMembers(archive, path.stat().st_size)
            missing = [k for k in required if k not in data]
            if missing:
                raise ValueError(f"not {article} {what} (missing {', '.join(missing)})")
            yield data
    except (OSError, EOFError, KeyError, zipfile.BadZipFile, TypeError, OverflowError, RecursionError,
            NotImplementedError, RuntimeError) as exc:         # zipfile: an unknown compression, a password
        raise ValueError(f"{path}: cannot read {what} ({exc})") from None
    except ValueError as exc:
        message = str(exc)
        raise ValueError(message if message.startswith(str(path)) else f"{path}: {message}") from None


def format_version(value, path, what: str) -> int:
    """A file's format version as an int (one line naming the file if it is not one)."""
    try:
        version = np.asarray(value)
        if version.shape != () or version.dtype.kind not in "iu":
            raise TypeError
        return int(version)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{path}: not {what} (its format_version is not a whole number)") from None
