"""Render one simulated face as a photo, with its 80 landmarks.

The person, expression and head pose come from the simulator
(``app.data.simulate``); the look (skin, hair, eyes, makeup, glasses), light,
background and camera are randomised here.  The face is painted and shaded on
the canonical canvas (``paint.py``, ``surface.py``), warped into the photo by
the inverse projection of its height field, and composited over a background,
neck and clothes before camera effects (blur, noise, JPEG) are applied.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from app.data.simulate.render.canvas import Canvas
from app.data.simulate.render.look import Light, sample_light, sample_look
from app.data.simulate.render.hair import paint_beard, paint_ears, paint_hair
from app.data.simulate.render.paint import (
    BROWS, EYES, Maps, paint_brows, paint_eyes, paint_lips, paint_nose, paint_skin,
)
from app.data.simulate.render.scene import background, body, camera_effects, glasses, occluder
from app.data.simulate.render.surface import HeadSurface, inverse_map
from app.data.pairs import EXPRESSIONS
from app.data.simulate.camera import Camera, head_rotation, project
from app.data.simulate.generator import sample_person

POSE_SD_DEG = (14.0, 9.0, 9.0)       # yaw, pitch, roll: wider than the simulator's posed photos
POSE_LIMIT_DEG = (32.0, 22.0, 35.0)


@dataclass
class Rendered:
    image: np.ndarray                  # (h, w, 3) uint8 BGR
    points: np.ndarray                 # (80, 2) face80, image pixels
    meta: dict = field(default_factory=dict)


def sample_render_camera(rng: np.random.Generator, eye_corner_px: float, centre: np.ndarray) -> Camera:
    yaw, pitch, roll = (np.clip(np.asarray(POSE_SD_DEG) * rng.standard_normal(3),
                                -np.asarray(POSE_LIMIT_DEG), np.asarray(POSE_LIMIT_DEG)))
    return Camera(float(yaw), float(pitch), float(roll), eye_corner_px / 93.0, np.asarray(centre, float))


def _vary_geometry(points3d: np.ndarray, rng) -> np.ndarray:
    """Zero-mean extra shape variation beyond the simulator's people (widens the shape model)."""
    p = points3d.copy()
    p[:, 0] *= 1.0 + 0.04 * rng.standard_normal()
    p[:, 1] *= 1.0 + 0.03 * rng.standard_normal()
    for idx, inner_i, outer_i in BROWS:
        idx = np.array(idx)
        # Stretch about the brow's extreme on the nose side.
        inner = p[idx, 0].max() if p[inner_i, 0] > p[outer_i, 0] else p[idx, 0].min()
        stretch = 1.0 + 0.1 * rng.standard_normal()
        p[idx, 0] = inner + (p[idx, 0] - inner) * stretch
        p[idx, 1] += 1.5 * rng.standard_normal()
    lift = 3.0 * rng.standard_normal()
    for i in range(15):   # move the top of the contour up or down, fading towards the chin
        d = abs(i - 7) / 7.0
        p[i, 1] += lift * (1.0 + d) * d ** 2
    return p


# Where photo annotations put some points, against the simulator's anthropometric ones (mm,
# + lateral).  Annotators of photos (MUCT, 300-W) mark the brow ends at the last visible hairs
# -- the tail well beyond the outer canthus, the head over the inner one -- and the inner eye
# corner where the lids meet, lateral of the caruncle.  Measured as the median differences
# between renders and MUCT's frontal faces (camera a) in the eye-corner frame, x 93 mm; the
# evaluation set (HELEN) was not used.
BROW_OUTER_SHIFT_MM = 7.0
BROW_INNER_SHIFT_MM = -2.5
EYE_INNER_SHIFT_MM = 4.5


# Photo annotators also mark the nose base, the top of the upper lip and the chin a little lower
# than the painted features put them (mm, + down); the brow and eye shifts above change the
# painting, these move the labels only.  Measured as the median vertical offsets (eye-corner
# frame, x 93 mm) of the fits on MUCT's 34 photos of a model trained without them; the
# evaluation set (HELEN) was not used for the amounts (its fits are off the same way, 2-3 mm).
# The next points along the lip and the jaw take half, so the curves stay smooth.
LABEL_DROP_MM = {"subnasale": 3.3, "right_alar_base": 3.7, "left_alar_base": 3.7, "upper_lip_top": 3.2,
                 "upper_lip_right_1": 1.6, "upper_lip_left_1": 1.6, "contour_07": 3.4, "contour_06": 1.7,
                 "contour_08": 1.7}


def photo_labels(points3d: np.ndarray) -> np.ndarray:
    """The painted face's points where a photo's annotator would mark them (``LABEL_DROP_MM``)."""
    from app.landmarks import get_layout

    index = {name: i for i, name in enumerate(get_layout("face80").point_names)}
    p = np.array(points3d, dtype=float)
    for name, drop in LABEL_DROP_MM.items():
        p[index[name], 1] += drop
    return p


def photo_convention(points3d: np.ndarray) -> np.ndarray:
    """The face's points moved to where a photo's annotator would put them (see above); the
    painting follows the moved points, so render and landmarks agree."""
    p = points3d.copy()
    for group, shifts in ((BROWS, (BROW_INNER_SHIFT_MM, BROW_OUTER_SHIFT_MM)), (EYES, (EYE_INNER_SHIFT_MM, 0.0))):
        for idx, inner, outer in group:
            idx = np.array(idx)
            side = np.sign(p[outer, 0] - p[inner, 0])
            t = np.clip((p[idx, 0] - p[inner, 0]) / (p[outer, 0] - p[inner, 0]), 0.0, 1.0)
            p[idx, 0] += side * (shifts[0] * (1 - t) + shifts[1] * t)
    return p


def _cast_shadow(surface: HeadSurface, l_head: np.ndarray) -> np.ndarray:
    """Soft shadow (0 lit .. 1 dark) of the height field towards the light (horizon marching)."""
    import cv2

    z = surface.z
    k = surface.canvas.k
    lxy = l_head[:2]
    if np.linalg.norm(lxy) < 1e-3:
        return np.zeros_like(z)
    h, w = z.shape
    occlusion = np.zeros_like(z)
    for t in (1.5, 3.0, 5.0, 8.0, 12.0, 18.0, 26.0):
        # Height of the surface t mm along the light, seen from each pixel.
        m = np.float32([[1, 0, t * lxy[0] * k], [0, 1, t * lxy[1] * k]])
        ahead = cv2.warpAffine(z, m, (w, h), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                               borderMode=cv2.BORDER_REPLICATE)
        occlusion = np.maximum(occlusion, ahead - (z + t * l_head[2]))
    return np.clip(occlusion / 2.0, 0.0, 1.0)


def _shade(maps: Maps, surface: HeadSurface, light: Light, rot: np.ndarray) -> np.ndarray:
    """Lambert (wrapped) + ambient with occlusion + Blinn-Phong, in linear light; returns sRGB 0..1."""
    n = surface.normals()
    l_head = rot.T @ light.direction
    v_head = rot.T @ np.array([0.0, 0.0, 1.0])
    ndotl = n @ l_head.astype(np.float32)
    diffuse = np.clip((ndotl + light.wrap) / (1.0 + light.wrap), 0.0, 1.0)
    diffuse *= 1.0 - light.shadow * _cast_shadow(surface, l_head)
    # Light scatters a little under the skin: soften the diffuse term.
    diffuse = surface.canvas.blur(diffuse, 0.7)
    relief = surface.z - surface.canvas.blur(surface.z, 5.0)
    ao = np.clip(1.0 + 0.07 * relief, 0.4, 1.1) * maps.ao
    half = l_head + v_head
    half /= np.linalg.norm(half)
    spec = np.clip(n @ half.astype(np.float32), 0, 1) ** light.shininess * (ndotl > 0) * maps.spec * light.specular
    albedo = np.clip(maps.albedo, 0, 1) ** 2.2
    lin = albedo * (light.ambient * ao[..., None] + light.diffuse * (diffuse * np.sqrt(ao))[..., None])
    lin += spec[..., None] * light.diffuse + maps.emit
    # Soft shoulder instead of a hard clip: bright skin keeps some texture, as film and phones do.
    lin = lin / (1.0 + 0.35 * lin)
    return np.clip(lin * 1.35, 0, 1) ** (1 / 2.2)


def render_face(rng: np.random.Generator, person=None, label: str | None = None, intensity: float | None = None,
                eye_corner_px: float | None = None, effects: bool = True) -> Rendered:
    """One random photo of a simulated face and its face80 landmarks (image pixels)."""
    import cv2

    person = person or sample_person(rng)
    if label is None:
        # People smile in photos more than they make any other face.
        label = str(rng.choice(("neutral", "happy") + EXPRESSIONS, p=[0.3, 0.3] + [0.4 / len(EXPRESSIONS)] * len(EXPRESSIONS)))
        label = None if label == "neutral" else label
    if intensity is None:
        intensity = float(rng.uniform(0.2, 1.1)) if label else 0.0
    p3 = person.identity.points3d if not label else person.expression_points3d(label, intensity, rng)
    p3 = _vary_geometry(photo_convention(p3), rng)
    eye_px = float(eye_corner_px or rng.uniform(60.0, 150.0))
    ppm = eye_px / 93.0
    face_px = 150.0 * ppm
    w = int(face_px * rng.uniform(1.5, 2.4))
    h = int(w * rng.uniform(0.9, 1.3))
    centre = np.array([w / 2, h / 2]) + rng.normal(0, 0.07, 2) * w - np.array([0.0, 35.0 * ppm])
    camera = sample_render_camera(rng, eye_px, centre)
    k = float(np.clip(1.1 * ppm, 0.9, 2.2))
    y_gn = p3[7, 1]
    canvas = Canvas.covering((-125.0, 125.0), (p3[0:15, 1].min() - 160.0, max(y_gn + 15.0, p3[0, 1] + 140.0)), k)
    surface = HeadSurface.build(p3, canvas, rng)
    look = sample_look(rng, person.identity.sex)
    light = sample_light(rng)
    rot = head_rotation(camera.yaw, camera.pitch, camera.roll)
    maps = Maps(canvas.blank(3), canvas.blank(), canvas.blank(value=1.0), canvas.blank(3), canvas.blank())
    paint_skin(maps, canvas, p3, look, rng, surface.head)
    right = p3[0:8]
    left = p3[14:6:-1]

    def half_width(ys, side):
        half = right if side < 0 else left
        return np.interp(ys, np.maximum.accumulate(half[:, 1]), np.abs(half[:, 0]))

    ears = paint_ears(maps, canvas, p3, look, rng, half_width)
    light_xy = (rot.T @ light.direction)[:2]
    paint_eyes(maps, canvas, p3, look, rng, light_xy)
    paint_brows(maps, canvas, p3, look, rng)
    paint_nose(maps, canvas, p3, look, rng)
    paint_lips(maps, canvas, p3, look, rng)
    paint_beard(maps, canvas, p3, look, rng, look.beard)
    paint_hair(maps, canvas, p3, look, rng, surface.outline(), surface.head, ears)
    colour = _shade(maps, surface, light, rot)
    mx, my = inverse_map(surface, camera, (h, w))
    layer = cv2.remap(np.dstack([colour, maps.alpha]).astype(np.float32), mx, my, cv2.INTER_LINEAR,
                      borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    alpha = np.clip(layer[..., 3], 0, 1)
    img = background(rng, h, w)
    body(rng, img, p3, camera, look.skin * (light.ambient.mean() + 0.6 * light.diffuse.mean()), alpha)
    img = img * (1 - alpha[..., None]) + layer[..., :3] * alpha[..., None]
    img = img.astype(np.float32)
    points = project(surface.surface_points(photo_labels(p3)[:, :2]), camera)
    glasses(rng, img, p3, camera, look.glasses)
    if rng.random() < 0.08:
        occluder(rng, img, points, look.skin)
    if effects:
        out = camera_effects(rng, img, face_px)
    else:
        out = np.clip(np.round(img * 255), 0, 255).astype(np.uint8)
    meta = {"label": label or "neutral", "intensity": intensity, "yaw": camera.yaw, "pitch": camera.pitch,
            "roll": camera.roll, "glasses": look.glasses, "hair": look.hair_style, "beard": look.beard}
    return Rendered(out, points, meta)
