"""The timeline playing on the canvas: its faces, looped at the export's frame rate."""

from __future__ import annotations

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
