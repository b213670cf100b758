"""One photo of a 3-D head of the ICT kit, with its face80 landmarks.

A person of the kit (``ict/person.py``, the module the expression database uses)
makes an expression (``expression.py``) and turns their head before a
perspective camera (``camera.py``: yaw up to +-45, pitch and roll up to +-20
degrees); the full mesh is rasterised with a z-buffer (``raster.py``) at up to
three times the photo's resolution and shaded per pixel (``shading.py``: key,
fill and sky light, ambient occlusion, a shadow map, specular), its skin
painted in the head's unrolled map (``skin.py``), its eyes and mouth in their
own colours (``eyes.py``, ``mouth.py``), hair grown over the scalp and hanging
beside the face (``hair.py``).  What is round the head -- background, neck and
clothes, glasses, an occluding hand, camera blur, noise and JPEG -- is the 2-D
renderer's (``app/data/simulate/render/scene.py``).

The landmarks are the projected rows of the landmark table (``ict/table.py``):
the kit's vertices and the points chosen for face80's others; the jaw's points
slide along the visible outline as the head turns (300-W's convention), each
pupil is the middle of the iris the lids leave visible.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache

import numpy as np

from app.data.simulate.camera import Camera, image_points, pose
from app.data.simulate.ict.person import face80_image, face80_points3d, landmark_rows, sample_person
from app.data.simulate.render.face import Rendered
from app.data.simulate.render.look import sample_look
from app.data.simulate.render.scene import background, body, camera_effects, glasses, occluder
from app.data.simulate.render3d import shading
from app.data.simulate.render3d.expression import sample_expression
from app.data.simulate.render3d.eyes import eye_centres, sample_eye_colours, turn_eyes
from app.data.simulate.render3d.hair import CHIN_V, grow_hair, paint_hair_map, paint_scalp, sample_hairline
from app.data.simulate.render3d.head_mesh import (
    GUMS, IRIS, MOUTH, SCLERA, SKIN, TEETH, HeadMesh, default_head_mesh, vertex_normals,
)
from app.data.simulate.render3d.mouth import sample_mouth_colours
from app.data.simulate.render3d.raster import rasterise
from app.data.simulate.render3d.skin import generic_points, paint_skin_maps
from app.data.simulate.render3d.surface import HAIR, Paints, Surfaces, shade_surfaces

# Head pose spread (yaw, pitch, roll): photos turn the head more often than they tilt it; a yaw
# of 24 degrees s.d. (a fifth of the heads beyond 30 degrees) against 18 made a 1000-face model
# 0.0029 better on strongly turned HELEN faces and 0.0004 worse on frontal ones (benchmarks.md).
POSE_SD_DEG = (24.0, 8.0, 8.0)
POSE_LIMIT_DEG = (45.0, 20.0, 20.0)
DISTANCE_MM = (450.0, 2000.0)          # log-uniform: from arm's length to across a room
SUPERSAMPLE_EYE_PX = 150.0             # render at least this large between the eye corners, then shrink
MOUTH_OPEN_FOR_OCCLUSION = {"jawOpen": 0.6}   # the mouth's inside is seen when it is open
DETAIL_AO_DIRECTIONS, DETAIL_AO_BIAS_MM = 48, 0.3
INSIDE_DEPTH_BIAS_MM = 4.0
NECK_CUT_MM = (80.0, 110.0)           # the mesh's neck ends this far below the chin
TEXELS_PER_PIXEL = 0.75                # of the large image: 1.5 texels per photo pixel at s = 2


@lru_cache(maxsize=2)
def generic_occlusion(mesh: HeadMesh) -> np.ndarray:
    """Per-vertex ambient occlusion of the generic head: the whole head, then the mouth's inside
    (with the jaw open: when it shows) and the eyes, each in maps framed on them (teeth and lids
    are millimetres across: a whole-head map would blur them)."""
    basis = mesh.kit.basis
    closed = basis.neutral
    opened = closed + basis.expression_delta(MOUTH_OPEN_FOR_OCCLUSION)
    out = shading.vertex_occlusion(closed, mesh.vertex_normals(closed), mesh.triangles)
    for shape, materials in ((opened, (MOUTH, GUMS, TEETH)), (closed, (SCLERA, IRIS))):
        part = np.unique(mesh.triangles[np.isin(mesh.material, materials)])
        out[part] = shading.vertex_occlusion(shape, mesh.vertex_normals(shape), mesh.triangles, part,
                                             directions=DETAIL_AO_DIRECTIONS, bias_mm=DETAIL_AO_BIAS_MM)
    return out


def _camera(rng, eye_px: float, eye_mm: float, size: tuple[int, int], ppm_face: float) -> Camera:
    yaw, pitch, roll = np.clip(np.asarray(POSE_SD_DEG) * rng.standard_normal(3),
                               -np.asarray(POSE_LIMIT_DEG), np.asarray(POSE_LIMIT_DEG))
    w, h = size
    centre = np.array([w / 2, h / 2]) + rng.normal(0, 0.07, 2) * w - np.array([0.0, 35.0 * ppm_face])
    distance = float(np.exp(rng.uniform(*np.log(DISTANCE_MM))))
    return Camera(float(yaw), float(pitch), float(roll), eye_px / eye_mm, centre, distance)


def _scaled(camera: Camera, s: int) -> Camera:
    """The camera of an image ``s`` times larger whose s x s blocks average to this one's pixels."""
    return dataclasses.replace(camera, pixels_per_mm=camera.pixels_per_mm * s, centre=camera.centre * s + (s - 1) / 2)


def render_head(rng: np.random.Generator, eye_corner_px: float | None = None, effects: bool = True,
                mesh: HeadMesh | None = None) -> Rendered:
    """One random photo of a head of the kit and its face80 landmarks (image pixels)."""
    import cv2

    from app.data.simulate.ict.extract import default_rows

    mesh = mesh or default_head_mesh()
    rows = default_rows()
    person = sample_person(rng, rows)
    label, intensity, weights, gaze = sample_expression(rng, person)
    look = sample_look(rng, float(rng.uniform(-1.0, 1.0)))
    lights = shading.sample_lights(rng)
    eye_px = float(eye_corner_px or rng.uniform(60.0, 150.0))
    neutral80 = face80_points3d(person.head({}).shape(rows.basis), rows.table)
    eye_mm = float(np.linalg.norm(neutral80[31] - neutral80[44]))
    ppm = eye_px / eye_mm
    face_px = 150.0 * ppm
    w = int(face_px * rng.uniform(1.5, 2.4))
    h = int(w * rng.uniform(0.9, 1.3))
    camera = _camera(rng, eye_px, eye_mm, (w, h), ppm)
    vertices = turn_eyes(person.head(weights, camera).shape(mesh.kit.basis), mesh, gaze)
    table_rows = landmark_rows(vertices, rows.table)
    points = face80_image(table_rows, rows.table, camera)
    p3 = face80_points3d(table_rows, rows.table)

    s = int(np.clip(np.ceil(SUPERSAMPLE_EYE_PX / eye_px), 1, 3))
    big = _scaled(camera, s)
    paints, hair = _paints(rng, look, mesh, vertices, big)
    neck_cut = float(rng.uniform(*NECK_CUT_MM)) + CHIN_V
    surfaces = _surfaces(mesh, vertices, hair, camera, neck_cut)
    cover = rasterise(image_points(surfaces.vertices, big), surfaces.depth, surfaces.triangles,
                      (h * s, w * s))
    colour = shade_surfaces(cover, surfaces, paints, lights, camera.eye, s)
    # Composite at the photo's size: the head's coverage and its colour times coverage, each
    # averaged over the s x s blocks (what compositing at the large size and shrinking gives).
    mask, layer = cover.image(np.ones(len(colour), np.float32)), cover.image(colour.astype(np.float32))
    if s > 1:
        mask = cv2.resize(mask, (w, h), interpolation=cv2.INTER_AREA)
        layer = cv2.resize(layer, (w, h), interpolation=cv2.INTER_AREA)
    img = background(rng, h, w)
    body(rng, img, p3, camera, look.skin * (lights.key.ambient.mean() + 0.6 * lights.key.diffuse.mean()), mask)
    img = (img * (1.0 - mask[..., None]) + layer).astype(np.float32)
    glasses(rng, img, p3, camera, look.glasses)
    if rng.random() < 0.08:
        occluder(rng, img, points, look.skin)
    out = camera_effects(rng, img, face_px) if effects else np.clip(np.round(img * 255), 0, 255).astype(np.uint8)
    meta = {"label": label, "intensity": intensity, "yaw": camera.yaw, "pitch": camera.pitch, "roll": camera.roll,
            "gaze": [float(g) for g in gaze], "glasses": look.glasses, "hair": look.hair_style,
            "beard": look.beard, "distance_mm": camera.distance_mm, "supersampling": s}
    return Rendered(out, points, meta)


def _paints(rng, look, mesh: HeadMesh, vertices: np.ndarray, big: Camera) -> tuple[Paints, object]:
    """The skin's maps, the hair (geometry and map), the eyes' and mouth's colours of one render."""
    k = float(np.clip(big.pixels_per_mm * TEXELS_PER_PIXEL, 1.0, 2.5))
    canvas, maps = paint_skin_maps(rng, look, k)
    hair_map = paint_hair_map(rng, look)
    hair = None
    if look.hair_style != "bald":
        hairline = sample_hairline(rng, look, float(generic_points()[15:31, 1].min()))
        paint_scalp(rng, hairline, hair_map, canvas, maps)
        hair = grow_hair(rng, look, mesh, vertices, hairline)
    paints = Paints(canvas, maps, sample_eye_colours(rng, look), sample_mouth_colours(rng, look.skin), hair_map, mesh)
    return paints, hair


def _surfaces(mesh: HeadMesh, vertices: np.ndarray, hair, camera: Camera, neck_cut: float) -> Surfaces:
    """Everything to draw, posed: the head's triangles down to ``neck_cut`` and the hair's."""
    posed = pose(vertices, camera)
    low = mesh.texture_uv[mesh.triangles, 1].min(1) > neck_cut
    keep = ~(low & (mesh.material == SKIN))
    triangles, material = mesh.triangles[keep], mesh.material[keep]
    normals, occlusion = mesh.vertex_normals(posed), generic_occlusion(mesh)
    # The eye's glossy surface is the eyeball's sphere (the kit's cornea is not drawn, and its
    # iris is a flat disc): the catchlight sits where a sphere puts it.
    for side, centre in eye_centres(vertices, mesh).items():
        eye = mesh.eyes[side].vertices
        offset = posed[eye] - pose(centre[None], camera)[0]
        normals[eye] = offset / np.linalg.norm(offset, axis=1, keepdims=True)
    # The mouth's inside lies behind the lips; where a strong expression presses it through the
    # skin by a little, the skin stays in front.
    depth = posed[:, 2].copy()
    inside = np.setdiff1d(np.unique(triangles[np.isin(material, (MOUTH, GUMS, TEETH))]),
                          np.unique(triangles[material == SKIN]))
    depth[inside] -= INSIDE_DEPTH_BIAS_MM
    texture, generic = mesh.texture_uv, mesh.kit.basis.neutral
    if hair is not None:
        hair_posed = pose(hair.vertices, camera)
        drawn = hair.drawn_triangles()
        triangles = np.vstack([triangles, drawn + len(posed)])
        material = np.r_[material, np.full(len(drawn), HAIR, np.int8)]
        normals = np.vstack([normals, vertex_normals(hair_posed, hair.triangles)])
        occlusion = np.r_[occlusion, hair.occlusion]
        texture = np.vstack([texture, hair.texture])
        generic = np.vstack([generic, np.zeros((len(hair_posed), 3))])
        depth = np.r_[depth, hair_posed[:, 2]]
        posed = np.vstack([posed, hair_posed])
    return Surfaces(posed, depth, triangles, material, normals, occlusion, texture, generic)
