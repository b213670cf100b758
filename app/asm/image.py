"""Turning whatever the user passes (a path, BGR, grey, RGBA, 16-bit) into the landmarker's working image.

A path is read by ``app.images.read_photo``, the decoder every command shares.
The landmarker works on an 8-bit grey image no larger than ``MAX_SIDE`` pixels
(a huge photo is shrunk first, and the points are scaled back to its pixels).
Every problem is reported as one ``ValueError`` sentence naming the input.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app.limits import MIN_PHOTO_SIDE

MAX_SIDE = 1280   # longest side of the working image
MIN_SIDE = MIN_PHOTO_SIDE   # smaller images cannot hold a detectable face


@dataclass(frozen=True)
class WorkingImage:
    grey: np.ndarray        # (h, w) uint8
    scale: float            # working pixels per original pixel (<= 1)
    original_shape: tuple   # (h, w) of the input

    def to_original(self, points: np.ndarray) -> np.ndarray:
        return np.asarray(points, dtype=float) / self.scale

    def box_to_original(self, box) -> tuple[float, float, float, float]:
        x, y, w, h = box
        s = self.scale
        return (x / s, y / s, w / s, h / s)


def to_grey_uint8(image: np.ndarray, where: str = "image") -> np.ndarray:
    """An 8-bit grey copy of a grey, BGR, BGRA, 16-bit or float image."""
    import cv2

    a = np.asarray(image)
    if a.dtype == bool or a.dtype.kind not in "uif":
        raise ValueError(f"{where}: expected an image array of numbers, got dtype {a.dtype}")
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[..., 0]
    if a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] not in (3, 4)):
        raise ValueError(f"{where}: expected an image of shape (h, w), (h, w, 3) or (h, w, 4), got {a.shape}")
    if min(a.shape[:2]) < MIN_SIDE:
        raise ValueError(f"{where}: {a.shape[1]}x{a.shape[0]} pixels is too small to hold a face")
    if a.dtype.kind == "f":
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{where}: image contains NaN or infinite values")
        hi = 1.0 if a.max() <= 1.0 else 255.0
        a = np.clip(a / hi * 255.0, 0, 255).astype(np.uint8)
    elif a.dtype != np.uint8:
        # 16-bit (or other integer) photos: scale by the type's range, not the content.
        top = float(np.iinfo(a.dtype).max) if a.max() > 255 else 255.0
        a = np.clip(a.astype(np.float64) * (255.0 / top), 0, 255).astype(np.uint8)
    if a.ndim == 3:
        if a.shape[2] == 4:
            # Composite over white so a transparent background is not black.
            alpha = a[..., 3:4].astype(np.float32) / 255.0
            a = (a[..., :3].astype(np.float32) * alpha + 255.0 * (1 - alpha)).astype(np.uint8)
        a = cv2.cvtColor(np.ascontiguousarray(a), cv2.COLOR_BGR2GRAY)
    return np.ascontiguousarray(a)


def working_image(image_or_path, max_side: int = MAX_SIDE) -> WorkingImage:
    """The grey working image of an array or a path, shrunk so its longest side is at most ``max_side``."""
    import cv2

    if isinstance(image_or_path, (str, Path)):
        from app.images import read_photo

        where = str(image_or_path)
        image = read_photo(image_or_path)
    else:
        where = "image"
        image = image_or_path
        if image is None:
            raise ValueError("image: got None instead of an image")
    grey = to_grey_uint8(image, where)
    h, w = grey.shape
    scale = min(1.0, max_side / max(h, w))
    if scale < 1.0:
        grey = cv2.resize(grey, (max(1, round(w * scale)), max(1, round(h * scale))), interpolation=cv2.INTER_AREA)
        scale = grey.shape[1] / w
    return WorkingImage(grey, float(scale), (h, w))
