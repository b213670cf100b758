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
    p0, p1, p2, p3 = ext[:segments], ext[1:segments + 1], ext[2:segments + 2], ext[3:segments + 3]

    def knot(a, b):
        return np.sqrt(np.linalg.norm(b - a, axis=1)) + _EPS

    t1 = knot(p0, p1)
    t2 = t1 + knot(p1, p2)
    t3 = t2 + knot(p2, p3)
    s = np.linspace(0.0, 1.0, samples_per_segment, endpoint=False)
    # t runs over [t1, t2] for each segment: shape (segments, samples, 1)
    t = (t1[:, None] + s[None, :] * (t2 - t1)[:, None])[..., None]
    t0_, t1_, t2_, t3_ = 0.0, t1[:, None, None], t2[:, None, None], t3[:, None, None]
    P0, P1, P2, P3 = (q[:, None, :] for q in (p0, p1, p2, p3))
    a1 = (t1_ - t) / (t1_ - t0_) * P0 + (t - t0_) / (t1_ - t0_) * P1
    a2 = (t2_ - t) / (t2_ - t1_) * P1 + (t - t1_) / (t2_ - t1_) * P2
    a3 = (t3_ - t) / (t3_ - t2_) * P2 + (t - t2_) / (t3_ - t2_) * P3
    b1 = (t2_ - t) / (t2_ - t0_) * a1 + (t - t0_) / (t2_ - t0_) * a2
    b2 = (t3_ - t) / (t3_ - t1_) * a2 + (t - t1_) / (t3_ - t1_) * a3
    c = (t2_ - t) / (t2_ - t1_) * b1 + (t - t1_) / (t2_ - t1_) * b2
    dense = c.reshape(-1, p.shape[1])
    if not closed:
        dense = np.vstack([dense, p[-1]])
    return dense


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
