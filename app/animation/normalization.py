"""Normalisation of faces for training and solving (paper Sect. 5).

Two steps, both similarity transforms from ``app.geometry``:

1. every training expression is aligned to its own neutral by the four eye corners,
   which do not move with expression, so head motion between the two photos is
   removed and only facial motion is left;
2. in every node of the face tree, the similarity that maps *the neutral's* node
   points onto the node's mean neutral is applied to both faces.  Because the
   transform is estimated on the neutral only, local rigid motion of the node (a
   brow lifting as a whole) survives in the motion ``X_rm = X_E - X_0``.

Units: the global mean neutral has an outer-eye-corner distance of 1, so every
node frame is in eye-corner distances; error figures and variances are in that unit.
"""

from __future__ import annotations

import numpy as np

from app.geometry import Similarity, fit_similarity, procrustes_mean
from app.landmarks import Layout

def align_expressions(neutral: np.ndarray, expression: np.ndarray, layout: Layout) -> np.ndarray:
    """Expressions (K, N, 2) aligned onto their neutrals by the eye corners."""
    return layout.align_by_eye_corners(expression, neutral)


def mean_neutral_shape(neutrals: np.ndarray, layout: Layout) -> np.ndarray:
    """Procrustes mean of the neutrals, upright, centred, outer-eye-corner distance 1."""
    mean, _ = procrustes_mean(neutrals)
    return layout.eye_frame(mean).apply(mean)


def node_transforms(neutral: np.ndarray, node_indices: np.ndarray, node_mean: np.ndarray) -> Similarity:
    """Similarities mapping each neutral's node points onto the node's mean neutral.

    ``neutral`` is one face (N, 2) or a batch (K, N, 2); the result broadcasts the same way.
    """
    return fit_similarity(neutral[..., node_indices, :], node_mean)


def check_face(neutral: np.ndarray, layout: Layout, what: str = "neutral") -> np.ndarray:
    """Validate a face (N, 2): finite, right size, not degenerate."""
    x = np.asarray(neutral, dtype=float)
    if x.shape != (layout.n_points, 2):
        raise ValueError(f"{what} must be ({layout.n_points}, 2) for layout {layout.name}, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{what} contains NaN or infinite coordinates")
    right, left = layout.outer_eye_corners()
    spread = np.ptp(x, axis=0).max()
    if spread <= 1e-9 or np.linalg.norm(x[left] - x[right]) <= 1e-6 * max(spread, 1.0):
        raise ValueError(f"{what} is degenerate (all points equal or eye corners coincide)")
    return x


def check_controls(controls, n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Validate drags {point index: (x, y)}: integer indices in range, finite pairs.

    Returns the indices, sorted, and their targets ``(K,), (K, 2)``.  A drag of the editor
    checks a dozen controls on every mouse move, so the common case is a few array
    operations; anything odd is re-read item by item for a message that names it.
    """
    if not isinstance(controls, dict):
        try:
            controls = dict(controls)
        except (TypeError, ValueError):
            raise ValueError("controls must be a dict {point index: (x, y)}") from None
    if not controls:
        return np.zeros(0, dtype=np.intp), np.zeros((0, 2))
    try:
        index = np.fromiter(controls.keys(), dtype=np.intp, count=len(controls))
        targets = np.array(list(controls.values()), dtype=float)
        exact = all(type(k) is int or isinstance(k, np.integer) for k in controls)
    except (TypeError, ValueError, OverflowError):
        exact = False
    if (exact and targets.shape == (len(index), 2) and index.min() >= 0 and index.max() < n_points
            and np.isfinite(targets).all()):
        order = np.argsort(index)
        return index[order], targets[order]
    return _check_controls_one_by_one(controls, n_points)


def _check_controls_one_by_one(controls: dict, n_points: int) -> tuple[np.ndarray, np.ndarray]:
    checked = {}
    for key, value in controls.items():
        try:
            index = int(key)
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"control index {key!r} is not an integer") from None
        if index != key and not (isinstance(key, (np.integer, float)) and float(key) == index):
            raise ValueError(f"control index {key!r} is not an integer")
        if not 0 <= index < n_points:
            raise ValueError(f"control index {index} is out of range (0-{n_points - 1})")
        try:
            pos = np.asarray(value, dtype=float).reshape(-1)
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f"control {index} must be an (x, y) pair, got {value!r}") from None
        if pos.shape != (2,):
            raise ValueError(f"control {index} must be an (x, y) pair, got {value!r}")
        if not np.all(np.isfinite(pos)):
            raise ValueError(f"control {index} has a NaN or infinite coordinate")
        if index in checked:
            raise ValueError(f"control {index} is given twice")
        checked[index] = pos
    order = sorted(checked)
    return np.array(order, dtype=np.intp), np.array([checked[i] for i in order], dtype=float).reshape(-1, 2)
