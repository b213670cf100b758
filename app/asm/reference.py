"""The search frame: the model's mean shape at a fixed size, at each pyramid level.

Search and training never look at the photo directly: the face is first warped
(by the similarity that takes the current shape onto the mean) into a small
upright image where the outer eye corners are ``eye_corner_px`` apart at level
0 and half as far at each coarser level.  Descriptors then need no rotation or
scale invariance, and one set of per-level appearance models serves every face.
"""

from __future__ import annotations

import numpy as np

from app.geometry import Similarity, fit_similarity


class ImagePyramid:
    """Halvings of a grey image (float32), made on demand, to warp from without aliasing."""

    def __init__(self, grey: np.ndarray):
        self.levels = [np.asarray(grey, np.float32)]

    def level(self, j: int) -> np.ndarray:
        import cv2

        while len(self.levels) <= j:
            prev = self.levels[-1]
            if min(prev.shape) < 8:
                break
            self.levels.append(cv2.pyrDown(prev))
        return self.levels[min(j, len(self.levels) - 1)]


class ReferenceFrame:
    """Placement of the mean shape in the search image of every level.

    Parameters
    ----------
    mean_shape : (N, 2) array (any scale; centred and scaled here)
    eye_corner_indices : the two outer eye corners
    eye_corner_px : their distance at level 0
    n_levels : pyramid levels (each half the size of the previous)
    margin : frame size around the mean shape's extent, in eye-corner distances
    """

    def __init__(self, mean_shape: np.ndarray, eye_corner_indices, eye_corner_px: float = 72.0,
                 n_levels: int = 3, margin: float = 0.45):
        m = np.asarray(mean_shape, dtype=float)
        i, j = eye_corner_indices
        d = np.linalg.norm(m[i] - m[j])
        m = (m - m.mean(0)) / d * eye_corner_px
        lo, hi = m.min(0) - margin * eye_corner_px, m.max(0) + margin * eye_corner_px
        size = np.ceil((hi - lo) / 2 ** (n_levels - 1)) * 2 ** (n_levels - 1)
        self.shape0 = m - lo
        self.size0 = size.astype(int)        # (w, h) at level 0
        self.eye_corner_px = eye_corner_px
        self.n_levels = n_levels

    def scale(self, level: int) -> float:
        return 0.5 ** level

    def mean_at(self, level: int) -> np.ndarray:
        return self.shape0 * self.scale(level)

    def size(self, level: int) -> tuple[int, int]:
        w, h = self.size0 * self.scale(level)
        return int(w), int(h)

    def pose(self, shape_image: np.ndarray, level: int, weights=None) -> Similarity:
        """The similarity taking image coordinates into level coordinates, fitted on ``shape_image``."""
        return fit_similarity(shape_image, self.mean_at(level), weights)

    def warp(self, pyramid: ImagePyramid, to_level: Similarity, level: int) -> np.ndarray:
        """The level's search image: the photo seen through ``to_level`` (float32)."""
        import cv2

        scale = float(to_level.scale)
        j = int(np.floor(np.log2(1.0 / scale))) if scale < 1.0 else 0
        j = max(j, 0)
        src = pyramid.level(j)
        f = 2.0 ** (len(pyramid.levels[: j + 1]) - 1)   # the pyramid may stop early on tiny images
        m = to_level.matrix * f
        t = np.asarray(to_level.t, float)
        affine = np.column_stack([m, t]).astype(np.float64)
        w, h = self.size(level)
        return cv2.warpAffine(src, affine, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
