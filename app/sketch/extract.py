"""A sketch from a photo and its landmarks: feature strokes plus detail strokes.

The features come from the landmarks (``app.sketch.features``), the details
from the picture (``app.sketch.details``), traced where the features do not
already draw.  Details are painted first, so the features' lines lie on top.
"""

from __future__ import annotations

import numpy as np

from app.sketch.details import DetailOptions, detail_strokes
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
        strokes = detail_strokes(img, g, features, face_scale(g, layout), options)
    return Sketch(strokes + features, (w, h), layout=layout,
                  metadata={"details": len(strokes), "features": len(features)})
