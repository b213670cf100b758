"""Hair, beard and ears painted on a rendered head (the parts that grow beyond the face).

The rest of the painting -- skin, eyes, brows, nose, lips -- is ``paint``; both draw into
the same ``Maps`` on the same ``Canvas``.
"""

from __future__ import annotations

import numpy as np

from app.data.simulate.render.canvas import Canvas, blend, darken
from app.data.simulate.render.look import Look
from app.data.simulate.render.paint import Maps, noise_field, stroke_mask


def paint_beard(maps: Maps, canvas: Canvas, p: np.ndarray, look: Look, rng, kind: str) -> None:
    if kind == "none":
        return
    shape = maps.ao.shape
    colour = look.hair * 0.8
    q = p[:, :2]
    moustache = np.vstack([q[[60]] + [-2, 1], q[53:60], q[[66]] + [2, 1], q[[65, 64, 63, 62, 61]]])
    m_must = canvas.mask(moustache, closed=True, blur_mm=1.5)
    jaw = np.vstack([q[2:13], q[[66]] + [6, -4], q[[69]] + [0, 4], q[[60]] + [-6, -4]])
    m_jaw = canvas.mask(jaw, closed=True, blur_mm=2.5)
    lips = canvas.mask(p[60:72, :2], closed=True, blur_mm=0.5)
    if kind == "stubble":
        speck = np.clip(noise_field(rng, shape, 0.5 * canvas.k) * 0.5 + 0.5, 0, 1)
        m = np.clip(m_must + m_jaw, 0, 1) * (1 - lips) * speck
        blend(maps.albedo, m, colour, rng.uniform(0.25, 0.6))
        return
    region = m_must if kind == "moustache" else np.clip(m_must + m_jaw, 0, 1)
    region = region * (1 - lips)
    texture = np.clip(0.6 + 0.5 * noise_field(rng, shape, 0.7 * canvas.k), 0, 1.2)
    blend(maps.albedo, region, colour * texture[..., None], rng.uniform(0.7, 0.95))
    maps.spec *= 1 - region


def paint_ears(maps: Maps, canvas: Canvas, p: np.ndarray, look: Look, rng, half_width) -> np.ndarray:
    """Ears beside the contour's top; returns their mask (they widen the layer)."""
    total = np.zeros_like(maps.ao)
    top_y = p[15:31, 1].mean() + rng.uniform(-3, 6)
    bottom_y = p[56, 1] + rng.uniform(-6, 4)
    reach = rng.uniform(6.0, 16.0)
    for side, top in ((-1.0, p[0]), (1.0, p[14])):
        ys = np.linspace(top_y, bottom_y, 12)
        base_x = side * (half_width(ys, side) - 3.0)
        bulge = np.sin(np.linspace(0.15, np.pi - 0.15, 12)) ** 0.7 * np.linspace(1.0, 0.7, 12)
        outer_x = base_x + side * reach * bulge
        outline = np.vstack([np.column_stack([outer_x, ys]), np.column_stack([base_x, ys])[::-1]])
        m = canvas.mask(outline, closed=True, blur_mm=0.4)
        blend(maps.albedo, m, look.skin * np.array([0.9, 0.86, 1.05], np.float32))
        fold = np.column_stack([base_x + side * reach * 0.45 * bulge, ys])[2:10]
        darken(maps.ao, 0.45 * stroke_mask(canvas, fold, 1.6, 0.8) * m, 1.0)
        total = np.maximum(total, m)
    maps.alpha[:] = np.maximum(maps.alpha, total)
    return total


def paint_hair(maps: Maps, canvas: Canvas, p: np.ndarray, look: Look, rng, outline: np.ndarray,
               head: np.ndarray, ears: np.ndarray) -> None:
    """Scalp hair above the hairline, its volume beyond the skull, long hair, a fringe."""
    import cv2

    X, Y = canvas.mm_grid()
    brow_top = p[15:31, 1].min()
    style = look.hair_style
    hair = np.zeros_like(head)
    if style != "bald":
        centre_y = brow_top - look.hairline_mm
        temple_y = brow_top + rng.uniform(-10.0, 12.0)
        half = np.abs(outline[:, 0]).max()
        hairline = centre_y + (temple_y - centre_y) * np.clip(np.abs(X) / (0.95 * half), 0, 1) ** rng.uniform(2.0, 4.0)
        hairline += noise_field(rng, X.shape, 6 * canvas.k) * 1.5
        scalp = (Y < hairline).astype(np.float32)
        side_band = (np.abs(X) > 0.8 * half) & (Y < p[0, 1] + rng.uniform(-10, 15))   # sideburns/temples
        scalp = np.maximum(scalp, side_band.astype(np.float32))
        thick = {"short": rng.uniform(3, 10), "medium": rng.uniform(8, 22), "long": rng.uniform(6, 20)}[style]
        volume = _grow(canvas, outline, thick) * (1 - (head > 0.5))
        hair = np.maximum(scalp * head, volume * (Y < p[0, 1] + 10)) if style == "short" else \
            np.maximum(scalp * head, volume * (Y < p[0, 1] + (10 if style == "medium" else 300)))
        if style in ("medium", "long"):
            drop = rng.uniform(10, 35) if style == "medium" else rng.uniform(60, 130)
            width = rng.uniform(8, 28)
            for side, top in ((-1.0, p[0]), (1.0, p[14])):
                strand = np.array([[side * (abs(top[0]) - 2), top[1] - 35], [side * (abs(top[0]) + width), top[1] - 20],
                                   [side * (abs(top[0]) + width * 1.2), top[1] + drop],
                                   [side * (abs(top[0]) - 6 + 0 * width), top[1] + drop],
                                   [side * (abs(top[0]) - 4), top[1] + 5]])
                hair = np.maximum(hair, canvas.mask(strand, closed=True, blur_mm=1.0) * (1 - head * (Y > p[0, 1] + 8)))
        if look.fringe > 0:
            bottom = brow_top - 4.0 - (1 - look.fringe) * (look.hairline_mm - 8)
            tilt = rng.normal(0, 8)
            fringe_y = bottom + tilt * X / 60.0 + noise_field(rng, X.shape, 3 * canvas.k) * 2.0
            hair = np.maximum(hair, ((Y < fringe_y) * head).astype(np.float32))
        hair = canvas.blur(hair, 0.5)
        if not look.ears_visible:
            hair = np.maximum(hair, canvas.blur(ears, 1.0))
    # Strands following a flow from the crown.
    if hair.max() > 0:
        base = look.hair
        colour = np.empty_like(maps.albedo)
        colour[:] = base
        crown = np.array([rng.normal(0, 8), outline[:, 1].min() + 20.0])
        strands = np.zeros_like(maps.albedo)
        weight = np.zeros_like(maps.ao)
        ys, xs = np.nonzero(hair > 0.5)
        if len(xs):
            n = 900
            pick = rng.integers(0, len(xs), n)
            q = np.column_stack([canvas.x0 + xs[pick] / canvas.k, canvas.y0 + ys[pick] / canvas.k])
            d = q - crown
            d = d / (np.linalg.norm(d, axis=1, keepdims=True) + 1e-9) + np.array([0, 0.6])
            d /= np.linalg.norm(d, axis=1, keepdims=True)
            length = rng.uniform(6, 25, (n, 1)) / 4
            bend = rng.normal(0, 0.1, (n, 1))
            pts = [q]
            for _ in range(4):
                d = d + bend * np.column_stack([-d[:, 1], d[:, 0]])
                pts.append(pts[-1] + d * length)
            polys = np.round(canvas.px(np.stack(pts, 1))).astype(np.int32)
            shade = rng.uniform(0.55, 1.5, n)
            groups = np.digitize(shade, np.linspace(0.55, 1.5, 7))
            for g in np.unique(groups):
                sel = list(polys[groups == g])
                level = float(np.mean(shade[groups == g]))
                cv2.polylines(strands, sel, False, tuple(float(v) for v in base * level), 1, cv2.LINE_AA)
                cv2.polylines(weight, sel, False, 1.0, 1, cv2.LINE_AA)
        weight = np.clip(weight, 0, 1)[..., None]
        colour = colour * (1 - weight * 0.8) + strands * 0.8
        colour *= (1.0 + 0.25 * noise_field(rng, hair.shape, 3 * canvas.k))[..., None]
        blend(maps.albedo, hair, np.clip(colour, 0, 1))
        maps.spec[:] = maps.spec * (1 - hair) + hair * rng.uniform(0.1, 0.8)
        maps.ao[:] = maps.ao * (1 - hair) + hair * (0.75 + 0.25 * maps.ao)
        # Hair throws a soft shadow on the forehead just below it.
        shadow = canvas.blur(hair, 2.0) * (1 - hair)
        darken(maps.ao, 0.5 * shadow, 1.0)
        maps.alpha[:] = np.maximum(maps.alpha, hair)


def _grow(canvas: Canvas, outline: np.ndarray, thickness_mm: float) -> np.ndarray:
    """The outline's interior grown by ``thickness_mm`` (a dilated mask)."""
    import cv2

    m = canvas.mask(outline, closed=True, smooth=False)
    r = max(1, int(round(thickness_mm * canvas.k)))
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))
    return cv2.dilate(m, kernel)
