"""Checking a session file's values as they are read: one line naming what is wrong.

``SessionReader`` turns the JSON values of a ``.mien.json`` (``app.document.session``) into
the state's values -- points, controls, a mix, a method, the settings -- and fails with a
``ValueError`` that names the file and the field.
"""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np

from app.document.state import Control, Mix, Settings, frozen_points
from app.errors import unknown_choice


class SessionReader:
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
        if isinstance(value, float) and not math.isfinite(value):
            self.fail(f"'{key}' is too large a number")           # 1e400, or 400 digits (app.json_text)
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

    def _part(self, value, what: str, weight_key: str) -> tuple[str, float]:
        if not isinstance(value, dict):
            self.fail(f"{what} must be an object")
        from app.document.state import MAX_WEIGHT, known_mix_label

        label = known_mix_label(str(self.get(value, "label", str)))
        if label is None:
            self.fail(f"{what}: unknown expression {value['label']!r}")
        weight = self.get(value, weight_key, float)
        if not (math.isfinite(weight) and 0.0 <= weight <= MAX_WEIGHT):
            self.fail(f"{what}: {weight_key} must be between 0 and {MAX_WEIGHT:g}")
        return label, weight

    def mix(self, doc: dict, what: str) -> Mix | None:
        """A keyframe's or the session's ``"mix"`` list (or a version-1 ``"preset"``)."""
        if doc.get("mix") is None:
            if doc.get("preset") is None:
                return None
            parts = [self._part(doc["preset"], f"{what}preset", "intensity")]
        else:
            value = doc["mix"]
            if not isinstance(value, list):
                self.fail(f"{what}mix must be a list or null")
            parts = [self._part(p, f"{what}mix[{i}]", "weight") for i, p in enumerate(value)]
        parts = [(label, weight) for label, weight in parts if weight > 0]
        try:
            return Mix(tuple(parts)) if parts else None
        except ValueError as exc:
            self.fail(f"{what}mix: {exc}")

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

    def ease(self, value, what: str) -> str:
        """A keyframe's easing (``app.sketch.keyframes.EASINGS``)."""
        from app.sketch.keyframes import EASINGS

        if not isinstance(value, str) or value not in EASINGS:
            self.fail(f"{what}: {unknown_choice(value, EASINGS, 'easing')}")
        return value

    def method(self, value, what: str) -> str:
        from app.document.state import EDITOR_METHODS

        if value not in EDITOR_METHODS:
            self.fail(f"{what}: {unknown_choice(value, EDITOR_METHODS, 'method')}")
        return value


def read_settings(reader: SessionReader, doc) -> tuple[Settings, list[str]]:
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
            if not math.isfinite(value):
                reader.fail(f"setting '{key}' is too large a number")
            value = type(default)(value)
        elif not isinstance(value, str):
            reader.fail(f"setting '{key}' must be text")
        values[key] = value
    try:
        settings = Settings(**values)
    except ValueError as exc:
        reader.fail(str(exc))
    return settings, ([f"ignored unknown settings: {', '.join(ignored)}"] if ignored else [])
