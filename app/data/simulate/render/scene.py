"""Everything around the face, in photo pixels: background, neck and clothes, glasses, camera effects."""

from __future__ import annotations

import numpy as np

from app.data.simulate.render.paint import noise_field
from app.data.simulate.camera import Camera, project


def _muted(rng, n: int = 3) -> np.ndarray:
    """A random colour, usually not very saturated (real scenes are mostly greys and browns)."""
    grey = rng.uniform(0.05, 0.95)
    sat = rng.uniform(0.0, 0.6) ** 1.5
    return np.clip(grey + sat * rng.uniform(-1, 1, n), 0, 1)


def background(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    """A random scene behind the head: a studio sweep, an outdoor-ish split, clutter or texture."""
    import cv2

    kind = rng.choice(["studio", "outdoor", "clutter", "texture"], p=[0.25, 0.2, 0.4, 0.15])
    c1, c2 = _muted(rng), _muted(rng)
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    ang = rng.uniform(0, 2 * np.pi)
    t = ((xx - w / 2) * np.cos(ang) + (yy - h / 2) * np.sin(ang)) / max(h, w) + 0.5
    img = (c1[None, None] * (1 - t[..., None]) + c2[None, None] * t[..., None]).astype(np.float32)
    if kind == "outdoor":
        sky = np.array([rng.uniform(0.7, 1.0), rng.uniform(0.6, 0.9), rng.uniform(0.4, 0.8)])
        ground = rng.uniform(0.05, 0.5, 3) * np.array([0.6, 1.0, 0.8])
        horizon = h * rng.uniform(0.3, 0.8) + noise_field(rng, (1, w), w / 6)[0] * h * 0.08
        img = np.where((yy < horizon[None, :])[..., None], sky, ground).astype(np.float32)
        img *= (1 + 0.2 * noise_field(rng, (h, w), rng.uniform(5, 40)))[..., None]
    if kind in ("clutter", "outdoor"):
        for _ in range(int(rng.integers(3, 25))):
            col = tuple(float(v) for v in _muted(rng))
            x, y = int(rng.uniform(0, w)), int(rng.uniform(0, h))
            s = int(rng.uniform(0.03, 0.5) * max(h, w))
            r = rng.random()
            if r < 0.45:
                cv2.rectangle(img, (x, y), (x + int(s * rng.uniform(0.2, 2)), y + s), col, -1)
            elif r < 0.8:
                cv2.ellipse(img, (x, y), (s // 2 + 1, int(s * rng.uniform(0.1, 0.6)) + 1), rng.uniform(0, 180),
                            0, 360, col, -1, cv2.LINE_AA)
            else:
                cv2.line(img, (x, y), (int(rng.uniform(0, w)), int(rng.uniform(0, h))), col,
                         int(rng.uniform(1, 8)), cv2.LINE_AA)
    if kind == "texture":
        img *= (1 + 0.35 * noise_field(rng, (h, w), rng.uniform(2, 20), 3) * rng.uniform(0.2, 1.0))
    img *= (1 + 0.06 * noise_field(rng, (h, w), rng.uniform(2, 12)))[..., None]
    blur = rng.uniform(0, 6) if rng.random() < 0.6 else 0.0
    if blur > 0.3:
        img = cv2.GaussianBlur(img, (0, 0), blur)
    return np.clip(img, 0, 1)


def body(rng, img: np.ndarray, p3: np.ndarray, camera: Camera, skin: np.ndarray, face_alpha: np.ndarray,
         collar_mm: float | None = None) -> None:
    """Neck, shoulders and clothes under the head (drawn before the face layer); the collar lies
    ``collar_mm`` below the chin (default: 40-90 mm at random)."""
    import cv2

    h, w = img.shape[:2]
    face_w = abs(p3[14, 0] - p3[0, 0])
    y_gn = p3[7, 1]
    nw = rng.uniform(0.3, 0.4) * face_w
    sw = rng.uniform(1.1, 1.6) * face_w
    drop = rng.uniform(40, 90)
    collar = y_gn + (drop if collar_mm is None else collar_mm)
    y_sh = y_gn + rng.uniform(80, 120)
    neck3 = np.array([[-nw, p3[60, 1], -40], [-nw, y_gn + 40, -45], [-nw * 1.15, collar + 10, -50],
                      [-sw, y_sh + 30, -70], [-sw * 1.05, y_gn + 500, -70], [sw * 1.05, y_gn + 500, -70],
                      [sw, y_sh + 30, -70], [nw * 1.15, collar + 10, -50], [nw, y_gn + 40, -45],
                      [nw, p3[60, 1], -40]])
    poly = project(neck3, camera)
    m = np.zeros((h, w), np.float32)
    cv2.fillPoly(m, [np.round(poly).astype(np.int32)], 1.0, cv2.LINE_AA)
    xs = np.arange(w, dtype=np.float32)
    cx = project(np.array([[0.0, y_gn + 40, -45]]), camera)[0, 0]
    half_px = max(np.abs(poly[:, 0] - cx).min(), 1.0)
    side = np.clip((xs - cx) / (half_px * 1.2), -1, 1)
    lit = 0.65 + 0.3 * np.sqrt(1 - side ** 2) + rng.uniform(-0.15, 0.15) * side
    neck_col = skin[None, None, :] * lit[None, :, None] * rng.uniform(0.7, 1.05)
    # The jaw shades the neck right under it.
    shift = max(2, int(0.012 * face_w * camera.pixels_per_mm * 10))
    under = np.zeros_like(face_alpha)
    under[shift:] = face_alpha[:-shift]
    shadow = cv2.GaussianBlur(under, (0, 0), max(1.0, shift * 0.8))
    neck_col = neck_col * (1 - rng.uniform(0.1, 0.6) * shadow)[..., None]
    img[:] = img * (1 - m[..., None]) + neck_col * m[..., None]
    # Clothes from the collar down.
    depth = rng.uniform(0, 50)
    cloth3 = np.array([[-sw * 1.1, collar, -60], [-nw * 1.2, collar, -45], [0, collar + depth, -40],
                       [nw * 1.2, collar, -45], [sw * 1.1, collar, -60], [sw * 1.1, y_gn + 600, -70],
                       [-sw * 1.1, y_gn + 600, -70]])
    cp = project(cloth3, camera)
    cm = np.zeros((h, w), np.float32)
    cv2.fillPoly(cm, [np.round(cp).astype(np.int32)], 1.0, cv2.LINE_AA)
    col = _muted(rng) * rng.uniform(0.3, 1.0)
    cloth = col[None, None] * (1 + 0.3 * noise_field(rng, (h, w), rng.uniform(3, 30)))[..., None]
    img[:] = img * (1 - cm[..., None]) + cloth * cm[..., None]


def glasses(rng, img: np.ndarray, p3: np.ndarray, camera: Camera, kind: str) -> None:
    import cv2

    if kind == "none":
        return
    ppm = camera.pixels_per_mm
    thick = max(1, int(round(rng.uniform(0.8, 3.0) * ppm)))
    colour = tuple(float(v) for v in (rng.uniform(0.02, 0.3, 3) if rng.random() < 0.6 else rng.uniform(0.4, 0.8, 3)))
    t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    expo = rng.uniform(0.4, 1.0)
    a = rng.uniform(17, 24)
    b = rng.uniform(10, 17)
    dz = rng.uniform(12, 18)
    rims = []
    for eye in ((31, 35), (40, 44)):
        c = p3[list(range(eye[0], eye[1] + 1))].mean(0)
        x = c[0] + a * np.sign(np.cos(t)) * np.abs(np.cos(t)) ** expo
        y = c[1] + 1.0 + b * np.sign(np.sin(t)) * np.abs(np.sin(t)) ** expo
        rim = project(np.column_stack([x, y, np.full_like(x, c[2] + dz)]), camera)
        rims.append(rim)
    lens = np.zeros(img.shape[:2], np.float32)
    for rim in rims:
        cv2.fillPoly(lens, [np.round(rim).astype(np.int32)], 1.0, cv2.LINE_AA)
    if kind == "dark":
        alpha, tint = rng.uniform(0.75, 0.93), rng.uniform(0.0, 0.2, 3)
    else:
        alpha, tint = rng.uniform(0.0, 0.15), rng.uniform(0.5, 1.0, 3)
    img[:] = img * (1 - alpha * lens[..., None]) + tint * alpha * lens[..., None]
    if rng.random() < 0.4:   # a reflection
        streak = np.zeros_like(lens)
        o = rims[int(rng.integers(0, 2))].mean(0)
        d = rng.normal(0, 1, 2) * a * ppm
        cv2.line(streak, tuple(int(v) for v in o - d), tuple(int(v) for v in o + d), 1.0,
                 max(1, int(rng.uniform(2, 8) * ppm)), cv2.LINE_AA)
        streak = cv2.GaussianBlur(streak, (0, 0), 2.0) * lens
        img[:] += rng.uniform(0.1, 0.35) * streak[..., None]
    for rim in rims:
        cv2.polylines(img, [np.round(rim).astype(np.int32)], True, colour, thick, cv2.LINE_AA)
    bridge = project(np.array([[-10, p3[49, 1] + 2, p3[49, 2] + dz], [0, p3[49, 1] - 1, p3[49, 2] + dz + 2],
                               [10, p3[49, 1] + 2, p3[49, 2] + dz]]), camera)
    cv2.polylines(img, [np.round(bridge).astype(np.int32)], False, colour, thick, cv2.LINE_AA)
    for rim_i, top in ((0, 0), (1, 14)):
        c = p3[31 if rim_i == 0 else 44]
        arm = project(np.array([[c[0] + np.sign(c[0]) * a * 0.95, c[1] - 2, c[2] + dz],
                                [p3[top, 0], p3[top, 1] - 4, p3[top, 2]]]), camera)
        cv2.polylines(img, [np.round(arm).astype(np.int32)], False, colour, thick, cv2.LINE_AA)


def occluder(rng, img: np.ndarray, points2d: np.ndarray, skin: np.ndarray) -> None:
    """Sometimes a hand-like blob or an object covers part of the lower face or a side."""
    import cv2

    h, w = img.shape[:2]
    lo, hi = points2d.min(0), points2d.max(0)
    size = (hi - lo).max()
    c = points2d[int(rng.choice([3, 5, 7, 9, 11, 69, 66, 60]))] + rng.normal(0, 0.15 * size, 2)
    m = np.zeros((h, w), np.float32)
    axes = (int(size * rng.uniform(0.1, 0.3)), int(size * rng.uniform(0.1, 0.45)))
    cv2.ellipse(m, tuple(int(v) for v in c), axes, rng.uniform(0, 180), 0, 360, 1.0, -1, cv2.LINE_AA)
    col = skin * rng.uniform(0.7, 1.1) if rng.random() < 0.5 else rng.uniform(0, 1, 3)
    tex = col[None, None] * (1 + 0.15 * noise_field(rng, (h, w), 10))[..., None]
    m = cv2.GaussianBlur(m, (0, 0), 1.0)
    img[:] = img * (1 - m[..., None]) + tex * m[..., None]


def camera_effects(rng, img: np.ndarray, face_px: float) -> np.ndarray:
    """Exposure, white balance, blur, sharpening, resolution loss, sensor noise, grey, JPEG: float 0..1 -> uint8 BGR."""
    import cv2

    h, w = img.shape[:2]
    img = img * rng.uniform(0.75, 1.25) * (1 + 0.07 * rng.standard_normal(3))
    img = np.clip(img, 0, 1) ** rng.uniform(0.8, 1.25)
    contrast = rng.uniform(0.8, 1.2)
    img = (img - 0.5) * contrast + 0.5
    if rng.random() < 0.7:
        img = cv2.GaussianBlur(img.astype(np.float32), (0, 0), rng.uniform(0.3, 1.0) * max(1.0, face_px / 150.0))
    if rng.random() < 0.5:
        # In-camera sharpening (unsharp masking): most consumer photos have it, with its halos.
        img = img.astype(np.float32)
        soft = cv2.GaussianBlur(img, (0, 0), rng.uniform(0.8, 2.0) * max(1.0, face_px / 150.0))
        img = img + np.float32(rng.uniform(0.3, 1.2)) * (img - soft)
    if rng.random() < 0.08:
        k = int(rng.integers(3, 9))
        kern = np.zeros((k, k), np.float32)
        kern[k // 2] = 1.0 / k
        rot = cv2.getRotationMatrix2D((k / 2 - 0.5, k / 2 - 0.5), rng.uniform(0, 180), 1.0)
        kern = cv2.warpAffine(kern, rot, (k, k))
        img = cv2.filter2D(img.astype(np.float32), -1, kern / max(kern.sum(), 1e-6))
    if rng.random() < 0.15:
        f = rng.uniform(0.4, 0.8)
        small = cv2.resize(img.astype(np.float32), (max(1, int(w * f)), max(1, int(h * f))), interpolation=cv2.INTER_AREA)
        img = cv2.resize(small, (w, h), interpolation=cv2.INTER_LINEAR)
    if rng.random() < 0.8:
        img = img + np.float32(rng.uniform(0.0, 0.03)) * rng.standard_normal(img.shape, dtype=np.float32)
    if rng.random() < 0.08:
        g = img.astype(np.float32) @ np.array([0.114, 0.587, 0.299], np.float32)
        img = np.repeat(g[..., None], 3, axis=2)
    out = np.clip(np.round(img * 255.0), 0, 255).astype(np.uint8)
    if rng.random() < 0.7:
        ok, buf = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, int(rng.uniform(30, 95))])
        out = cv2.imdecode(buf, cv2.IMREAD_COLOR)
    return out
