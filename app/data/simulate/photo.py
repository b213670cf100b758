"""One photo of a simulated person: its camera and the annotators' marks.

Shared by both sources of simulated people (``generator.py``, ``ict/database.py``).
"""

from __future__ import annotations

import numpy as np

from app.data.simulate.camera import Camera, photo_camera
from app.data.simulate.prototypes import POSE_HABIT
from app.landmarks import get_layout

ANNOTATION_SD_MM = 0.55                # marking noise per coordinate on well-defined points
VAGUE_POINTS = np.r_[0:15, 15:31, 49:52]   # contour, brows, nose bridge: marked less precisely
VAGUE_FACTOR = 1.5


def habit_camera(camera: Camera, rng: np.random.Generator, label: str | None = None,
                 intensity: float = 0.0, habits: dict | None = None) -> Camera:
    """One photo's camera: ``photo_camera`` with the head-pose habit of ``label`` (a chin-down
    in anger; ``habits`` {label: degrees}, default ``POSE_HABIT``)."""
    habits = POSE_HABIT if habits is None else habits
    return photo_camera(camera, rng, habits.get(label, 0.0) * intensity if label else 0.0)


def annotate(points2d: np.ndarray, camera: Camera, rng: np.random.Generator) -> np.ndarray:
    """Add the marking noise a human annotator would (larger on vague points).

    An annotator never marks a lid or lip through its opposite: where noise would
    cross an opposing pair (a closed mouth, a closed eye), both get the pair's mean.
    """
    sd = np.full(len(points2d), ANNOTATION_SD_MM * camera.pixels_per_mm)
    sd[VAGUE_POINTS] *= VAGUE_FACTOR
    marked = points2d + rng.standard_normal(points2d.shape) * sd[:, None]
    layout = get_layout("face80")
    frame = layout.eye_frame(marked).apply(marked)
    for name in ("right_lids", "left_lids", "inner_lips"):
        for upper, lower in layout.opposing[name]:
            if frame[upper, 1] > frame[lower, 1]:
                marked[upper] = marked[lower] = 0.5 * (marked[upper] + marked[lower])
    return marked
