"""Sketches written as SVG (exact look); reading them back is ``app.sketch.svg_read``.

Written files show each stroke as a filled path (its variable-width outline,
``fill-rule="nonzero"`` so the overlapping pieces join) and carry the centre
line, the widths and the flags as ``data-mien-*`` attributes, so reading a Mien
file back gives the same strokes.  Coordinates are the output's (the view), the
photo-to-output view is kept on the root element.
"""

from __future__ import annotations

import base64

import numpy as np

from app.sketch.outline import outlines
from app.sketch.stroke import Sketch
from app.sketch.view import View

SVG_NS = "http://www.w3.org/2000/svg"


def _hex(colour) -> str:
    return "#" + "".join(f"{int(round(255 * c)):02x}" for c in colour)


def _fmt(values) -> str:
    return " ".join(f"{v:.3f}".rstrip("0").rstrip(".") for v in values)


def _path_data(polygons) -> str:
    parts = []
    for poly in polygons:
        if len(poly) < 3:
            continue
        pts = " ".join(f"{x:.2f},{y:.2f}" for x, y in poly)
        parts.append(f"M{pts}Z")
    return "".join(parts)


def sketch_to_svg(sketch: Sketch, view: View | None = None, background="white",
                  photo_png: bytes | None = None, min_width: float = 0.75) -> str:
    """SVG text of ``sketch`` through ``view`` (default: photo pixels).

    ``background``: ``"white"``, ``"transparent"`` or an RGB colour; ``photo_png`` (a PNG of
    the view's size, e.g. the warped photo) is embedded under the strokes.
    """
    view = view or View.identity(sketch.size)
    w, h = view.size
    strokes = sketch.strokes
    pts = [view.apply(s.points) for s in strokes]
    inked = [s.inked for s in strokes]
    pens = iter(outlines([p for p, i in zip(pts, inked) if i],
                         [np.maximum(s.widths * view.scale, min_width) for s, i in zip(strokes, inked) if i],
                         [s.closed for s, i in zip(strokes, inked) if i]))
    lines = [f'<svg xmlns="{SVG_NS}" width="{w}" height="{h}" viewBox="0 0 {w} {h}" '
             f'data-mien-sketch="1" data-mien-photo-size="{sketch.size[0]} {sketch.size[1]}" '
             f'data-mien-view="{view.scale!r} {view.offset[0]!r} {view.offset[1]!r}" '
             f'data-mien-layout="{sketch.layout or ""}">']
    if isinstance(background, str):
        if background == "white":
            lines.append(f'<rect width="{w}" height="{h}" fill="#ffffff"/>')
        elif background != "transparent":
            raise ValueError(f"unknown background {background!r} (white, transparent, or an RGB colour)")
    else:
        lines.append(f'<rect width="{w}" height="{h}" fill="{_hex(background)}"/>')
    if photo_png is not None:
        data = base64.b64encode(photo_png).decode("ascii")
        lines.append(f'<image width="{w}" height="{h}" href="data:image/png;base64,{data}"/>')
    for stroke, p, has_pen in zip(strokes, pts, inked):
        colour = _hex(stroke.colour)
        attrs = (f'data-mien-points="{_fmt(p.ravel())}" data-mien-widths="{_fmt(stroke.widths * view.scale)}" '
                 f'data-mien-closed="{int(stroke.closed)}" data-mien-filled="{int(stroke.filled)}" '
                 f'data-mien-name="{_escape(stroke.name)}"')
        shapes = []
        if stroke.filled and len(p) >= 3:
            shapes.append(f'<path d="{_path_data([p])}" fill="{colour}"/>')
        if has_pen:
            d = _path_data(next(pens))
            if d:
                shapes.append(f'<path d="{d}" fill="{colour}" fill-rule="nonzero"/>')
        if not shapes:
            continue
        lines.append(f'<g {attrs}>' + "".join(shapes) + "</g>")
    lines.append("</svg>")
    return "\n".join(lines) + "\n"


def _escape(text: str) -> str:
    return (text.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;").replace(">", "&gt;"))
