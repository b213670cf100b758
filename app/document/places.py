"""Where the editor suggests saving: beside the user's photo, never inside the installation.

The bundled sample lives in Mien's own ``assets/``; a session or an export saved beside it
would land inside the installation (read-only for most users, lost on upgrade, and in a
developer's checkout).  For such a photo -- or one in a folder the user cannot write -- the
suggestion is a user folder: the current directory when it is writable and not inside the
installation, else the platform's pictures folder, else documents, else home.
"""

from __future__ import annotations

import os
import re
from pathlib import Path


def installation_folders() -> tuple[Path, ...]:
    """Mien's own folders: the package's root and the shipped assets."""
    from app.paths import PROJECT_ROOT, assets_dir

    return (PROJECT_ROOT, assets_dir())


def in_installation(path: str | os.PathLike) -> bool:
    from app.paths import is_inside

    return any(is_inside(path, folder) for folder in installation_folders())


def _writable_folder(path: Path) -> bool:
    return path.is_dir() and os.access(path, os.W_OK | os.X_OK)


def _xdg_folder(name: str, home: Path) -> Path | None:
    """``XDG_<NAME>_DIR`` from ``~/.config/user-dirs.dirs`` (the desktop's localised folder names)."""
    config = Path(os.environ.get("XDG_CONFIG_HOME") or home / ".config") / "user-dirs.dirs"
    try:
        text = config.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    match = re.search(rf'^XDG_{name}_DIR="([^"]*)"', text, re.MULTILINE)
    if not match:
        return None
    return Path(match.group(1).replace("$HOME", str(home)))


def user_folder(cwd: Path | None = None, home: Path | None = None) -> Path:
    """The folder for files made from the bundled sample (see the module's docstring)."""
    cwd = Path.cwd() if cwd is None else Path(cwd)
    home = Path.home() if home is None else Path(home)
    if _writable_folder(cwd) and not in_installation(cwd):
        return cwd
    for name, fallback in (("PICTURES", "Pictures"), ("DOCUMENTS", "Documents")):
        for candidate in (_xdg_folder(name, home), home / fallback):
            if candidate is not None and _writable_folder(candidate) and not in_installation(candidate):
                return candidate
    return home


def output_folder(photo_path: str | os.PathLike | None) -> Path:
    """Where to suggest saving work on ``photo_path``: beside it, unless that is inside the
    installation or not writable (then ``user_folder()``)."""
    if photo_path is not None:
        folder = Path(photo_path).resolve().parent
        if _writable_folder(folder) and not in_installation(folder):
            return folder
    return user_folder()


def suggested_session_path(photo_path: str | os.PathLike | None) -> Path:
    stem = Path(photo_path).stem if photo_path else "untitled"
    return output_folder(photo_path) / f"{stem}.mien.json"


def suggested_export_path(photo_path: str | os.PathLike | None, extension: str = ".gif") -> Path:
    stem = Path(photo_path).stem if photo_path else "untitled"
    return output_folder(photo_path) / f"{stem}_expression{extension}"


def typed_path(text: str, folder: str | os.PathLike) -> Path:
    """A path typed into a file chooser: absolute and ``~`` paths as they are, others in ``folder``."""
    text = str(text).strip()
    path = Path(os.path.expanduser(text))
    return path if path.is_absolute() else Path(folder) / path


def next_free_name(path: str | os.PathLike) -> str:
    """``path`` if nothing is there, else the first free ``name-2``, ``name-3`` … beside it
    (``anim.gif`` -> ``anim-2.gif``, ``frames/`` -> ``frames-2/``, ``anim-2.gif`` -> ``anim-3.gif``):
    an export proposes a new name instead of silently reusing the last one."""
    text = str(path)
    folder_like = text.endswith(("/", os.sep))
    target = Path(text.rstrip("/\\") or ".")
    if not os.path.lexists(target):
        return text
    suffix = "" if folder_like else target.suffix
    stem = target.name[:len(target.name) - len(suffix)] if suffix else target.name
    match = re.fullmatch(r"(.*)-(\d{1,6})", stem)
    base, n = (match.group(1), int(match.group(2))) if match else (stem, 1)
    for k in range(n + 1, n + 10_000):
        candidate = target.with_name(f"{base}-{k}{suffix}")
        if not os.path.lexists(candidate):
            return str(candidate) + (os.sep if folder_like else "")
    return text
