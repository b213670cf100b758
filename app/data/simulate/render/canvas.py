"""The canonical canvas: a pixel grid over the face's own frame (millimetres).

The renderer paints colour, height and material maps of a face in the
simulator's canonical frame (origin between the inner eye corners, x towards
the subject's left, y down, z towards the viewer) and only then warps them into
the photo.  ``Canvas`` converts between millimetres and canvas pixels and draws
smooth anti-aliased shapes through landmark points.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.landmarks.curves import smooth_curve

_SHIFT = 3  # sub-pixel bits for cv2's anti-aliased drawing


@dataclass(frozen=True)
class Canvas:
    """``width`` x ``height`` pixels covering millimetres from ``(x0, y0)`` at ``k`` px/mm."""

    k: float
    x0: float
    y0: float
    width: int
    height: int

    @staticmethod
    def covering(x_range: tuple[float, float], y_range: tuple[float, float], k: float) -> "Canvas":
        w = int(np.ceil((x_range[1] - x_range[0]) * k))
        h = int(np.ceil((y_range[1] - y_range[0]) * k))
        return Canvas(float(k), float(x_range[0]), float(y_range[0]), w, h)

    def px(self, mm: np.ndarray) -> np.ndarray:
        """Canvas pixel coordinates of points in millimetres (only x, y are used)."""
        p = np.asarray(mm, dtype=float)[..., :2]
        return (p - (self.x0, self.y0)) * self.k

    def mm_grid(self) -> tuple[np.ndarray, np.ndarray]:
        """Millimetre coordinates (x, y) of every pixel centre, each (height, width)."""
        xs = self.x0 + (np.arange(self.width) + 0.5) / self.k
        ys = self.y0 + (np.arange(self.height) + 0.5) / self.k
        return np.meshgrid(xs.astype(np.float32), ys.astype(np.float32))

    def blank(self, channels: int = 0, value: float = 0.0) -> np.ndarray:
        shape = (self.height, self.width) if channels == 0 else (self.height, self.width, channels)
        return np.full(shape, value, np.float32)

    def mask(self, outline_mm: np.ndarray, closed: bool = True, smooth: bool = True,
             thickness: float = 0.0, blur_mm: float = 0.0) -> np.ndarray:
        """A float mask (0..1) of a filled outline, or of a stroke ``thickness`` mm wide."""
        import cv2

        pts = np.asarray(outline_mm, dtype=float)[:, :2]
        if smooth and len(pts) >= 3:
            pts = smooth_curve(pts, closed=closed, samples_per_segment=8)
        px = self.px(pts)
        t = max(1, int(round(thickness * self.k))) if thickness > 0 else 0
        # Draw and blur only the shape's neighbourhood; the rest of the canvas stays zero.
        margin = int(np.ceil(3 * blur_mm * self.k)) + t + 2
        x0, y0 = np.floor(px.min(0)).astype(int) - margin
        x1, y1 = np.ceil(px.max(0)).astype(int) + margin
        x0, y0 = max(x0, 0), max(y0, 0)
        x1, y1 = min(x1, self.width), min(y1, self.height)
        out = np.zeros((self.height, self.width), np.float32)
        if x1 <= x0 or y1 <= y0:
            return out
        m = np.zeros((y1 - y0, x1 - x0), np.uint8)
        fixed = np.round((px - (x0, y0)) * (1 << _SHIFT)).astype(np.int32)
        if t:
            cv2.polylines(m, [fixed], closed, 255, t, cv2.LINE_AA, _SHIFT)
        else:
            cv2.fillPoly(m, [fixed], 255, cv2.LINE_AA, _SHIFT)
        crop = m.astype(np.float32) / 255.0
        if blur_mm > 0:
            crop = cv2.GaussianBlur(crop, (0, 0), blur_mm * self.k)
        out[y0:y1, x0:x1] = crop
        return out

    def ellipse_mask(self, centre_mm, axes_mm, angle_deg: float = 0.0, blur_mm: float = 0.0) -> np.ndarray:
        c = np.asarray(centre_mm, float)[:2]
        a, b = float(axes_mm[0]), float(axes_mm[1])
        t = np.linspace(0, 2 * np.pi, 32, endpoint=False)
        ang = np.radians(angle_deg)
        x, y = a * np.cos(t), b * np.sin(t)
        pts = c + np.column_stack([x * np.cos(ang) - y * np.sin(ang), x * np.sin(ang) + y * np.cos(ang)])
        return self.mask(pts, closed=True, smooth=False, blur_mm=blur_mm)

    def blur(self, image: np.ndarray, sigma_mm: float) -> np.ndarray:
        import cv2

        if sigma_mm <= 0:
            return image
        return cv2.GaussianBlur(image, (0, 0), sigma_mm * self.k)


def support(mask: np.ndarray) -> tuple[slice, slice]:
    """The rows and columns where ``mask`` is non-zero (so painting can skip the rest)."""
    rows = np.flatnonzero(mask.max(1) > 1e-4)
    if len(rows) == 0:
        return slice(0, 0), slice(0, 0)
    cols = np.flatnonzero(mask[rows[0]:rows[-1] + 1].max(0) > 1e-4)
    return slice(rows[0], rows[-1] + 1), slice(cols[0], cols[-1] + 1)


def blend(image: np.ndarray, mask: np.ndarray, colour, alpha: float = 1.0) -> np.ndarray:
    """``image`` with ``colour`` (a triple or an image) painted through ``mask``, in place."""
    rs, cs = support(mask)
    m = (mask[rs, cs] * np.float32(alpha))[..., None]
    colour = np.asarray(colour, np.float32)
    if colour.ndim == 3:
        colour = colour[rs, cs]
    part = image[rs, cs]
    part *= 1.0 - m
    part += m * colour
    return image


def darken(shade: np.ndarray, mask: np.ndarray, amount: float) -> np.ndarray:
    """``shade *= 1 - amount * mask``, in place, where the mask is non-zero."""
    rs, cs = support(mask)
    shade[rs, cs] *= 1.0 - np.float32(amount) * mask[rs, cs]
    return shade
