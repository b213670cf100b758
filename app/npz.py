"""Reading and writing Mien's ``.npz`` files (pairs archives, models) with one-line errors."""

from __future__ import annotations

import contextlib
import zipfile
from pathlib import Path

import numpy as np

from app.atomic import atomic_path


def save_npz(path: str | Path, arrays: dict) -> None:
    """Write ``arrays`` compressed, atomically (nothing half-written under the final name)."""
    with atomic_path(path, suffix=".npz") as tmp:
        np.savez_compressed(tmp, **arrays)


@contextlib.contextmanager
def open_npz(path: str | Path, what: str, required=()):
    """Open an ``.npz`` of kind ``what``; every failure is a ``ValueError`` naming the file.

    ``required`` keys must be present; pickled objects are never loaded.
    """
    from app.images import require_regular_file

    path = Path(path)
    article = "an" if what[:1] in "aeiou" else "a"
    require_regular_file(path, f"{article} {what}")
    if not zipfile.is_zipfile(path):
        raise ValueError(f"{path}: not {article} {what} (.npz)")
    try:
        with np.load(path, allow_pickle=False) as data:
            missing = [k for k in required if k not in data]
            if missing:
                raise ValueError(f"not {article} {what} (missing {', '.join(missing)})")
            yield data
    except (OSError, EOFError, KeyError, zipfile.BadZipFile, TypeError, OverflowError, RecursionError) as exc:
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
