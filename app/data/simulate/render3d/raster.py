"""A z-buffered triangle rasteriser in vectorised NumPy: which triangle each pixel sees, and where.

The classic scan conversion by edge functions (Pineda, "A parallel algorithm for
polygon rasterization", SIGGRAPH 1988), done for every triangle at once: each
triangle lists the pixel centres of its bounding box, keeps those on its inner
side of all three edges, and the nearest surface wins each pixel through one
``np.maximum.at`` over integer keys that pack the depth above the triangle's
number.  The result is exact and deterministic (a tie in depth goes to the
higher triangle number, whatever the order of work) and it is a G-buffer: per
covered pixel the triangle and its barycentric weights, from which the caller
interpolates any vertex attribute (normals, texture coordinates, positions).

Pixel ``(x, y)`` is sampled at its centre, the point ``(x, y)`` in image
coordinates (OpenCV's convention, the landmarks' too).  Depth is interpolated
linearly in the image, not perspective-correctly: at the nearest camera (450 mm)
it is off by up to 0.15 mm, far less than the gaps between surfaces that
decide what is seen; measured figures in docs/landmarker.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEPTH_QUANTUM = 1e-3          # depth resolution of the z-buffer (in the caller's depth units, here mm)
_TRIANGLE_BITS = 20           # up to a million triangles per call


@dataclass(frozen=True)
class Coverage:
    """What a rasterised image sees.

    Attributes
    ----------
    shape : (height, width)
    pixels : (K,) flat indices (``y * width + x``) of the covered pixels, increasing
    triangles : (K,) the triangle (row of the caller's array) seen at each of them
    weights : (K, 3) float32 barycentric weights of that triangle's corners at the pixel
    """

    shape: tuple
    pixels: np.ndarray
    triangles: np.ndarray
    weights: np.ndarray

    def mask(self) -> np.ndarray:
        """(h, w) bool: where any triangle is seen."""
        out = np.zeros(self.shape[0] * self.shape[1], bool)
        out[self.pixels] = True
        return out.reshape(self.shape)

    def interpolate(self, corner_values: np.ndarray) -> np.ndarray:
        """Per covered pixel, the barycentric blend of per-corner values (T, 3, C) -> (K, C)."""
        v = np.take(corner_values, self.triangles, axis=0)           # (K, 3, C)
        return np.einsum("kj,kjc->kc", self.weights, v)

    def interpolate_vertices(self, vertex_values: np.ndarray, triangles: np.ndarray) -> np.ndarray:
        """Per covered pixel, the blend of per-vertex values (V, C) over ``triangles`` (T, 3)."""
        corners = np.take(triangles, self.triangles, axis=0)           # (K, 3)
        out = self.weights[:, 0:1] * np.take(vertex_values, corners[:, 0], axis=0)
        out += self.weights[:, 1:2] * np.take(vertex_values, corners[:, 1], axis=0)
        out += self.weights[:, 2:3] * np.take(vertex_values, corners[:, 2], axis=0)
        return out

    def image(self, values: np.ndarray, background=0.0) -> np.ndarray:
        """An (h, w, C) or (h, w) image holding ``values`` (K, ...) at the covered pixels."""
        values = np.asarray(values)
        out = np.full((self.shape[0] * self.shape[1],) + values.shape[1:], background, dtype=values.dtype)
        out[self.pixels] = values
        return out.reshape(tuple(self.shape) + values.shape[1:])


def front_facing(xy: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(T,) bool: triangles whose corners run clockwise in the image (y down), i.e. counter-clockwise
    seen by a viewer with y up -- the side the mesh's outward winding shows."""
    a, b, c = (np.take(xy, triangles[:, k], axis=0) for k in range(3))
    return _signed_area(a, b, c) < 0


def _signed_area(a, b, c) -> np.ndarray:
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


def rasterise(xy: np.ndarray, depth: np.ndarray, triangles: np.ndarray, shape: tuple,
              cull_back: bool = True) -> Coverage:
    """The nearest triangle and its barycentric weights at every pixel centre.

    Parameters
    ----------
    xy : (V, 2) image positions of the vertices (pixels)
    depth : (V,) nearness of each vertex: **larger is nearer** the camera
    triangles : (T, 3) vertex indices
    shape : (height, width) of the image
    cull_back : drop triangles that face away from the camera (``front_facing``): a closed
        mesh's back never shows, and it halves the work
    """
    h, w = int(shape[0]), int(shape[1])
    triangles = np.asarray(triangles, dtype=np.intp)
    if len(triangles) >= 1 << _TRIANGLE_BITS:
        raise ValueError(f"at most {1 << _TRIANGLE_BITS} triangles per call")
    xy = np.asarray(xy, dtype=np.float64)
    x = [np.take(xy[:, 0], triangles[:, k]) for k in range(3)]
    y = [np.take(xy[:, 1], triangles[:, k]) for k in range(3)]
    area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0])
    x0 = np.ceil(np.minimum(np.minimum(x[0], x[1]), x[2])).astype(np.intp)
    x1 = np.floor(np.maximum(np.maximum(x[0], x[1]), x[2])).astype(np.intp)
    y0 = np.ceil(np.minimum(np.minimum(y[0], y[1]), y[2])).astype(np.intp)
    y1 = np.floor(np.maximum(np.maximum(y[0], y[1]), y[2])).astype(np.intp)
    np.maximum(x0, 0, out=x0)
    np.maximum(y0, 0, out=y0)
    np.minimum(x1, w - 1, out=x1)
    np.minimum(y1, h - 1, out=y1)
    keep = (x1 >= x0) & (y1 >= y0) & (np.abs(area) > 1e-12)
    if cull_back:
        keep &= area < 0
    order = np.flatnonzero(keep)
    if len(order) == 0:
        return Coverage((h, w), np.zeros(0, np.intp), np.zeros(0, np.intp), np.zeros((0, 3), np.float32))
    bw = (x1 - x0 + 1)[order]
    count = bw * (y1 - y0 + 1)[order]
    # Per kept triangle: its corners relative to its box's first pixel (small numbers, so single
    # precision is exact enough), depths relative to the nearest-to-farthest range, 1 / area.
    ox, oy = x0[order].astype(np.float64), y0[order].astype(np.float64)
    d = np.asarray(depth, dtype=np.float64)
    d = d - d.min()
    table = np.empty((10, len(order)), np.float32)
    for k in range(3):
        table[k] = np.take(x[k], order) - ox
        table[3 + k] = np.take(y[k], order) - oy
        table[6 + k] = np.take(d, np.take(triangles[:, k], order))
    table[9] = 1.0 / np.take(area, order)
    # Every (triangle, pixel of its box) pair, flattened.
    owner = np.repeat(np.arange(len(order)), count)
    local = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    bw_o = np.take(bw, owner)
    lx, ly = local % bw_o, local // bw_o
    c = np.take(table, owner, axis=1)
    fx, fy = lx.astype(np.float32), ly.astype(np.float32)
    # Barycentric weight of corner k: the area of the triangle the pixel makes with the other
    # two corners, over the whole area (edge functions; all >= 0 inside, either winding).
    dx1, dy1, dx2, dy2 = c[1] - fx, c[4] - fy, c[2] - fx, c[5] - fy
    w0 = (dx1 * dy2 - dy1 * dx2) * c[9]
    dx0, dy0 = c[0] - fx, c[3] - fy
    w1 = (dx2 * dy0 - dy2 * dx0) * c[9]
    w2 = 1.0 - w0 - w1
    inside = np.flatnonzero((w0 >= 0) & (w1 >= 0) & (w2 >= 0))
    w0, w1, w2, c = w0[inside], w1[inside], w2[inside], np.take(c[6:9], inside, axis=1)
    owner = np.take(owner, inside)
    tri = np.take(order, owner)
    px = np.take(x0[order], owner) + np.take(lx, inside)
    py = np.take(y0[order], owner) + np.take(ly, inside)
    z = w0 * c[0] + w1 * c[1] + w2 * c[2]
    flat = py * w + px
    # Nearer is larger; the depth fills the high bits, the triangle number breaks ties.
    quantised = np.round(z / DEPTH_QUANTUM).astype(np.int64) + 1
    key = (quantised << _TRIANGLE_BITS) | tri.astype(np.int64)
    buffer = np.zeros(h * w, np.int64)
    np.maximum.at(buffer, flat, key)
    won = np.take(buffer, flat) == key
    pixels = flat[won]
    sort = np.argsort(pixels, kind="stable")
    weights = np.column_stack([w0[won], w1[won], w2[won]]).astype(np.float32)[sort]
    return Coverage((h, w), pixels[sort], tri[won][sort], weights)
