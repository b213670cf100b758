"""Painting the face's materials on the canonical canvas: skin, eyes, brows, nose, lips, hair, ears.

Each painter draws into ``Maps``: albedo (BGR, sRGB 0..1), specular strength,
ambient occlusion (1 = open, < 1 = in a crease) and emission (catchlights, added
after shading), plus the layer's coverage ``alpha``.  Shapes follow the face80
points of the face being rendered, so a painted feature is exactly where its
landmarks say it is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.data.simulate.render.canvas import Canvas, blend, darken
from app.data.simulate.render.look import Look
from app.landmarks.curves import smooth_curve

RIGHT_EYE = (31, 32, 33, 34, 35, 36, 37, 38)
LEFT_EYE = (40, 41, 42, 43, 44, 45, 46, 47)
EYES = ((RIGHT_EYE, 35, 31), (LEFT_EYE, 40, 44))                          # (points, inner corner, outer corner)
BROWS = ((tuple(range(15, 23)), 19, 15), (tuple(range(23, 31)), 23, 27))   # (points, inner end, outer end)


@dataclass
class Maps:
    albedo: np.ndarray
    spec: np.ndarray
    ao: np.ndarray
    emit: np.ndarray
    alpha: np.ndarray


def noise_field(rng, shape, cells: float, channels: int = 0) -> np.ndarray:
    """Smooth zero-mean unit-ish noise with features about ``cells`` pixels across."""
    import cv2

    h, w = shape
    gh, gw = max(2, int(h / cells) + 2), max(2, int(w / cells) + 2)
    size = (gh, gw) if channels == 0 else (gh, gw, channels)
    small = rng.standard_normal(size).astype(np.float32)
    return cv2.resize(small, (w, h), interpolation=cv2.INTER_CUBIC)


def stroke_mask(canvas: Canvas, pts, thickness_mm, blur_mm=0.0, closed=False, smooth=True):
    return canvas.mask(np.asarray(pts), closed=closed, smooth=smooth, thickness=thickness_mm, blur_mm=blur_mm)


def _offset_curve(pts: np.ndarray, amounts, towards: np.ndarray | None = None) -> np.ndarray:
    """Move each point of an open curve along its normal by ``amounts`` (mm, sign chosen by ``towards``)."""
    p = np.asarray(pts, float)[:, :2]
    tangent = np.gradient(p, axis=0)
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True) + 1e-9
    if towards is not None:
        sign = np.sign(((towards - p) * normal).sum(1, keepdims=True))
        normal = normal * np.where(sign == 0, 1, sign)
    return p + normal * np.asarray(amounts, float)[:, None]


def paint_skin(maps: Maps, canvas: Canvas, p: np.ndarray, look: Look, rng, head: np.ndarray) -> None:
    h, w = head.shape
    base = np.asarray(look.skin, np.float32)
    var = noise_field(rng, (h, w), 14 * canvas.k, 3) * 0.035 + noise_field(rng, (h, w), 4 * canvas.k, 3) * 0.02
    maps.albedo[:] = base * (1.0 + var)
    lum = noise_field(rng, (h, w), 0.8 * canvas.k) * rng.uniform(0.0, 0.035)
    maps.albedo *= (1.0 + lum)[..., None]
    redder = base * np.array([0.88, 0.8, 1.08], np.float32)
    blush = rng.uniform(0.1, 0.6) * (1.4 if look.makeup else 1.0)
    for i in (31, 44):
        c = p[i, :2] + np.array([0.0, 24.0]) + np.array([-8.0 if i == 31 else 8.0, 0.0])
        blend(maps.albedo, canvas.ellipse_mask(c, (16, 12), blur_mm=8.0), redder, blush)
    blend(maps.albedo, canvas.ellipse_mask(p[52, :2], (9, 7), blur_mm=4.0), redder, rng.uniform(0.1, 0.5))
    # Darker skin around the eyes, sometimes.
    if rng.random() < 0.6:
        for eye in (RIGHT_EYE, LEFT_EYE):
            c = p[list(eye), :2].mean(0) + np.array([0.0, 4.0])
            blend(maps.albedo, canvas.ellipse_mask(c, (17, 9), blur_mm=4.0), base * 0.78,
                  rng.uniform(0.1, 0.45))
    if rng.random() < 0.15:   # freckles
        n = int(rng.uniform(40, 200))
        pts = np.column_stack([rng.normal(0, 30, n), rng.normal(22, 14, n)])
        m = np.zeros((h, w), np.float32)
        import cv2
        for q in canvas.px(pts).astype(int):
            cv2.circle(m, (int(q[0]), int(q[1])), max(1, int(0.6 * canvas.k)), 1.0, -1)
        blend(maps.albedo, canvas.blur(m, 0.3), base * 0.75, rng.uniform(0.2, 0.5))
    if look.age > 0.45:
        _wrinkles(maps, canvas, p, look, rng)
    maps.spec[:] = rng.uniform(0.3, 1.0)
    # Oily T-zone.
    maps.spec += canvas.ellipse_mask(p[52, :2] + [0, -12], (8, 22), blur_mm=6) * rng.uniform(0, 0.8)
    maps.alpha[:] = head


def _wrinkles(maps: Maps, canvas: Canvas, p: np.ndarray, look: Look, rng) -> None:
    depth = (look.age - 0.45) * rng.uniform(0.5, 1.2)
    top = min(p[15:31, 1].min(), 0.0)
    for k in range(int(rng.integers(2, 5))):   # forehead lines
        y = top - 10.0 - 7.0 * k + rng.normal(0, 1.5)
        xs = np.linspace(-30 + rng.normal(0, 5), 30 + rng.normal(0, 5), 6)
        ys = y + rng.normal(0, 1.0, 6)
        darken(maps.ao, depth * 0.35 * stroke_mask(canvas, np.column_stack([xs, ys]), 0.6, 0.5), 1.0)
    for corner, s in ((31, -1.0), (44, 1.0)):   # crow's feet
        c = p[corner, :2]
        for ang in (-25, 0, 25):
            a = np.radians(ang)
            end = c + 9.0 * np.array([s * np.cos(a), np.sin(a)])
            darken(maps.ao, depth * 0.3 * stroke_mask(canvas, np.array([c + [s * 3, 0], end]), 0.5, 0.4), 1.0)
    for ala, corner, s in ((53, 60, -1.0), (59, 66, 1.0)):
        line = np.array([p[ala, :2] + [s * 3, 1], p[ala, :2] + [s * 6, 10], p[corner, :2] + [s * 5, 6]])
        darken(maps.ao, depth * 0.45 * stroke_mask(canvas, line, 1.0, 0.8), 1.0)


@dataclass(frozen=True)
class EyeOutline:
    """One eye's landmarks on the canvas: the opening, the lids from the outer corner to the
    inner one (both eyes in the same order), its centre and pupil (mm)."""

    opening: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    centre: np.ndarray
    pupil: np.ndarray


def eye_outlines(p: np.ndarray) -> tuple[EyeOutline, EyeOutline]:
    """The right and the left eye's outlines from face80 points ``p``."""
    out = []
    for eye, pupil, outer_first in ((RIGHT_EYE, 39, True), (LEFT_EYE, 48, False)):
        pts = p[list(eye), :2]
        if outer_first:
            upper, lower = p[[31, 32, 33, 34, 35], :2], p[[35, 36, 37, 38, 31], :2]
        else:
            upper, lower = p[[44, 43, 42, 41, 40], :2], p[[40, 47, 46, 45, 44], :2]   # outer -> inner
        out.append(EyeOutline(pts, upper, lower, pts.mean(0), p[pupil, :2]))
    return out[0], out[1]


def paint_eyes(maps: Maps, canvas: Canvas, p: np.ndarray, look: Look, rng, light_xy: np.ndarray) -> None:
    """Lids, eyeballs and lashes of both eyes (the 2-D renderer paints the eyeball too)."""
    for eye in eye_outlines(p):
        paint_lid(maps, canvas, eye, look, rng)
        _paint_eyeball(maps, canvas, eye, look, rng, light_xy)
        paint_lashes(maps, canvas, eye, look, rng)


def paint_lid(maps: Maps, canvas: Canvas, eye: EyeOutline, look: Look, rng) -> None:
    """The eyelid crease and the lid's skin above the lashes (eye shadow with make-up)."""
    upper, centre = eye.upper, eye.centre
    if look.crease:
        lift = rng.uniform(3.5, 8.5) * np.array([0.45, 0.9, 1.0, 0.85, 0.35])
        crease = _offset_curve(upper, -lift, towards=centre)
        crease_m = stroke_mask(canvas, crease, rng.uniform(0.6, 1.4), rng.uniform(0.4, 1.0))
        darken(maps.ao, rng.uniform(0.2, 0.55) * crease_m, 1.0)
    above = _offset_curve(upper, -5.0 * np.array([0.2, 0.8, 1, 0.8, 0.2]), towards=centre)
    lid_area = canvas.mask(np.vstack([above, upper[::-1]]), closed=True, blur_mm=1.2)
    lid_colour = look.skin * np.array([0.9, 0.86, 0.95], np.float32)
    if look.makeup and rng.random() < 0.6:
        lid_colour = np.clip(rng.uniform(0.2, 0.8, 3), 0, 1).astype(np.float32)
        blend(maps.albedo, lid_area, lid_colour, rng.uniform(0.3, 0.7))
    else:
        blend(maps.albedo, lid_area, lid_colour, 0.5)


def _paint_eyeball(maps: Maps, canvas: Canvas, eye: EyeOutline, look: Look, rng, light_xy: np.ndarray) -> None:
    """Sclera, iris, pupil, catchlight and caruncle in the opening, the lid's shade over them."""
    X, Y = canvas.mm_grid()
    opening = canvas.mask(eye.opening, closed=True)
    upper, centre = eye.upper, eye.centre
    blend(maps.albedo, opening, look.sclera)
    iris_r = rng.uniform(5.7, 6.5)
    c = eye.pupil
    # Iris and pupil, computed on the eye's neighbourhood only.
    lo = canvas.px(c - iris_r - 1.0).astype(int)
    hi = canvas.px(c + iris_r + 1.0).astype(int) + 1
    lo = np.clip(lo, 0, [canvas.width, canvas.height])
    hi = np.clip(hi, 0, [canvas.width, canvas.height])
    box = (slice(lo[1], hi[1]), slice(lo[0], hi[0]))
    dx, dy = X[box] - c[0], Y[box] - c[1]
    r = np.sqrt(dx * dx + dy * dy)
    ang = np.arctan2(dy, dx)
    streaks = np.zeros_like(r)
    for f in (7, 13, 23):
        streaks += np.sin(f * ang + rng.uniform(0, 6.3)) / 3.0
    iris_col = look.iris[None, None, :] * (1.0 + 0.25 * streaks[..., None] + 0.25 * (r / iris_r)[..., None])
    limbus = np.clip((r - 0.8 * iris_r) / (0.2 * iris_r), 0, 1)[..., None]
    iris_col = iris_col * (1 - 0.55 * limbus)
    iris_m = np.clip((iris_r - r) * canvas.k + 0.5, 0, 1) * opening[box]
    blend(maps.albedo[box], iris_m, iris_col)
    pupil_r = rng.uniform(1.2, 2.4)
    pupil_m = np.clip((pupil_r - r) * canvas.k + 0.5, 0, 1) * opening[box]
    blend(maps.albedo[box], pupil_m, np.array([0.02, 0.02, 0.02], np.float32))
    maps.spec[:] = maps.spec * (1 - opening) + opening * rng.uniform(0.5, 1.5)
    # Catchlight on the cornea, towards the light.
    cl = c + np.clip(light_xy, -1, 1) * iris_r * 0.45
    cl_m = canvas.ellipse_mask(cl, (rng.uniform(0.4, 1.0),) * 2, blur_mm=0.15) * opening
    maps.emit += cl_m[..., None] * rng.uniform(0.3, 0.9)
    # Pink caruncle at the inner corner.
    inner = upper[-1]
    car = canvas.ellipse_mask(inner + 0.12 * (centre - inner), (1.6, 1.1), blur_mm=0.3) * opening
    blend(maps.albedo, car, np.array([0.55, 0.55, 0.82], np.float32) * look.skin.max(), 0.7)
    # The upper lid shades the eyeball under it.
    under_lid = stroke_mask(canvas, smooth_pts(upper), rng.uniform(1.5, 3.5), 1.0) * opening
    darken(maps.ao, under_lid, rng.uniform(0.5, 0.8))
    corners = (canvas.ellipse_mask(upper[0], (2.5, 2.5), blur_mm=1.5)
               + canvas.ellipse_mask(upper[-1], (2, 2), blur_mm=1.5)) * opening
    darken(maps.ao, 0.35 * np.clip(corners, 0, 1), 1.0)


def paint_lashes(maps: Maps, canvas: Canvas, eye: EyeOutline, look: Look, rng) -> None:
    """Lash line, lashes, the lower lid's rim and the faint shadow under it."""
    import cv2

    upper, lower, centre = eye.upper, eye.lower, eye.centre
    dark = np.minimum(look.hair, look.brow) * 0.5
    lash_t = rng.uniform(0.7, 1.6) * look.lash_weight
    # The lash line runs corner to corner along the lid's edge (the landmarks), slightly above it.
    line = _offset_curve(upper, -0.25 * lash_t * np.array([0.0, 1, 1, 1, 0.0]), towards=centre)
    blend(maps.albedo, stroke_mask(canvas, line, lash_t, 0.2), dark, rng.uniform(0.6, 0.95))
    dense = smooth_curve(upper, samples_per_segment=8)[: -6]
    if look.lash_weight > 0.5:
        lash_m = np.zeros_like(maps.ao)
        normal = _offset_curve(dense, np.ones(len(dense)), towards=centre) - dense
        for q, nrm in zip(dense[::2], normal[::2]):
            tip = q - nrm * rng.uniform(1.2, 2.8) + (q - centre) * 0.12
            a, b = canvas.px(q), canvas.px(tip)
            cv2.line(lash_m, (int(a[0]), int(a[1])), (int(b[0]), int(b[1])), 1.0, 1, cv2.LINE_AA)
        blend(maps.albedo, lash_m, dark, 0.5 * look.lash_weight)
    rim = stroke_mask(canvas, smooth_pts(lower), rng.uniform(0.3, 0.8), 0.2)
    blend(maps.albedo, rim, dark * 1.5 + look.skin * 0.3, rng.uniform(0.2, 0.55))
    # Lower-lid skin: faint shadow below (tear trough).
    below = _offset_curve(smooth_pts(lower), 3.0 * np.ones(len(smooth_pts(lower))), towards=centre)
    darken(maps.ao, rng.uniform(0.05, 0.25) * stroke_mask(canvas, 2 * smooth_pts(lower) - below, 2.0, 1.5), 1.0)


def smooth_pts(pts: np.ndarray) -> np.ndarray:
    return smooth_curve(np.asarray(pts)[:, :2], samples_per_segment=4)


def _brow_fade(canvas: Canvas, inner: np.ndarray, outer: np.ndarray, rng) -> np.ndarray:
    """Opacity along the brow (inner end 0, outer end 1): rising over the head, falling
    over the tail to a random fraction at each end."""
    X, Y = canvas.mm_grid()
    span = outer - inner
    t = ((X - inner[0]) * span[0] + (Y - inner[1]) * span[1]) / max(float(span @ span), 1e-9)
    head_end, head_len = rng.uniform(0.25, 0.7), rng.uniform(0.08, 0.2)
    tail_end, tail_len = rng.uniform(0.1, 0.6), rng.uniform(0.25, 0.5)
    head = head_end + (1 - head_end) * np.clip(t / head_len, 0, 1)
    tail = tail_end + (1 - tail_end) * np.clip((1 - t) / tail_len, 0, 1)
    return (np.minimum(head, tail)).astype(np.float32)


def paint_brows(maps: Maps, canvas: Canvas, p: np.ndarray, look: Look, rng) -> None:
    import cv2

    for idx, inner_i, outer_i in BROWS:
        pts = p[list(idx), :2]
        inner, outer = p[inner_i, :2], p[outer_i, :2]
        axis = (outer - inner) / (np.linalg.norm(outer - inner) + 1e-9)
        # Real brows fade at both ends -- a sparse head and a thin tail -- and annotators put
        # the end points at the last visible hairs, beyond the dense part.
        m = canvas.mask(pts, closed=True, blur_mm=rng.uniform(0.2, 0.8)) * _brow_fade(canvas, inner, outer, rng)
        density = look.brow_density
        blend(maps.albedo, m, look.brow, 0.2 + 0.5 * density)
        up = np.array([axis[1], -axis[0]]) if axis[0] > 0 else np.array([-axis[1], axis[0]])
        if up[1] > 0:
            up = -up
        lo, hi = pts.min(0), pts.max(0)
        n = int(220 * density)
        cand = rng.uniform(lo, hi, (n * 3, 2))
        px = canvas.px(cand).astype(int)
        ok = (px[:, 0] >= 0) & (px[:, 1] >= 0) & (px[:, 0] < canvas.width) & (px[:, 1] < canvas.height)
        cand, px = cand[ok], px[ok]
        cand = cand[m[px[:, 1], px[:, 0]] > 0.5][:n]
        hairs = np.zeros_like(maps.ao)
        span = np.linalg.norm(outer - inner) + 1e-9
        if len(cand):
            s_along = np.clip(((cand - inner) @ axis) / span, 0, 1)[:, None]
            tilt = (1 - s_along) ** 2 * 1.1 + 0.15
            d = axis[None] * np.cos(tilt) + up[None] * np.sin(tilt)
            length = rng.uniform(2.5, 5.5, (len(cand), 1))
            segs = np.stack([canvas.px(cand - d * length * 0.3), canvas.px(cand + d * length * 0.7)], 1)
            segs = np.round(segs).astype(np.int32)
            half = len(segs) // 2
            cv2.polylines(hairs, list(segs[:half]), False, 1.0, 1, cv2.LINE_AA)
            cv2.polylines(hairs, list(segs[half:]), False, 0.6, 1, cv2.LINE_AA)
        # Hairs stay inside the outline (slightly grown): the landmarks mark the brow's visible edge.
        inside = canvas.mask(pts, closed=True, blur_mm=0.35)
        hairs = canvas.blur(hairs, 0.15) * np.clip(inside * 1.6, 0, 1) * np.sqrt(np.clip(m, 0, 1) / max(m.max(), 1e-6))
        blend(maps.albedo, np.clip(hairs, 0, 1), look.brow * 0.8, 0.3 + 0.5 * density)
        maps.spec *= 1.0 - 0.7 * m


def paint_nose(maps: Maps, canvas: Canvas, p: np.ndarray, look: Look, rng) -> None:
    dark = look.skin * 0.18
    for base, nostril, sub, ala in ((54, 55, 56, 53), (58, 57, 56, 59)):
        # Nostril: a dark oval between the alar base and the columella, just above the nose's
        # lower edge, tilted up towards the tip.
        c = 0.45 * p[base, :2] + 0.55 * p[nostril, :2] + np.array([0.0, -rng.uniform(0.8, 1.8)])
        d = p[sub, :2] - p[base, :2]
        ang = np.degrees(np.arctan2(d[1], d[0])) + rng.uniform(-10, 25) * np.sign(d[0])
        m = canvas.ellipse_mask(c, (rng.uniform(3.0, 5.0), rng.uniform(1.5, 2.8)), ang, blur_mm=0.6)
        blend(maps.albedo, m, dark, rng.uniform(0.55, 0.95))
        darken(maps.ao, m, 0.6)
        # Alar crease round the wing of the nose.
        out = np.sign(p[ala, 0] - p[52, 0]) or 1.0
        crease = np.array([p[ala, :2] + [-out * 1.0, -5.5], p[ala, :2] + [out * 1.2, -1.0],
                           p[ala, :2] + [out * 0.6, 3.0], p[base, :2] + [out * 0.2, 1.0]])
        darken(maps.ao, rng.uniform(0.2, 0.5) * stroke_mask(canvas, crease, 1.2, 0.7), 1.0)
    # Columella shadow under the tip, and the nose's shadow on the lip just below its base line.
    darken(maps.ao, rng.uniform(0.1, 0.35) * canvas.ellipse_mask(p[56, :2] + [0, -1.5], (3.0, 1.5), blur_mm=1.0), 1.0)
    base_line = p[[54, 55, 56, 57, 58], :2] + np.array([0.0, 1.2])
    darken(maps.ao, stroke_mask(canvas, base_line, 2.0, 0.8), rng.uniform(0.1, 0.4))


def paint_lips(maps: Maps, canvas: Canvas, p: np.ndarray, look: Look, rng) -> None:
    upper = np.vstack([p[60:67, :2], p[[76, 75, 74, 73, 72], :2]])
    lower = np.vstack([p[[66, 67, 68, 69, 70, 71, 60], :2], p[[72, 79, 78, 77, 76], :2]])
    lip_u = canvas.mask(upper, closed=True, blur_mm=rng.uniform(0.3, 0.8))
    lip_l = canvas.mask(lower, closed=True, blur_mm=rng.uniform(0.3, 0.8))
    strength = rng.uniform(0.6, 1.0)
    blend(maps.albedo, lip_u, look.lips * rng.uniform(0.85, 1.0), strength)
    blend(maps.albedo, lip_l, look.lips * rng.uniform(0.95, 1.1), strength)
    maps.spec += (lip_l * rng.uniform(0.5, 2.0) + lip_u * 0.5)
    # Mouth opening: dark cavity, teeth.
    inner = p[72:80, :2]
    gap = np.linalg.norm(p[74, :2] - p[78, :2])
    cavity = canvas.mask(inner, closed=True)
    if gap > 1.0:
        blend(maps.albedo, cavity, np.array([0.05, 0.05, 0.16], np.float32) * rng.uniform(0.3, 1.2))
        darken(maps.ao, 0.6 * cavity, 1.0)
        maps.spec *= 1.0 - cavity
        teeth_h = rng.uniform(2.5, 7.0)
        up_inner = p[[72, 73, 74, 75, 76], :2]
        shift = teeth_h * np.array([0.3, 0.85, 1.0, 0.85, 0.3])[:, None] * np.array([0.0, 1.0])
        band = canvas.mask(np.vstack([up_inner, (up_inner + shift)[::-1]]), closed=True, blur_mm=0.3) * cavity
        if rng.random() < 0.9:
            teeth = np.array([0.78, 0.86, 0.9], np.float32) * rng.uniform(0.75, 1.05)
            blend(maps.albedo, band, teeth)
            darken(maps.ao, 0.4 * band * np.clip(np.abs(canvas.mm_grid()[0] - p[74, 0]) / 20.0, 0, 1), 1.0)
        if gap > 6.0 and rng.random() < 0.4:
            lo_inner = p[[72, 79, 78, 77, 76], :2]
            shift = rng.uniform(1.5, 4.0) * np.array([0.2, 0.8, 1.0, 0.8, 0.2])[:, None] * np.array([0.0, -1.0])
            band = canvas.mask(np.vstack([lo_inner, (lo_inner + shift)[::-1]]), closed=True, blur_mm=0.3) * cavity
            blend(maps.albedo, band, np.array([0.72, 0.8, 0.86], np.float32) * rng.uniform(0.7, 1.0))
    # Line between the lips (always: a closed mouth is one dark line).
    line = stroke_mask(canvas, p[[60, 72, 73, 74, 75, 76, 66], :2], rng.uniform(0.7, 1.6), 0.35)
    blend(maps.albedo, line, look.lips * 0.25, rng.uniform(0.6, 0.95))
    for corner in (60, 66):
        m = canvas.ellipse_mask(p[corner, :2], (1.0, 0.9), blur_mm=0.6)
        darken(maps.ao, 0.45 * m, 1.0)
    # Vermilion border: a faint light rim on the upper lip's edge.
    rim = stroke_mask(canvas, p[60:67, :2], 0.7, 0.4)
    blend(maps.albedo, rim * (1 - lip_u), look.skin * 1.08, rng.uniform(0.0, 0.5))
