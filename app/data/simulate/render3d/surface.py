"""The colour of every pixel the head covers: its material, albedo, normal, occlusion and light.

After rasterising (``raster.py``), each covered pixel knows its triangle and
barycentric weights; one interpolation of a per-vertex table gives it the
surface normal, the 3-D position, the ambient occlusion, the skin's texture
coordinates and the generic neutral's position (the eyes' own map).  The
material of the triangle picks the albedo: skin from the painted maps
(``skin.py``), eyes from ``eyes.py``, teeth, gums and the mouth's back from
``mouth.py``, hair from ``hair.py``; ``shading.shade`` lights them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.data.simulate.render3d import shading
from app.data.simulate.render3d.eyes import eye_albedo
from app.data.simulate.render3d.head_mesh import GUMS, IRIS, MOUTH, SCLERA, SKIN, SOCKET, TEETH
from app.data.simulate.render3d.raster import Coverage
from app.data.simulate.render3d.skin import sample_maps

HAIR = 7                      # the material of the hair's triangles (after the head's)
SHADOW_SOFTNESS_PX = 1.2      # blur of the shadow's edge, in pixels of the photo
# Specular strength and shininess of the parts that are not skin or hair.
GLOSS = {TEETH: (0.4, 40.0), GUMS: (0.8, 60.0), MOUTH: (0.3, 30.0), SOCKET: (0.0, 1.0)}
EYE_GLOSS = (2.0, 250.0)      # the wet cornea: a small, bright catchlight


@dataclass(frozen=True)
class Surfaces:
    """Everything drawn: posed vertices (V, 3), their depth for the z-buffer (V,), triangles
    (T, 3), material per triangle, and per vertex the normal, ambient occlusion, texture
    coordinates (skin: the unrolled map; hair: its own) and generic-neutral position (eyes)."""

    vertices: np.ndarray
    depth: np.ndarray
    triangles: np.ndarray
    material: np.ndarray
    normals: np.ndarray
    occlusion: np.ndarray
    texture: np.ndarray
    generic: np.ndarray

    def table(self) -> np.ndarray:
        """(V, 12) float32: normal, position, occlusion, texture (2), generic position (3)."""
        return np.column_stack([self.normals, self.vertices, self.occlusion, self.texture,
                                self.generic]).astype(np.float32)


@dataclass(frozen=True)
class Paints:
    """What colours the surfaces: the skin's maps and canvas, eye and mouth colours, the hair."""

    canvas: object
    maps: object
    eyes: object
    mouth: object
    hair: object
    mesh: object


def shade_surfaces(cover: Coverage, surfaces: Surfaces, paints: Paints, lights: shading.Lights,
                   eye_point: np.ndarray, s: int) -> np.ndarray:
    """sRGB colours (K, 3) of the covered pixels (``cover`` of ``surfaces.triangles``)."""
    import cv2

    at = cover.interpolate_vertices(surfaces.table(), surfaces.triangles)
    normals, position, occlusion = at[:, 0:3], at[:, 3:6], at[:, 6].copy()
    texture, generic = at[:, 7:9], at[:, 9:12]
    normals /= np.linalg.norm(normals, axis=1, keepdims=True) + 1e-9
    view = eye_point[None].astype(np.float32) - position
    view /= np.linalg.norm(view, axis=1, keepdims=True) + 1e-9
    # Seen from behind (the inside of hanging hair): lit as its front.
    flip = (normals * view).sum(1) < 0
    normals[flip] *= -1.0
    material = surfaces.material[cover.triangles]
    n = len(cover.pixels)
    albedo = np.zeros((n, 3), np.float32)
    specular = np.zeros(n, np.float32)
    shininess = np.full(n, lights.key.shininess, np.float32)
    skin = material == SKIN
    if skin.any():
        albedo[skin], specular[skin], painted_ao = sample_maps(paints.canvas, paints.maps, texture[skin])
        occlusion[skin] *= painted_ao
    eye = (material == SCLERA) | (material == IRIS)
    if eye.any():
        albedo[eye] = eye_albedo(generic[eye], material[eye] == IRIS, paints.mesh, paints.eyes)
        specular[eye], shininess[eye] = EYE_GLOSS
    for kind, colour in ((TEETH, paints.mouth.teeth), (GUMS, paints.mouth.gums), (MOUTH, paints.mouth.socket),
                         (SOCKET, paints.mouth.eye_socket)):
        where = material == kind
        albedo[where] = colour
        specular[where], shininess[where] = GLOSS[kind]
    hair = material == HAIR
    if hair.any():
        albedo[hair], specular[hair] = paints.hair.albedo(texture[hair])
        shininess[hair] = paints.hair.shininess
    lit = None
    if lights.cast_shadows:
        shadow = shading.depth_map(surfaces.vertices, surfaces.triangles, lights.key.direction,
                                   shading.SHADOW_MAP_PX)
        lit_image = cover.image(shading.shadow_factor(position, shadow), background=1.0)
        lit_image = cv2.GaussianBlur(lit_image, (0, 0), SHADOW_SOFTNESS_PX * s)
        lit = lit_image.reshape(-1)[cover.pixels]
    return shading.shade(albedo, normals, view, occlusion, specular, shininess, lights, lit)
