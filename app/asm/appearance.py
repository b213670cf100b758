"""Per-landmark appearance models: where, near its current position, does each landmark look right?

Two local models with one interface (``suggest``: a target position and a
confidence per landmark):

* ``PatchExperts`` (default): a linear scorer per landmark and level on the
  gradient-orientation descriptor of ``descriptors.OrientationMaps``, trained by
  ridge regression to a Gaussian bump at the true position (positives and
  displaced negatives from every training face), evaluated on a square grid of
  candidate offsets -- a learned 2-D classifier in the spirit of Stasm's HAT.
* ``ProfileModel``: Cootes' normalised derivative profiles along the curve
  normal, matched by Mahalanobis distance (the classic ASM).

Training accumulates sufficient statistics face by face (``accumulate``) and
solves once (``finish``), so a training set never has to sit in memory.
"""

from __future__ import annotations

import numpy as np

from app.asm.descriptors import (
    SMOOTHING, OrientationMaps, candidate_axis, candidate_offsets, profiles, step_fits_cells,
)


class PatchExperts:
    """Linear patch experts on orientation descriptors, one per landmark and level.

    Parameters
    ----------
    n_levels, n_points : model size
    radius : window radius in level pixels: one for every level, or one per level from fine
        (0) to coarse.  Training samples negatives over the window (plus 1.5 px), so a wide
        window also makes sharper experts: on HELEN a radius of 7 at every level beat 3 or 5
        and beat (3, 5, 7) from fine to coarse, in training and search.
    cell, grid, bins, smoothing : descriptor geometry and pre-smoothing (see ``OrientationMaps``)
    sigma : width of the target bump, level pixels
    ridge : ridge penalty relative to the mean diagonal of X^T X (render-trained experts on
        HELEN's first 300 faces: 0.001-0.01 alike, 0.02 a little worse, 0.1 clearly)
    mean_shift : > 0: each landmark moves to the mean of its response map under a Gaussian
        of this width (level pixels) around its current position (Saragih et al. 2011);
        0: to the best candidate
    step : spacing of the candidates in search (level pixels, multiples of it within the
        search radius), one for every level or one per level from fine to coarse.  A response map is
        smooth on this scale (the cells pool 4 x 4 pixels, the target bump is 1.5 px wide),
        so the coarse levels read it every other pixel (7 x 7 candidates instead of 15 x 15):
        on HELEN's 870 faces (1, 2, 2) from fine to coarse gave 0.0787 against 0.0795 for 1
        everywhere, 2 everywhere 0.0798, and the search took 30 % less time.  Training does
        not depend on it.
    search_radius : the window searched, per level like ``radius`` (None: ``radius``; the
        default goes with the default radius of 7).  By the finest level the coarse ones have
        brought the points within a few pixels, so it searches 5 px of experts trained on 7:
        HELEN 0.0789 against 0.0787 (6 px 0.0792), MUCT the same, the search 14 % faster.
        Training does not depend on it.
    """

    kind = "patch"

    def __init__(self, n_levels: int, n_points: int, radius=7, cell: int = 4, grid: int = 4,
                 bins: int = 8, sigma: float = 1.5, ridge: float = 0.005, train_offsets: int = 24,
                 mean_shift: float = 3.0, smoothing: float = SMOOTHING, step=(1, 2, 2),
                 search_radius=(5, 7, 7)):
        self.n_levels = n_levels
        self.n_points = n_points
        self.radius = radius
        self.cell = cell
        self.grid = grid
        self.bins = bins
        self.sigma = sigma
        self.ridge = ridge
        self.train_offsets = train_offsets
        self.mean_shift = mean_shift
        self.smoothing = smoothing
        self.step = step
        self.search_radius = search_radius

    def radius_at(self, level: int) -> int:
        return _per_level(self.radius, level)

    def search_radius_at(self, level: int) -> int:
        return _per_level(self.radius if self.search_radius is None else self.search_radius, level)

    def step_at(self, level: int) -> int:
        return _per_level(self.step, level)

    @property
    def dim(self) -> int:
        return self.grid * self.grid * self.bins + 1

    def features(self, image: np.ndarray) -> OrientationMaps:
        return OrientationMaps(image, self.bins, self.cell, self.grid, self.smoothing)

    # -- training -----------------------------------------------------------
    def begin(self) -> "PatchExperts":
        d = self.dim
        self._xtx = np.zeros((self.n_levels, self.n_points, d, d))
        self._xty = np.zeros((self.n_levels, self.n_points, d))
        self._count = np.zeros(self.n_levels, dtype=int)
        return self

    def accumulate(self, level: int, feats: OrientationMaps, points: np.ndarray, rng) -> None:
        """Add one face: descriptors at the true points and at random displacements."""
        r = self.radius_at(level) + 1.5
        k = self.train_offsets
        off = np.vstack([np.zeros((1, 2)), rng.uniform(-r, r, (k, 2)),
                         rng.normal(0, 1.0, (k // 3, 2))])
        x = feats.describe(points, off).astype(np.float32)                # (P, K, D-1)
        x = np.concatenate([x, np.ones(x.shape[:2] + (1,), np.float32)], axis=2)
        target = np.exp(-0.5 * (off ** 2).sum(1) / self.sigma ** 2).astype(np.float32)   # (K,)
        # One face's products in float32 (fast), summed over faces in float64 (exact enough).
        self._xtx[level] += np.matmul(np.ascontiguousarray(x.transpose(0, 2, 1)), x)
        self._xty[level] += np.matmul(target, x)
        self._count[level] += 1

    def finish(self) -> "PatchExperts":
        if np.any(self._count == 0):
            raise ValueError("patch experts: no training faces reached some pyramid level")
        d = self.dim
        w = np.zeros((self.n_levels, self.n_points, d))
        for lv in range(self.n_levels):
            for p in range(self.n_points):
                a = self._xtx[lv, p].copy()
                lam = self.ridge * np.trace(a) / d
                a[np.arange(d - 1), np.arange(d - 1)] += lam      # no penalty on the bias
                w[lv, p] = np.linalg.solve(a, self._xty[lv, p])
        self.weights_ = w.astype(np.float32)
        del self._xtx, self._xty
        return self

    # -- search -------------------------------------------------------------
    def responses(self, level: int, feats: OrientationMaps, points: np.ndarray):
        """Scores ``(P, K)`` of the candidate offsets ``(K, 2)`` around each (rounded) point."""
        w = self.weights_[level]
        radius, step = self.search_radius_at(level), self.step_at(level)
        s, centres = feats.window_scores(points, w[:, :-1], w[:, -1], radius, step)
        return s, candidate_offsets(radius, step), centres

    def suggest(self, level: int, feats: OrientationMaps, points: np.ndarray, normals=None):
        s, off, centres = self.responses(level, feats, points)
        if self.mean_shift > 0:
            # Regularised landmark mean-shift (Saragih et al. 2011): the response map as a
            # likelihood, weighted by a Gaussian around the current point -- robust to a
            # second peak that argmax would jump to.  The Gaussian of a square grid is the
            # outer product of one per axis (2n exponentials per landmark instead of n^2).
            r = candidate_axis(self.search_radius_at(level), self.step_at(level)).astype(np.float32)
            n = len(r)
            cur = (np.asarray(points, float) - centres).astype(np.float32)   # current point, window frame
            gx = np.exp(np.float32(-0.5 / self.mean_shift ** 2) * (r[None, :] - cur[:, :1]) ** 2)   # (P, n)
            gy = np.exp(np.float32(-0.5 / self.mean_shift ** 2) * (r[None, :] - cur[:, 1:]) ** 2)
            wts = np.square(np.maximum(s.reshape(-1, n, n), 0.0))          # (P, rows y, columns x)
            wts *= gy[:, :, None]
            wts *= gx[:, None, :]
            total = wts.sum((1, 2))
            mean = np.column_stack([wts.sum(1) @ r, wts.sum(2) @ r]) / np.maximum(total, 1e-9)[:, None]
            mean = np.where(total[:, None] > 1e-9, mean, cur)
            return centres + mean, s.max(1)
        points = centres
        best = np.argmax(s, axis=1)
        top = s[np.arange(len(s)), best]
        # Sub-pixel: softly weighted mean of the candidates near the best one.
        d2 = ((off[None, :, :] - off[best][:, None, :]) ** 2).sum(-1)
        near = d2 <= 2.0
        wts = np.where(near, np.exp((s - top[:, None]) / 0.05), 0.0)
        shift = (wts[..., None] * off[None]).sum(1) / wts.sum(1, keepdims=True)
        return points + shift, top

    def to_arrays(self, prefix: str) -> dict:
        params = [self.n_levels, self.n_points, self.cell, self.grid, self.bins, self.sigma,
                  self.ridge, self.train_offsets, self.mean_shift, self.smoothing]
        radii = [self.radius_at(lv) for lv in range(self.n_levels)]
        steps = [self.step_at(lv) for lv in range(self.n_levels)]
        searched = [self.search_radius_at(lv) for lv in range(self.n_levels)]
        return {f"{prefix}params": np.array(params, dtype=float), f"{prefix}radii": np.array(radii, dtype=int),
                f"{prefix}steps": np.array(steps, dtype=int), f"{prefix}search_radii": np.array(searched, dtype=int),
                f"{prefix}weights": self.weights_}

    @classmethod
    def from_arrays(cls, arrays, prefix: str) -> "PatchExperts":
        p = np.asarray(arrays[f"{prefix}params"], dtype=float)
        radii = tuple(int(r) for r in np.asarray(arrays[f"{prefix}radii"]))
        # Models written before the smoothing, the step and the search radius were parameters
        # used 0.7, 1 and the training radius.
        smoothing = float(p[9]) if len(p) > 9 else 0.7
        steps = tuple(int(v) for v in np.asarray(arrays[f"{prefix}steps"])) if f"{prefix}steps" in arrays else 1
        key = f"{prefix}search_radii"
        searched = tuple(int(v) for v in np.asarray(arrays[key])) if key in arrays else radii
        m = cls(int(p[0]), int(p[1]), radii, int(p[2]), int(p[3]), int(p[4]), float(p[5]), float(p[6]), int(p[7]),
                float(p[8]), smoothing, steps, searched)
        m.weights_ = np.asarray(arrays[f"{prefix}weights"], dtype=np.float32)
        if m.weights_.shape != (m.n_levels, m.n_points, m.dim):
            raise ValueError("patch expert weights do not match their parameters")
        for lv in range(m.n_levels):
            if m.search_radius_at(lv) < 1:
                raise ValueError("patch experts: a search radius must be at least 1")
            if not step_fits_cells(m.step_at(lv), m.grid, m.cell):
                raise ValueError(f"patch experts: a candidate step of {m.step_at(lv)} does not divide the cell offsets")
        return m


def _per_level(value, level: int) -> int:
    """One value for every level, or one per level from fine (0) to coarse (the last repeats)."""
    v = np.atleast_1d(np.asarray(value, dtype=int))
    return int(v[min(level, len(v) - 1)])


class ProfileModel:
    """Cootes' profile model: mean and inverse covariance of normalised derivative profiles.

    Parameters
    ----------
    half_length : profile samples each side of the point (profile length 2k + 1)
    search : candidate offsets each side along the normal
    """

    kind = "profile"

    def __init__(self, n_levels: int, n_points: int, half_length: int = 4, search: int = 3,
                 regularise: float = 0.05):
        self.n_levels = n_levels
        self.n_points = n_points
        self.half_length = half_length
        self.search = search
        self.regularise = regularise

    def features(self, image: np.ndarray) -> np.ndarray:
        return np.asarray(image, np.float32)

    def begin(self) -> "ProfileModel":
        n = 2 * self.half_length + 1
        self._sum = np.zeros((self.n_levels, self.n_points, n))
        self._outer = np.zeros((self.n_levels, self.n_points, n, n))
        self._count = np.zeros(self.n_levels, dtype=int)
        return self

    def accumulate(self, level: int, image: np.ndarray, points: np.ndarray, normals: np.ndarray) -> None:
        g = profiles(image, points, normals, self.half_length)
        self._sum[level] += g
        self._outer[level] += g[:, :, None] * g[:, None, :]
        self._count[level] += 1

    def finish(self) -> "ProfileModel":
        if np.any(self._count < 2):
            raise ValueError("profile model: too few training faces")
        n = self._count[:, None, None]
        mean = self._sum / n
        cov = self._outer / n[..., None] - mean[..., :, None] * mean[..., None, :]
        k = cov.shape[-1]
        scale = np.trace(cov, axis1=-2, axis2=-1)[..., None, None] / k
        cov = cov + self.regularise * scale * np.eye(k)
        self.mean_ = mean.astype(np.float32)
        self.icov_ = np.linalg.inv(cov).astype(np.float32)
        del self._sum, self._outer
        return self

    def suggest(self, level: int, image: np.ndarray, points: np.ndarray, normals: np.ndarray):
        k, ns = self.half_length, self.search
        long = profiles(image, points, normals, k + ns)            # (P, 2(k+ns)+1) unnormalised windows below
        raw = long * 1.0
        windows = np.lib.stride_tricks.sliding_window_view(raw, 2 * k + 1, axis=1)   # (P, 2ns+1, 2k+1)
        windows = windows / (np.abs(windows).sum(-1, keepdims=True) + 1e-6)
        diff = windows - self.mean_[level][:, None, :]
        cost = np.einsum("pki,pij,pkj->pk", diff, self.icov_[level], diff)
        best = np.argmin(cost, axis=1)
        shift = (best - ns).astype(float)
        conf = 1.0 / (1.0 + cost[np.arange(len(cost)), best] / (2 * k + 1))
        return points + shift[:, None] * normals, conf

    def to_arrays(self, prefix: str) -> dict:
        params = [self.n_levels, self.n_points, self.half_length, self.search, self.regularise]
        return {f"{prefix}params": np.array(params, dtype=float), f"{prefix}mean": self.mean_,
                f"{prefix}icov": self.icov_}

    @classmethod
    def from_arrays(cls, arrays, prefix: str) -> "ProfileModel":
        p = np.asarray(arrays[f"{prefix}params"], dtype=float)
        m = cls(int(p[0]), int(p[1]), int(p[2]), int(p[3]), float(p[4]))
        m.mean_ = np.asarray(arrays[f"{prefix}mean"], dtype=np.float32)
        m.icov_ = np.asarray(arrays[f"{prefix}icov"], dtype=np.float32)
        return m
