"""2-D similarity transforms (rotation, uniform scale, translation).

The one implementation of shape alignment in Mien: the expression model
normalises faces and tree nodes with it (paper Sect. 5), the ASM uses it for
Procrustes analysis, the data tools for eye-corner alignment.

A similarity is stored as ``x' = A x + t`` with ``A = [[a, -b], [b, a]]``.
Every function works on one shape ``(N, 2)`` or a batch ``(K, N, 2)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Similarity:
    """``x' = [[a, -b], [b, a]] x + t``; ``a``, ``b``, ``t`` broadcast over a batch."""

    a: np.ndarray
    b: np.ndarray
    t: np.ndarray  # (..., 2)

    @property
    def matrix(self) -> np.ndarray:
        """``[[a, -b], [b, a]]`` per transform, ``(..., 2, 2)``."""
        a, b = np.asarray(self.a, float), np.asarray(self.b, float)
        m = np.empty(a.shape + (2, 2))
        m[..., 0, 0], m[..., 0, 1], m[..., 1, 0], m[..., 1, 1] = a, -b, b, a
        return m

    @property
    def scale(self) -> np.ndarray:
        return np.hypot(self.a, self.b)

    @property
    def angle(self) -> np.ndarray:
        return np.arctan2(self.b, self.a)

    def apply(self, points: np.ndarray) -> np.ndarray:
        return self.apply_vectors(points) + np.asarray(self.t)[..., None, :]

    def apply_vectors(self, vectors: np.ndarray) -> np.ndarray:
        """Rotate and scale displacements (no translation)."""
        # Row vectors times the transposed matrix: one product for a shape, a batch of shapes
        # or a batch of transforms of one shape (the ASM's inner loop applies a few per iteration).
        return np.asarray(vectors, dtype=float) @ np.swapaxes(self.matrix, -1, -2)

    def inverse(self) -> "Similarity":
        a, b = np.asarray(self.a, float), np.asarray(self.b, float)
        s2 = a * a + b * b
        ia, ib = a / s2, -b / s2
        t = np.asarray(self.t, float)
        tx, ty = t[..., 0], t[..., 1]
        return Similarity(ia, ib, -np.stack([ia * tx - ib * ty, ib * tx + ia * ty], -1))

    def compose(self, first: "Similarity") -> "Similarity":
        """The transform that applies ``first`` and then ``self``."""
        a1, b1 = np.asarray(first.a), np.asarray(first.b)
        a2, b2 = np.asarray(self.a), np.asarray(self.b)
        return Similarity(a2 * a1 - b2 * b1, b2 * a1 + a2 * b1, self.apply(np.asarray(first.t)[..., None, :])[..., 0, :])

    @staticmethod
    def identity() -> "Similarity":
        return Similarity(np.float64(1.0), np.float64(0.0), np.zeros(2))


def fit_similarity(source: np.ndarray, target: np.ndarray, weights: np.ndarray | None = None) -> Similarity:
    """Least-squares similarity mapping ``source`` onto ``target`` (no reflection).

    Closed form of Umeyama (1991) for 2-D: with centred points, ``a`` and ``b``
    are the normalised dot and cross sums.  Works on batches ``(K, N, 2)``; ``weights``
    is one row (N,) or one row per batch item (K, N) (zero weights leave points out).
    """
    src = np.asarray(source, dtype=float)
    dst = np.asarray(target, dtype=float)
    w = np.ones(src.shape[-2]) if weights is None else np.asarray(weights, dtype=float)   # (N,) or (..., N)
    w = w / w.sum(-1, keepdims=True)
    # Weighted means and sums as matrix products: this runs in every ASM iteration.
    mu_s = (w[..., None, :] @ src)[..., 0, :]
    mu_d = (w[..., None, :] @ dst)[..., 0, :]
    s = src - mu_s[..., None, :]
    d = dst - mu_d[..., None, :]
    sw = s * w[..., None]
    norm = (sw * s).sum((-2, -1))
    if np.any(norm <= 1e-12):
        raise ValueError("cannot align a degenerate shape (all points equal)")
    m = np.swapaxes(sw, -1, -2) @ d                          # m[i, j] = sum w s_i d_j
    a = (m[..., 0, 0] + m[..., 1, 1]) / norm
    b = (m[..., 0, 1] - m[..., 1, 0]) / norm
    rotation = Similarity(a, b, np.zeros_like(mu_d))
    return Similarity(a, b, mu_d - rotation.apply_vectors(mu_s[..., None, :])[..., 0, :])


def similarity_from_two_points(p: np.ndarray, q: np.ndarray, p_target: np.ndarray, q_target: np.ndarray) -> Similarity:
    """The exact similarity taking the segment ``p -> q`` onto ``p_target -> q_target``.

    Used for the eye-corner alignment of Sect. 5 (two points fix a similarity) and for every
    face's eye frame.  In complex numbers the map is z -> w z + c with
    w = (q' - p') / (q - p), written out so it costs a few array operations (the
    naturalness test takes one per candidate face).  Any argument may be a batch (..., 2).
    """
    p = np.asarray(p, dtype=float)
    src = np.asarray(q, dtype=float) - p
    dst = np.asarray(q_target, dtype=float) - np.asarray(p_target, dtype=float)
    norm = (src * src).sum(-1)
    if np.any(norm <= 1e-24):
        raise ValueError("cannot align a degenerate shape (all points equal)")
    a = (dst * src).sum(-1) / norm
    b = (dst[..., 1] * src[..., 0] - dst[..., 0] * src[..., 1]) / norm
    rotation = Similarity(a, b, 0.0)
    return Similarity(a, b, p_target - rotation.apply_vectors(p[..., None, :])[..., 0, :])


def procrustes_mean(shapes: np.ndarray, iterations: int = 10, tol: float = 1e-10) -> tuple[np.ndarray, np.ndarray]:
    """Generalised Procrustes analysis.

    Returns the mean shape (centred, unit RMS radius) and the shapes aligned to it.
    """
    x = np.asarray(shapes, dtype=float)
    mean = x[0] - x[0].mean(0)
    mean = mean / np.sqrt((mean ** 2).sum(-1).mean())
    aligned = x
    for _ in range(iterations):
        aligned = fit_similarity(x, mean).apply(x)
        new_mean = aligned.mean(0)
        new_mean = new_mean - new_mean.mean(0)
        new_mean = fit_similarity(new_mean, mean).apply(new_mean)
        new_mean /= np.sqrt((new_mean ** 2).sum(-1).mean())
        change = np.abs(new_mean - mean).max()
        mean = new_mean
        if change < tol:
            break
    aligned = fit_similarity(x, mean).apply(x)
    return mean, aligned


def bezier(control, samples: int, with_start: bool = True) -> np.ndarray:
    """``samples`` points of the quadratic (3 control points) or cubic (4) Bezier curve with
    ``control``, evenly spaced in its parameter; ``with_start=False`` leaves out the first (a path
    that continues from where the curve starts)."""
    control = np.asarray(control, dtype=float)
    t = np.linspace(0.0, 1.0, samples + (0 if with_start else 1))[(0 if with_start else 1):, None]
    if len(control) == 3:
        p0, p1, p2 = control
        return (1 - t) ** 2 * p0 + 2 * (1 - t) * t * p1 + t ** 2 * p2
    p0, p1, p2, p3 = control
    return (1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * p1 + 3 * (1 - t) * t ** 2 * p2 + t ** 3 * p3
