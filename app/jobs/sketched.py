"""A sketched face: a photo, its neutral landmarks, and its sketch bound to them.

Everything that renders a face's frames starts here -- ``mien animate``, the export of a
session's timeline, the editor's live preview, the documentation's strip and the demo --
so the sketch is drawn, bound and framed one way:

>>> face = SketchedFace.draw(photo, neutral)                 # the sketch drawn from the photo
>>> renderer = face.renderer("both", size=512)               # square frames of the head
>>> frames = face.frames(geometries, "sketch", 384)          # a generator of BGR images
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app.limits import MAX_FRAME_SIDE, MIN_FRAME_SIDE
from app.sketch.view import View, head_box

def head_view(geometry: np.ndarray, photo_size, size: int) -> View:
    """A square ``size`` x ``size`` view of the head of ``geometry`` in a photo of ``photo_size``."""
    if not MIN_FRAME_SIDE <= int(size) <= MAX_FRAME_SIDE:
        raise ValueError(f"--size must be between {MIN_FRAME_SIDE} and {MAX_FRAME_SIDE} pixels, got {size}")
    return View.framing(head_box(geometry, photo_size), (int(size), int(size)))


def read_sketch_for(photo: np.ndarray, sketch_path) -> "object":
    """An SVG sketch's strokes in the photo's pixels (one drawn over the photo at another size,
    same aspect, is scaled to it)."""
    from app.sketch.svg_read import read_svg

    sketch = read_svg(sketch_path)
    h, w = photo.shape[:2]
    sw, sh = sketch.size
    if (sw, sh) == (w, h):
        return sketch
    if abs(sw / sh - w / h) > 0.02 * (w / h):
        raise ValueError(f"{sketch_path}: the SVG is {sw} x {sh}, which does not fit the {w} x {h} photo")
    factor = np.array([w / sw, h / sh])
    strokes = [dataclasses.replace(s.moved_to(s.points * factor), widths=s.widths * float(factor.mean()))
               for s in sketch.strokes]
    return dataclasses.replace(sketch.with_strokes(strokes), size=(w, h))


@dataclass(frozen=True, eq=False)
class SketchedFace:
    """A photo's sketch bound to its neutral landmarks (``SketchBinding``)."""

    photo: np.ndarray          # BGR uint8
    neutral: np.ndarray        # (80, 2) face80, photo pixels
    binding: object            # fitted app.sketch.binding.SketchBinding

    @classmethod
    def draw(cls, photo: np.ndarray, neutral: np.ndarray, sketch=None, sketch_path: str | Path | None = None,
             details: bool = True) -> "SketchedFace":
        """Bind ``sketch``, or the SVG at ``sketch_path``, or a sketch drawn from the photo."""
        from app.sketch.binding import SketchBinding

        neutral = np.asarray(neutral, dtype=float)
        if sketch is None and sketch_path:
            sketch = read_sketch_for(photo, sketch_path)
        if sketch is None:
            from app.sketch.extract import sketch_from_photo

            sketch = sketch_from_photo(photo, neutral, details=details)
        return cls(photo, neutral, SketchBinding().bind(sketch, neutral))

    @property
    def strokes(self) -> int:
        return len(self.binding.sketch_)

    @property
    def photo_size(self) -> tuple[int, int]:
        return int(self.photo.shape[1]), int(self.photo.shape[0])

    def view(self, size: int) -> View:
        return head_view(self.neutral, self.photo_size, size)

    def renderer(self, style: str = "sketch", size: int = 512, background="white", expression_lines: bool = True):
        """A ``FrameRenderer`` of square ``size`` frames of the head, in ``style`` (``expression_lines``:
        the skin's creases with the expression)."""
        from app.sketch.frames import FrameRenderer

        return FrameRenderer(self.binding, self.view(size), style, photo=self.photo, background=background,
                             expression_lines=expression_lines)

    def frames(self, geometries, style: str = "sketch", size: int = 512, frame_format: str = "png",
               background="white", expression_lines: bool = True):
        """A generator of frames (BGR images, or SVG texts for ``frame_format="svg"``), one per geometry."""
        renderer = self.renderer(style, size, background, expression_lines)
        for g in geometries:
            yield renderer.svg(g) if frame_format == "svg" else renderer.image(g)
