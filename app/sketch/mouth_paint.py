"""The inside of a mouth an expression opens further than the photo shows, painted in the photo's tones.

A neutral photo has no mouth interior: warping its lip line open only smears the lips.  So where
an expression parts the lips beyond the photo's own opening, the opening is painted, faded in by
how much further it opened (``mouth_gap``): nothing at rest -- there the frame is the photo's own
pixels -- fully once the lips are 4 % of the mouth's width further apart.

Nothing is a flat colour.  The tones are the person's own (``MouthTones``, sampled once from the
photo: the lips' colour and the skin's light around the mouth), so a sepia or a dim photo gets
a sepia or dim mouth:

* the interior is the lip colour in deep shadow, darkest under the upper lip and towards the
  corners (the back of the mouth), a little lighter above the lower lip;
* the upper teeth (the sketch's ``teeth`` band under the upper lip) are the skin's light made
  nearly grey, lit from the front and receding into shadow towards the corners, darker at the
  gum line, with the gaps between the incisors, canines and premolars drawn as soft shadows;
* the lower teeth show above the lower lip as the jaw drops further, in the upper lip's shadow;
* a wide opening shows the tongue at the bottom, in the lips' hue.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

OUTER_LIPS, INNER_LIPS = slice(60, 72), slice(72, 80)      # face80
FULL_AT = 0.04               # mouth widths further apart than the photo's opening: painted fully
LOWER_TEETH_FROM = 0.10      # the lips this far apart (mouth widths): the lower teeth start to show
TONGUE_FROM = 0.16           # and from here the tongue
OWN_FROM = 0.05              # the photo's lips this far apart: its own opening starts to be carried
# the gaps between teeth, from the middle of the mouth, in mouth widths (the central incisors are
# the widest; premolars towards the corners)
TOOTH_GAPS = (0.0, 0.085, 0.16, 0.225)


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


@dataclass(frozen=True, eq=False)
class MouthTones:
    """The person's lip colour, the skin's light around the mouth and, where the photo's lips are
    apart, the darks of its own opening (BGR floats; ``inside`` None for a shut mouth)."""

    lip: np.ndarray
    skin_light: np.ndarray
    inside: np.ndarray | None = None

    @staticmethod
    def default() -> "MouthTones":
        return MouthTones(np.array([70.0, 80.0, 150.0]), np.array([170.0, 190.0, 215.0]))

    @staticmethod
    def of(photo: np.ndarray, geometry: np.ndarray) -> "MouthTones":
        """Sampled from ``photo`` (BGR) around the mouth of ``geometry`` (face80, photo pixels): the
        median of the lips' band, and the 80th percentile of the skin just around the lips."""
        import cv2

        g = np.asarray(geometry, dtype=float)
        if len(g) < 80:
            return MouthTones.default()
        outer, inner = g[OUTER_LIPS], g[INNER_LIPS]
        lo = np.floor(outer.min(0) - 0.35 * np.ptp(outer, 0)).astype(int)
        hi = np.ceil(outer.max(0) + 0.35 * np.ptp(outer, 0)).astype(int)
        h, w = photo.shape[:2]
        lo, hi = np.maximum(lo, 0), np.minimum(hi, (w - 1, h - 1))
        if np.any(hi - lo < 4):
            return MouthTones.default()
        roi = photo[lo[1]:hi[1] + 1, lo[0]:hi[0] + 1].reshape(-1, 3).astype(np.float32)
        size = (hi[0] - lo[0] + 1, hi[1] - lo[1] + 1)
        lips, opening, around = (np.zeros(size[::-1], np.uint8) for _ in range(3))
        cv2.fillPoly(lips, [np.round(outer - lo).astype(np.int32)], 1)
        cv2.fillPoly(opening, [np.round(inner - lo).astype(np.int32)], 1)
        grown = cv2.dilate(lips, np.ones((max(3, size[1] // 3),) * 2, np.uint8))
        around[:] = grown & (1 - lips)
        band = (lips & (1 - opening)).ravel().astype(bool)
        skin = around.ravel().astype(bool)
        if band.sum() < 8 or skin.sum() < 8:
            return MouthTones.default()
        dark = opening.ravel().astype(bool)
        inside = None
        if dark.sum() >= 12:                     # the darker half of what the photo's opening shows
            values = roi[dark]
            inside = np.median(values[values.sum(1) <= np.median(values.sum(1))], axis=0)
        return MouthTones(np.median(roi[band], axis=0), np.percentile(roi[skin], 80, axis=0), inside)


def _grey_of(colour: np.ndarray) -> np.ndarray:
    return np.full(3, float(colour @ np.array([0.114, 0.587, 0.299])))


def paint_mouth(image: np.ndarray, sketch, view, rest_gap: float = 0.0, tones: MouthTones | None = None,
                own=None, geometry: np.ndarray | None = None) -> None:
    """Paint the warped sketch's mouth interior onto ``image`` (in place) as far as its lips are
    further apart than the photo's own (``rest_gap``: ``mouth_gap`` of the sketch at rest).

    ``own`` (an ``app.sketch.own_mouth.OwnMouth``) with the face's ``geometry`` carries the photo's
    own opening -- its teeth -- with the lips, and the paint fills only what opens between them.
    """
    import cv2

    shapes = {s.name: s for s in sketch.strokes if s.name in ("mouth_opening", "teeth")}
    gap = mouth_gap(sketch)
    if gap is None:
        return
    # a shut mouth is marked with a small gap: the photo's opening counts as at least 2 %
    strength = float(np.clip((gap - max(rest_gap, 0.02)) / FULL_AT, 0.0, 1.0))
    if strength <= 0:
        return
    tones = tones or MouthTones.default()
    outline = view.apply(shapes["mouth_opening"].points)
    width = float(np.ptp(outline[:, 0]))
    x0, y0 = np.floor(outline.min(0)).astype(int) - 6
    x1, y1 = np.ceil(outline.max(0)).astype(int) + 7
    h, w = image.shape[:2]
    x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
    if x1 <= x0 or y1 <= y0 or width < 2:
        return
    origin = np.array([x0, y0])
    blur = max(0.6, 0.012 * width)

    def mask_of(points, grow: int = 0) -> np.ndarray:
        mask = np.zeros((y1 - y0, x1 - x0), np.float32)
        cv2.fillPoly(mask, [np.round((points - origin) * 16).astype(np.int32)], 1.0, cv2.LINE_AA, 4)
        if grow:
            mask = cv2.dilate(mask, np.ones((2 * grow + 1, 2 * grow + 1), np.uint8))
        return cv2.GaussianBlur(mask, (0, 0), blur)

    # a little over the lips' inner edge: the photo's dark slit between its lips, stretched open by
    # the warp, would otherwise stay round the painted opening as an outline
    opening = mask_of(outline, grow=max(1, int(round(0.015 * width))))
    cx = 0.5 * (outline[:, 0].min() + outline[:, 0].max()) - x0
    top, bottom = outline[:, 1].min() - y0, outline[:, 1].max() - y0
    xs = np.arange(x1 - x0, dtype=np.float32)
    ys = np.arange(y1 - y0, dtype=np.float32)
    u = np.clip(np.abs(xs - cx) / (0.5 * width), 0, 1)[None, :]              # 0 middle .. 1 corners
    v = np.clip((ys - top) / max(bottom - top, 1.0), 0, 1)[:, None]           # 0 upper lip .. 1 lower
    # the interior: the lips' colour in shadow, darkest at the back under the upper lip
    shade = (0.20 + 0.10 * v ** 1.5) * (1.0 - 0.25 * u ** 2)
    colour = tones.lip[None, None, :] * shade[..., None]
    if tones.inside is not None and rest_gap > OWN_FROM:
        # the photo shows its own opening: the new inside continues its darks, no seam round it
        own_dark = np.minimum(tones.inside, tones.lip * 0.33)
        colour = own_dark[None, None, :] * (0.9 + 0.3 * v ** 1.5)[..., None] * (1.0 - 0.2 * u ** 2)[..., None]
    cover = opening.copy()
    opened = gap - max(rest_gap, 0.02)
    if opened > TONGUE_FROM - 0.02:                                            # the tongue, at the bottom
        k = float(np.clip((opened - TONGUE_FROM + 0.02) / 0.06, 0, 1))
        ty, ry, rx = bottom - 0.22 * (bottom - top), 0.30 * (bottom - top), 0.30 * width
        d = ((xs[None, :] - cx) / rx) ** 2 + ((ys[:, None] - ty) / ry) ** 2
        tongue = k * np.clip(1.3 - d, 0, 1) * opening
        lit = (0.55 + 0.15 * (1 - d.clip(0, 1)))[..., None]
        colour = colour * (1 - tongue[..., None]) + (tones.lip * 0.85)[None, None, :] * lit * tongue[..., None]
    light = 0.6 * tones.skin_light + 0.4 * _grey_of(tones.skin_light)          # the teeth: the skin's light, paler
    gaps = np.zeros_like(u)
    for offset in TOOTH_GAPS:
        for side in ((1,) if offset == 0 else (-1, 1)):
            gaps = np.maximum(gaps, np.exp(-((xs[None, :] - cx - side * offset * width) / (0.01 * width + 0.6)) ** 2))
    receding = (1.0 - 0.3 * u ** 2) * (1.0 - 0.12 * gaps)
    # the photo's own opening is carried where it shows one (its lips 5-9 % of the mouth's width
    # apart and more: teeth, a tongue); a thinner one is only the dark between closed lips, carried
    # it would ring the new opening in black, and the painted teeth take its place
    carry = float(np.clip((rest_gap - OWN_FROM) / 0.04, 0, 1)) if own is not None and geometry is not None else 0.0
    painted_teeth = 1.0 - carry
    teeth = shapes.get("teeth")
    if teeth is not None and len(teeth.points) >= 3 and painted_teeth > 0:
        # reaching a little under the upper lip, so the opening's soft edge fades the teeth into the
        # lip rather than showing a dark rim above them; towards the corners the teeth give way to
        # the dark of the cheeks' inside
        band = painted_teeth * mask_of(view.apply(teeth.points) - (0.0, 2.0 * blur)) * np.clip((0.92 - u) / 0.3, 0, 1)
        rows = np.clip((ys - top) / max(0.07 * width, 1.0), 0, 1)[:, None]    # gum line .. biting edge
        tooth = light[None, None, :] * (receding * (0.80 + 0.18 * rows))[..., None]
        colour = colour * (1 - band[..., None]) + tooth * band[..., None]
    if opened > LOWER_TEETH_FROM - 0.02 and painted_teeth > 0:                 # the lower row, as the jaw drops
        k = float(np.clip((opened - LOWER_TEETH_FROM + 0.02) / 0.05, 0, 1))
        depth = 0.05 * width
        inner = mask_of(outline)              # the lips' own edge (``opening`` reaches over it)
        lower_edge = np.where(inner > 0.5, ys[:, None], -1.0).max(0)          # the lower lip, column by column
        rows = (lower_edge[None, :] - ys[:, None]) / max(depth, 1.0)          # 0 at the lip .. 1 the teeth's top
        # the middle of the row only: towards the corners the lower lip hides it
        lower = (painted_teeth * k * inner * np.clip(rows * 3, 0, 1) * np.clip((1 - rows) * 2, 0, 1)
                 * np.clip((0.55 - u) / 0.2, 0, 1))
        tooth = light[None, None, :] * (0.72 * receding)[..., None]
        colour = colour * (1 - lower[..., None]) + tooth * lower[..., None]
    roi = image[y0:y1, x0:x1].astype(np.float32)
    alpha = (strength * cover)[..., None]
    out = roi * (1 - alpha) + colour * alpha
    if carry > 0:
        pixels, carried, _ = own.layer((x0, y0, x1, y1), geometry, view, blur)
        carried = carry * carried[..., None]
        out = out * (1 - carried) + pixels.astype(np.float32) * carried
    image[y0:y1, x0:x1] = np.clip(out, 0, 255).astype(np.uint8)
