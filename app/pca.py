"""Gaussian PCA model: the one principal-component analysis in Mien.

Used for the expression model's priors (paper Eqs. 5-8: P(X) = G(mean, Phi Lambda Phi^T)
with X ~ mean + Phi b, b ~ G(0, Lambda)) and for the ASM's point distribution
model.  Learned attributes end in ``_``; ``fit`` returns ``self``.
"""

from __future__ import annotations

import numpy as np

from app.schema import Array

# How far from orthonormal a saved model's axes may be (round-off of the SVD is ~1e-14).
ORTHONORMAL_TOLERANCE = 1e-6


class PCAModel:
    """Principal components of row vectors, keeping a fraction of the variance.

    Parameters
    ----------
    variance : float
        Fraction of the total variance to keep (the paper keeps 95 %).
    max_components : int, optional
        Upper bound on the number of components.
    min_eigenvalue : float
        Floor on kept eigenvalues, so a nearly degenerate direction cannot make
        the prior infinitely confident.
    center : bool
        Centre on the sample mean (usual PCA).  ``False`` keeps the origin as the mean
        and takes the axes of the second moment about it: a zero-mean Gaussian.

    Attributes
    ----------
    mean_ : (D,) array
    components_ : (D, M) array, orthonormal columns (Phi)
    eigenvalues_ : (M,) array (Lambda), descending
    total_variance_ : float
    n_samples_ : int
    """

    def __init__(self, variance: float = 0.95, max_components: int | None = None,
                 min_eigenvalue: float = 1e-12, center: bool = True):
        self.variance = variance
        self.max_components = max_components
        self.min_eigenvalue = min_eigenvalue
        self.center = center

    def fit(self, samples: np.ndarray, weights: np.ndarray | None = None) -> "PCAModel":
        x = np.asarray(samples, dtype=float)
        if x.ndim != 2 or len(x) < 2:
            raise ValueError(f"PCA needs at least 2 samples as rows, got array of shape {x.shape}")
        if not np.all(np.isfinite(x)):
            raise ValueError("PCA samples contain NaN or infinite values")
        if not 0.0 < self.variance <= 1.0:
            raise ValueError(f"variance must be in (0, 1], got {self.variance}")
        w = np.ones(len(x)) if weights is None else np.asarray(weights, dtype=float)
        w = w / w.sum()
        mean = w @ x if self.center else np.zeros(x.shape[1])
        centred = (x - mean) * np.sqrt(w)[:, None]
        # SVD of the weighted, centred data: right singular vectors are the axes.
        _, s, vt = np.linalg.svd(centred, full_matrices=False)
        n_eff = 1.0 / np.sum(w ** 2)                    # effective sample size
        dof = max(n_eff - 1.0, 1.0) if self.center else n_eff
        eig = s ** 2 * n_eff / dof                      # unbiased variance along each axis
        total = float(eig.sum())
        if total <= 0:
            raise ValueError("PCA samples have no variance")
        keep = int(np.searchsorted(np.cumsum(eig) / total, self.variance - 1e-12) + 1)
        keep = min(keep, len(eig))
        if self.max_components is not None:
            keep = min(keep, self.max_components)
        self.mean_ = mean
        self.components_ = vt[:keep].T.copy()
        self.eigenvalues_ = np.maximum(eig[:keep], self.min_eigenvalue)
        self.total_variance_ = total
        self.n_samples_ = len(x)
        return self

    @property
    def n_components(self) -> int:
        return self.components_.shape[1]

    def project(self, x: np.ndarray) -> np.ndarray:
        """Coefficients b = Phi^T (x - mean) of one vector (D,) or rows (K, D)."""
        return (np.asarray(x, dtype=float) - self.mean_) @ self.components_

    def instance(self, b: np.ndarray) -> np.ndarray:
        """The vector mean + Phi b."""
        return self.mean_ + np.asarray(b, dtype=float) @ self.components_.T

    def reconstruct(self, x: np.ndarray) -> np.ndarray:
        """Closest vector in the model's subspace."""
        return self.instance(self.project(x))

    def clamp(self, b: np.ndarray, n_sd: float = 3.0) -> np.ndarray:
        """Coefficients limited to +/- ``n_sd`` standard deviations each."""
        limit = n_sd * np.sqrt(self.eigenvalues_)
        return np.clip(b, -limit, limit)

    def mahalanobis2(self, b: np.ndarray) -> np.ndarray:
        """Squared Mahalanobis distance b^T Lambda^-1 b of coefficients (Eq. 8's exponent x 2)."""
        b = np.asarray(b, dtype=float)
        return np.sum(b * b / self.eigenvalues_, axis=-1)

    def log_density(self, x: np.ndarray) -> np.ndarray:
        """Log of the Gaussian density of x restricted to the model subspace (Eq. 8)."""
        b = self.project(x)
        m = self.n_components
        return -0.5 * (self.mahalanobis2(b) + np.sum(np.log(self.eigenvalues_)) + m * np.log(2 * np.pi))

    def to_arrays(self, prefix: str) -> dict:
        return {f"{prefix}mean": self.mean_, f"{prefix}components": self.components_,
                f"{prefix}eigenvalues": self.eigenvalues_,
                f"{prefix}meta": np.array([self.variance, self.total_variance_, self.n_samples_])}

    @staticmethod
    def fields(prefix: str, dim: int, span: float | None = None) -> dict:
        """What ``from_arrays`` reads, as an ``app.schema`` schema: a model of ``dim``-vectors
        whose number of modes is the side ``prefix + "modes"``; with ``span``, its mean lies
        within +/- ``span`` and its eigenvalues are at most ``span ** 2``."""
        modes = f"{prefix}modes"
        bounds = {} if span is None else {"low": -span, "high": span}
        return {f"{prefix}mean": Array(shape=(dim,), **bounds), f"{prefix}components": Array(shape=(dim, modes)),
                f"{prefix}eigenvalues": Array(shape=(modes,), above=0.0, high=None if span is None else span ** 2),
                f"{prefix}meta": Array(shape=(3,))}

    @classmethod
    def from_arrays(cls, arrays, prefix: str) -> "PCAModel":
        """The model saved by ``to_arrays``; a ``ValueError`` naming the array unless it is one
        that works (shapes agree, eigenvalues positive, axes orthonormal, meta in range)."""
        meta = np.asarray(arrays[f"{prefix}meta"], dtype=float)
        mean = np.asarray(arrays[f"{prefix}mean"], dtype=float)
        components = np.asarray(arrays[f"{prefix}components"], dtype=float)
        eigenvalues = np.asarray(arrays[f"{prefix}eigenvalues"], dtype=float)
        if meta.shape != (3,) or mean.ndim != 1 or components.shape != (mean.size, eigenvalues.size) \
                or eigenvalues.ndim != 1:
            raise ValueError(f"inconsistent PCA arrays for {prefix!r}")
        variance, total, n_samples = meta
        if not (np.all(np.isfinite(meta)) and 0.0 < variance <= 1.0 and total > 0 and n_samples >= 1
                and n_samples == int(n_samples)):
            raise ValueError(f"{prefix}meta must be (variance in (0, 1], total variance > 0, samples >= 1)")
        if not 1 <= eigenvalues.size <= mean.size:
            raise ValueError(f"{prefix}components must have 1 to {mean.size} modes, not {eigenvalues.size}")
        if not np.all(np.isfinite(mean)):
            raise ValueError(f"{prefix}mean holds NaN or infinite values")
        if not (np.all(np.isfinite(eigenvalues)) and np.all(eigenvalues > 0)):
            raise ValueError(f"{prefix}eigenvalues must be positive")
        gram = components.T @ components if np.all(np.isfinite(components)) else None
        if gram is None or np.abs(gram - np.eye(len(gram))).max() > ORTHONORMAL_TOLERANCE:
            raise ValueError(f"{prefix}components must be orthonormal axes")
        model = cls(variance=float(variance))
        model.mean_, model.components_, model.eigenvalues_ = mean, components, eigenvalues
        model.total_variance_ = float(total)
        model.n_samples_ = int(n_samples)
        return model
