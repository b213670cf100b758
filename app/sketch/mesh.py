"""The triangle mesh a sketch and a photo are warped with: landmarks plus a still frame.

The mesh's vertices are the face's landmarks (they move with the expression)
followed by anchors that never move: a ring around the head, at a distance from
the face that expressions do not reach (brows rise, the jaw drops), and a box
far outside the picture, so every point of any view lies in some triangle.  The
space between the face and the ring absorbs the motion; hair, ears and
background beyond the ring stay exactly still.

The triangulation is the Delaunay triangulation of the rest (neutral) vertices.
A warp is piecewise affine on it, so it is one-to-one exactly when no triangle
changes orientation: ``FaceMesh.flipped`` checks that for any geometry.

Some landmarks legitimately pass over others: a lid closes over the pupil, an
inner lip corner slides past the outer one a pixel away, a pressed lip's inner
line reaches its outer outline.  So the mesh leaves the pupils out (the iris
stroke follows them) and joins each mouth corner's inner and outer point into
one vertex; and ``FaceMesh.untangle`` moves the vertices of any triangle that a
geometry still reverses rigidly with their surroundings until every triangle is
positive again.  The warp stays one-to-one whatever geometry it is given;
feature strokes still follow the landmarks exactly (``app.sketch.features``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

RING_POINTS = 20
# Ring around the landmarks' box, in face widths (sides) and face heights (top, bottom).
RING_MARGIN = {"side": 0.32, "top": 0.6, "bottom": 0.32}


MIN_AREA = 1e-6      # px^2: a triangle must keep a positive area to count as unflipped
UNTANGLE_GROWTH = 4   # rings of neighbours the repaired region may grow by
KEEP_AREA = 0.05      # a repaired triangle keeps at least this fraction of its rest area
# face80 landmarks kept out of the mesh: the pupils (lids pass over them, the iris stroke follows them);
# and landmarks that share a mesh vertex: the inner and outer point of each mouth corner.
MESH_EXCLUDE = {"face80": (39, 48)}
MESH_MERGE = {"face80": ((60, 72), (66, 76))}


@dataclass(frozen=True, eq=False)
class FaceMesh:
    """Rest vertices ``(M, 2)`` and triangles ``(T, 3)`` of positive signed area.

    The first ``len(weights)`` vertices move with the face: ``weights @ geometry``
    (each a landmark, or the mean of landmarks joined into one vertex); the others
    are still anchors.
    """

    rest: np.ndarray
    weights: np.ndarray           # (n_moving, N)
    triangles: np.ndarray

    @property
    def n_points(self) -> int:
        return self.weights.shape[1]

    @property
    def n_moving(self) -> int:
        return self.weights.shape[0]

    @property
    def anchors(self) -> np.ndarray:
        return self.rest[self.n_moving:]

    def vertices(self, geometry: np.ndarray) -> np.ndarray:
        """All mesh vertices for a face ``geometry`` (N, 2): the landmarks moved, the anchors still."""
        g = np.asarray(geometry, dtype=float)
        if g.shape != (self.n_points, 2):
            raise ValueError(f"geometry must be {self.n_points} x 2, got {g.shape}")
        if not np.all(np.isfinite(g)):
            raise ValueError("geometry contains NaN or infinite coordinates")
        return np.vstack([self.weights @ g, self.anchors])

    def signed_areas(self, vertices: np.ndarray) -> np.ndarray:
        a, b, c = (vertices[self.triangles[:, k]] for k in range(3))
        return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))

    def flipped(self, vertices: np.ndarray) -> np.ndarray:
        """Indices of triangles that ``vertices`` (M, 2) reverse or flatten (empty: one-to-one)."""
        return np.flatnonzero(self.signed_areas(vertices) <= MIN_AREA)

    def untangle(self, vertices: np.ndarray) -> np.ndarray:
        """``vertices`` with every triangle positive, changed as little as it can be.

        Only the moving vertices of reversed triangles (the region) are changed:
        they take the positions nearest to the asked ones (least squares) at which
        every triangle touching them keeps at least ``KEEP_AREA`` of its rest
        area, found by SLSQP from a start where the region moves rigidly with its
        surroundings.  If that fails, the region grows by a ring of neighbours and
        is solved again; should even that not settle, the whole motion is scaled
        down to the largest fraction that keeps the mesh positive (the rest mesh is,
        by construction).
        """
        v = np.asarray(vertices, dtype=float)
        bad = self.flipped(v)
        if len(bad) == 0:
            return v
        neighbours = self._neighbours()
        region = {int(i) for i in np.unique(self.triangles[bad]) if i < self.n_moving}
        for _ in range(UNTANGLE_GROWTH):
            if not region:
                break
            placed = self._solve_region(v, sorted(region), neighbours)
            if placed is not None:
                return placed
            region |= {int(j) for i in region for j in neighbours[i] if j < self.n_moving}
        motion = v - self.rest
        lo, hi = 0.0, 1.0
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            if len(self.flipped(self.rest + mid * motion)) == 0:
                lo = mid
            else:
                hi = mid
        return self.rest + lo * motion

    def _solve_region(self, target: np.ndarray, inside: list[int], neighbours) -> np.ndarray | None:
        """Least-squares placement of the ``inside`` vertices keeping their triangles positive."""
        from scipy.optimize import minimize

        touching = np.flatnonzero(np.isin(self.triangles, inside).any(1))
        tris = self.triangles[touching]
        floor = KEEP_AREA * self.signed_areas(self.rest)[touching] + MIN_AREA
        v = target.copy()
        ring = sorted({j for i in inside for j in neighbours[i]} - set(inside))
        start = self.rest[inside] + (target[ring] - self.rest[ring]).mean(0)

        def placed(x):
            v[inside] = x.reshape(-1, 2)
            return v

        column = {vertex: k for k, vertex in enumerate(inside)}
        corner_cols = np.array([[column.get(int(i), -1) for i in t] for t in tris])

        def margin(x):
            w = placed(x)
            a, b, c = w[tris[:, 0]], w[tris[:, 1]], w[tris[:, 2]]
            area = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
            return area - floor

        def margin_jac(x):
            w = placed(x)
            a, b, c = w[tris[:, 0]], w[tris[:, 1]], w[tris[:, 2]]
            grads = (0.5 * np.column_stack([b[:, 1] - c[:, 1], c[:, 0] - b[:, 0]]),
                     0.5 * np.column_stack([c[:, 1] - a[:, 1], a[:, 0] - c[:, 0]]),
                     0.5 * np.column_stack([a[:, 1] - b[:, 1], b[:, 0] - a[:, 0]]))
            jac = np.zeros((len(tris), 2 * len(inside)))
            rows = np.arange(len(tris))
            for k in range(3):
                ok = corner_cols[:, k] >= 0
                jac[rows[ok], 2 * corner_cols[ok, k]] += grads[k][ok, 0]
                jac[rows[ok], 2 * corner_cols[ok, k] + 1] += grads[k][ok, 1]
            return jac

        goal = target[inside].ravel()
        res = minimize(lambda x: float(((x - goal) ** 2).sum()), start.ravel(), jac=lambda x: 2 * (x - goal),
                       constraints=[{"type": "ineq", "fun": margin, "jac": margin_jac}], method="SLSQP",
                       options={"maxiter": 100, "ftol": 1e-4})
        out = placed(res.x).copy()
        return out if len(self.flipped(out)) == 0 else None

    def _neighbours(self) -> list[list[int]]:
        """Each vertex's mesh neighbours (cached)."""
        cached = self.__dict__.get("_nbr")
        if cached is None:
            sets = [set() for _ in range(len(self.rest))]
            for a, b, c in self.triangles.tolist():
                sets[a] |= {b, c}
                sets[b] |= {a, c}
                sets[c] |= {a, b}
            cached = [sorted(x) for x in sets]
            object.__setattr__(self, "_nbr", cached)
        return cached

    def warp_vertices(self, geometry: np.ndarray) -> np.ndarray:
        """Mesh vertices for ``geometry``, untangled: the warp they define is one-to-one."""
        return self.untangle(self.vertices(geometry))


def head_ring(geometry: np.ndarray, n: int = RING_POINTS) -> np.ndarray:
    """``n`` points on an ellipse around the face, beyond the reach of its expressions."""
    g = np.asarray(geometry, dtype=float)
    lo, hi = g.min(0), g.max(0)
    fw, fh = hi - lo
    x0, x1 = lo[0] - RING_MARGIN["side"] * fw, hi[0] + RING_MARGIN["side"] * fw
    y0, y1 = lo[1] - RING_MARGIN["top"] * fh, hi[1] + RING_MARGIN["bottom"] * fh
    centre = np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1)])
    radii = np.array([0.5 * (x1 - x0), 0.5 * (y1 - y0)]) * np.sqrt(2.0)   # the ellipse round the box
    angle = np.linspace(0.0, 2 * np.pi, n, endpoint=False) + np.pi / n
    return centre + radii * np.column_stack([np.cos(angle), np.sin(angle)])


def outer_frame(canvas_size, ring: np.ndarray) -> np.ndarray:
    """Eight points of a box three times the canvas (and the ring), so every view is covered."""
    w, h = float(canvas_size[0]), float(canvas_size[1])
    lo = np.minimum([-w, -h], ring.min(0) - [w, h])
    hi = np.maximum([2 * w, 2 * h], ring.max(0) + [w, h])
    mid = 0.5 * (lo + hi)
    return np.array([[lo[0], lo[1]], [mid[0], lo[1]], [hi[0], lo[1]], [hi[0], mid[1]],
                     [hi[0], hi[1]], [mid[0], hi[1]], [lo[0], hi[1]], [lo[0], mid[1]]])


def delaunay_triangles(points: np.ndarray) -> np.ndarray:
    """The Delaunay triangulation of distinct points (M, 2): vertex indices (T, 3).

    OpenCV's ``Subdiv2D`` (the library already loaded for every picture) rather than
    SciPy's: ``scipy.spatial`` costs 0.3 s to import, a quarter of the budget of a whole
    ``mien animate`` run.  ``Subdiv2D`` keeps its points in float32 and reports triangles
    by their corners, which are mapped back to the points they were inserted as.
    """
    import cv2

    p = np.asarray(points, dtype=float)
    lo, hi = np.floor(p.min(0)) - 2, np.ceil(p.max(0)) + 2
    subdiv = cv2.Subdiv2D((int(lo[0]), int(lo[1]), int(hi[0] - lo[0]) + 1, int(hi[1] - lo[1]) + 1))
    subdiv.insert([(float(x), float(y)) for x, y in p])
    corners = subdiv.getTriangleList().reshape(-1, 2).astype(np.float32)
    index = {pt: k for k, pt in enumerate(map(tuple, p.astype(np.float32)))}
    try:
        return np.array([index[tuple(c)] for c in corners], dtype=np.int64).reshape(-1, 3)
    except KeyError:
        raise ValueError("mesh points must be distinct at float32 precision") from None


def build_mesh(rest_geometry: np.ndarray, canvas_size, layout: str | None = "face80") -> FaceMesh:
    """Mesh of a neutral face ``rest_geometry`` (N, 2) on a canvas of ``(width, height)`` pixels."""
    g = np.asarray(rest_geometry, dtype=float)
    if g.ndim != 2 or g.shape[1] != 2 or len(g) < 3 or not np.all(np.isfinite(g)):
        raise ValueError(f"rest geometry must be a finite N x 2 array, got shape {g.shape}")
    weights = _moving_vertices(len(g), layout)
    ring = head_ring(g)
    rest = np.vstack([_separate_coincident(weights @ g), ring, outer_frame(canvas_size, ring)])
    tri = delaunay_triangles(rest)
    mesh = FaceMesh(rest, weights, tri)
    areas = mesh.signed_areas(rest)
    tri[areas < 0] = tri[areas < 0][:, [0, 2, 1]]           # every triangle of positive signed area
    return FaceMesh(rest, weights, tri)


def _moving_vertices(n_points: int, layout: str | None) -> np.ndarray:
    """(n_moving, N) weights: one row per mesh vertex that follows the landmarks."""
    known = layout == "face80" and n_points == 80
    exclude = set(MESH_EXCLUDE.get(layout, ())) if known else set()
    groups = [tuple(m) for m in MESH_MERGE.get(layout, ())] if known else []
    grouped = {i for grp in groups for i in grp}
    rows = [(i,) for i in range(n_points) if i not in exclude and i not in grouped] + groups
    w = np.zeros((len(rows), n_points))
    for r, grp in enumerate(rows):
        w[r, list(grp)] = 1.0 / len(grp)
    return w


def _separate_coincident(points: np.ndarray, gap: float = 1e-3) -> np.ndarray:
    """Move apart landmarks that coincide (a shut mouth marked with one line for both lips),
    by ``gap`` pixels, so each gets triangles of its own and can pull the mesh when it moves."""
    p = points.copy()
    for i in range(len(p)):
        d = np.abs(p[:i] - p[i]).max(1) if i else np.zeros(0)
        if np.any(d < gap):
            p[i] += gap * np.array([0.0, 1.0]) * (1 + np.count_nonzero(d < gap))
    return p
