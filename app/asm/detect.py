"""Finding faces and eyes with OpenCV's Haar cascades (shipped in ``cv2.data``).

Detection runs on a copy shrunk to ``detect_side`` pixels (a full-size 512 px
photo takes ~70 ms, the shrunk copy ~15 ms).  When the frontal cascade finds
nothing, the second frontal cascade, then the image turned by +/- ``ROLL_STEPS``
degrees, then the profile cascade (both ways) are tried, so a tilted or turned
head still gets a start.  Eyes are then looked for in the upper part of each
face box; two plausible eyes give the roll and a better scale.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

ROLL_STEPS = (-22.0, 22.0)
# Where the eyes usually are in a frontal face box (fractions of its side), to pick among candidates.
EYE_IN_BOX = ((0.31, 0.38), (0.69, 0.38))


@dataclass(frozen=True)
class Detection:
    """A face: the centre, side and roll of its (square) detector box, in working-image pixels.

    ``kind`` is ``"frontal"`` or ``"profile"``; ``eyes`` is ``(2, 2)`` (the eye on
    the image's left first) or ``None``.
    """

    centre: np.ndarray
    size: float
    angle: float
    kind: str
    eyes: np.ndarray | None = None
    eye_size: float = 0.0

    @property
    def box(self) -> tuple[float, float, float, float]:
        """Axis-aligned ``(x, y, w, h)`` of the box (before its roll)."""
        h = self.size / 2
        return (float(self.centre[0] - h), float(self.centre[1] - h), float(self.size), float(self.size))


@lru_cache(maxsize=None)
def _cascade(name: str):
    import cv2

    path = cv2.data.haarcascades + name
    c = cv2.CascadeClassifier(path)
    if c.empty():
        raise RuntimeError(f"OpenCV cascade {path} could not be loaded")
    return c


def _rotate(grey: np.ndarray, angle: float):
    import cv2

    h, w = grey.shape
    m = cv2.getRotationMatrix2D((w / 2.0, h / 2.0), angle, 1.0)
    return cv2.warpAffine(grey, m, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE), m


def _overlap(a: Detection, b: Detection) -> bool:
    return np.linalg.norm(a.centre - b.centre) < 0.5 * max(a.size, b.size)


class FaceDetector:
    """Haar-cascade face (and eye) detector.

    Parameters
    ----------
    detect_side : int
        Longest side of the shrunk copy the face cascade runs on.
    min_face : float
        Smallest face, as a fraction of the shorter image side.
    find_eyes : bool
        Look for the eyes in each face box.
    """

    def __init__(self, detect_side: int = 320, min_face: float = 0.1, find_eyes: bool = True):
        self.detect_side = detect_side
        self.min_face = min_face
        self.find_eyes = find_eyes

    def detect(self, grey: np.ndarray) -> list[Detection]:
        """All faces in an 8-bit grey image, largest first."""
        import cv2

        h, w = grey.shape
        s = min(1.0, self.detect_side / max(h, w))
        small = cv2.resize(grey, (max(1, round(w * s)), max(1, round(h * s))), interpolation=cv2.INTER_AREA) \
            if s < 1 else grey
        s = small.shape[1] / w
        small = cv2.equalizeHist(small)
        min_px = max(20, int(self.min_face * min(small.shape)))
        found = self._frontal(small, min_px, "haarcascade_frontalface_default.xml")
        if not found:
            found = self._frontal(small, min_px, "haarcascade_frontalface_alt2.xml")
        if not found:
            for angle in ROLL_STEPS:
                found += self._frontal(small, min_px, "haarcascade_frontalface_default.xml", angle)
        if not found:
            found = self._profile(small, min_px)
        found = self._merge(found)
        out = []
        for d in found:
            d = Detection(d.centre / s, d.size / s, d.angle, d.kind)
            if self.find_eyes and d.kind == "frontal":
                d = self._with_eyes(grey, d)
            out.append(d)
        return sorted(out, key=lambda d: -d.size)

    # -- faces --------------------------------------------------------------
    def _frontal(self, small, min_px, cascade, angle: float = 0.0) -> list[Detection]:
        import cv2

        img, m = (small, None) if angle == 0 else _rotate(small, angle)
        boxes = _cascade(cascade).detectMultiScale(img, scaleFactor=1.1, minNeighbors=4, minSize=(min_px, min_px))
        out = []
        for x, y, bw, bh in (boxes if len(boxes) else []):
            c = np.array([x + bw / 2.0, y + bh / 2.0])
            if m is not None:
                inv = cv2.invertAffineTransform(m)
                c = inv[:, :2] @ c + inv[:, 2]
            # cv2 turns the image by +angle counter-clockwise as displayed (y down), so an upright
            # face in it was rolled clockwise by angle: +angle in Detection's convention
            # (positive = x axis turning towards +y).
            out.append(Detection(c, float(bw), angle, "frontal"))
        return out

    def _profile(self, small, min_px) -> list[Detection]:
        import cv2

        out = []
        cascade = _cascade("haarcascade_profileface.xml")
        w = small.shape[1]
        for flip in (False, True):
            img = cv2.flip(small, 1) if flip else small
            boxes = cascade.detectMultiScale(img, scaleFactor=1.1, minNeighbors=4, minSize=(min_px, min_px))
            for x, y, bw, bh in (boxes if len(boxes) else []):
                cx = x + bw / 2.0
                if flip:
                    cx = w - cx
                out.append(Detection(np.array([cx, y + bh / 2.0]), float(bw), 0.0, "profile"))
        return out

    @staticmethod
    def _merge(found: list[Detection]) -> list[Detection]:
        kept: list[Detection] = []
        for d in sorted(found, key=lambda d: -d.size):
            if not any(_overlap(d, k) for k in kept):
                kept.append(d)
        return kept

    # -- eyes ---------------------------------------------------------------
    def _with_eyes(self, grey: np.ndarray, d: Detection) -> Detection:
        """Look for each eye in its half of the upper face box (in the box's own, un-rolled frame)."""
        import cv2

        side = 96.0   # the eye search works on the face box scaled to this size
        scale = side / d.size
        a = np.radians(d.angle)
        # Similarity taking the box frame (origin top-left, side 96) to the image.
        rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]) / scale
        origin = d.centre - rot @ np.array([side / 2, side / 2])
        to_box = cv2.invertAffineTransform(np.column_stack([rot, origin]).astype(np.float64))
        crop = cv2.warpAffine(grey, to_box, (int(side), int(side * 0.62)), flags=cv2.INTER_AREA,
                              borderMode=cv2.BORDER_REPLICATE)
        crop = cv2.equalizeHist(crop)
        lo, hi = int(side * 0.12), int(side * 0.46)
        centres, sizes = [], []
        for x0, x1, expected in ((0, int(side * 0.58), EYE_IN_BOX[0]), (int(side * 0.42), int(side), EYE_IN_BOX[1])):
            best = None
            for name in ("haarcascade_eye.xml", "haarcascade_eye_tree_eyeglasses.xml"):
                eyes = _cascade(name).detectMultiScale(crop[:, x0:x1], 1.05, 1, minSize=(lo, lo), maxSize=(hi, hi))
                if len(eyes):
                    c = np.array([[x + x0 + w / 2.0, y + h / 2.0, w] for x, y, w, h in eyes])
                    k = int(np.argmin(np.linalg.norm(c[:, :2] - np.asarray(expected) * side, axis=1)))
                    best = c[k]
                    break
            if best is None:
                return d
            centres.append(best[:2])
            sizes.append(best[2])
        c = np.array(centres)
        dx, dy = c[1] - c[0]
        dist = np.hypot(dx, dy)
        if not (0.25 * side < dist < 0.65 * side) or abs(dy) > 0.3 * dist or max(sizes) > 1.8 * min(sizes):
            return d
        img_pts = c @ rot.T + origin
        return Detection(d.centre, d.size, d.angle, d.kind, img_pts, float(np.mean(sizes) / scale))
