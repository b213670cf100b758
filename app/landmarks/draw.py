"""Drawing shapes onto images with OpenCV (overlays, documentation pictures).

The editor and the sketch have their own renderers; this one is for quick,
faithful overlays: the layout's smooth curves, the points, optional labels.
"""

from __future__ import annotations

import numpy as np

from app.landmarks.curves import smooth_curve
from app.landmarks.registry import get_layout

_SHIFT = 4  # sub-pixel bits for cv2 anti-aliased drawing
COMPONENT_COLOURS = {  # BGR
    "FC": (60, 160, 60), "RB": (40, 90, 200), "LB": (40, 90, 200), "RE": (200, 120, 30),
    "LE": (200, 120, 30), "NS": (30, 160, 190), "MS": (60, 40, 200),
}


def _fixed(points: np.ndarray) -> np.ndarray:
    return np.round(np.asarray(points) * (1 << _SHIFT)).astype(np.int32)


def draw_shape(image: np.ndarray, shape: np.ndarray, layout="face80", colour=None, thickness: int = 1,
               radius: float = 2.0, labels: bool = False, curves: bool = True,
               font_scale: float = 0.3) -> np.ndarray:
    """Draw ``shape`` (N, 2) on a copy of ``image`` (BGR uint8) and return it."""
    import cv2

    lay = get_layout(layout)
    out = image.copy()
    if out.ndim == 2:
        out = cv2.cvtColor(out, cv2.COLOR_GRAY2BGR)
    component_of = np.empty(lay.n_points, dtype=object)
    for name, idx in lay.components.items():
        component_of[list(idx)] = name
    if curves:
        for curve in lay.curves:
            dense = smooth_curve(shape[list(curve.indices)], curve.closed)
            c = colour or COMPONENT_COLOURS[component_of[curve.indices[0]]]
            cv2.polylines(out, [_fixed(dense)], curve.closed, c, thickness, cv2.LINE_AA, _SHIFT)
    r = int(round(radius * (1 << _SHIFT)))
    for i, p in enumerate(_fixed(shape)):
        c = colour or COMPONENT_COLOURS[component_of[i]]
        cv2.circle(out, tuple(int(v) for v in p), r, c, -1, cv2.LINE_AA, _SHIFT)
        if labels:
            x, y = shape[i]
            cv2.putText(out, str(i), (int(x) + 2, int(y) - 2), cv2.FONT_HERSHEY_SIMPLEX, font_scale,
                        (0, 0, 0), 1, cv2.LINE_AA)
    return out


def blank_canvas_for(shapes: np.ndarray, margin: float = 0.15, width: int = 256) -> tuple[np.ndarray, callable]:
    """A white canvas and a function mapping shape coordinates into it, framing ``shapes``."""
    pts = np.asarray(shapes, dtype=float).reshape(-1, 2)
    lo, hi = pts.min(0), pts.max(0)
    size = (hi - lo).max() * (1 + 2 * margin)
    scale = width / size
    centre = 0.5 * (lo + hi)
    height = int(round((hi - lo)[1] * (1 + 2 * margin) * scale))
    height = max(height, width // 2)
    canvas = np.full((height, width, 3), 255, np.uint8)

    def to_canvas(p: np.ndarray) -> np.ndarray:
        return (np.asarray(p) - centre) * scale + np.array([width / 2, height / 2])

    return canvas, to_canvas
