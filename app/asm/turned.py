"""Photos lying on their side or upside down: the picture turned, and points turned back.

A phone photo whose orientation tag was lost, or a scan the wrong way up, holds a face
turned by 90, 180 or 270 degrees; the detector and the search are trained on upright faces
and fit such a face badly.  When a fit looks wrong, ``Landmarker.fit`` tries the picture
turned each way and keeps a turn whose fit looks right, with its points turned back.
"""

from __future__ import annotations

import numpy as np

TURNS = (90, 180, 270)        # degrees clockwise that bring the face upright


def turn_image(grey: np.ndarray, degrees: int) -> np.ndarray:
    import cv2

    code = {90: cv2.ROTATE_90_CLOCKWISE, 180: cv2.ROTATE_180, 270: cv2.ROTATE_90_COUNTERCLOCKWISE}[degrees]
    return np.ascontiguousarray(cv2.rotate(grey, code))


def points_back(points: np.ndarray, degrees: int, shape: tuple[int, int]) -> np.ndarray:
    """Points of the picture turned ``degrees`` clockwise, in the original picture of ``shape`` (h, w)."""
    h, w = shape
    p = np.asarray(points, dtype=float)
    u, v = p[..., 0], p[..., 1]
    if degrees == 90:
        x, y = v, h - 1 - u
    elif degrees == 180:
        x, y = w - 1 - u, h - 1 - v
    elif degrees == 270:
        x, y = w - 1 - v, u
    else:
        return p.copy()
    return np.stack([x, y], -1)


def box_back(box, degrees: int, shape: tuple[int, int]) -> tuple[float, float, float, float]:
    """A box (x, y, w, h) of the turned picture as a box of the original one."""
    x, y, bw, bh = box
    corners = points_back(np.array([[x, y], [x + bw, y + bh]]), degrees, shape)
    lo, hi = corners.min(0), corners.max(0)
    return float(lo[0]), float(lo[1]), float(hi[0] - lo[0]), float(hi[1] - lo[1])
