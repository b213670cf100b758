"""Where the shipped assets and the optional shared evaluation data live."""

from __future__ import annotations

import os
from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parent.parent


def assets_dir() -> Path:
    """The folder of shipped models and samples (``MIEN_ASSETS`` overrides it)."""
    override = os.environ.get("MIEN_ASSETS")
    return Path(override) if override else PROJECT_ROOT / "assets"


def sample_photo() -> Path:
    """The bundled frontal neutral face photo."""
    return assets_dir() / "samples" / "hopper.png"


def shared_data_dir() -> Path:
    """``../shared/data`` next to the project (internal evaluation data; may be absent)."""
    override = os.environ.get("MIEN_SHARED_DATA")
    return Path(override) if override else PROJECT_ROOT.parent / "shared" / "data"


def is_inside(path: str | os.PathLike, folder: str | os.PathLike) -> bool:
    """``path`` lies in ``folder`` or below it (both resolved; False when either cannot be)."""
    try:
        Path(path).resolve().relative_to(Path(folder).resolve())
        return True
    except (ValueError, OSError):
        return False
