"""Sessions: an editor state as a ``.mien.json`` file, and back.

The format (version 1; documented in docs/editor.md)::

    {"format": "mien-session", "format_version": 1, "saved_by": "mien 0.1.0",
     "photo": {"path": "hopper.png", "absolute_path": "/…/hopper.png", "sha256": "…",
               "width": 400, "height": 440},
     "layout": "face80",
     "landmarks": {"source": "landmarker", "auto": [[x, y], …], "neutral": [[x, y], …]},
     "mode": "expression", "method": "map-mp",
     "preset": {"label": "happy", "intensity": 0.8} or null,
     "controls": [{"index": 60, "position": [x, y], "track": [[x, y], …]}, …],
     "face": [[x, y], …],
     "keyframes": [{"name": "happy 0.8", "duration": 1.0, "method": "map-mp", "preset": …,
                    "controls": […], "face": [[x, y], …]}, …],
     "selected": 0 or null,
     "settings": {"show_curves": true, …, "export_format": "gif", "export_fps": 12.0, …}}

Coordinates are the photo's pixels.  ``photo.path`` is relative to the session's
folder when the photo lies beside or below it (the pair can be moved together),
``absolute_path`` is the fallback.  A session whose photo is missing or changed
still loads (with a warning): the landmarks and the expressions are the user's work.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from app.document.state import (
    Control, EditorState, KeyframeSpec, PhotoInfo, Preset, Settings, frozen_points,
)
from app.limits import MAX_KEYFRAMES, MAX_PHOTO_SIDE

FORMAT = "mien-session"
FORMAT_VERSION = 1
SUFFIX = ".mien.json"
MAX_BYTES = 64 * 1024 * 1024


def is_session_path(path: str | os.PathLike) -> bool:
    name = str(path).lower()
    return name.endswith(SUFFIX) or name.endswith(".json")


def file_sha256(path: str | os.PathLike) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


# -- writing -----------------------------------------------------------------
def read_photo_info(path: str | os.PathLike) -> tuple[np.ndarray, PhotoInfo]:
    """A session's photo: its BGR pixels (``app.images.read_photo``) and its ``PhotoInfo``."""
    from app.images import read_photo
    from app.limits import MIN_PHOTO_SIDE

    path = Path(path)
    image = read_photo(path)
    if min(image.shape[:2]) < MIN_PHOTO_SIDE:
        raise ValueError(f"{path}: the photo is too small ({image.shape[1]} x {image.shape[0]}; "
                         f"at least {MIN_PHOTO_SIDE} x {MIN_PHOTO_SIDE} pixels)")
    return image, PhotoInfo(str(path.resolve()), file_sha256(path), int(image.shape[1]), int(image.shape[0]))


def _points(a) -> list | None:
    return None if a is None else [[round(float(x), 4), round(float(y), 4)] for x, y in np.asarray(a)]


def _controls(controls) -> list:
    return [{"index": c.index, "position": [round(c.position[0], 4), round(c.position[1], 4)],
             "track": [[round(x, 3), round(y, 3)] for x, y in c.track]} for c in controls]


def _preset(preset: Preset | None):
    return None if preset is None else {"label": preset.label, "intensity": preset.intensity}


def _photo_entry(photo: PhotoInfo | None, session_path: Path | None) -> dict | None:
    if photo is None:
        return None
    absolute = Path(photo.path).resolve()
    path = str(absolute)
    if session_path is not None:
        base = session_path.resolve().parent
        try:
            path = absolute.relative_to(base).as_posix()
        except ValueError:
            pass
    return {"path": path, "absolute_path": str(absolute), "sha256": photo.sha256,
            "width": photo.width, "height": photo.height}


def state_to_dict(state: EditorState, session_path: str | os.PathLike | None = None) -> dict:
    from app import __version__

    where = Path(session_path) if session_path is not None else None
    return {
        "format": FORMAT, "format_version": FORMAT_VERSION, "saved_by": f"mien {__version__}",
        "photo": _photo_entry(state.photo, where),
        "layout": "face80",
        "landmarks": {"source": state.landmark_source, "auto": _points(state.auto_landmarks),
                      "neutral": _points(state.neutral)},
        "mode": state.mode, "method": state.method, "preset": _preset(state.preset),
        "controls": _controls(state.controls), "face": _points(state.face),
        "keyframes": [{"name": k.name, "duration": k.duration, "method": k.method, "preset": _preset(k.preset),
                       "controls": _controls(k.controls), "face": _points(k.face)} for k in state.keyframes],
        "selected": state.selected,
        "settings": asdict(state.settings),
    }


def format_session(state: EditorState, session_path: str | os.PathLike | None = None) -> str:
    return json.dumps(state_to_dict(state, session_path), indent=1) + "\n"


def save_session(path: str | os.PathLike, state: EditorState) -> None:
    """Write ``state`` to ``path`` atomically (the previous file survives any failure)."""
    from app.atomic import write_text

    if state.photo is None or state.neutral is None:
        raise ValueError("nothing to save yet: open a photo and wait for its landmarks")
    write_text(path, format_session(state, path))


# -- reading -----------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class LoadedSession:
    """A session read from disk: its ``state`` (the current face still to be solved) and ``warnings``."""

    state: EditorState
    warnings: tuple[str, ...]
    photo_found: bool


class _Reader:
    def __init__(self, where: str):
        self.where = where
        self.bounds = None          # (low, high) coordinates points may take, once the photo is known

    def fail(self, what: str):
        raise ValueError(f"{self.where}: {what}")

    def get(self, doc: dict, key: str, kind, optional: bool = False):
        if key not in doc or doc[key] is None:
            if optional:
                return None
            self.fail(f"'{key}' is missing")
        value = doc[key]
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, kind) or (kind in (int, float) and isinstance(value, bool)):
            names = {str: "text", int: "an integer", float: "a number", dict: "an object", list: "a list"}
            self.fail(f"'{key}' must be {names.get(kind, kind.__name__)}")
        return value

    def points(self, value, what: str, n: int | None = 80) -> np.ndarray:
        try:
            a = np.array(value, dtype=float)
        except (TypeError, ValueError, OverflowError):
            self.fail(f"{what} must be a list of [x, y] numbers of sensible size")
        if a.ndim != 2 or a.shape[1] != 2 or (n is not None and len(a) != n):
            self.fail(f"{what} must be {n if n else 'N'} [x, y] pairs, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            self.fail(f"{what} holds NaN or infinite coordinates")
        if self.bounds is not None and len(a) and (np.any(a < self.bounds[0]) or np.any(a > self.bounds[1])):
            self.fail(f"{what} lies far outside the photo")
        return frozen_points(a) if len(a) else a

    def preset(self, value, what: str) -> Preset | None:
        if value is None:
            return None
        if not isinstance(value, dict):
            self.fail(f"{what} must be an object or null")
        from app.data.pairs import EXPRESSIONS, canonical_label

        label = canonical_label(str(self.get(value, "label", str)))
        if label not in EXPRESSIONS:
            self.fail(f"{what}: unknown expression {label!r}")
        intensity = self.get(value, "intensity", float)
        if not (math.isfinite(intensity) and 0.0 <= intensity <= 2.0):
            self.fail(f"{what}: intensity must be between 0 and 2")
        return Preset(label, intensity)

    def controls(self, value, what: str) -> tuple[Control, ...]:
        if not isinstance(value, list):
            self.fail(f"{what} must be a list")
        out = {}
        for i, c in enumerate(value):
            if not isinstance(c, dict):
                self.fail(f"{what}[{i}] must be an object")
            index = self.get(c, "index", int)
            if not 0 <= index < 80:
                self.fail(f"{what}[{i}]: landmark {index} does not exist (0-79)")
            if index in out:
                self.fail(f"{what}: landmark {index} is dragged twice")
            position = self.points([c.get("position")], f"{what}[{i}].position", 1)[0]
            track = c.get("track") or []
            track = self.points(track, f"{what}[{i}].track", None) if track else ()
            out[index] = Control.make(index, position, track)
        return tuple(out[k] for k in sorted(out))

    def method(self, value, what: str) -> str:
        from app.document.state import EDITOR_METHODS

        if value not in EDITOR_METHODS:
            self.fail(f"{what}: unknown method {value!r} (known: {', '.join(EDITOR_METHODS)})")
        return value


def _settings(reader: _Reader, doc) -> tuple[Settings, list[str]]:
    if doc is None:
        return Settings(), []
    if not isinstance(doc, dict):
        reader.fail("'settings' must be an object")
    known = {f.name: f for f in fields(Settings)}
    values, ignored = {}, []
    for key, value in doc.items():
        if key not in known:
            ignored.append(key)
            continue
        default = getattr(Settings(), key)
        if isinstance(default, bool):
            if not isinstance(value, bool):
                reader.fail(f"setting '{key}' must be true or false")
        elif isinstance(default, (int, float)):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                reader.fail(f"setting '{key}' must be a number")
            value = type(default)(value)
        elif not isinstance(value, str):
            reader.fail(f"setting '{key}' must be text")
        values[key] = value
    try:
        settings = Settings(**values)
    except ValueError as exc:
        reader.fail(str(exc))
    return settings, ([f"ignored unknown settings: {', '.join(ignored)}"] if ignored else [])


def _inside(path: Path, folder: Path) -> bool:
    try:
        path.resolve().relative_to(folder.resolve())
        return True
    except (ValueError, OSError):
        return False


def _photo(reader: _Reader, doc, session_path: Path, allow_outside: bool) -> tuple[PhotoInfo, list[str], bool]:
    """The session's photo: its path is taken relative to the session's folder, and a photo
    outside that folder (an absolute path, ``../..``) is used only when ``allow_outside`` --
    a session from someone else must not pull any picture of the machine into an export."""
    if not isinstance(doc, dict):
        reader.fail("'photo' must be an object")
    rel = reader.get(doc, "path", str)
    absolute = reader.get(doc, "absolute_path", str, optional=True)
    sha = reader.get(doc, "sha256", str)
    width, height = reader.get(doc, "width", int), reader.get(doc, "height", int)
    if not (1 <= width <= MAX_PHOTO_SIDE and 1 <= height <= MAX_PHOTO_SIDE):
        reader.fail(f"the photo's size must be 1 to {MAX_PHOTO_SIDE} pixels a side")
    side = max(width, height)
    reader.bounds = (-2.0 * side, 3.0 * side)
    folder = session_path.parent
    candidates = [folder / rel] + ([Path(absolute)] if absolute else [])
    warnings = []
    outside = [p for p in candidates if not _inside(p, folder)]
    if not allow_outside:
        if outside and not any(p.is_file() for p in candidates if p not in outside):
            warnings.append(f"the photo {rel} lies outside the session's folder: not opened "
                            "(--allow-outside-photo to use it)")
        candidates = [p for p in candidates if p not in outside]
    found = next((p for p in candidates if p.is_file()), None)
    if found is None:
        if not warnings:
            warnings.append(f"the photo {rel} was not found: the landmarks and expressions are shown "
                            "without it (File > Open photo… to relink)")
        path = str(Path(absolute) if absolute else folder / rel)
    else:
        path = str(found.resolve())
        if file_sha256(found) != sha:
            warnings.append(f"{found.name} changed since the session was saved (its SHA-256 differs)")
    return PhotoInfo(path, sha, width, height), warnings, found is not None


def read_session(path: str | os.PathLike, allow_outside_photo: bool = True) -> LoadedSession:
    """Read and check a session; a one-line ``ValueError`` for anything wrong with it.

    ``allow_outside_photo=False`` (``mien animate --session``) uses a photo only when it lies
    in the session's folder.
    """
    from app.images import require_regular_file

    path = Path(path)
    reader = _Reader(str(path))
    if not path.exists():
        reader.fail("no such session file")
    require_regular_file(path, "a session")
    if path.stat().st_size > MAX_BYTES:
        reader.fail("too large to be a Mien session")
    try:
        text = path.read_text(encoding="utf-8-sig")          # a byte-order mark is allowed
    except UnicodeDecodeError:
        reader.fail("not a Mien session (not UTF-8 text)")
    except OSError as exc:
        reader.fail(f"cannot be read ({exc.strerror or exc})")
    try:
        doc = json.loads(text, parse_constant=lambda c: reader.fail(f"{c} is not a number"))
    except json.JSONDecodeError as exc:
        reader.fail(f"not a Mien session (invalid JSON: {exc.msg} at line {exc.lineno})")
    except RecursionError:
        reader.fail("not a Mien session (JSON nested too deeply)")
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        reader.fail("not a Mien session (no \"format\": \"mien-session\")")
    version = doc.get("format_version")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        reader.fail("the session has no valid format_version")
    if version > FORMAT_VERSION:
        reader.fail(f"session format {version} is newer than this Mien reads ({FORMAT_VERSION})")
    if doc.get("layout", "face80") != "face80":
        reader.fail(f"layout {doc.get('layout')!r} is not supported (face80)")
    photo, warnings, found = _photo(reader, doc.get("photo"), path, allow_outside_photo)
    marks = reader.get(doc, "landmarks", dict)
    neutral = reader.points(marks.get("neutral"), "landmarks.neutral")
    auto = reader.points(marks["auto"], "landmarks.auto") if marks.get("auto") is not None else neutral
    source = str(marks.get("source", "session"))
    mode = doc.get("mode", "expression")
    if mode not in ("expression", "landmarks"):
        reader.fail(f"unknown mode {mode!r}")
    method = reader.method(doc.get("method", "map-mp"), "method")
    preset = reader.preset(doc.get("preset"), "preset")
    controls = reader.controls(doc.get("controls", []), "controls")
    keyframes = []
    raw_keys = doc.get("keyframes", [])
    if not isinstance(raw_keys, list):
        reader.fail("'keyframes' must be a list")
    if len(raw_keys) > MAX_KEYFRAMES:
        reader.fail(f"the timeline has {len(raw_keys)} keyframes; Mien reads at most {MAX_KEYFRAMES}")
    from app.document.commands import MAX_DURATION, MIN_DURATION

    for i, k in enumerate(raw_keys):
        what = f"keyframes[{i}]"
        if not isinstance(k, dict):
            reader.fail(f"{what} must be an object")
        duration = reader.get(k, "duration", float)
        if not (math.isfinite(duration) and MIN_DURATION <= duration <= MAX_DURATION):
            reader.fail(f"{what}: duration must be {MIN_DURATION:g} to {MAX_DURATION:g} s")
        keyframes.append(KeyframeSpec(
            name=str(k.get("name") or f"key {i + 1}"), duration=duration,
            method=reader.method(k.get("method", "map-mp"), f"{what}.method"),
            preset=reader.preset(k.get("preset"), f"{what}.preset"),
            controls=reader.controls(k.get("controls", []), f"{what}.controls"),
            face=reader.points(k.get("face"), f"{what}.face")))
    selected = doc.get("selected")
    if selected is not None and (not isinstance(selected, int) or not 0 <= selected < len(keyframes)):
        selected = None
    settings, more = _settings(reader, doc.get("settings"))
    state = EditorState(photo=photo, auto_landmarks=auto, landmark_source=source, neutral=neutral, mode=mode,
                        method=method, preset=preset, controls=controls, keyframes=tuple(keyframes),
                        selected=selected, settings=settings)
    return LoadedSession(state, tuple(warnings + more), found)


def restore(loaded: LoadedSession, solver) -> EditorState:
    """The loaded state with its preset's drags and its face solved by ``solver``."""
    from app.document import commands

    state = loaded.state
    if state.preset is not None:
        state = commands.with_preset(state, state.preset, solver)
    return commands.solve(state, solver)
