"""Smooth curves through landmarks, and resampling along them.

One implementation serves drawing (editor, sketch) and layout conversion.  The
curve is a centripetal Catmull-Rom spline (alpha = 1/2): an interpolating cubic
that passes through every landmark and, unlike the uniform variant, makes no
cusps or self-loops when neighbouring points are unevenly spaced -- as lid and
lip points are when an eye closes or a mouth opens.
"""

from __future__ import annotations

import numpy as np

_EPS = 1e-9


def smooth_curve(points: np.ndarray, closed: bool = False, samples_per_segment: int = 8) -> np.ndarray:
    """Dense polyline of the centripetal Catmull-Rom spline through ``points``.

    Parameters
    ----------
    points : (M, D) array (2-D image points; 3-D for the simulator's faces)
    closed : bool
        Join the last point back to the first.
    samples_per_segment : int
        Samples between consecutive control points.

    Returns
    -------
    (K, D) array, starting at ``points[0]``; for open curves it ends at
    ``points[-1]``, for closed ones it ends just before returning to ``points[0]``.

    Each segment is the cubic Hermite curve whose end tangents are the centripetal
    Catmull-Rom tangents (Yuksel et al. 2011), so the samples are one matrix product
    with fixed Hermite weights: the editor draws nine of these every mouse move.
    """
    p = np.asarray(points, dtype=float)
    m = len(p)
    if m < 3:
        return p.copy()
    if closed:
        ext = np.vstack([p[-1], p, p[0], p[1]])
    else:
        # Reflect the end points so that the first and last segments are curved naturally.
        ext = np.vstack([2 * p[0] - p[1], p, 2 * p[-1] - p[-2]])
    segments = m if closed else m - 1
    # Centripetal knot intervals: sqrt of the chord lengths.
    d = np.sqrt(np.linalg.norm(np.diff(ext, axis=0), axis=1)) + _EPS      # (segments + 2,)
    p0, p1, p2, p3 = ext[:segments], ext[1:segments + 1], ext[2:segments + 2], ext[3:segments + 3]
    d0, d1, d2 = d[:segments, None], d[1:segments + 1, None], d[2:segments + 2, None]
    # Tangents at p1 and p2 in the segment's own parameter (scaled by its interval d1).
    m1 = ((p1 - p0) / d0 - (p2 - p0) / (d0 + d1) + (p2 - p1) / d1) * d1
    m2 = ((p2 - p1) / d1 - (p3 - p1) / (d1 + d2) + (p3 - p2) / d2) * d1
    weights = _hermite_weights(samples_per_segment)                          # (S, 4)
    stacked = np.stack([p1, m1, p2, m2], axis=1)                             # (segments, 4, D)
    dense = (weights[None] @ stacked).reshape(-1, p.shape[1])
    if not closed:
        dense = np.vstack([dense, p[-1]])
    return dense


_HERMITE: dict[int, np.ndarray] = {}


def _hermite_weights(samples: int) -> np.ndarray:
    """Cubic Hermite basis (h00, h10, h01, h11) at ``samples`` parameters in [0, 1)."""
    if samples not in _HERMITE:
        s = np.linspace(0.0, 1.0, samples, endpoint=False)
        s2, s3 = s * s, s * s * s
        _HERMITE[samples] = np.column_stack([2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2])
    return _HERMITE[samples]


def resample_polyline(polyline: np.ndarray, n: int, closed: bool = False) -> np.ndarray:
    """``n`` points equally spaced by arc length along a polyline.

    For an open polyline the first and last points are kept; for a closed one the
    first point is kept and the spacing wraps around.
    """
    pts = np.asarray(polyline, dtype=float)
    if closed:
        pts = np.vstack([pts, pts[:1]])
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    total = cum[-1]
    if total < _EPS:
        return np.repeat(pts[:1], n, axis=0)
    targets = np.linspace(0.0, total, n, endpoint=not closed)
    return np.column_stack([np.interp(targets, cum, pts[:, k]) for k in range(pts.shape[1])])


def resample_curve(points: np.ndarray, n: int, closed: bool = False) -> np.ndarray:
    """``n`` points equally spaced along the smooth curve through ``points``."""
    return resample_polyline(smooth_curve(points, closed, samples_per_segment=16), n, closed)
