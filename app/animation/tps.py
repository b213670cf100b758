"""Thin-plate spline interpolation of control displacements (a baseline with no face model).

Bookstein's TPS, U(r) = r^2 log r, interpolates the controls' displacements over
the plane and moves every other landmark by the interpolated field -- SciPy's
``RBFInterpolator`` with the thin-plate kernel and its affine part.  With fewer
than three controls, or all on one line, the affine part is undetermined; it is
then reduced to the mean displacement (a translation), the least-committal choice.
"""

from __future__ import annotations

import numpy as np


def tps_warp(sources: np.ndarray, targets: np.ndarray, points: np.ndarray, regularisation: float = 1e-8) -> np.ndarray:
    """Move ``points`` by the TPS that takes ``sources`` (K, 2) to ``targets`` (K, 2).

    ``regularisation`` is the spline's smoothing (0: exact interpolation), relative to the
    square of the controls' extent so that it means the same at any photo size.
    """
    from scipy.interpolate import RBFInterpolator

    src = np.asarray(sources, dtype=float)
    disp = np.asarray(targets, dtype=float) - src
    pts = np.asarray(points, dtype=float)
    k = len(src)
    if k == 0:
        return pts.copy()
    if k < 3 or np.linalg.matrix_rank(np.column_stack([np.ones(k), src - src.mean(0)]), tol=1e-9) < 3:
        return pts + disp.mean(0)
    scale = np.ptp(src, axis=0).max() or 1.0
    spline = RBFInterpolator(src / scale, disp, kernel="thin_plate_spline", degree=1, smoothing=regularisation)
    return pts + spline(pts / scale)
