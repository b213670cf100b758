"""The parts of the ICT head a renderer draws: triangles, their materials, eyeballs, texture coordinates.

Built once per process from the full kit (``../shared/third_party/ict-facekit``,
26 719 vertices; ``load_full_kit``), in the simulator's canonical frame (mm, y
down; ``basis.py``).  What is drawn, and why (the measured facts are in
``../shared/notes/3d-face-rendering.md``):

* skin (``face``, ``head_and_neck``), the mouth's inside (``mouth_socket``,
  ``gums_and_tongue``, ``teeth``), the cups behind the eyes (``eye_socket_*``)
  and the eyeballs (``sclera_*``, ``iris_*``).  The sockets close the mesh, so
  an open mouth or eye shows its inside, never the background;
* the sclera's **cornea bulge is dropped**: in the kit it is transparent, and an
  opaque one hides the iris (every sclera polygon whose corners all lie within
  ``CORNEA_RADIUS_MM`` of the eye's axis, in front of the centre);
* not drawn: the lacrimal fluid, eye-blend and eye-occlusion layers (thin
  transparent films) and the lash cards (lashes are painted on the lids).

Texture coordinates are the renderer's own: the generic neutral unrolled about
a vertical axis through the head (``unroll``: u = R * azimuth, v = height, in
mm, so u is x on the front of the face).  The kit's UV layout squeezes the
lid margins and eye corners into a few texels (``docs/landmarker.md``); in the
unrolled map a millimetre of the front of the face is a millimetre everywhere,
so the 2-D painter's brushes, sized in mm, paint there unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from app.data.simulate.ict.basis import FullKit, full_kit_path, load_full_kit
from app.data.simulate.ict.mesh import triangles as split_quads

# Materials, one per drawn part.
SKIN, MOUTH, GUMS, TEETH, SOCKET, SCLERA, IRIS = range(7)
DRAWN = (("face", SKIN), ("head_and_neck", SKIN), ("mouth_socket", MOUTH), ("gums_and_tongue", GUMS),
         ("teeth", TEETH), ("eye_socket_left", SOCKET), ("eye_socket_right", SOCKET),
         ("sclera_left", SCLERA), ("sclera_right", SCLERA), ("iris_left", IRIS), ("iris_right", IRIS))
EYES = (("right", "sclera_right", "iris_right"), ("left", "sclera_left", "iris_left"))
CORNEA_RADIUS_MM = 6.2        # the kit's transparent cornea: this close to the eye's axis
UNROLL_AXIS_Z_MM = -85.0      # the vertical axis of the unrolled map (the head's middle, canonical z)
UNROLL_RADIUS_MM = 100.0      # u = this x azimuth: about the face's distance from the axis


@dataclass(frozen=True)
class Eyeball:
    """One eye: its vertices (sclera and iris), the centre of its sphere and its radius (mm)."""

    vertices: np.ndarray
    centre: np.ndarray
    radius: float


@dataclass(frozen=True, eq=False)
class HeadMesh:
    """What the renderer draws of the kit's mesh.

    Attributes
    ----------
    kit : the full kit (its linear model gives each person's vertices)
    triangles : (T, 3) vertex indices, the kit's outward winding
    material : (T,) int8, one of SKIN ... IRIS
    texture_uv : (V, 2) float32 the unrolled map of the generic neutral (mm)
    eyes : {"right": Eyeball, "left": Eyeball}
    incidence : sparse (V, T) matrix that sums each triangle's normal into its three corners
    """

    kit: FullKit
    triangles: np.ndarray
    material: np.ndarray
    texture_uv: np.ndarray
    eyes: dict
    incidence: object

    @property
    def n_vertices(self) -> int:
        return self.kit.basis.n_rows

    def vertex_normals(self, vertices: np.ndarray) -> np.ndarray:
        """Area-weighted unit normals (V, 3) of ``vertices`` (canonical or posed), pointing out."""
        normals = self.incidence @ _face_normals(vertices, self.triangles)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True) + 1e-12
        return normals


def _face_normals(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Outward normals (T, 3) of triangles in the kit's winding, as long as twice their area."""
    v = np.asarray(vertices, dtype=np.float32)
    a, b, c = (np.take(v, triangles[:, k], axis=0) for k in range(3))
    # The canonical frame mirrors the kit's (y flipped): its outward winding gives inward normals.
    return np.cross(c - a, b - a)


def vertex_normals(vertices: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Area-weighted unit normals (V, 3) of any triangles in the kit's winding over ``vertices``."""
    face = _face_normals(vertices, triangles)
    normals = np.zeros((len(vertices), 3), np.float32)
    for k in range(3):
        np.add.at(normals, triangles[:, k], face)
    return normals / (np.linalg.norm(normals, axis=1, keepdims=True) + 1e-12)


def unroll(points: np.ndarray) -> np.ndarray:
    """(N, 2) unrolled map of canonical points: (R * azimuth about the head's axis, y)."""
    p = np.asarray(points, dtype=float)
    azimuth = np.arctan2(p[:, 0], p[:, 2] - UNROLL_AXIS_Z_MM)
    return np.column_stack([UNROLL_RADIUS_MM * azimuth, p[:, 1]])


def _cornea(kit: FullKit, sclera: str, centre: np.ndarray) -> np.ndarray:
    """Polygons (rows of ``kit.polygons``) of the sclera's transparent cornea bulge."""
    _, _, first, last = kit.groups[sclera]
    polygons = kit.polygons[first:last + 1]
    p = kit.basis.neutral
    near_axis = np.linalg.norm(p[:, :2] - centre[:2], axis=1) < CORNEA_RADIUS_MM
    in_front = p[:, 2] > centre[2]
    corner_ok = np.where(polygons >= 0, near_axis[polygons] & in_front[polygons], True)
    return first + np.flatnonzero(corner_ok.all(1))


def _sphere(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares sphere through points: centre (3,), radius."""
    a = np.column_stack([2.0 * points, np.ones(len(points))])
    solution = np.linalg.lstsq(a, (points ** 2).sum(1), rcond=None)[0]
    centre = solution[:3]
    return centre, float(np.sqrt(solution[3] + centre @ centre))


def build_head_mesh(kit: FullKit) -> HeadMesh:
    p = kit.basis.neutral
    eyes, dropped = {}, []
    for side, sclera, iris in EYES:
        vertices = np.r_[kit.group_vertices(sclera), kit.group_vertices(iris)]
        centre, radius = _sphere(p[kit.group_vertices(sclera)])
        eyes[side] = Eyeball(vertices, centre, radius)
        dropped.append(_cornea(kit, sclera, centre))
    dropped = np.concatenate(dropped)
    tris, mats = [], []
    for group, material in DRAWN:
        _, _, first, last = kit.groups[group]
        rows = np.setdiff1d(np.arange(first, last + 1), dropped)
        t = split_quads(kit.polygons[rows])
        tris.append(t)
        mats.append(np.full(len(t), material, np.int8))
    triangles = np.vstack(tris).astype(np.intp)
    return HeadMesh(kit, triangles, np.concatenate(mats), unroll(p).astype(np.float32), eyes,
                    _incidence(triangles, kit.basis.n_rows))


def _incidence(triangles: np.ndarray, n_vertices: int):
    from scipy.sparse import csr_matrix

    rows = triangles.reshape(-1)
    cols = np.repeat(np.arange(len(triangles)), 3)
    return csr_matrix((np.ones(len(rows), np.float32), (rows, cols)), shape=(n_vertices, len(triangles)))


@lru_cache(maxsize=1)
def default_head_mesh() -> HeadMesh:
    """The head mesh of the full kit in ``../shared`` (a one-line error when it is absent)."""
    path = full_kit_path()
    if not path.is_file():
        raise ValueError(f"rendering ICT heads needs the full ICT Face Model Light at {path} "
                         "(../shared/third_party/ict-facekit; it is not in a fresh clone)")
    return build_head_mesh(load_full_kit(path))
