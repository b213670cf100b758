"""The timeline playing on the canvas: its faces, looped at the export's frame rate.

``Player`` is a part the ``Editor`` owns (``editor.player``); ``Playback`` is
one run of the timeline, solved once when it starts.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Playback:
    """The timeline playing: its faces at ``fps``, started at ``start`` (``time.perf_counter``)."""

    faces: list
    fps: float
    start: float

    def time_at(self, now: float) -> float:
        """Seconds into the (looping) timeline at ``now``."""
        return (now - self.start) % (len(self.faces) / self.fps)

    def face_at(self, now: float) -> np.ndarray:
        return self.faces[min(len(self.faces) - 1, int(self.time_at(now) * self.fps))]


class Player:
    """Plays ``editor``'s timeline; ``playback`` is the run on screen (None: stopped)."""

    def __init__(self, editor):
        self.editor = editor
        self.playback: Playback | None = None

    def toggle(self, now: float | None = None) -> None:
        """Space: play the timeline on the canvas (every frame solved once, then looped), or stop."""
        if self.playback is not None:
            self.stop()
            return
        from app.document.timeline import sample_faces

        ed = self.editor
        if not ed.state.keyframes:
            ed.say("The timeline is empty: add keyframes to play", "warning")
            return
        fps = ed.state.settings.export_fps
        faces = sample_faces(ed.state, ed.solver, fps=fps)
        self.playback = Playback(faces, fps, time.perf_counter() if now is None else now)
        ed.changed("playback")
        ed.say(f"Playing {len(faces)} frames at {fps:g} fps (Space or Stop to end)")

    def stop(self) -> None:
        if self.playback is not None:
            self.playback = None
            self.editor.changed("playback")

    def playhead(self, now: float | None = None) -> float | None:
        """Seconds into the timeline while playing, else None."""
        if self.playback is None:
            return None
        return self.playback.time_at(time.perf_counter() if now is None else now)

    def face(self, now: float | None = None) -> np.ndarray | None:
        """The face the timeline shows at ``now`` while playing, else None."""
        if self.playback is None:
            return None
        return self.playback.face_at(time.perf_counter() if now is None else now)
