"""The face as a height field over the canonical frame, and its projection into a photo.

``HeadSurface`` turns the simulator's 80 3-D points into a smooth surface
``z = Z(x, y)`` (millimetres, z towards the viewer): an elliptic head section
narrowing to the chin along the face80 jaw contour, plus the nose ridge, tip
and alae, eye sockets and eyeballs, brow ridge, cheekbones, lips and chin.  It
is only as accurate as shading needs -- the landmarks' own depths are not
reproduced exactly -- and it is *self-consistent*: the ground-truth position of
every landmark is where its canonical point lands on this same surface, so the
painted features and the landmark positions always agree.

``inverse_map`` finds, for every photo pixel, the canonical point seen there
(Newton's method on the projection of the surface), so any canonical map can be
warped into the photo with ``cv2.remap``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.data.simulate.render.canvas import Canvas, support
from app.data.simulate.camera import Camera, project
from app.landmarks.curves import smooth_curve


def _monotone(x: np.ndarray) -> np.ndarray:
    return np.maximum.accumulate(x)


def _bump(dx: np.ndarray, dy: np.ndarray, sx: float, sy: float) -> np.ndarray:
    return np.exp(-0.5 * ((dx / sx) ** 2 + (dy / sy) ** 2))


@dataclass
class HeadSurface:
    """Height and masks of one face on a canvas (all maps are ``(height, width)`` float32).

    Attributes
    ----------
    canvas : Canvas
    z : height in mm (towards the viewer)
    head : mask of the head outline (face, forehead, cranium)
    y_top : top of the skull, mm
    half_width : callable ``(y, side) -> mm``, the head outline's half-width (side -1 right, +1 left)
    """

    canvas: Canvas
    z: np.ndarray
    head: np.ndarray
    y_top: float
    contour_right: np.ndarray
    contour_left: np.ndarray

    # -- construction -----------------------------------------------------
    @staticmethod
    def build(points3d: np.ndarray, canvas: Canvas, rng: np.random.Generator) -> "HeadSurface":
        p = np.asarray(points3d, dtype=float)
        X, Y = canvas.mm_grid()
        right = p[0:8]            # top (eye level) -> chin, x < 0
        left = p[14:6:-1]         # top -> chin, x > 0
        y_gn = p[7, 1]
        y_top = float(min(right[0, 1], left[0, 1]) - rng.uniform(112.0, 128.0))

        def half_width(y, half):
            ys = _monotone(half[:, 1])
            ws = np.abs(half[:, 0])
            w = np.interp(y, ys, ws)
            y0, w0 = ys[0], ws[0] + 1.0
            above = y < y0
            frac = np.clip((y - y0) / (y_top - y0), 0.0, 1.0)
            w_cranium = w0 * np.sqrt(np.clip(1.0 - frac ** 2.2, 0.0, 1.0))
            return np.where(above, w_cranium, w)

        def edge_depth(y, half):
            return np.interp(y, _monotone(half[:, 1]), half[:, 2])

        w = np.where(X < 0, half_width(Y, right), half_width(Y, left)).astype(np.float32)
        z_edge = np.where(X < 0, edge_depth(Y, right), edge_depth(Y, left)).astype(np.float32)
        y_n, y_sn = p[49, 1], p[56, 1]
        y_sto = p[72:80, 1].mean()
        # The chin rolls under towards the jaw line, so its edge is shaded as on a real face.
        prof_y = [y_top, y_top + 25, y_top + 50, -20.0, 0.0, 25.0, y_sn, y_sto, y_gn - 18.0, y_gn - 8.0, y_gn]
        prof_z = [p[0, 2], -18.0, 0.0, 9.0, 5.0, 6.0, 11.0, 11.0, 10.0, 6.0, p[7, 2] - 7.0]
        order = np.argsort(prof_y)
        z_front = np.interp(Y, np.asarray(prof_y)[order], np.asarray(prof_z)[order]).astype(np.float32)
        t = np.clip(np.abs(X) / np.maximum(w, 1e-3), 0.0, 1.0)
        z = z_front - (z_front - z_edge) * t ** 2
        head = ((np.abs(X) < w) & (Y > y_top) & (Y < y_gn)).astype(np.float32)
        # The relief lives on the face only: compute it there.
        lo = canvas.px(np.array([p[:, 0].min() - 30.0, p[15:31, 1].min() - 30.0])).astype(int)
        hi = canvas.px(np.array([p[:, 0].max() + 30.0, y_gn + 15.0])).astype(int)
        lo = np.clip(lo, 0, [canvas.width, canvas.height])
        hi = np.clip(hi, 0, [canvas.width, canvas.height])
        box = (slice(lo[1], hi[1]), slice(lo[0], hi[0]))
        z[box] += HeadSurface._relief(p, X[box], Y[box], rng)
        z = z.astype(np.float32)
        surface = HeadSurface(canvas, z, head, y_top, right, left)
        surface.z = surface._with_eyeballs(p, X, Y)
        surface.head = canvas.blur(canvas.mask(surface.outline(), smooth=False), 0.25)
        return surface

    @staticmethod
    def _relief(p: np.ndarray, X: np.ndarray, Y: np.ndarray, rng) -> np.ndarray:
        """Nose, sockets, brow ridge, cheekbones, lips, chin: bumps and grooves in mm."""
        r = np.zeros_like(X)
        # Nose ridge: height above the base surface along the bridge, tapering sideways.
        y_n, y_tip, y_sn = p[49, 1], p[52, 1], p[56, 1]
        ys = np.array([y_n, p[50, 1], p[51, 1], y_tip, y_sn + 1.0])
        ys = _monotone(ys + np.arange(5) * 1e-3)
        heights = np.array([3.0, 8.0, 14.0, 22.0, 5.0]) * rng.uniform(0.8, 1.25)
        half = np.array([5.0, 5.5, 6.5, 8.5, 6.0]) * rng.uniform(0.85, 1.2)
        xc = np.interp(Y, ys, p[[49, 50, 51, 52, 56], 0])
        inside = (Y >= ys[0] - 4.0) & (Y <= ys[-1])
        h = np.interp(Y, ys, heights) * np.clip((Y - ys[0] + 4.0) / 4.0, 0, 1)
        hw = np.interp(Y, ys, half)
        u = np.clip(np.abs(X - xc) / hw, 0, 1)
        ridge = np.where(inside, h * (1 - u ** 2) ** 1.5, 0.0)
        tip = 19.0 * heights[3] / 19.0 * _bump(X - p[52, 0], Y - (y_tip + 1.5), 6.5, 5.5)
        alae = sum(8.0 * _bump(X - p[i, 0], Y - p[i, 1], 5.5, 5.0) for i in (53, 59))
        r += np.maximum(np.maximum(ridge, tip), alae)
        # Eye sockets and brow ridge.
        for eye, brow in ((range(31, 39), range(15, 23)), (range(40, 48), range(23, 31))):
            c = p[list(eye)].mean(0)
            r -= rng.uniform(6.0, 11.0) * _bump(X - c[0], Y - c[1] + 1.0, 14.0, 11.0)
            b = p[list(brow)].mean(0)
            r += rng.uniform(2.0, 5.0) * _bump(X - b[0], Y - b[1] - 2.0, 18.0, 6.0)
            # Cheekbone below and outside the eye; the temple hollow beside the brow's tail.
            r += rng.uniform(4.0, 8.0) * _bump(X - (c[0] * 1.15), Y - (c[1] + 24.0), 16.0, 12.0)
            r -= rng.uniform(1.0, 4.0) * _bump(X - c[0] * 1.9, Y - c[1] + 8.0, 10.0, 14.0)
        # Lips: rounded vermilion, groove of the philtrum, mentolabial sulcus, chin.
        upper = p[[60, 61, 62, 63, 64, 65, 66]]
        lower = p[[66, 67, 68, 69, 70, 71, 60]]
        mouth_c = p[60:72].mean(0)
        mouth_w = np.linalg.norm(p[66, :2] - p[60, :2])
        r += 4.0 * _bump(X - mouth_c[0], Y - upper[:, 1].mean(), mouth_w * 0.42, 6.0)
        r += 4.5 * _bump(X - mouth_c[0], Y - lower[:, 1].mean() - 1.0, mouth_w * 0.38, 5.0)
        r -= 1.2 * _bump(X - p[56, 0], Y - 0.5 * (p[56, 1] + p[63, 1]), 2.5, 5.0)
        r -= rng.uniform(1.0, 3.0) * _bump(X - p[69, 0], Y - (p[69, 1] + 5.0), mouth_w * 0.35, 3.0)
        chin_y = 0.5 * (p[69, 1] + p[7, 1]) + 4.0
        r += rng.uniform(2.0, 5.0) * _bump(X - p[7, 0], Y - chin_y, 14.0, 9.0)
        # Nasolabial folds: a crease from the ala towards the outside of the mouth corner.
        depth = rng.uniform(0.3, 1.6)
        for ala, corner, s in ((53, 60, -1.0), (59, 66, 1.0)):
            a = p[ala, :2] + np.array([s * 3.0, 2.0])
            b = p[corner, :2] + np.array([s * 5.0, 4.0])
            r -= depth * _segment_falloff(X, Y, a, b, 2.0)
        return r

    def _with_eyeballs(self, p: np.ndarray, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """Inside each eye opening the surface is the eyeball (a 12 mm sphere), under the lids."""
        z = self.z.copy()
        for eye in (range(31, 39), range(40, 48)):
            pts = p[list(eye)]
            opening = self.canvas.mask(pts, closed=True)
            rs, cs = support(opening)
            c = pts.mean(0)
            zc = pts[:, 2].mean() + 1.5 - 12.0
            x, y, o = X[rs, cs], Y[rs, cs], opening[rs, cs]
            sphere = zc + np.sqrt(np.clip(144.0 - (x - c[0]) ** 2 - (y - c[1]) ** 2, 0, None))
            z[rs, cs] = z[rs, cs] * (1 - o) + np.minimum(z[rs, cs] + 1.0, sphere) * o
        return z.astype(np.float32)

    # -- queries ------------------------------------------------------------
    def outline(self, samples: int = 90) -> np.ndarray:
        """The head outline (mm): right contour up, over the skull, down the left contour."""
        top_r, top_l = self.contour_right[0], self.contour_left[0]
        theta = np.linspace(0.0, np.pi, samples)
        cx = 0.5 * (top_r[0] + top_l[0])
        rx = 0.5 * (top_l[0] - top_r[0]) + 1.0
        y0 = 0.5 * (top_r[1] + top_l[1])
        ry = y0 - self.y_top
        # Superellipse: flatter crown, fuller temples than an ellipse.
        c, s = np.cos(theta), np.sin(theta)
        arc = np.column_stack([cx - rx * np.sign(c) * np.abs(c) ** 0.8, y0 - ry * np.abs(s) ** 0.9])
        # right top -> crown -> left top -> left contour down -> chin -> right contour up (smooth)
        jaw = np.vstack([self.contour_left[:, :2], self.contour_right[-2::-1, :2]])
        jaw = smooth_curve(jaw, samples_per_segment=6)
        return np.vstack([arc, jaw[1:-1]])

    def height_at(self, xy_mm: np.ndarray) -> np.ndarray:
        """Surface height (mm) at canonical points (bilinear)."""
        import cv2

        px = self.canvas.px(xy_mm).astype(np.float32) - 0.5
        out = cv2.remap(self.z, px[..., 0].reshape(-1, 1), px[..., 1].reshape(-1, 1), cv2.INTER_LINEAR,
                        borderMode=cv2.BORDER_REPLICATE)
        return out.reshape(px.shape[:-1])

    def surface_points(self, xy_mm: np.ndarray) -> np.ndarray:
        xy = np.asarray(xy_mm, dtype=float)[..., :2]
        return np.concatenate([xy, self.height_at(xy)[..., None]], axis=-1)

    def normals(self) -> np.ndarray:
        """Unit surface normals (h, w, 3) in the head frame."""
        gy, gx = np.gradient(self.z, 1.0 / self.canvas.k)
        n = np.stack([-gx, -gy, np.ones_like(gx)], -1)
        return (n / np.linalg.norm(n, axis=-1, keepdims=True)).astype(np.float32)


def _segment_falloff(X, Y, a, b, sigma):
    ab = b - a
    t = np.clip(((X - a[0]) * ab[0] + (Y - a[1]) * ab[1]) / (ab @ ab + 1e-9), 0, 1)
    dx = X - (a[0] + t * ab[0])
    dy = Y - (a[1] + t * ab[1])
    return np.exp(-0.5 * (dx * dx + dy * dy) / sigma ** 2) * np.sin(np.pi * t) ** 0.5


def inverse_map(surface: HeadSurface, camera: Camera, shape: tuple[int, int], step: int = 4,
                iterations: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Canvas pixel coordinates seen at every photo pixel: maps for ``cv2.remap`` of canvas maps.

    Newton's method on ``F(x, y) = project(x, y, Z(x, y))`` on a grid every ``step``
    photo pixels (Jacobian from the projection by finite differences and the
    surface's slopes), then upsampled.  Pixels beyond the surface keep the flat
    extension of its border, which is where the mask is zero anyway.
    """
    import cv2

    h, w = shape
    gh, gw = h // step + 2, w // step + 2
    gu, gv = np.meshgrid(np.arange(gw) * step, np.arange(gh) * step)
    target = np.column_stack([gu.ravel(), gv.ravel()]).astype(float)
    canvas = surface.canvas
    gy, gx = np.gradient(surface.z, 1.0 / canvas.k)
    slopes = np.dstack([gx, gy]).astype(np.float32)
    # Start: invert the projection of the plane z = 0 (an affine map).
    base = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    pb = project(base, camera)
    a2 = np.column_stack([pb[1] - pb[0], pb[2] - pb[0]])
    xy = np.linalg.solve(a2, (target - pb[0]).T).T
    # Projection Jacobian w.r.t. the 3-D point, once at the face: the perspective factor
    # varies by a few per cent over a face, so Newton with it still converges quickly.
    eps = 1.0
    probe = np.array([[0.0, 20.0, 0.0], [eps, 20.0, 0.0], [0.0, 20.0 + eps, 0.0], [0.0, 20.0, eps]])
    pp = project(probe, camera)
    jac = (pp[1:] - pp[0]) / eps                        # rows: d/dx, d/dy, d/dz
    lo = np.array([canvas.x0, canvas.y0])
    hi = lo + np.array([canvas.width, canvas.height]) / canvas.k
    for _ in range(iterations):
        xy = np.clip(xy, lo, hi)
        px = canvas.px(xy).astype(np.float32) - 0.5
        z = cv2.remap(surface.z, px[:, 0:1], px[:, 1:2], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)[:, 0]
        sl = cv2.remap(slopes, px[:, 0:1], px[:, 1:2], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)[:, 0]
        f = project(np.column_stack([xy, z]), camera)
        jx = jac[0][None] + jac[2][None] * sl[:, 0:1]
        jy = jac[1][None] + jac[2][None] * sl[:, 1:2]
        det = jx[:, 0] * jy[:, 1] - jy[:, 0] * jx[:, 1]
        det = np.where(np.abs(det) < 1e-6, 1e-6, det)
        r = target - f
        step_x = (jy[:, 1] * r[:, 0] - jy[:, 0] * r[:, 1]) / det
        step_y = (-jx[:, 1] * r[:, 0] + jx[:, 0] * r[:, 1]) / det
        delta = np.column_stack([step_x, step_y])
        # Damp long steps: near the silhouette the surface folds away and Newton overshoots.
        norm = np.linalg.norm(delta, axis=1, keepdims=True)
        delta *= np.minimum(1.0, 15.0 / (norm + 1e-9))
        xy = xy + delta
    px = canvas.px(xy).astype(np.float32).reshape(gh, gw, 2) - 0.5
    # Grid node k sits at photo pixel k * step: sample the grid at pixel / step.
    u, v = np.meshgrid(np.arange(w, dtype=np.float32) / step, np.arange(h, dtype=np.float32) / step)
    full = cv2.remap(px, u, v, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return np.ascontiguousarray(full[..., 0]), np.ascontiguousarray(full[..., 1])
