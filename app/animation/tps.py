"""Thin-plate spline interpolation of control displacements (a baseline with no face model).

Bookstein's TPS, U(r) = r^2 log r, interpolates the controls' displacements over
the plane and moves every other landmark by the interpolated field.  With fewer
than three controls the affine part is undetermined; it is then reduced to the
mean displacement (a translation), the least-committal choice.
"""

from __future__ import annotations

import numpy as np


def _kernel(r2: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        k = 0.5 * r2 * np.log(r2)
    return np.nan_to_num(k, nan=0.0, posinf=0.0, neginf=0.0)


def tps_warp(sources: np.ndarray, targets: np.ndarray, points: np.ndarray, regularisation: float = 1e-8) -> np.ndarray:
    """Move ``points`` by the TPS that takes ``sources`` (K, 2) to ``targets`` (K, 2)."""
    src = np.asarray(sources, dtype=float)
    disp = np.asarray(targets, dtype=float) - src
    pts = np.asarray(points, dtype=float)
    k = len(src)
    if k == 0:
        return pts.copy()
    if k < 3 or np.linalg.matrix_rank(np.column_stack([np.ones(k), src - src.mean(0)]), tol=1e-9) < 3:
        return pts + disp.mean(0)
    scale = np.ptp(src, axis=0).max() or 1.0
    s = (src - src.mean(0)) / scale
    p = (pts - src.mean(0)) / scale
    d2 = ((s[:, None] - s[None]) ** 2).sum(-1)
    kmat = _kernel(d2) + regularisation * np.eye(k)
    pmat = np.column_stack([np.ones(k), s])
    system = np.zeros((k + 3, k + 3))
    system[:k, :k] = kmat
    system[:k, k:] = pmat
    system[k:, :k] = pmat.T
    rhs = np.zeros((k + 3, 2))
    rhs[:k] = disp
    coef = np.linalg.lstsq(system, rhs, rcond=None)[0]
    w, a = coef[:k], coef[k:]
    kp = _kernel(((p[:, None] - s[None]) ** 2).sum(-1))
    return pts + kp @ w + np.column_stack([np.ones(len(p)), p]) @ a
