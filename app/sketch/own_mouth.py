"""The photo's own mouth, moved as a real mouth moves when an expression opens it further.

Where the photo already shows an opening -- teeth, a tongue, the dark between parted lips -- the
mesh warp would stretch it with the lips.  Real teeth do not stretch: the upper row stays with
the upper lip and the skull, the lower row with the lower lip and the jaw, and what opens in
between is the mouth's inside.  So the photo's opening is cut in two along the middle between
its lips: the upper half is carried by the new upper inner lip, the lower half by the new lower
inner lip, each unstretched vertically (sideways it follows the lips, corner to corner), and the
band between them is left to the painter (``app.sketch.mouth_paint``).  Where the lips come
closer together than in the photo, the warp's own pixels stay (nothing to reveal).
"""

from __future__ import annotations

import numpy as np

UPPER, LOWER = (72, 73, 74, 75, 76), (76, 77, 78, 79, 72)     # face80 inner lips, corner to corner
RIGHT, LEFT = 72, 76


def _edge(points: np.ndarray, xs: np.ndarray) -> np.ndarray:
    """A lip line's height at each ``xs`` (the line's points sorted by x, linear in between)."""
    order = np.argsort(points[:, 0])
    return np.interp(xs, points[order, 0], points[order, 1])


class OwnMouth:
    """The photo's opening at rest, ready to be carried by new lips.

    Parameters
    ----------
    photo : (H, W, 3) BGR uint8
    rest : (80, 2) face80 landmarks of the photo at rest (photo pixels)
    """

    def __init__(self, photo: np.ndarray, rest: np.ndarray):
        self.photo = photo
        self.rest = np.asarray(rest, dtype=float)

    def layer(self, box, geometry: np.ndarray, view, blur: float):
        """``(pixels, alpha, revealed)`` over ``box = (x0, y0, x1, y1)`` of the output: the photo's
        own opening carried by the lips of ``geometry`` (photo pixels, seen through ``view``), how
        much of it covers each pixel, and the band opened between its halves (0..1 each)."""
        import cv2

        x0, y0, x1, y1 = box
        new = view.apply(np.asarray(geometry, dtype=float))
        xs = np.arange(x0, x1, dtype=np.float32)
        ys = np.arange(y0, y1, dtype=np.float32)[:, None]
        new_up, new_low = _edge(new[list(UPPER)], xs), _edge(new[list(LOWER)], xs)
        # the same place along the mouth, corner to corner, in the photo at rest
        span = new[LEFT, 0] - new[RIGHT, 0]
        s = (xs - new[RIGHT, 0]) / (span if abs(span) > 1e-6 else 1e-6)
        rest = self.rest
        rx = rest[RIGHT, 0] + s * (rest[LEFT, 0] - rest[RIGHT, 0])
        rest_up, rest_low = _edge(rest[list(UPPER)], rx), _edge(rest[list(LOWER)], rx)
        half = 0.5 * np.maximum(rest_low - rest_up, 0.0) * view.scale            # output pixels
        opened = (new_low - new_up) - 2 * half                                   # what is new in between
        from_top, from_bottom = ys - new_up, new_low - ys
        upper = from_top <= half
        map_y = np.where(upper, rest_up + from_top / view.scale, rest_low - from_bottom / view.scale)
        map_x = np.broadcast_to(rx, map_y.shape)
        pixels = cv2.remap(self.photo, map_x.astype(np.float32), map_y.astype(np.float32), cv2.INTER_LINEAR,
                           borderMode=cv2.BORDER_REPLICATE)
        inside = ((from_top >= 0) & (from_bottom >= 0) & (s >= 0) & (s <= 1)).astype(np.float32)
        carried = ((from_top <= half) | (from_bottom <= half)).astype(np.float32) * inside
        revealed = inside * (1 - carried)
        # only where the lips are further apart than in the photo; elsewhere the warp is right
        active = (opened > 0.5)[None, :].astype(np.float32)
        soft = lambda m: cv2.GaussianBlur(m, (0, 0), blur)                      # noqa: E731
        return pixels, soft(carried * active), soft(revealed * active)
