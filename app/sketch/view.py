"""Where the photo's pixels land in an output picture: a scale and an offset.

``View.framing`` frames a region of the photo in an output of any size (aspect kept,
centred); ``head_box`` is the region a portrait animation shows: the face with
room for hair and ears, kept inside the photo when it fits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class View:
    """``output = photo * scale + offset``; the output is ``size = (width, height)`` pixels."""

    scale: float
    offset: tuple[float, float]
    size: tuple[int, int]

    @staticmethod
    def identity(size) -> "View":
        return View(1.0, (0.0, 0.0), (int(size[0]), int(size[1])))

    @staticmethod
    def framing(box, size) -> "View":
        """The view showing ``box = (x0, y0, x1, y1)`` of the photo, centred in ``size``."""
        x0, y0, x1, y1 = (float(v) for v in box)
        w, h = int(size[0]), int(size[1])
        if w < 1 or h < 1:
            raise ValueError(f"output size must be positive, got {w} x {h}")
        if x1 <= x0 or y1 <= y0:
            raise ValueError(f"empty region to show: {box}")
        scale = min(w / (x1 - x0), h / (y1 - y0))
        offset = (0.5 * w - scale * 0.5 * (x0 + x1), 0.5 * h - scale * 0.5 * (y0 + y1))
        return View(float(scale), offset, (w, h))

    def apply(self, points: np.ndarray) -> np.ndarray:
        return np.asarray(points, dtype=float) * self.scale + np.asarray(self.offset)

    def invert(self, points: np.ndarray) -> np.ndarray:
        return (np.asarray(points, dtype=float) - np.asarray(self.offset)) / self.scale


def head_box(geometry: np.ndarray, photo_size, aspect: float = 1.0) -> tuple[float, float, float, float]:
    """A region of ``aspect`` (width / height) around the head: the landmarks' box widened for
    ears and raised for the hair, shifted (not shrunk) to stay inside the photo where it can."""
    g = np.asarray(geometry, dtype=float)
    lo, hi = g.min(0), g.max(0)
    fw, fh = hi - lo
    cx = 0.5 * (lo[0] + hi[0])
    top, bottom = lo[1] - 0.85 * fh, hi[1] + 0.3 * fh       # hair (or a hat) above the brows, neck below the chin
    height = max(bottom - top, 1.8 * fw / aspect)
    width = height * aspect
    cy = 0.5 * (top + bottom)
    box = np.array([cx - width / 2, cy - height / 2, cx + width / 2, cy + height / 2])
    pw, ph = float(photo_size[0]), float(photo_size[1])
    for axis, limit in ((0, pw), (1, ph)):
        lo_v, hi_v = box[axis], box[axis + 2]
        if hi_v - lo_v <= limit:                       # fits: slide it inside
            shift = max(0.0, -lo_v) - max(0.0, hi_v - limit)
            box[[axis, axis + 2]] += shift
    return tuple(float(v) for v in box)
