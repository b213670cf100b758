"""A sketch from a photo and its landmarks: feature strokes plus detail strokes.

The features come from the landmarks (``app.sketch.features``), the details
from the picture (``app.sketch.details``), traced where the features do not
already draw.  Details are painted first, so the features' lines lie on top.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from app.limits import SKETCH_WORKING_SIDE
from app.sketch.details import DetailOptions, detail_strokes, head_region_box
from app.sketch.features import face_scale, feature_strokes
from app.sketch.stroke import Sketch


def sketch_from_photo(image: np.ndarray, geometry: np.ndarray, layout: str = "face80",
                      details: bool = True, options: DetailOptions | None = None) -> Sketch:
    """The sketch of a face photo (BGR or gray uint8) with landmarks ``geometry`` in its pixels."""
    img = np.asarray(image)
    if img.ndim not in (2, 3) or img.dtype != np.uint8 or min(img.shape[:2]) < 8:
        raise ValueError(f"expected an 8-bit photo of at least 8 x 8 pixels, got {img.shape} {img.dtype}")
    g = np.asarray(geometry, dtype=float)
    h, w = img.shape[:2]
    features = feature_strokes(g, layout)
    strokes = []
    if details:
        if layout != "face80":
            raise ValueError("detail strokes need face80 landmarks (convert them with app.landmarks.convert)")
        strokes = _traced_details(img, g, layout, options)
    return Sketch(strokes + features, (w, h), layout=layout,
                  metadata={"details": len(strokes), "features": len(features)})


def _traced_details(img: np.ndarray, g: np.ndarray, layout: str, options) -> list:
    """Detail strokes traced on the head's part of the photo at a working resolution: at most
    ``SKETCH_WORKING_SIDE`` pixels across, so a 40-megapixel photo costs what a small one does
    (the strokes are scaled back to the photo's pixels).  A head that is already small is
    traced as it is."""
    import cv2

    h, w = img.shape[:2]
    x0, y0, x1, y1 = head_region_box(g)
    x0, y0 = int(max(0, np.floor(x0))), int(max(0, np.floor(y0)))
    x1, y1 = int(min(w, np.ceil(x1))), int(min(h, np.ceil(y1)))
    if x1 - x0 < 8 or y1 - y0 < 8:
        return []
    scale = min(1.0, SKETCH_WORKING_SIDE / max(x1 - x0, y1 - y0))
    crop = img[y0:y1, x0:x1]
    if scale < 1.0:
        size = (max(8, round((x1 - x0) * scale)), max(8, round((y1 - y0) * scale)))
        crop = cv2.resize(crop, size, interpolation=cv2.INTER_AREA)
    local = (g - (x0, y0)) * scale
    strokes = detail_strokes(np.ascontiguousarray(crop), local, feature_strokes(local, layout),
                             face_scale(local, layout), options)
    return [dataclasses.replace(s.moved_to(s.points / scale + (x0, y0)), widths=s.widths / scale) for s in strokes]
