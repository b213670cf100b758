"""Zoom and pan of the canvas: photo pixels <-> canvas pixels.

``canvas = photo * scale + offset``.  Pure values: the view keeps one and replaces it on
wheel and pan, so it is tested without a screen.  (Which landmark is under the pointer is
the editor's question: ``app.document.gestures.nearest_landmark``.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MIN_SCALE, MAX_SCALE = 0.05, 40.0


@dataclass(frozen=True)
class CanvasView:
    scale: float = 1.0
    offset: tuple[float, float] = (0.0, 0.0)

    @staticmethod
    def framing(image_size, canvas_size, margin: float = 12.0) -> "CanvasView":
        """The whole photo centred in the canvas."""
        w, h = (float(v) for v in image_size)
        cw, ch = (float(v) for v in canvas_size)
        scale = max(MIN_SCALE, min((cw - 2 * margin) / max(w, 1.0), (ch - 2 * margin) / max(h, 1.0)))
        return CanvasView(scale, (0.5 * (cw - scale * w), 0.5 * (ch - scale * h)))

    @staticmethod
    def framing_box(box, canvas_size, margin: float = 12.0) -> "CanvasView":
        """A region ``(x0, y0, x1, y1)`` of the photo centred in the canvas."""
        x0, y0, x1, y1 = (float(v) for v in box)
        view = CanvasView.framing((x1 - x0, y1 - y0), canvas_size, margin)
        return CanvasView(view.scale, (view.offset[0] - view.scale * x0, view.offset[1] - view.scale * y0))

    def to_canvas(self, points) -> np.ndarray:
        return np.asarray(points, dtype=float) * self.scale + np.asarray(self.offset)

    def to_image(self, points) -> np.ndarray:
        return (np.asarray(points, dtype=float) - np.asarray(self.offset)) / self.scale

    def zoom_at(self, factor: float, canvas_point) -> "CanvasView":
        """Zoom by ``factor`` keeping the photo pixel under ``canvas_point`` in place."""
        scale = float(np.clip(self.scale * factor, MIN_SCALE, MAX_SCALE))
        c = np.asarray(canvas_point, dtype=float)
        anchor = self.to_image(c)
        offset = c - anchor * scale
        return CanvasView(scale, (float(offset[0]), float(offset[1])))

    def panned(self, dx: float, dy: float) -> "CanvasView":
        return CanvasView(self.scale, (self.offset[0] + float(dx), self.offset[1] + float(dy)))


def face_box(points, margin: float = 0.12, forehead: float = 0.3) -> tuple[float, float, float, float]:
    """The region the editor opens on: the landmarks' box with ``margin`` of the face's size on
    each side and ``forehead`` above the brows (the points fill most of the canvas)."""
    p = np.asarray(points, dtype=float)
    lo, hi = p.min(0), p.max(0)
    size = float(max(hi - lo))
    return (float(lo[0] - margin * size), float(lo[1] - forehead * size),
            float(hi[0] + margin * size), float(hi[1] + margin * size))

