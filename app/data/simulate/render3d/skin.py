"""The skin's albedo, painted in the head's unrolled texture map by the 2-D renderer's painters.

The map is the head mesh's own (``head_mesh.unroll``: u = R x azimuth about a
vertical axis through the head, v = height, both mm, so the front of the face
is the frontal picture and the sides are unrolled, not squeezed).  The
painters of ``app/data/simulate/render/`` draw into it exactly as onto their
frontal canvas -- skin tone and mottling, blush, freckles, wrinkles, brows as
hair strokes, lids with crease, make-up and lashes, nostrils and alar creases,
lips and lipstick, stubble and beards -- at the generic neutral's face80 points
unrolled, so every painted feature sits under its landmarks on every head
(the texture moves with the mesh).  The eyeballs are geometry of their own
(``eyes.py``): of the 2-D painter's eyes only the lids and lashes are used.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from app.data.simulate.render.canvas import Canvas
from app.data.simulate.render.hair import paint_beard
from app.data.simulate.render.look import Look
from app.data.simulate.render.paint import (
    Maps, eye_outlines, paint_brows, paint_lashes, paint_lid, paint_lips, paint_nose, paint_skin,
)
from app.data.simulate.render3d.head_mesh import unroll

U_RANGE_MM = (-250.0, 250.0)     # azimuth +-143 degrees: the sides and part of the back
V_RANGE_MM = (-130.0, 240.0)     # from above the head to the bottom of the neck
REMAP_ROW = 1024


@lru_cache(maxsize=1)
def generic_points() -> np.ndarray:
    """face80 points (80, 3) of the kit's generic neutral in the unrolled map (u, v, canonical z)."""
    from app.data.simulate.ict.extract import default_rows
    from app.data.simulate.ict.person import face80_points3d

    rows = default_rows()
    p = face80_points3d(rows.basis.neutral, rows.table)
    return np.column_stack([unroll(p), p[:, 2]])


def skin_canvas(k: float) -> Canvas:
    """The unrolled map at ``k`` texels per mm."""
    return Canvas.covering(U_RANGE_MM, V_RANGE_MM, k)


def paint_skin_maps(rng: np.random.Generator, look: Look, k: float) -> tuple[Canvas, Maps]:
    """A person's skin maps (albedo, specular strength, occlusion of painted creases, emission)."""
    canvas = skin_canvas(k)
    p = generic_points()
    maps = Maps(canvas.blank(3), canvas.blank(), canvas.blank(value=1.0), canvas.blank(3), canvas.blank())
    paint_skin(maps, canvas, p, look, rng, canvas.blank(value=1.0))
    for eye in eye_outlines(p):
        paint_lid(maps, canvas, eye, look, rng)
        paint_lashes(maps, canvas, eye, look, rng)
    paint_brows(maps, canvas, p, look, rng)
    paint_nose(maps, canvas, p, look, rng)
    paint_lips(maps, canvas, p, look, rng)
    paint_beard(maps, canvas, p, look, rng, look.beard)
    return canvas, maps


def sample_maps(canvas: Canvas, maps: Maps, uv: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Albedo (K, 3), specular strength (K,) and painted occlusion (K,) at unrolled points ``uv`` (K, 2)."""
    import cv2

    n = len(uv)
    px = np.zeros((-(-n // REMAP_ROW) * REMAP_ROW, 2), np.float32)
    px[:n] = canvas.px(uv) - 0.5                         # texel centres sit at half-texels
    # cv2.remap wants image-shaped maps of under 32767 rows: the points in rows of REMAP_ROW.
    mx, my = px[:, 0].reshape(-1, REMAP_ROW), px[:, 1].reshape(-1, REMAP_ROW)

    def at(image):
        out = cv2.remap(image, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        return out.reshape(len(px), -1)[:n]

    return at(maps.albedo), at(maps.spec)[:, 0], at(maps.ao)[:, 0]
