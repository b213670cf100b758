"""Strokes and sketches: the vector form of a facial line drawing.

A ``Stroke`` is a polyline with a width at every vertex (the width profile: a
pen line that swells and tapers) and an RGB colour; a filled stroke is a closed
outline painted inside (an iris, an open mouth).  A stroke drawn from the
layout's curves carries the ``feature`` that places it from any face geometry;
strokes traced from the photo or loaded from SVG carry none and are bound to the
geometry by barycentric coordinates (``app.sketch.binding``).

A ``Sketch`` is an ordered list of strokes (painted first to last) in the pixel
coordinates of the photo it was drawn on, with that photo's size.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

INK = (0.13, 0.12, 0.11)   # warm near-black, like graphite on paper


@dataclass(frozen=True, eq=False)
class Stroke:
    """One pen stroke.

    Attributes
    ----------
    points : (K, 2) float array, photo pixels
    widths : (K,) float array, full pen width at each vertex, photo pixels
    colour : (r, g, b) in [0, 1]
    closed : bool
        The polyline returns to its first point.
    filled : bool
        Paint the inside of the (closed) outline with ``colour``; ``widths`` then
        give an outline drawn on top (zeros for none).
    feature : object or None
        A placement recipe with ``place(geometry) -> (K, 2)`` (see ``app.sketch.features``).
    name : str
        What the stroke draws (``"right_upper_lid"``, ``"detail"``, ...).
    """

    points: np.ndarray
    widths: np.ndarray
    colour: tuple[float, float, float] = INK
    closed: bool = False
    filled: bool = False
    feature: object | None = None
    name: str = ""

    def __post_init__(self):
        p = np.asarray(self.points, dtype=float)
        w = np.broadcast_to(np.asarray(self.widths, dtype=float), (len(p),)).copy()
        if p.ndim != 2 or p.shape[1] != 2 or len(p) < 1:
            raise ValueError(f"stroke {self.name!r}: points must be K x 2, got shape {p.shape}")
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(w))):
            raise ValueError(f"stroke {self.name!r}: contains NaN or infinite values")
        if np.any(w < 0):
            raise ValueError(f"stroke {self.name!r}: negative width")
        colour = tuple(float(c) for c in self.colour)
        if len(colour) != 3 or not all(0.0 <= c <= 1.0 for c in colour):
            raise ValueError(f"stroke {self.name!r}: colour must be three values in [0, 1]")
        object.__setattr__(self, "points", p)
        object.__setattr__(self, "widths", w)
        object.__setattr__(self, "colour", colour)
        object.__setattr__(self, "inked", bool(w.max(initial=0.0) > 0))   # has a pen line to draw

    def __len__(self) -> int:
        return len(self.points)

    def moved_to(self, points: np.ndarray) -> "Stroke":
        """The same stroke (widths, colour, feature) through new vertex positions.

        Called for every stroke of every animation frame, so it skips the
        constructor's checks: the positions come from a warp of checked input.
        """
        p = np.asarray(points, dtype=float)
        if p.shape != self.points.shape:
            return replace(self, points=p, widths=np.full(len(p), float(np.median(self.widths))))
        moved = object.__new__(Stroke)
        moved.__dict__.update(self.__dict__)
        moved.__dict__["points"] = p
        return moved

    def length(self) -> float:
        p = np.vstack([self.points, self.points[:1]]) if self.closed else self.points
        return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


@dataclass(frozen=True, eq=False)
class Sketch:
    """An ordered list of strokes drawn on a photo of ``size = (width, height)`` pixels."""

    strokes: tuple[Stroke, ...]
    size: tuple[int, int]
    layout: str | None = "face80"
    metadata: dict = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "strokes", tuple(self.strokes))
        w, h = (int(v) for v in self.size)
        if w < 1 or h < 1:
            raise ValueError(f"sketch size must be positive, got {self.size}")
        object.__setattr__(self, "size", (w, h))

    def __len__(self) -> int:
        return len(self.strokes)

    def __iter__(self):
        return iter(self.strokes)

    @property
    def n_vertices(self) -> int:
        return sum(len(s) for s in self.strokes)

    def with_strokes(self, strokes) -> "Sketch":
        return replace(self, strokes=tuple(strokes))

    def bounds(self) -> tuple[float, float, float, float]:
        """``(x0, y0, x1, y1)`` of all vertices, widened by half the widest pen."""
        if not self.strokes:
            return 0.0, 0.0, float(self.size[0]), float(self.size[1])
        pts = np.vstack([s.points for s in self.strokes])
        pad = 0.5 * max(float(s.widths.max(initial=0.0)) for s in self.strokes)
        lo, hi = pts.min(0) - pad, pts.max(0) + pad
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])
