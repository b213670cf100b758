"""One animation frame from one face geometry, in the chosen style.

* ``sketch`` -- the warped line drawing on white (or transparent) paper;
* ``photo``  -- the photo warped to the geometry (piecewise affine, same mesh);
* ``both``   -- the drawing's lines over the warped photo, lightened a little so
  the ink reads, laid on like pencil on a print (multiplied, so a line darkens
  the colour under it rather than covering it); the sketch's fills -- irises,
  mouth -- are left to the photo.

A neutral photo has no mouth interior: warping its lip line open only smears the
lips.  So in the photo styles a mouth opened *beyond the photo's own opening* is painted --
the sketch's opening and teeth shapes in the colours of a mouth's inside, with soft edges,
faded in by how much further it opened.  At rest, and wherever the mouth is no more open than
in the photo (closed lips under a moustache, a smiling person's own teeth), the frame is the
photo's own pixels.
"""

from __future__ import annotations

import numpy as np

from app.sketch.binding import SketchBinding
from app.sketch.photo_warp import PhotoWarp
from app.sketch.render import render
from app.sketch.svg import sketch_to_svg
from app.sketch.view import View

STYLES = ("sketch", "photo", "both")
PHOTO_LIGHTEN = 0.2                # "both": the photo mixed with this much white under the ink
INK_STRENGTH = 0.85                # "both": how dark the lines multiply the photo
MOUTH_INSIDE = (22, 30, 72)        # BGR, dark red-brown (bluer darks read as navy beside skin)
TEETH = (165, 212, 240)            # BGR, warm ivory (neutral whites look blue beside skin)
TEETH_SHADOW = (50, 72, 110)       # BGR, the teeth towards the corners: a warm shadow, not grey


def mouth_gap(sketch) -> float | None:
    """How far the sketch's lips are apart: the opening's mean height over the mouth's width
    (0 shut; None without an opening)."""
    opening = next((s for s in sketch.strokes if s.name == "mouth_opening"), None)
    if opening is None or len(opening.points) < 3:
        return None
    x, y = np.asarray(opening.points, dtype=float).T
    area = 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    width = max(float(np.ptp(x)), 1e-9)
    return area / width / width


def paint_mouth(image: np.ndarray, sketch, view: View, rest_gap: float = 0.0) -> None:
    """Paint the warped sketch's mouth opening and teeth onto ``image`` (in place), feathered --
    as far as the lips are further apart than the photo's own (``rest_gap``, ``mouth_gap`` of
    the sketch at rest): the photo shows its own mouth as far as it is open."""
    import cv2

    shapes = {s.name: s for s in sketch.strokes if s.name in ("mouth_opening", "teeth")}
    gap = mouth_gap(sketch)
    if gap is None:
        return
    # Fade the paint in as the lips part beyond the photo's opening (a shut mouth is marked
    # with a small gap, so the photo's gap counts as at least 2 % of the mouth's width):
    # nothing up to it, full 4 % of the width further.
    strength = float(np.clip((gap - max(rest_gap, 0.02)) / 0.04, 0.0, 1.0))
    if strength <= 0:
        return
    outline = view.apply(shapes["mouth_opening"].points)
    x = outline[:, 0]
    width = float(np.ptp(x))
    x0, y0 = np.floor(outline.min(0)).astype(int) - 4
    x1, y1 = np.ceil(outline.max(0)).astype(int) + 5
    h, w = image.shape[:2]
    x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
    if x1 <= x0 or y1 <= y0:
        return
    origin = np.array([x0, y0])
    roi = image[y0:y1, x0:x1].astype(np.float32)
    inside = np.asarray(MOUTH_INSIDE, np.float32)
    # teeth recede into the shadow towards the corners of the mouth
    cx, half = 0.5 * (x.min() + x.max()) - x0, 0.5 * width
    u = np.clip(np.abs(np.arange(x1 - x0) - cx) / max(half, 1e-9), 0, 1)
    lit = (1.0 - 0.75 * u ** 2)[None, :, None]
    shadow = np.asarray(TEETH_SHADOW, np.float32)
    teeth = shadow + (np.asarray(TEETH, np.float32) - shadow) * lit
    blur = max(0.6, 0.012 * width)
    for name, colour in (("mouth_opening", inside), ("teeth", teeth)):
        shape = shapes.get(name)
        if shape is None or len(shape.points) < 3:
            continue
        mask = np.zeros(roi.shape[:2], np.float32)
        pts = np.round((view.apply(shape.points) - origin) * 16).astype(np.int32)
        cv2.fillPoly(mask, [pts], 1.0, cv2.LINE_AA, 4)
        mask = strength * cv2.GaussianBlur(mask, (0, 0), blur)[..., None]
        roi = roi * (1 - mask) + colour * mask
    image[y0:y1, x0:x1] = np.clip(roi, 0, 255).astype(np.uint8)


class FrameRenderer:
    """Renders a bound sketch (and optionally its photo) at any face geometry.

    Parameters
    ----------
    binding : fitted SketchBinding
    view : View, the output's size and framing
    style : ``"sketch"``, ``"photo"`` or ``"both"``
    photo : BGR uint8 photo the sketch was drawn on (needed for photo and both)
    background : for ``"sketch"``: ``"white"``, ``"transparent"`` or an RGB colour
    """

    def __init__(self, binding: SketchBinding, view: View, style: str = "sketch", photo=None,
                 background="white", photo_resolution: float = 0.5):
        if style not in STYLES:
            raise ValueError(f"unknown style {style!r} (known: {', '.join(STYLES)})")
        if style != "sketch" and photo is None:
            raise ValueError(f"style {style!r} needs the photo")
        self.binding = binding
        self.view = view
        self.style = style
        self.background = background
        self.photo_warp = PhotoWarp(photo, binding.mesh_, photo_resolution) if style != "sketch" else None
        self.rest_gap = mouth_gap(binding.sketch_) or 0.0       # the photo's own mouth, as open as it is

    def with_view(self, view: View) -> "FrameRenderer":
        """The same renderer framing another ``view`` (the photo's texture is shared)."""
        import copy

        other = copy.copy(self)
        other.view = view
        return other

    def _photo_and_lines(self, geometry):
        """The warped photo (mouth painted, lightened under ink for "both") and the ink strokes."""
        vertices = self.binding.mesh_.warp_vertices(geometry)
        sketch = self.binding.warp(geometry, vertices)
        photo = self.photo_warp.render(geometry, self.view, vertices)
        paint_mouth(photo, sketch, self.view, self.rest_gap)
        if self.style == "photo":
            return photo, sketch.with_strokes([])
        import cv2

        photo = cv2.addWeighted(photo, 1 - PHOTO_LIGHTEN, photo, 0.0, 255 * PHOTO_LIGHTEN)
        return photo, sketch.with_strokes([s for s in sketch.strokes if not s.filled])

    def image(self, geometry: np.ndarray) -> np.ndarray:
        """BGR uint8 frame (BGRA for a transparent sketch)."""
        if self.style == "sketch":
            return render(self.binding.warp(geometry), self.view, self.background)
        photo, lines = self._photo_and_lines(geometry)
        if not lines.strokes:
            return photo
        import cv2

        ink = render(lines, self.view, "white")
        ink = cv2.addWeighted(ink, INK_STRENGTH, ink, 0.0, 255 * (1 - INK_STRENGTH))
        return cv2.multiply(photo, ink, scale=1 / 255)

    def svg(self, geometry: np.ndarray) -> str:
        """SVG frame: vector strokes (over the warped photo, embedded as PNG, for photo styles)."""
        if self.style == "sketch":
            return sketch_to_svg(self.binding.warp(geometry), self.view, self.background)
        import cv2

        photo, lines = self._photo_and_lines(geometry)
        ok, png = cv2.imencode(".png", photo)
        if not ok:
            raise OSError("could not encode the warped photo as PNG")
        return sketch_to_svg(lines, self.view, "white", photo_png=png.tobytes())
