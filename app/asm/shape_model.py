"""The point distribution model: Procrustes-aligned shapes and their principal modes.

A shape is ``T(mean + Phi b)``: a similarity ``T`` (pose) of the mean shape plus
a few modes ``Phi`` weighted by ``b`` (Cootes et al. 1995).  Alignment is
``app.geometry.procrustes_mean`` and the modes are ``app.pca.PCAModel``; during
search ``b`` is kept within +/- ``n_sd`` standard deviations (``PCAModel.clamp``).
"""

from __future__ import annotations

import numpy as np

from app.geometry import Similarity, fit_similarity, procrustes_mean
from app.pca import PCAModel


class ShapeModel:
    """Point distribution model of ``(N, 2)`` shapes.

    Parameters
    ----------
    variance : float
        Fraction of the aligned shapes' variance the modes keep.
    max_modes : int
        Upper bound on the number of modes.
    n_sd : float
        Bound on each mode's coefficient during search, in standard deviations.

    Attributes
    ----------
    mean_ : (N, 2) array, centred, unit RMS radius
    pca_ : PCAModel of the flattened aligned shapes
    """

    def __init__(self, variance: float = 0.995, max_modes: int = 60, n_sd: float = 3.0):
        self.variance = variance
        self.max_modes = max_modes
        self.n_sd = n_sd

    def fit(self, shapes: np.ndarray) -> "ShapeModel":
        x = np.asarray(shapes, dtype=float)
        if x.ndim != 3 or x.shape[2] != 2 or len(x) < 3:
            raise ValueError(f"a shape model needs at least 3 shapes (K, N, 2), got {x.shape}")
        mean, aligned = procrustes_mean(x)
        self.mean_ = mean
        self.pca_ = PCAModel(self.variance, self.max_modes).fit(aligned.reshape(len(x), -1))
        # The PCA mean equals the Procrustes mean up to round-off; use it so b = 0 is the mean.
        self.mean_ = self.pca_.mean_.reshape(-1, 2)
        return self

    @property
    def n_points(self) -> int:
        return self.mean_.shape[0]

    def instance(self, b: np.ndarray) -> np.ndarray:
        return self.pca_.instance(b).reshape(-1, 2)

    def fit_points(self, target: np.ndarray, weights: np.ndarray | None = None, iterations: int = 4,
                   prior: float = 0.0, b0: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, Similarity]:
        """The model shape closest to ``target`` (weighted): ``(shape, b, pose)``.

        Alternates the weighted similarity fit with a weighted, optionally
        regularised (``prior`` x the inverse eigenvalues) least-squares solve for
        ``b``, then clamps ``b`` to +/- ``n_sd``.  ``b0`` starts the alternation (a search's
        previous coefficients: then fewer iterations reach the same fit).
        """
        y = np.asarray(target, dtype=float)
        w = np.ones(len(y)) if weights is None else np.maximum(np.asarray(weights, float), 1e-6)
        phi = self.pca_.components_                          # (2N, M), rows x0, y0, x1, ...
        lam = self.pca_.eigenvalues_
        # Weighted normal equations: (Phi^T W Phi + prior / (s^2 lambda)) b = Phi^T W r; only
        # the pose scale s changes between alternations, so Phi^T W Phi is formed once.
        pw = phi * np.repeat(w, 2)[:, None]
        normal = pw.T @ phi
        ridge = prior * w.mean() / lam
        diagonal = np.arange(len(lam))
        b = np.zeros(len(lam)) if b0 is None else np.asarray(b0, dtype=float).copy()
        for _ in range(iterations):
            x = self.instance(b)
            pose = fit_similarity(x, y, w)
            r = pose.inverse().apply(y) - self.mean_        # (N, 2), in the model frame
            a = normal.copy()
            a[diagonal, diagonal] += ridge / float(pose.scale) ** 2
            b = self.pca_.clamp(np.linalg.solve(a, pw.T @ r.ravel()), self.n_sd)
        x = self.instance(b)
        pose = fit_similarity(x, y, w)
        return pose.apply(x), b, pose

    def to_arrays(self, prefix: str = "shape_") -> dict:
        out = self.pca_.to_arrays(f"{prefix}pca_")
        out[f"{prefix}params"] = np.array([self.variance, self.max_modes, self.n_sd], dtype=float)
        return out

    @classmethod
    def from_arrays(cls, arrays, prefix: str = "shape_") -> "ShapeModel":
        variance, max_modes, n_sd = np.asarray(arrays[f"{prefix}params"], dtype=float)
        model = cls(float(variance), int(max_modes), float(n_sd))
        model.pca_ = PCAModel.from_arrays(arrays, f"{prefix}pca_")
        model.mean_ = model.pca_.mean_.reshape(-1, 2)
        return model
