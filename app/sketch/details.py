"""Detail strokes from the photo: hair and hat outline, ears, glasses, folds, wrinkles.

The lines an artist would draw are the thin dark structures of the picture.  A
difference of Gaussians (the core of XDoG, Winnemoeller et al. 2012) at a scale
tied to the face's size responds negatively on dark lines and on the dark side
of edges; thresholded inside the head region, thinned to a one-pixel skeleton
(Zhang-Suen) and traced, it gives candidate polylines.  What makes the result a
clean drawing rather than an edge map:

* the scale and threshold follow the face (the pen unit of ``face_scale``),
  with a stricter threshold on the skin, where texture is not worth a line,
  and hysteresis (as in Canny) so a line survives where its contrast dips;
* paths are joined where they continue each other (at junctions and across
  gaps of a few pixels), smoothed along their length and resampled; short and
  faint ones are dropped;
* nothing is traced where a feature stroke already draws (eyes, lips, nose base,
  jaw line), so no double lines;
* the pen thins and lightens with the line's contrast and fades out at the edge
  of the head region (a vignette instead of lines cut off short).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.landmarks.curves import resample_polyline, smooth_curve
from app.sketch.stroke import INK, Stroke
from app.sketch.trace import bridge_gaps, link_paths, trace_skeleton


@dataclass(frozen=True)
class DetailOptions:
    """Tuning of the detail tracer (defaults chosen by looking at portraits; units are pen units)."""

    sigma: float = 1.1               # DoG inner scale, pen units
    threshold: float = 0.02          # DoG response (contrast-normalised image) for a line outside the skin
    skin_threshold: float = 0.05     # ... and on the skin (wrinkles must be marked)
    weak: float = 0.55               # hysteresis: a line continues down to this fraction of its threshold
    bridge: float = 3.0              # gaps in a line bridged up to this length, pen units
    min_length: float = 9.0          # shortest kept path, pen units
    min_length_skin: float = 14.0
    smoothing: float = 1.3           # Gaussian smoothing along traced paths, pen units
    spacing: float = 2.0             # vertex spacing of detail strokes, pen units
    max_strokes: int = 260
    width: float = 1.5               # pen width of the strongest detail line, pen units
    skin_pen: float = 0.8            # ... times this on the skin
    skin_lighten: float = 0.1        # ... and this much lighter (0 ink .. 1 paper)


def _contrast_normalised(gray: np.ndarray, region: np.ndarray) -> np.ndarray:
    lo, hi = np.percentile(gray[region], [2, 98]) if region.any() else (0.0, 1.0)
    return np.clip((gray - lo) / max(hi - lo, 1e-3), 0.0, 1.0)


def _head_ellipse(geometry: np.ndarray) -> tuple[float, float, float, float]:
    """(cx, cy, rx, ry) of the head: an ellipse around the landmarks, reaching above the brows
    for hair and hats and out past the jaw for ears and hair on the sides."""
    g = np.asarray(geometry, dtype=float)
    lo, hi = g.min(0), g.max(0)
    fw, fh = hi - lo
    top, bottom = lo[1] - 0.85 * fh, hi[1] + 0.22 * fh
    # At least a pixel across: landmarks on one line (a wrong file) must not divide by zero.
    return 0.5 * (lo[0] + hi[0]), 0.5 * (top + bottom), max(0.7 * fw, 1.0), max(0.5 * (bottom - top), 1.0)


def head_region_box(geometry: np.ndarray, margin: float = 0.1) -> tuple[float, float, float, float]:
    """(x0, y0, x1, y1) around the head's ellipse, widened by ``margin`` of its size: everything
    the detail tracing looks at (its blurs reach a few pixels past the ellipse)."""
    cx, cy, rx, ry = _head_ellipse(geometry)
    pad = margin * max(rx, ry)
    return cx - rx - pad, cy - ry - pad, cx + rx + pad, cy + ry + pad


def head_region(geometry: np.ndarray, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Boolean head mask and a 0..1 fade (1 well inside, 0 at the border) of an image of ``shape``
    (the ellipse of ``head_region_box``)."""
    cx, cy, rx, ry = _head_ellipse(geometry)
    h, w = shape
    ys, xs = np.mgrid[0:h, 0:w].astype(np.float32)
    r = np.sqrt(((xs - cx) / rx) ** 2 + ((ys - cy) / ry) ** 2)
    mask = r < 1.0
    fade = np.clip((1.0 - r) / 0.18, 0.0, 1.0)
    return mask, fade


def _skin_mask(geometry: np.ndarray, shape) -> np.ndarray:
    """Inside the face outline (jaw closed over the brows): where texture is skin."""
    import cv2

    g = np.asarray(geometry, dtype=float)
    jaw = g[list(range(0, 15))]
    brows_top = np.vstack([g[15:19], g[19:20], g[23:28]])
    hull = np.vstack([jaw, brows_top[np.argsort(-brows_top[:, 0])]])
    mask = np.zeros(shape, np.uint8)
    cv2.fillPoly(mask, [np.round(hull).astype(np.int32)], 1)
    return mask.astype(bool)


def feature_exclusion(feature_strokes, shape, radius: float) -> np.ndarray:
    """Pixels within ``radius`` of a feature stroke (or inside a filled one): no detail there."""
    import cv2

    mask = np.zeros(shape, np.uint8)
    thick = max(1, int(round(2 * radius)))
    for s in feature_strokes:
        pts = np.round(s.points).astype(np.int32)
        if s.filled and len(pts) >= 3:
            cv2.fillPoly(mask, [pts], 1)
        cv2.polylines(mask, [pts], s.closed, 1, thick)
    return mask.astype(bool)


def _eye_and_mouth_mask(geometry: np.ndarray, shape, unit: float) -> np.ndarray:
    """The eye openings and lips, widened: their inner texture is drawn by the features."""
    import cv2

    g = np.asarray(geometry, dtype=float)
    mask = np.zeros(shape, np.uint8)
    for idx in (range(31, 39), range(40, 48), range(60, 72)):
        poly = smooth_curve(g[list(idx)], closed=True)
        cv2.fillPoly(mask, [np.round(poly).astype(np.int32)], 1)
    k = max(3, int(round(2.5 * unit)) | 1)
    return cv2.dilate(mask, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k))).astype(bool)


def detail_strokes(image: np.ndarray, geometry: np.ndarray, features=(), unit: float = 1.4,
                   options: DetailOptions | None = None) -> list[Stroke]:
    """Trace the detail strokes of a face photo (BGR or gray uint8) with face80 landmarks ``geometry``."""
    import cv2

    opt = options or DetailOptions()
    img = np.asarray(image)
    gray = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY) if img.ndim == 3 else img
    gray = gray.astype(np.float32) / 255.0
    shape = gray.shape
    region, fade = head_region(geometry, shape)
    gray = _contrast_normalised(gray, region)
    sigma = opt.sigma * unit
    dog = cv2.GaussianBlur(gray, (0, 0), sigma) - cv2.GaussianBlur(gray, (0, 0), 1.6 * sigma)
    skin = _skin_mask(geometry, shape)
    threshold = np.where(skin, opt.skin_threshold, opt.threshold)
    lines = _hysteresis(-dog, threshold, opt.weak) & region
    lines &= ~_eye_and_mouth_mask(geometry, shape, unit)
    if features:
        lines &= ~feature_exclusion(features, shape, 2.2 * unit)
    line_mask = lines.astype(np.uint8) * 255
    # Close pin holes so a line does not thin into a ladder of loops.
    line_mask = cv2.morphologyEx(line_mask, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8))
    skeleton = cv2.ximgproc.thinning(line_mask) > 0

    strength = np.clip(-dog / (2.5 * opt.threshold), 0.0, 1.0)
    candidates = []
    for path in bridge_gaps(link_paths(trace_skeleton(skeleton)), opt.bridge * unit):
        if len(path) < 3:
            continue
        length = float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
        ix, iy = path[:, 0].astype(int), path[:, 1].astype(int)
        on_skin = bool(skin[iy, ix].mean() > 0.5)
        shortest = (opt.min_length_skin if on_skin else opt.min_length) * unit
        if length < shortest:
            continue
        s = strength[iy, ix]
        f = fade[iy, ix]
        score = length * float(s.mean()) * float(f.mean())
        candidates.append((score, path, s, f, shortest, on_skin))
    candidates.sort(key=lambda c: -c[0])
    strokes = []
    for score, path, s, f, shortest, on_skin in candidates[:opt.max_strokes]:
        stroke = _pen_stroke(path, s, f, unit, opt, on_skin)
        if stroke is not None and stroke.length() >= shortest:   # smoothing shortens staircases
            strokes.append(stroke)
    return strokes


def _smooth_path(path: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian smoothing of a traced path along its length (pixel staircases become curves).

    The kernel reaches four sigmas and the ends repeat, as ``scipy.ndimage.gaussian_filter1d``
    with ``mode="nearest"`` (the same values to 1e-14); OpenCV's, because ``scipy.ndimage``
    costs 0.3 s to import on a one-photo command.
    """
    import cv2

    if len(path) < 4 or sigma <= 0:
        return path.astype(float)
    radius = int(4.0 * sigma + 0.5)
    return cv2.GaussianBlur(np.ascontiguousarray(path, dtype=float), (1, 2 * radius + 1), sigmaX=0,
                            sigmaY=sigma, borderType=cv2.BORDER_REPLICATE)


def _hysteresis(response: np.ndarray, strong: np.ndarray, weak_ratio: float) -> np.ndarray:
    """Pixels above ``weak_ratio * strong`` connected to a pixel above ``strong`` (as Canny does):
    faint texture is dropped while a line stays whole where its contrast dips."""
    import cv2

    weak = (response > weak_ratio * strong).astype(np.uint8)
    n, labels = cv2.connectedComponents(weak, connectivity=8)
    seeded = np.zeros(n, bool)
    seeded[np.unique(labels[response > strong])] = True
    seeded[0] = False
    return seeded[labels]


def _pen_stroke(path: np.ndarray, strength: np.ndarray, fade: np.ndarray, unit: float,
                opt: DetailOptions, on_skin: bool = False) -> Stroke | None:
    """Smooth, resample and dress one traced path as a tapered pen stroke.

    Lines on the skin (folds, wrinkles) are drawn lighter and finer than outlines
    (hair, hat, ears), so the face's own features keep the strongest lines.
    """
    smooth = _smooth_path(path, opt.smoothing * unit)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(smooth, axis=0), axis=1))])
    if arc[-1] <= 0:
        return None
    n = int(np.clip(np.ceil(arc[-1] / (opt.spacing * unit)) + 1, 3, 600))
    points = resample_polyline(smooth, n)
    # Carry strength and fade along the path by arc length.
    at = np.linspace(0.0, arc[-1], n)
    s = np.interp(at, arc, _smooth1d(strength))
    f = np.interp(at, arc, fade)
    u = np.linspace(0.0, 1.0, n)
    taper = np.minimum(1.0, np.minimum(u, 1 - u) * arc[-1] / (4.0 * unit)) ** 0.7 * 0.8 + 0.2
    skin_pen = opt.skin_pen if on_skin else 1.0
    widths = opt.width * unit * taper * (0.45 + 0.55 * s) * f * skin_pen
    mean_s = float(np.mean(s * f))
    level = 0.52 - 0.45 * mean_s + (opt.skin_lighten if on_skin else 0.0)  # weaker lines: lighter greys
    colour = tuple(float(c + (1 - c) * level) for c in INK)
    return Stroke(points, widths, colour, name="detail")


def _smooth1d(values: np.ndarray, k: int = 5) -> np.ndarray:
    if len(values) < k:
        return values.astype(float)
    kernel = np.ones(k) / k
    return np.convolve(np.pad(values.astype(float), k // 2, mode="edge"), kernel, mode="valid")
