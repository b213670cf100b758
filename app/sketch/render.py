"""Anti-aliased rasterisation of a sketch into an image of any size.

Strokes are painted first to last as filled outlines (``app.sketch.outline``)
with OpenCV's anti-aliased polygon filler at 1/16-pixel precision.  The canvas is
white paper, any colour, a transparent sheet (BGRA, straight alpha), or a
picture to draw over (the warped photo).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from app.sketch.outline import outlines
from app.sketch.stroke import Sketch
from app.sketch.view import View

_SHIFT = 4
MIN_WIDTH = 0.75   # output pixels: thinner pens are drawn at this width so they stay visible
# OpenCV's anti-aliased filler paints about 0.67 px beyond every polygon edge (measured: a
# band of width w covers w + 1.35 px), and a band thinner than a pixel still covers ~1.8 px.
# Pens are narrowed by the growth, and pens too thin for that are drawn at the thinnest
# band in a lighter ink carrying the same amount of it, so the picture matches the SVG.
FILL_GROWTH = 1.35
THINNEST_BAND = 0.4
THIN_COVERAGE = 1.77


@lru_cache(maxsize=1024)
def _bgr(colour) -> tuple[int, int, int]:
    r, g, b = (int(round(255 * c)) for c in colour)
    return b, g, r


def blank_canvas(size, background="white") -> np.ndarray:
    """A canvas of ``size = (width, height)``: ``"white"``, ``"transparent"`` (BGRA) or an RGB colour in [0, 1]."""
    w, h = int(size[0]), int(size[1])
    if isinstance(background, str):
        if background == "transparent":
            return np.zeros((h, w, 4), np.uint8)
        if background != "white":
            raise ValueError(f"unknown background {background!r} (white, transparent, or an RGB colour)")
        return np.full((h, w, 3), 255, np.uint8)
    return np.full((h, w, 3), _bgr(background), np.uint8)


def render(sketch: Sketch, view: View | None = None, background="white",
           min_width: float = MIN_WIDTH) -> np.ndarray:
    """Paint ``sketch`` as seen through ``view`` (default: the photo's own pixels).

    Parameters
    ----------
    background : ``"white"``, ``"transparent"``, an RGB colour in [0, 1], or a BGR uint8 image
        of the view's size to draw over (copied, not modified).

    Returns
    -------
    (H, W, 3) BGR uint8, or (H, W, 4) BGRA with straight alpha for ``"transparent"``.
    """
    import cv2

    view = view or View.identity(sketch.size)
    w, h = view.size
    if isinstance(background, np.ndarray):
        if background.shape[:2] != (h, w) or background.dtype != np.uint8 or background.ndim != 3:
            raise ValueError(f"background image must be {h} x {w} x 3 uint8, got {background.shape} {background.dtype}")
        canvas = background[..., :3].copy()
    else:
        canvas = blank_canvas((w, h), background)
    transparent = canvas.shape[2] == 4
    scale = float(1 << _SHIFT)
    strokes = sketch.strokes
    # Fixed-point coordinates of the whole frame at once; pen outlines in one batch.
    fixed = view.scale * scale
    offset = np.asarray(view.offset) * scale + 0.5   # + 0.5: astype truncates, we want rounding
    points = [s.points * fixed + offset for s in strokes]
    inked = [s.inked for s in strokes]
    pen_strokes = [s for s, i in zip(strokes, inked) if i]
    counts = [len(s) for s in pen_strokes]
    if pen_strokes:
        pen_px = np.maximum(np.concatenate([s.widths for s in pen_strokes]) * view.scale, min_width)
        band_px = np.maximum(pen_px - FILL_GROWTH, THINNEST_BAND)
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        n = np.asarray(counts, dtype=float)
        mean_pen, mean_band = np.add.reduceat(pen_px, starts) / n, np.add.reduceat(band_px, starts) / n
        # ink of each pen relative to what the narrowed band paints (1 unless the pen is very thin)
        strength = iter(np.minimum(1.0, mean_pen / np.maximum(mean_band + FILL_GROWTH, THIN_COVERAGE)).tolist())
        band_px = band_px * scale
        ends = np.cumsum(counts).tolist()
        bands = [band_px[lo:hi] for lo, hi in zip([0] + ends[:-1], ends)]
    else:
        strength, bands = iter(()), []
    pens = iter(outlines([p for p, i in zip(points, inked) if i], bands, [s.closed for s in pen_strokes]))
    for stroke, pts, has_pen in zip(strokes, points, inked):
        colour = _bgr(stroke.colour) + ((255,) if transparent else ())
        if stroke.filled and len(pts) >= 3:
            cv2.fillPoly(canvas, [pts.astype(np.int32)], colour, cv2.LINE_AA, _SHIFT)
        if has_pen:
            k = next(strength)
            ink = colour if k >= 1.0 else tuple(int(round(255 - (255 - c) * k)) for c in colour[:3]) + colour[3:]
            for polygon in next(pens):
                cv2.fillPoly(canvas, [polygon.astype(np.int32)], ink, cv2.LINE_AA, _SHIFT)
    if transparent:
        # The filler blends every channel the same way, so colours come out premultiplied.
        alpha = canvas[..., 3:4].astype(np.float32)
        with np.errstate(invalid="ignore", divide="ignore"):
            straight = np.where(alpha > 0, canvas[..., :3] * (255.0 / np.maximum(alpha, 1)), 0)
        canvas[..., :3] = np.clip(np.round(straight), 0, 255).astype(np.uint8)
    return canvas
