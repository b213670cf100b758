"""Hair as geometry: a shell grown over the scalp and, for longer styles, hair hanging beside the face.

* The **hairline** (``Hairline``) is drawn in the unrolled map of the generic
  head (``head_mesh.unroll``): its height above the brows on the forehead, the
  temples (receding or not), a sideburn in front of the ear, over the ear, down
  to the nape; a fringe brings it down towards the brows.
* The **shell**: the skin's triangles above the hairline, each vertex moved out
  along its normal by the hair's thickness, which grows from nothing at the
  hairline over ``RAMP_MM`` (hair thins out at its edge) and is fuller on the
  crown.  It gives the head its volume and silhouette and covers the brows
  under a fringe.
* The **curtains**: for long hair (and some medium cuts), a sheet round the back
  of the head from the temples down past the jaw or to the shoulders, outside
  every part of the head above it (hair falls), its front edge in front of or
  behind the ear.  It hides the far side of the jaw's outline on turned heads
  and meets the near side's cheek, as hair does in photos.

The albedo is the hair colour with strands: noise stretched along the fall of
the hair, finer streaks, darker depths (``HairPaint``).  The skin under the
hairline is painted in the hair's colour too (``paint_scalp``), so the shell's
thin edge and the skin agree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.data.simulate.render.canvas import Canvas, blend
from app.data.simulate.render.look import Look
from app.data.simulate.render.paint import Maps, noise_field
from app.data.simulate.render3d.head_mesh import SKIN, UNROLL_AXIS_Z_MM, HeadMesh, vertex_normals

RAMP_MM = 20.0               # the shell's thickness grows over this much from the hairline
TIPS_MM = (3.0, 4.0)         # the hair's edge: locks this wide, reaching this far either way
THICKNESS_MM = {"short": (2.0, 7.0), "medium": (5.0, 14.0), "long": (5.0, 12.0)}
CURTAIN_SHARE = {"short": 0.0, "medium": 0.3, "long": 1.0}
CURTAIN_DROP_MM = {"medium": (50.0, 120.0), "long": (120.0, 260.0)}   # below the chin's height: less
CURTAIN_TOP_V = -55.0        # the curtains start on the shell, above the ears
HAIR_MAP_U = (-330.0, 330.0)
HAIR_MAP_V = (-130.0, 420.0)
HAIR_TEXELS_PER_MM = 1.5
U_LIMIT = (-320.0, 320.0)
CHIN_V = 108.0               # the generic chin's height in the map


@dataclass(frozen=True)
class Hairline:
    """The hairline's height v (mm, down) at each |u| of the unrolled map, per side."""

    knots_u: np.ndarray
    right_v: np.ndarray
    left_v: np.ndarray

    def v_at(self, u: np.ndarray) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        return np.where(u < 0, np.interp(-u, self.knots_u, self.right_v), np.interp(u, self.knots_u, self.left_v))

    def depth(self, uv: np.ndarray) -> np.ndarray:
        """How far (mm) each point lies above the hairline, into the hair (negative: skin)."""
        return self.v_at(uv[:, 0]) - uv[:, 1]


def sample_hairline(rng: np.random.Generator, look: Look, brow_top_v: float) -> Hairline:
    front = brow_top_v - 0.85 * look.hairline_mm
    if look.fringe > 0:
        front = max(front, brow_top_v - 3.0 - (1.0 - look.fringe) * (0.75 * look.hairline_mm - 8.0))
    sides = []
    for _ in range(2):
        temple = front + rng.uniform(-3.0, 18.0)
        sideburn = rng.uniform(-15.0, 30.0)
        over_ear = rng.uniform(-30.0, -18.0)
        nape = rng.uniform(50.0, 100.0)
        sides.append([front, front + rng.uniform(-2.0, 4.0), temple, temple + 10.0, -20.0, sideburn, sideburn,
                      over_ear, over_ear, 20.0, nape])
    knots = np.array([0.0, 40.0, 72.0, 105.0, 120.0, 126.0, 136.0, 142.0, 185.0, 205.0, 245.0])
    return Hairline(knots, np.array(sides[0]), np.array(sides[1]))


@dataclass(frozen=True)
class HairPaint:
    """The hair's albedo map over the unrolled head and the curtains' own (u, v)."""

    canvas: Canvas
    colour: np.ndarray
    specular: float
    shininess: float

    def albedo_at(self, uv: np.ndarray) -> np.ndarray:
        import cv2

        px = self.canvas.px(uv).astype(np.float32) - 0.5
        row = 1024
        n = len(uv)
        grid = np.zeros((-(-n // row) * row, 2), np.float32)
        grid[:n] = px
        out = cv2.remap(self.colour, grid[:, 0].reshape(-1, row), grid[:, 1].reshape(-1, row), cv2.INTER_LINEAR,
                        borderMode=cv2.BORDER_REPLICATE)
        return out.reshape(-1, 3)[:n]

    def albedo(self, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.albedo_at(uv), np.full(len(uv), self.specular, np.float32)


def paint_hair_map(rng: np.random.Generator, look: Look) -> HairPaint:
    canvas = Canvas.covering(HAIR_MAP_U, HAIR_MAP_V, HAIR_TEXELS_PER_MM)
    shape = (canvas.height, canvas.width)
    curly = rng.random() < 0.2
    # Strands: noise long along the fall (v) and fine across it (u); curls: round blobs.
    along, across = (3.0, 3.0) if curly else (rng.uniform(15.0, 40.0), rng.uniform(0.6, 1.5))
    small = rng.standard_normal((max(2, int(canvas.height / (along * canvas.k)) + 2),
                                 max(2, int(canvas.width / (across * canvas.k)) + 2))).astype(np.float32)
    import cv2

    strands = cv2.resize(small, (canvas.width, canvas.height), interpolation=cv2.INTER_CUBIC)
    broad = noise_field(rng, shape, 20.0 * canvas.k)
    variation = rng.uniform(0.15, 0.35)
    shade = 1.0 + variation * strands + 0.12 * broad
    albedo = np.clip(look.hair[None, None] * shade[..., None], 0.0, 1.0).astype(np.float32)
    return HairPaint(canvas, albedo, float(rng.uniform(0.05, 0.35)), float(rng.uniform(8.0, 30.0)))


def paint_scalp(rng: np.random.Generator, hairline: Hairline, hair: HairPaint, canvas: Canvas, maps: Maps) -> None:
    """The skin above the hairline in the hair's colour, thinning out across the hairline."""
    X, Y = canvas.mm_grid()
    depth = hairline.v_at(X) - Y
    jitter = noise_field(rng, depth.shape, 1.0 * canvas.k) * 2.0
    cover = np.clip((depth + jitter) / 4.0 + 0.5, 0.0, 1.0).astype(np.float32)
    colour = hair.albedo_at(np.column_stack([X.ravel(), Y.ravel()])).reshape(X.shape + (3,))
    blend(maps.albedo, cover, colour, 1.0)
    maps.spec[:] *= 1.0 - 0.5 * cover


@dataclass(frozen=True)
class HairGeometry:
    """The hair's triangles over vertices of their own (canonical, not posed), wound as the kit's
    (outwards), and which of them are seen from both sides (the curtains)."""

    vertices: np.ndarray
    triangles: np.ndarray
    two_sided: np.ndarray        # (T,) bool
    texture: np.ndarray          # (V, 2) coordinates in the hair map
    occlusion: np.ndarray        # (V,) ambient occlusion (hair's inside is darker)

    def drawn_triangles(self) -> np.ndarray:
        """The triangles to rasterise: the two-sided ones once more, wound the other way."""
        return np.vstack([self.triangles, self.triangles[self.two_sided][:, ::-1]])


def grow_hair(rng: np.random.Generator, look: Look, mesh: HeadMesh, vertices: np.ndarray,
              hairline: Hairline) -> HairGeometry | None:
    """The shell and curtains of ``look.hair_style`` on a head (``vertices``: canonical, the
    person's own shape), or None for a bald head."""
    if look.hair_style == "bald":
        return None
    thickness = float(rng.uniform(*THICKNESS_MM[look.hair_style]))
    parts = [_shell(mesh, vertices, hairline, thickness, rng)]
    if rng.random() < CURTAIN_SHARE[look.hair_style]:
        parts.append(_curtains(rng, look, mesh, vertices, thickness))
    offset, tri = 0, []
    for part in parts:
        tri.append(part.triangles + offset)
        offset += len(part.vertices)
    return HairGeometry(np.vstack([p.vertices for p in parts]), np.vstack(tri),
                        np.concatenate([p.two_sided for p in parts]), np.vstack([p.texture for p in parts]),
                        np.concatenate([p.occlusion for p in parts]))


def _shell(mesh: HeadMesh, vertices: np.ndarray, hairline: Hairline, thickness: float, rng) -> HairGeometry:
    skin = mesh.triangles[mesh.material == SKIN]
    u = mesh.texture_uv[:, 0]
    # A ragged edge: locks of hair reach over the hairline or stop short of it.
    knots = np.arange(U_LIMIT[0], U_LIMIT[1] + TIPS_MM[0], TIPS_MM[0])
    locks = np.interp(u, knots, rng.uniform(-1.0, 1.0, len(knots)) * TIPS_MM[1])
    depth = hairline.depth(mesh.texture_uv) + locks
    in_hair = depth[skin].min(1) > -1.0
    tri = skin[in_hair]
    used = np.unique(tri)
    index = np.full(len(vertices), -1)
    index[used] = np.arange(len(used))
    normals = vertex_normals(vertices, skin)[used]
    uv = mesh.texture_uv[used]
    crown = np.clip((-60.0 - uv[:, 1]) / 50.0, 0.0, 1.0) * np.clip(1.0 - np.abs(uv[:, 0]) / 150.0, 0.0, 1.0)
    grow = np.clip(depth[used] / RAMP_MM, 0.0, 1.0) ** 0.7
    lift = 0.4 + thickness * grow * (1.0 + 0.6 * crown * rng.uniform(0.0, 1.0))
    shell = vertices[used] + normals * lift[:, None]
    occlusion = (0.75 + 0.25 * grow).astype(np.float32)
    return HairGeometry(shell, index[tri], np.zeros(len(tri), bool), uv.astype(np.float32), occlusion)


def _curtains(rng, look: Look, mesh: HeadMesh, vertices: np.ndarray, thickness: float) -> HairGeometry:
    """Two sheets (one per side) falling from above the ears round the back, outside the head."""
    drop = float(rng.uniform(*CURTAIN_DROP_MM[look.hair_style]))
    bottom = CHIN_V + drop - 60.0
    rows = np.linspace(CURTAIN_TOP_V, bottom, 28)
    outside = _head_radius(vertices[np.unique(mesh.triangles[mesh.material == SKIN])], rows)
    verts, tris, texture, occlusion = [], [], [], []
    for sign in (-1.0, 1.0):
        front = np.radians(rng.uniform(58.0, 95.0))
        angles = sign * np.linspace(front, np.pi, 24)
        grid = np.zeros((len(rows), len(angles), 3))
        flare = rng.uniform(0.0, 0.08)
        for j, a in enumerate(angles):
            # Hair falls: at each height outside everything of the head above it.
            r = np.maximum.accumulate(outside(a)) + thickness * 0.8 + 1.5 + (rows - rows[0]) * flare
            grid[:, j] = np.column_stack([r * np.sin(a), rows + rng.normal(0.0, 2.0), UNROLL_AXIS_Z_MM + r * np.cos(a)])
        grid[-1, :, 1] += rng.normal(0.0, 8.0, len(angles))      # a ragged end
        base = sum(len(v) for v in verts)
        verts.append(grid.reshape(-1, 3))
        texture.append(np.column_stack([100.0 * np.repeat(angles[None], len(rows), 0).ravel(),
                                         np.repeat(rows, len(angles))]))
        depth_share = np.repeat(np.linspace(0.0, 1.0, len(rows)), len(angles))
        occlusion.append(0.85 - 0.25 * depth_share)
        tris.append(base + _grid_triangles(grid))
    tris = np.vstack(tris)
    return HairGeometry(np.vstack(verts), tris, np.ones(len(tris), bool), np.vstack(texture).astype(np.float32),
                        np.concatenate(occlusion).astype(np.float32))


def _head_radius(points: np.ndarray, rows: np.ndarray):
    """``radius(azimuth) -> (len(rows),)``: the head's largest distance from the unrolled map's axis
    at each height of ``rows`` within 8 degrees of ``azimuth`` (60 mm where nothing is)."""
    azimuth = np.arctan2(points[:, 0], points[:, 2] - UNROLL_AXIS_Z_MM)
    radius = np.hypot(points[:, 0], points[:, 2] - UNROLL_AXIS_Z_MM)
    n_az, step = 90, rows[1] - rows[0]
    ia = np.floor((azimuth + np.pi) / (2 * np.pi) * n_az).astype(int) % n_az
    iv = np.round((points[:, 1] - rows[0]) / step).astype(int)
    ok = (iv >= 0) & (iv < len(rows))
    table = np.full((n_az, len(rows)), 60.0)
    np.maximum.at(table, (ia[ok], iv[ok]), radius[ok])

    def radius_at(angle: float) -> np.ndarray:
        k = int(np.floor((angle + np.pi) / (2 * np.pi) * n_az)) % n_az
        return table[[(k + d) % n_az for d in (-2, -1, 0, 1, 2)]].max(0)

    return radius_at


def _grid_triangles(grid: np.ndarray) -> np.ndarray:
    """The quads of a (rows, cols, 3) vertex grid round the head's axis as triangles wound so that
    their normals point away from the axis (the kit's outward winding)."""
    n_rows, n_cols = grid.shape[:2]
    r, c = np.meshgrid(np.arange(n_rows - 1), np.arange(n_cols - 1), indexing="ij")
    a = (r * n_cols + c).ravel()
    b, d = a + 1, a + n_cols
    tri = np.vstack([np.column_stack([a, d, b]), np.column_stack([b, d, d + 1])])
    flat = grid.reshape(-1, 3)
    normals = vertex_normals(flat, tri)
    outward = flat - np.array([0.0, 0.0, UNROLL_AXIS_Z_MM])
    outward[:, 1] = 0.0
    return tri if (normals * outward).sum() > 0 else tri[:, ::-1]
