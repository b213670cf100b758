"""Local appearance descriptors sampled in the search frame.

Two kinds, both computed on the warped level image:

* ``OrientationMaps``: gradient magnitude split into signed orientation bins
  (soft-assigned to the two nearest) and pooled over square cells; a landmark's
  descriptor is the cells of a ``grid`` x ``grid`` patch around it, square-rooted
  and L2-normalised, so contrast and brightness do not matter -- a render and a
  photo of the same edge look alike.
* ``profiles``: grey levels sampled along a direction (the curve normal), as
  derivatives normalised by their absolute sum (Cootes' profiles).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np


# Gaussian smoothing (level pixels) before the gradients.  Little is best for render-trained
# experts on photos: on HELEN's first 300 faces 0.7 -> 0.4 took the error from 0.0845 to 0.0794
# (and from 0.082 to 0.077 together with the renders' label drop and a lower ridge, where none
# gave 0.0775 and 1.2 gave 0.094); a little is kept against sensor noise.
SMOOTHING = 0.4


class OrientationMaps:
    """Pooled orientation channels of one level image, ready for fast patch look-ups.

    A descriptor is the ``grid`` x ``grid`` cells around a point, each cell the
    square root of its pooled orientation energies (Hellinger / RootSIFT: strong
    edges do not drown weak ones), the whole L2-normalised.  Because the
    normalisation is a single division, a linear score of every candidate in a
    window can be computed from per-cell dot products (``window_scores``)
    instead of building each descriptor.
    """

    def __init__(self, image: np.ndarray, bins: int = 8, cell: int = 4, grid: int = 4,
                 smoothing: float = SMOOTHING):
        import cv2

        img = np.asarray(image, np.float32)
        if smoothing > 0:
            img = cv2.GaussianBlur(img, (0, 0), smoothing)
        gx = cv2.Sobel(img, cv2.CV_32F, 1, 0, ksize=1)
        gy = cv2.Sobel(img, cv2.CV_32F, 0, 1, ksize=1)
        mag, ang = cv2.cartToPolar(gx, gy)                 # ang in [0, 2 pi)
        h, w = img.shape
        # Soft assignment: each bin takes 1 - (circular distance to the bin centre), if positive.
        a = ang * np.float32(bins / (2 * np.pi))
        maps = np.empty((h, w, bins), np.float32)
        for k in range(bins):
            d = np.abs(a - np.float32(k))
            np.minimum(d, bins - d, out=d)
            np.maximum(1.0 - d, 0.0, out=d)
            np.multiply(d, mag, out=maps[..., k])
        box = (lambda x: cv2.boxFilter(x, -1, (cell, cell), normalize=False)) if cell > 1 else (lambda x: x)
        pooled = box(maps)
        if pooled.ndim == 2:
            pooled = pooled[..., None]
        np.maximum(pooled, 0.0, out=pooled)                # box sums of non-negatives, up to round-off
        self.maps = np.sqrt(pooled, out=pooled)
        # Sum of squares of a cell's channels; the soft weights of a pixel sum to 1.
        self.energy = np.maximum(box(mag), 0.0)
        self.bins, self.cell, self.grid = bins, cell, grid
        self.cell_offsets = cell_centres(grid, cell)                          # (C, 2), C = grid^2
        self.cell_steps = np.rint(self.cell_offsets).astype(int)              # the same, whole pixels
        self.shape = (h, w)
        # 1 / the descriptor norm of a patch centred on each pixel: the sum over its cells of
        # their energies, the cells clipped to the image as ``describe`` clips them.
        reach = int(np.abs(self.cell_steps).max())
        padded = np.pad(self.energy, reach, mode="edge")
        total = np.zeros((h, w), np.float32)
        for ox, oy in self.cell_steps:
            total += padded[reach + oy:reach + oy + h, reach + ox:reach + ox + w]
        self.inverse_norm = (1.0 / (np.sqrt(total) + EPS)).astype(np.float32)

    @property
    def dim(self) -> int:
        return self.grid * self.grid * self.bins

    def _index(self, pos: np.ndarray):
        h, w = self.shape
        xi = np.clip(np.rint(pos[..., 0]).astype(np.intp), 0, w - 1)
        yi = np.clip(np.rint(pos[..., 1]).astype(np.intp), 0, h - 1)
        return yi, xi

    def describe(self, points: np.ndarray, offsets: np.ndarray | None = None) -> np.ndarray:
        """Descriptors at ``points`` (P, 2) shifted by each of ``offsets`` (K, 2): ``(P, K, dim)``."""
        p = np.asarray(points, dtype=float)
        off = np.zeros((1, 2)) if offsets is None else np.asarray(offsets, dtype=float)
        pos = p[:, None, None, :] + off[None, :, None, :] + self.cell_offsets[None, None, :, :]
        yi, xi = self._index(pos)
        d = self.maps[yi, xi].reshape(len(p), len(off), -1)        # (P, K, C * bins)
        n = np.sqrt(self.energy[yi, xi].sum(-1))[..., None] + EPS
        return d / n

    def window_scores(self, points: np.ndarray, weights: np.ndarray, bias: np.ndarray,
                      radius: int, step: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """Linear scores ``(P, n^2)`` of the candidate offsets of each (rounded) point -- the
        multiples of ``step`` within ``radius`` on each axis (``candidate_axis``) -- and the
        rounded points; equal to ``describe(...) @ w + b`` wherever the candidate lies inside
        the image.

        ``step`` must divide the cell offsets: every pixel a candidate's cells read is then on
        the same ``step`` lattice, so a coarser grid reads ``step^2`` times fewer pixels.
        """
        p = np.rint(np.asarray(points, dtype=float))
        if not step_fits_cells(step, self.grid, self.cell):
            raise ValueError(f"a candidate step of {step} does not divide the cell offsets")
        offsets = self.cell_steps
        cell_reach = int(np.abs(offsets).max())
        axis = candidate_axis(radius, step)
        reach = cell_reach + int(axis[-1])
        side, n = 2 * reach // step + 1, len(axis)     # lattice points of the region, of the window
        h, wd = self.shape
        # Rows and columns clip separately, so the window's pixel indices are an outer sum.
        base = p.astype(np.intp)
        r = np.arange(-reach, reach + 1, step)
        rows = np.clip(base[:, 1, None] + r, 0, h - 1)
        cols = np.clip(base[:, 0, None] + r, 0, wd - 1)
        flat = (rows[:, :, None] * wd + cols[:, None, :]).ravel()
        region = np.take(self.maps.reshape(-1, self.bins), flat, axis=0).reshape(len(p), side * side, self.bins)
        w = np.asarray(weights, np.float32).reshape(len(p), -1, self.bins)             # (P, C, bins)
        # Every cell's dot product at every lattice point of the region (P, C, side, side),
        # cell-major so that the shifted slices summed below are contiguous; a candidate's
        # score sums its cells' products, each at the cell's offset.
        per_cell = np.matmul(w, region.transpose(0, 2, 1)).reshape(len(p), -1, side, side)
        num = np.zeros((len(p), n, n), np.float32)
        for c, (ox, oy) in enumerate(offsets):
            y0, x0 = (cell_reach + oy) // step, (cell_reach + ox) // step
            num += per_cell[:, c, y0:y0 + n, x0:x0 + n]
        inner = slice(cell_reach // step, cell_reach // step + n)
        norm = np.take(self.inverse_norm.ravel(), rows[:, inner, None] * wd + cols[:, None, inner])
        scores = num * norm + bias[:, None, None]
        return scores.reshape(len(p), -1), p


def _square_grid(axis: np.ndarray) -> np.ndarray:
    """``(n^2, 2)`` points (x, y) of the square grid on ``axis``, row by row (read-only: shared)."""
    gy, gx = np.meshgrid(axis, axis, indexing="ij")
    grid = np.column_stack([gx.ravel(), gy.ravel()]).astype(float)
    grid.flags.writeable = False
    return grid


@lru_cache(maxsize=8)
def cell_centres(grid: int, cell: int) -> np.ndarray:
    """Offsets ``(grid^2, 2)`` of a descriptor's cell centres from its point."""
    return _square_grid((np.arange(grid) - (grid - 1) / 2.0) * cell)


def step_fits_cells(step: int, grid: int, cell: int) -> bool:
    """Whether candidates ``step`` pixels apart read their cells on one lattice (``window_scores``)."""
    return step >= 1 and not np.any(np.rint(cell_centres(grid, cell)).astype(int) % step)


def candidate_axis(radius: int, step: int = 1) -> np.ndarray:
    """The candidate offsets along one axis: the multiples of ``step`` within ``radius``."""
    extent = (radius // step) * step
    return np.arange(-extent, extent + 1, step)


@lru_cache(maxsize=16)
def candidate_offsets(radius: int, step: int = 1) -> np.ndarray:
    """The candidate offsets ``(n^2, 2)`` of ``window_scores``, in its order of scores."""
    return _square_grid(candidate_axis(radius, step))


EPS = 1e-2


def profiles(image: np.ndarray, points: np.ndarray, directions: np.ndarray, half_length: int) -> np.ndarray:
    """Normalised derivative profiles: ``(P, 2 * half_length + 1)`` grey-level differences along
    ``directions`` (unit vectors), centred on each point, each divided by its absolute sum."""
    import cv2

    t = np.arange(-half_length - 0.5, half_length + 1.0, 1.0)          # 2L + 2 samples
    pos = points[:, None, :] + t[None, :, None] * directions[:, None, :]
    mx = pos[..., 0].astype(np.float32)
    my = pos[..., 1].astype(np.float32)
    samples = cv2.remap(np.asarray(image, np.float32), mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    g = np.diff(samples, axis=1)
    return g / (np.abs(g).sum(1, keepdims=True) + 1e-6)


def curve_normals(shape: np.ndarray, layout) -> np.ndarray:
    """Unit normals of every landmark from the layout's curves (vertical for points on none)."""
    from app.landmarks import get_layout

    lay = get_layout(layout)
    p = np.asarray(shape, dtype=float)
    tangent = np.zeros_like(p)
    for curve in lay.curves:
        idx = list(curve.indices)
        n = len(idx)
        for k, i in enumerate(idx):
            if curve.closed:
                prev, nxt = idx[(k - 1) % n], idx[(k + 1) % n]
            else:
                prev, nxt = idx[max(k - 1, 0)], idx[min(k + 1, n - 1)]
            tangent[i] += p[nxt] - p[prev]
    norm = np.linalg.norm(tangent, axis=1)
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    normal[norm < 1e-9] = (0.0, 1.0)
    return normal / np.linalg.norm(normal, axis=1, keepdims=True)
