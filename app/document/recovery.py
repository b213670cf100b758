"""Autosave, crash recovery and the recent-files list, in the user's state folder.

While the editor runs it keeps ``recovery/<run>.mien.json`` up to date (atomically, a
couple of seconds after each change), where ``<run>`` is unique to this editor run (its
process id and random digits: in a container every start may get the same process id).  The
run holds an advisory lock on ``recovery/<run>.lock`` for as long as it lives; the operating
system drops it when the process ends, however it ends, so an autosave whose lock is free
belongs to an editor that is gone.  A clean exit with everything saved deletes the run's own
files and no other; a crash, a kill, or closing with unsaved changes leaves them, and the next
start offers the work back.  Declined recoveries are moved to ``recovery/declined/``, never
deleted: nothing the user made is lost.

The folder is ``$MIEN_STATE_DIR``, else ``$XDG_STATE_HOME/mien``, else
``~/.local/state/mien``.
"""

from __future__ import annotations

import contextlib
import json
import os
import secrets
import time
from dataclasses import dataclass
from pathlib import Path

from app.atomic import write_text

RECENT_MAX = 10
AUTOSAVE_DELAY = 2.0       # seconds after the last change


def state_dir() -> Path:
    override = os.environ.get("MIEN_STATE_DIR")
    if override:
        return Path(override)
    base = os.environ.get("XDG_STATE_HOME") or str(Path.home() / ".local" / "state")
    return Path(base) / "mien"


def recovery_dir() -> Path:
    return state_dir() / "recovery"


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


def _lock_path(recovery: Path) -> Path:
    return recovery.with_name(recovery.name.replace(".mien.json", ".lock"))


def _held_elsewhere(recovery: Path) -> bool:
    """Whether a running editor holds this autosave's lock.  Autosaves of earlier versions
    (``<pid>.mien.json``, no lock) fall back to asking whether that process exists."""
    lock = _lock_path(recovery)
    if not lock.exists():
        name = recovery.name.split(".")[0]
        return name.isdigit() and int(name) != os.getpid() and _pid_alive(int(name))
    try:
        import fcntl
    except ImportError:                                  # no advisory locks here: trust the process id
        name = recovery.name.split("-")[0]
        return name.isdigit() and _pid_alive(int(name))
    try:
        with open(lock, "a") as fh:
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                return True
            fcntl.flock(fh, fcntl.LOCK_UN)
            return False
    except OSError:
        return True


@dataclass(frozen=True)
class Recoverable:
    """An autosave left by an editor that did not finish cleanly."""

    path: Path
    saved_at: float           # seconds since the epoch
    session_path: str | None  # the session file it was editing, if it had one
    photo: str | None


def _meta_path(recovery: Path) -> Path:
    return recovery.with_name(recovery.name.replace(".mien.json", ".meta.json"))


def find_recoverable(own: Path | None = None) -> list[Recoverable]:
    """Autosaves of editors no longer running, newest first (never ``own``, this run's file)."""
    folder = recovery_dir()
    if not folder.is_dir():
        return []
    out = []
    for path in folder.glob("*.mien.json"):
        if own is not None and path == own:
            continue
        if _held_elsewhere(path):
            continue
        meta = {}
        try:
            meta = json.loads(_meta_path(path).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            pass
        out.append(Recoverable(path, path.stat().st_mtime, meta.get("session_path"), meta.get("photo")))
    return sorted(out, key=lambda r: r.saved_at, reverse=True)


def decline(item: Recoverable) -> Path:
    """Keep a declined autosave out of the way (``recovery/declined/``) instead of deleting it."""
    target_dir = item.path.parent / "declined"
    target_dir.mkdir(parents=True, exist_ok=True)
    stamp = time.strftime("%Y%m%d-%H%M%S", time.localtime(item.saved_at))
    target = target_dir / f"{stamp}-{item.path.name}"
    os.replace(item.path, target)
    meta = _meta_path(item.path)
    if meta.exists():
        os.replace(meta, target_dir / f"{stamp}-{meta.name}")
    with contextlib.suppress(OSError):
        _lock_path(item.path).unlink()
    return target


def forget(item: Recoverable) -> None:
    """The autosave was taken back into an editor (which now keeps its own)."""
    for p in (item.path, _meta_path(item.path), _lock_path(item.path)):
        try:
            p.unlink()
        except FileNotFoundError:
            pass


class Autosaver:
    """Writes this process's recovery file ``AUTOSAVE_DELAY`` seconds after the last change."""

    def __init__(self, folder: Path | None = None, delay: float = AUTOSAVE_DELAY):
        self.folder = folder or recovery_dir()
        self.delay = delay
        self.run = f"{os.getpid()}-{secrets.token_hex(4)}"
        self.path = self.folder / f"{self.run}.mien.json"
        self._due: float | None = None
        self._lock = None
        self.last_error: str | None = None
        self.saves = 0

    def _hold_lock(self) -> None:
        """Lock this run's lock file for the life of the process (before the first autosave,
        so that no other editor can take this run's work for a crashed one's)."""
        if self._lock is not None:
            return
        try:
            import fcntl
        except ImportError:
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        self._lock = open(_lock_path(self.path), "a")
        fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)

    def changed(self, now: float | None = None) -> None:
        self._due = (time.monotonic() if now is None else now) + self.delay

    @property
    def pending(self) -> bool:
        return self._due is not None

    def maybe_save(self, text_of, meta: dict, now: float | None = None, force: bool = False) -> bool:
        """Save if due; ``text_of()`` gives the session text (only called when saving)."""
        now = time.monotonic() if now is None else now
        if self._due is None or (not force and now < self._due):
            return False
        self._due = None
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            self._hold_lock()
            write_text(self.path, text_of())
            write_text(_meta_path(self.path), json.dumps(meta) + "\n")
            self.saves += 1
            self.last_error = None
            return True
        except OSError as exc:
            self.last_error = f"autosave failed: {exc}"
            self._due = now + 10 * self.delay
            return False

    def discard(self) -> None:
        """Everything is saved: this run's recovery file is not needed (no other run's is touched)."""
        self._due = None
        for p in (self.path, _meta_path(self.path)):
            try:
                p.unlink()
            except FileNotFoundError:
                pass

    def release(self) -> None:
        """The editor is closing: drop the lock (and its file, when nothing is left to recover)."""
        if self._lock is not None:
            self._lock.close()
            self._lock = None
        if not self.path.exists():
            with contextlib.suppress(OSError):
                _lock_path(self.path).unlink()


def recent_files() -> list[str]:
    try:
        items = json.loads((state_dir() / "recent.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    return [str(p) for p in items if isinstance(p, str)][:RECENT_MAX] if isinstance(items, list) else []


def remember_recent(path: str | os.PathLike) -> list[str]:
    """Put ``path`` first in the recent files (best effort: a read-only home is not an error)."""
    path = str(Path(path).resolve())
    items = [path] + [p for p in recent_files() if p != path]
    items = items[:RECENT_MAX]
    try:
        state_dir().mkdir(parents=True, exist_ok=True)
        write_text(state_dir() / "recent.json", json.dumps(items, indent=1) + "\n")
    except OSError:
        pass
    return items
