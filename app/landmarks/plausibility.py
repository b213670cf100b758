"""Is a face geometrically possible?  The checks behind the naturalness test (``--wild``).

A face is implausible when a brow crosses into its eye, an upper lid falls
below its lower lid, the lips cross, or the jaw contour folds.  All tests run
in the face's own frame (x along the eye-corner line, y down), so they hold at
any rotation and scale, and use the layout's components, ``opposing`` pairs and
anatomy, so they work for every built-in layout.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from app.landmarks.registry import get_layout

CHECKS = ("brow_crosses_eye", "lids_cross", "lips_cross", "contour_folds")


def face_frame(shape: np.ndarray, layout) -> np.ndarray:
    """``shape`` rotated so the outer eye corners are level, in units of their distance."""
    lay = get_layout(layout)
    right, left = lay.eye_corner_indices()
    across = shape[left] - shape[right]
    iod = np.linalg.norm(across)
    if iod < 1e-9:
        return np.zeros_like(shape)
    c, s = across / iod
    rot = np.array([[c, s], [-s, c]])
    return (shape - 0.5 * (shape[left] + shape[right])) @ rot.T / iod


@lru_cache(maxsize=None)
def _plan(layout_name: str):
    """Index arrays of the checks for one layout (built once)."""
    lay = get_layout(layout_name)
    sides = [(np.array(lay.components[b]), np.array(lay.components[e])) for b, e in (("RB", "RE"), ("LB", "LE"))]
    lid_pairs = np.array([p for name, pairs in lay.opposing.items() if "lids" in name for p in pairs],
                         dtype=np.intp).reshape(-1, 2)
    lip_pairs = np.array([p for name, pairs in lay.opposing.items() if "lids" not in name for p in pairs],
                         dtype=np.intp).reshape(-1, 2)
    curve = next((c for c in lay.curves if c.name == "contour"), None)
    contour = np.array(curve.indices) if curve is not None and len(curve.indices) >= 4 else None
    chin_lip = ((lay.anatomy["chin"], lay.anatomy["lower_lip_bottom"])
                if "chin" in lay.anatomy and "lower_lip_bottom" in lay.anatomy else None)
    return lay, sides, lid_pairs, lip_pairs, contour, chin_lip


def violations(shape: np.ndarray, layout="face80", tolerance: float = 0.01) -> dict[str, bool]:
    """Which checks ``shape`` fails (``tolerance`` in eye-corner distances, about 1 mm).

    The tolerance absorbs marking noise: touching lips or a closed eye are fine, a
    lid or lip more than a millimetre through its opposite is not.
    """
    lay, sides, lid_pairs, lip_pairs, contour, chin_lip = _plan(get_layout(layout).name)
    f = face_frame(np.asarray(shape, dtype=float), lay)
    out = {name: False for name in CHECKS}
    for brow_idx, eye_idx in sides:
        # The brow's lowest point must stay above the eye's highest point where they overlap in x.
        b, e = f[brow_idx], f[eye_idx]
        lo, hi = max(b[:, 0].min(), e[:, 0].min()), min(b[:, 0].max(), e[:, 0].max())
        if hi > lo:
            b_in = b[(b[:, 0] >= lo) & (b[:, 0] <= hi), 1]
            e_in = e[(e[:, 0] >= lo) & (e[:, 0] <= hi), 1]
            if len(b_in) and len(e_in) and b_in.max() > e_in.min() + tolerance:
                out["brow_crosses_eye"] = True
    if len(lid_pairs):
        out["lids_cross"] = bool(np.any(f[lid_pairs[:, 0], 1] > f[lid_pairs[:, 1], 1] + tolerance))
    if len(lip_pairs):
        out["lips_cross"] = bool(np.any(f[lip_pairs[:, 0], 1] > f[lip_pairs[:, 1], 1] + tolerance))
    out["contour_folds"] = _contour_folds(f, contour, chin_lip)
    return out


def is_plausible(shape: np.ndarray, layout="face80") -> bool:
    return not any(violations(shape, layout).values())


def _any_segments_cross(c: np.ndarray) -> bool:
    """Does the open polyline ``c`` (M, 2) cross itself (non-adjacent segments only)?"""
    p1, p2 = c[:-1], c[1:]
    n = len(p1)
    i, j = np.triu_indices(n, k=2)
    a1, a2, b1, b2 = p1[i], p2[i], p1[j], p2[j]

    def orient(p, q, r):
        return (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])

    d1, d2 = orient(b1, b2, a1), orient(b1, b2, a2)
    d3, d4 = orient(a1, a2, b1), orient(a1, a2, b2)
    return bool(np.any((d1 * d2 < 0) & (d3 * d4 < 0)))


def _contour_folds(f: np.ndarray, contour, chin_lip) -> bool:
    """The jaw folds when it intersects itself, turns back on itself, or rises above the lower lip."""
    if contour is None:
        return False
    c = f[contour]
    if _any_segments_cross(c):
        return True
    seg = np.diff(c, axis=0)
    # Turning back: consecutive segments pointing in opposite directions.
    norms = np.linalg.norm(seg, axis=1)
    dots = (seg[:-1] * seg[1:]).sum(1) / (norms[:-1] * norms[1:] + 1e-12)
    if np.any(dots < -0.5):
        return True
    if chin_lip is not None and f[chin_lip[0], 1] < f[chin_lip[1], 1]:
        return True
    return False
