"""Geometry on the kit's mesh for placing landmarks: surface paths, surface points, plane cuts.

Used once, to build the landmark table from the full mesh (``table.py``); every
result is a set of *rows*: a point as a fixed linear combination of a few
vertices (``vertices``, ``weights``), so it follows identity and expression
exactly (the model is linear).  Positions are measured on the
generic neutral in the canonical frame (mm, y down).
"""

from __future__ import annotations

import numpy as np

from app.data.simulate.ict.basis import FullKit

PLANE_OFFSET_MM = 1e-3


def triangles(polygons: np.ndarray) -> np.ndarray:
    """Quads (a, b, c, d) split into (a, b, c) and (a, c, d); -1 pads a triangle."""
    polygons = np.asarray(polygons)
    first = polygons[:, [0, 1, 2]]
    quads = polygons[polygons[:, 3] >= 0]
    return np.vstack([first, quads[:, [0, 2, 3]]])


def face_triangles(kit: FullKit, groups=("face",)) -> np.ndarray:
    return np.vstack([triangles(kit.group_polygons(g)) for g in groups])


def _edges(kit: FullKit, groups) -> np.ndarray:
    tri = face_triangles(kit, groups)
    return np.unique(np.sort(np.vstack([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1), axis=0)


def rings(kit: FullKit, seeds: np.ndarray, groups=("face",)) -> np.ndarray:
    """Edge hops from the nearest of ``seeds`` for every vertex (a large number where unreachable)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import shortest_path

    edges, n = _edges(kit, groups), kit.basis.n_rows
    graph = coo_matrix((np.ones(2 * len(edges)), (np.r_[edges[:, 0], edges[:, 1]], np.r_[edges[:, 1], edges[:, 0]])),
                       shape=(n, n)).tocsr()
    hops = shortest_path(graph, unweighted=True, indices=np.asarray(seeds)).min(0)
    return np.where(np.isfinite(hops), hops, 10 ** 6).astype(int)


def surface_path(kit: FullKit, start: int, end: int, groups=("face",), allowed: np.ndarray | None = None) -> np.ndarray:
    """The shortest path along mesh edges from vertex ``start`` to ``end`` (vertex indices),
    through ``allowed`` vertices only (a boolean mask; default all)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    edges = _edges(kit, groups)
    if allowed is not None:
        ok = np.asarray(allowed).copy()
        ok[[start, end]] = True
        edges = edges[ok[edges[:, 0]] & ok[edges[:, 1]]]
    points = kit.basis.neutral
    length = np.linalg.norm(points[edges[:, 0]] - points[edges[:, 1]], axis=1)
    n = len(points)
    graph = coo_matrix((np.r_[length, length], (np.r_[edges[:, 0], edges[:, 1]], np.r_[edges[:, 1], edges[:, 0]])),
                       shape=(n, n)).tocsr()
    _, previous = dijkstra(graph, indices=start, return_predecessors=True)
    path = [end]
    while path[-1] != start:
        step = previous[path[-1]]
        if step < 0:
            raise ValueError(f"no path on the mesh from vertex {start} to {end}")
        path.append(step)
    return np.array(path[::-1])


def along_polyline(points2d: np.ndarray, fractions) -> list[tuple[int, float]]:
    """For arc-length ``fractions`` of a 2-D polyline: (segment k, share t) with p = (1-t) p_k + t p_k+1."""
    seg = np.linalg.norm(np.diff(points2d, axis=0), axis=1)
    cum = np.r_[0.0, np.cumsum(seg)]
    out = []
    for f in fractions:
        s = float(np.clip(f, 0.0, 1.0)) * cum[-1]
        k = int(np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(seg) - 1))
        out.append((k, float((s - cum[k]) / max(seg[k], 1e-12))))
    return out


def path_rows(kit: FullKit, path: np.ndarray, fractions) -> tuple[np.ndarray, np.ndarray]:
    """Rows at arc-length ``fractions`` of a vertex path, measured in the frontal view (x, y)."""
    xy = kit.basis.neutral[path, :2]
    vertices, weights = [], []
    for k, t in along_polyline(xy, fractions):
        vertices.append([path[k], path[k + 1], path[k + 1]])
        weights.append([1.0 - t, t, 0.0])
    return np.array(vertices), np.array(weights)


def frontal_surface_point(kit: FullKit, xy, groups=("face",)) -> tuple[np.ndarray, np.ndarray]:
    """The front-most surface point seen at frontal position ``xy``: 3 vertices and barycentric weights."""
    tri = face_triangles(kit, groups)
    p = kit.basis.neutral
    a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
    q = np.asarray(xy, dtype=float)
    v0, v1, v2 = (b - a)[:, :2], (c - a)[:, :2], q - a[:, :2]
    den = v0[:, 0] * v1[:, 1] - v1[:, 0] * v0[:, 1]
    ok = np.abs(den) > 1e-12
    den = np.where(ok, den, 1.0)
    u = (v2[:, 0] * v1[:, 1] - v1[:, 0] * v2[:, 1]) / den
    v = (v0[:, 0] * v2[:, 1] - v2[:, 0] * v0[:, 1]) / den
    inside = ok & (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9)
    if not np.any(inside):
        raise ValueError(f"no surface at frontal position {q}")
    depth = np.where(inside, (1 - u - v) * a[:, 2] + u * b[:, 2] + v * c[:, 2], -np.inf)
    k = int(np.argmax(depth))
    return tri[k], np.array([1 - u[k] - v[k], u[k], v[k]])


def plane_cut(kit: FullKit, point: np.ndarray, normal: np.ndarray, groups=("face",)) -> tuple[np.ndarray, np.ndarray]:
    """The curve where the plane through ``point`` with ``normal`` cuts the mesh, in order.

    The cut crosses mesh edges; two crossings are neighbours when they share a triangle.
    Returned is the chain of crossings through the one nearest ``point``, as rows:
    vertex pairs (M, 2) and weights (M, 2).
    """
    tri = face_triangles(kit, groups)
    p = kit.basis.neutral
    normal = np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    # A hair off the given point: the mirror-symmetric mesh has vertices exactly on its midline.
    side = (p - point) @ normal - PLANE_OFFSET_MM
    tri_edges = np.stack([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]], axis=1)     # (T, 3, 2)
    tri_edges = np.sort(tri_edges, axis=2)
    crossed = side[tri_edges[..., 0]] * side[tri_edges[..., 1]] < 0                     # (T, 3)
    cut = crossed.sum(1) == 2
    pairs = tri_edges[cut][crossed[cut]].reshape(-1, 2, 2)                              # two edges per triangle
    edges, inverse = np.unique(pairs.reshape(-1, 2), axis=0, return_inverse=True)
    links = inverse.reshape(-1, 2)
    s0, s1 = side[edges[:, 0]], side[edges[:, 1]]
    t = s0 / (s0 - s1)
    position = (1 - t)[:, None] * p[edges[:, 0]] + t[:, None] * p[edges[:, 1]]
    neighbours: dict[int, list[int]] = {}
    for a, b in links:
        neighbours.setdefault(int(a), []).append(int(b))
        neighbours.setdefault(int(b), []).append(int(a))
    start = int(np.argmin(np.linalg.norm(position - point, axis=1)))
    # Walk both ways from the start a step at a time, so that a cut closing round the head
    # ends opposite the start, not next to it.
    seen = {start}
    ends = [[start], [start]]
    grown = True
    while grown:
        grown = False
        for walk in ends:
            nxt = [n for n in neighbours.get(walk[-1], []) if n not in seen]
            if nxt:
                walk.append(nxt[0])
                seen.add(nxt[0])
                grown = True
    chain = ends[0][::-1] + ends[1][1:]
    chain = np.array(chain)
    return edges[chain], np.column_stack([1 - t[chain], t[chain]])


def combine(kit: FullKit, vertices: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Positions (R, 3) of rows on the generic neutral."""
    return np.einsum("rkc,rk->rc", kit.basis.neutral[np.asarray(vertices)], np.asarray(weights))
