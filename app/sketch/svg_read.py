"""Reading sketches from SVG: Mien's own files (the same strokes back) and plain SVG paths.

A Mien file carries each stroke's centre line, widths and flags as ``data-mien-*``
attributes.  Any other SVG loads too: every ``path`` (M, L, H, V, C, S, Q, T, A, Z,
absolute or relative; curves flattened), ``polyline``, ``polygon`` and ``line`` becomes
a stroke of its ``stroke-width`` and ``stroke`` colour (or, when it has a fill and no
stroke, a filled stroke), with ``transform`` attributes applied.

A file is bounded before it is parsed: its size (``MAX_SVG_BYTES``), then, while parsing, its
elements (``MAX_SVG_ELEMENTS``) and the points of its paths, curves flattened
(``MAX_SVG_POINTS``); every coordinate must come out finite.  A file over a limit is refused in
one line, not read for a minute into a gigabyte.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from app.geometry import bezier
from app.limits import MAX_PHOTO_SIDE, MAX_SVG_POINTS
from app.sketch.stroke import INK, Sketch, Stroke
from app.sketch.svg_limits import PointBudget, TooLarge, parse_bounded, read_bounded
from app.sketch.view import View

CURVE_SAMPLES = 8        # flattening of one Bezier or arc segment
_NUM = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_NAMED = {"black": (0, 0, 0), "white": (1, 1, 1), "gray": (0.5, 0.5, 0.5), "grey": (0.5, 0.5, 0.5),
          "red": (1, 0, 0), "green": (0, 0.5, 0), "blue": (0, 0, 1)}


def _parse_colour(text: str | None):
    """RGB in [0, 1] of an SVG paint, ``None`` for ``none``/absent/url()."""
    if text is None:
        return None
    t = text.strip().lower()
    if t in ("", "none", "transparent") or t.startswith("url("):
        return None
    if t.startswith("#"):
        digits = t[1:]
        if len(digits) == 3:
            digits = "".join(c * 2 for c in digits)
        if len(digits) == 6 and all(c in "0123456789abcdef" for c in digits):
            return tuple(int(digits[i:i + 2], 16) / 255 for i in (0, 2, 4))
        return None
    m = re.match(r"rgb\(([^)]*)\)", t)
    if m:
        vals = []
        for part in m.group(1).split(","):
            part = part.strip()
            number = _NUM.fullmatch(part[:-1] if part.endswith("%") else part)
            if number is None:
                return None                                  # as a browser: a paint it cannot read is none
            v = float(number.group()) * (2.55 if part.endswith("%") else 1.0)
            vals.append(min(max(v / 255.0, 0.0), 1.0) if math.isfinite(v) else 1.0)
        return tuple(vals[:3]) if len(vals) >= 3 else None
    return _NAMED.get(t)


def _style(elem, inherited: dict) -> dict:
    out = dict(inherited)
    for key in ("stroke", "fill", "stroke-width", "opacity"):
        if elem.get(key) is not None:
            out[key] = elem.get(key)
    for item in (elem.get("style") or "").split(";"):
        if ":" in item:
            key, value = item.split(":", 1)
            out[key.strip()] = value.strip()
    return out


def _transform(text: str | None) -> np.ndarray:
    """3x3 matrix of an SVG ``transform`` list (matrix, translate, scale, rotate, skewX, skewY)."""
    m = np.eye(3)
    if not text:
        return m
    for name, args in re.findall(r"(\w+)\s*\(([^)]*)\)", text):
        v = [float(x) for x in _NUM.findall(args)]
        if name == "matrix" and len(v) == 6:
            t = np.array([[v[0], v[2], v[4]], [v[1], v[3], v[5]], [0, 0, 1]])
        elif name == "translate" and v:
            t = np.array([[1, 0, v[0]], [0, 1, v[1] if len(v) > 1 else 0.0], [0, 0, 1]])
        elif name == "scale" and v:
            t = np.diag([v[0], v[1] if len(v) > 1 else v[0], 1.0])
        elif name == "rotate" and v:
            a = math.radians(v[0])
            r = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
            if len(v) == 3:
                c = np.array([[1, 0, v[1]], [0, 1, v[2]], [0, 0, 1]])
                r = c @ r @ np.linalg.inv(c)
            t = r
        elif name == "skewX" and v:
            t = np.array([[1, math.tan(math.radians(v[0])), 0], [0, 1, 0], [0, 0, 1]])
        elif name == "skewY" and v:
            t = np.array([[1, 0, 0], [math.tan(math.radians(v[0])), 1, 0], [0, 0, 1]])
        else:
            raise ValueError(f"unsupported SVG transform {name}({args})")
        m = m @ t
    return m


def _bezier(points: np.ndarray, n: int = CURVE_SAMPLES) -> np.ndarray:
    """Samples (excluding the start) of a quadratic or cubic Bezier with control ``points``."""
    return bezier(points, n, with_start=False)


def _arc(p0, rx, ry, phi, large, sweep, p1, n: int = CURVE_SAMPLES) -> np.ndarray:
    """Samples (excluding the start) of an SVG elliptical arc (endpoint parametrisation, F.6.5)."""
    if rx == 0 or ry == 0 or np.allclose(p0, p1):
        return np.array([p1])
    c, s = math.cos(phi), math.sin(phi)
    dx, dy = (p0 - p1) / 2
    x1, y1 = c * dx + s * dy, -s * dx + c * dy
    rx, ry = abs(rx), abs(ry)
    lam = x1 ** 2 / rx ** 2 + y1 ** 2 / ry ** 2
    if lam > 1:
        rx, ry = rx * math.sqrt(lam), ry * math.sqrt(lam)
    num = rx ** 2 * ry ** 2 - rx ** 2 * y1 ** 2 - ry ** 2 * x1 ** 2
    coef = math.sqrt(max(num, 0.0) / (rx ** 2 * y1 ** 2 + ry ** 2 * x1 ** 2))
    if large == sweep:
        coef = -coef
    cx1, cy1 = coef * rx * y1 / ry, -coef * ry * x1 / rx
    centre = np.array([c * cx1 - s * cy1, s * cx1 + c * cy1]) + (p0 + p1) / 2
    ang = lambda ux, uy: math.atan2(uy, ux)  # noqa: E731
    t0 = ang((x1 - cx1) / rx, (y1 - cy1) / ry)
    dt = ang((-x1 - cx1) / rx, (-y1 - cy1) / ry) - t0
    if sweep and dt < 0:
        dt += 2 * math.pi
    elif not sweep and dt > 0:
        dt -= 2 * math.pi
    t = t0 + dt * np.linspace(0.0, 1.0, n + 1)[1:]
    e = np.column_stack([rx * np.cos(t), ry * np.sin(t)])
    return e @ np.array([[c, s], [-s, c]]) + centre


def parse_path(d: str, max_points: int = MAX_SVG_POINTS) -> list[tuple[np.ndarray, bool]]:
    """Subpaths of SVG path data as ``(points (K, 2), closed)``, curves flattened; a ``ValueError``
    once they pass ``max_points`` points."""
    tokens = re.findall(r"[MmLlHhVvCcSsQqTtAaZz]|" + _NUM.pattern, d or "")
    subpaths, current, closed = [], [], False
    pos = np.zeros(2)
    start = np.zeros(2)
    last_ctrl, last_cmd = None, ""
    i, cmd = 0, None

    def number():
        nonlocal i
        if i >= len(tokens) or tokens[i].isalpha():
            raise ValueError(f"SVG path data ends early or is malformed near token {i}: {d[:60]!r}")
        i += 1
        return float(tokens[i - 1])

    count = 0

    def flush():
        nonlocal current, closed, count
        if len(current) >= 1:
            subpaths.append((np.array(current, dtype=float), closed))
        count += len(current)
        current, closed = [], False

    while i < len(tokens):
        if tokens[i].isalpha():
            cmd = tokens[i]
            i += 1
        elif cmd is None:
            raise ValueError(f"SVG path data must start with a command: {d[:60]!r}")
        rel = cmd.islower()
        c = cmd.upper()
        base = pos if rel else np.zeros(2)
        if c == "Z":
            closed = True
            pos = start.copy()
            flush()
            last_cmd = "Z"
            continue
        if c == "M":
            flush()
            pos = base + [number(), number()]
            start = pos.copy()
            current = [pos.copy()]
            cmd = "l" if rel else "L"                        # further pairs are line-tos
        elif c == "L":
            pos = base + [number(), number()]
            current.append(pos.copy())
        elif c == "H":
            pos = np.array([(pos[0] if rel else 0.0) + number(), pos[1]])
            current.append(pos.copy())
        elif c == "V":
            pos = np.array([pos[0], (pos[1] if rel else 0.0) + number()])
            current.append(pos.copy())
        elif c in "CS":
            if c == "C":
                c1 = base + [number(), number()]
            else:
                c1 = 2 * pos - last_ctrl if last_cmd in "CS" and last_ctrl is not None else pos.copy()
            c2 = base + [number(), number()]
            end = base + [number(), number()]
            current.extend(_bezier(np.array([pos, c1, c2, end])))
            last_ctrl, pos = c2, end
        elif c in "QT":
            if c == "Q":
                c1 = base + [number(), number()]
            else:
                c1 = 2 * pos - last_ctrl if last_cmd in "QT" and last_ctrl is not None else pos.copy()
            end = base + [number(), number()]
            current.extend(_bezier(np.array([pos, c1, end])))
            last_ctrl, pos = c1, end
        elif c == "A":
            rx, ry, phi = number(), number(), math.radians(number())
            large, sweep = bool(number()), bool(number())
            end = base + [number(), number()]
            current.extend(_arc(pos, rx, ry, phi, large, sweep, end))
            pos = end
        if not current:
            current = [pos.copy()]
        last_cmd = c
        if count + len(current) > max_points:
            raise TooLarge(f"more than {MAX_SVG_POINTS} points (curves flattened); Mien reads sketches "
                           "of at most that many")
    flush()
    return subpaths


def _points_attr(text: str) -> np.ndarray:
    v = [float(x) for x in _NUM.findall(text or "")]
    if len(v) < 2 or len(v) % 2:
        raise ValueError("SVG points attribute needs an even number of coordinates")
    return np.array(v).reshape(-1, 2)


def _length(text, default: float) -> float:
    if text is None:
        return default
    m = _NUM.match(str(text).strip())
    return float(m.group(0)) if m else default


def _apply(m: np.ndarray, pts: np.ndarray) -> np.ndarray:
    return pts @ m[:2, :2].T + m[:2, 2]


def read_svg(path: str | Path) -> Sketch:
    """Load a sketch from an SVG file (see the module docstring)."""
    path = Path(path)
    data = read_bounded(path)
    try:
        root = parse_bounded(data)
    except ET.ParseError as exc:
        raise ValueError(f"{path}: not a valid SVG/XML file ({exc})") from None
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None
    if root.tag.split("}")[-1] != "svg":
        raise ValueError(f"{path}: the root element is not <svg>")
    try:
        return _read_root(root)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None


def svg_to_sketch(text: str) -> Sketch:
    """Load a sketch from SVG text."""
    try:
        root = parse_bounded(text)
    except ET.ParseError as exc:
        raise ValueError(f"not a valid SVG/XML document ({exc})") from None
    return _read_root(root)


def _side(value: float, what: str) -> float:
    if not (math.isfinite(value) and abs(value) <= MAX_PHOTO_SIDE):
        raise ValueError(f"its {what} {value:g} is not a picture's size (at most {MAX_PHOTO_SIDE} pixels)")
    return value


def _read_root(root) -> Sketch:
    with np.errstate(over="ignore", invalid="ignore"):      # a number out of range is refused below
        return _read_numbers(root)


def _read_numbers(root) -> Sketch:
    view_box = [_side(float(v), "viewBox") for v in _NUM.findall(root.get("viewBox") or "")]
    width = _side(_length(root.get("width"), view_box[2] if len(view_box) == 4 else 0.0), "width")
    height = _side(_length(root.get("height"), view_box[3] if len(view_box) == 4 else 0.0), "height")
    base = np.eye(3)
    if len(view_box) == 4 and view_box[2] > 0 and view_box[3] > 0:
        if width <= 0 or height <= 0:
            width, height = view_box[2], view_box[3]
        base = np.array([[width / view_box[2], 0, -view_box[0] * width / view_box[2]],
                         [0, height / view_box[3], -view_box[1] * height / view_box[3]], [0, 0, 1]])
    strokes: list[Stroke] = []
    _walk(root, base, {}, strokes, PointBudget())
    mien_view = [_side(float(v), "data-mien-view") for v in _NUM.findall(root.get("data-mien-view") or "")]
    photo_size = [int(_side(float(v), "data-mien-photo-size")) for v in
                  _NUM.findall(root.get("data-mien-photo-size") or "")]
    layout = root.get("data-mien-layout") or None
    if len(mien_view) == 3 and len(photo_size) == 2 and mien_view[0] > 0:
        view = View(mien_view[0], (mien_view[1], mien_view[2]), (int(round(width)), int(round(height))))
        strokes = [Stroke(view.invert(s.points), s.widths / view.scale, s.colour, s.closed, s.filled, name=s.name)
                   for s in strokes]
        size = tuple(photo_size)
    else:
        pts = [s.points for s in strokes]
        if width <= 0 or height <= 0:
            if not pts:
                raise ValueError("SVG has no size and no strokes")
            hi = np.vstack(pts).max(0)
            width, height = max(1.0, hi[0]), max(1.0, hi[1])
        size = (int(math.ceil(width)), int(math.ceil(height)))
    if not strokes:
        raise ValueError("no strokes found (no path, polyline, polygon or line elements)")
    return Sketch(strokes, size, layout=layout)


def _walk(elem, matrix: np.ndarray, style: dict, out: list, budget: PointBudget) -> None:
    tag = elem.tag.split("}")[-1]
    if tag in ("defs", "clipPath", "mask", "symbol", "metadata", "title", "desc", "style", "image", "text"):
        return
    m = matrix @ _transform(elem.get("transform"))
    st = _style(elem, style)
    if elem.get("data-mien-points") is not None:
        out.append(_mien_stroke(elem, m))
        budget.take(len(out[-1].points))
        return
    shapes: list[tuple[np.ndarray, bool]] = []
    if tag == "path":
        shapes = parse_path(elem.get("d", ""), budget.left)
    elif tag in ("polyline", "polygon"):
        shapes = [(_points_attr(elem.get("points", "")), tag == "polygon")]
    elif tag == "line":
        shapes = [(np.array([[_length(elem.get("x1"), 0), _length(elem.get("y1"), 0)],
                             [_length(elem.get("x2"), 0), _length(elem.get("y2"), 0)]]), False)]
    scale = math.sqrt(abs(np.linalg.det(m[:2, :2])))
    stroke_colour = _parse_colour(st.get("stroke"))
    fill_colour = _parse_colour(st.get("fill", "black" if tag in ("path", "polygon") else "none"))
    width = _length(st.get("stroke-width"), 1.0) * scale
    budget.take(sum(len(pts) for pts, _ in shapes))
    for pts, closed in shapes:
        pts = _apply(m, pts)
        if not (np.isfinite(pts).all() and np.isfinite(width)):
            raise ValueError(f"a <{tag}> has coordinates or a width out of range once transformed")
        if closed and len(pts) > 2 and np.allclose(pts[0], pts[-1]):
            pts = pts[:-1]
        if stroke_colour is not None:
            out.append(Stroke(pts, width, stroke_colour, closed=closed, name=tag))
        elif fill_colour is not None and len(pts) >= 3:
            out.append(Stroke(pts, 0.0, fill_colour, closed=True, filled=True, name=tag))
    for child in elem:
        _walk(child, m, st, out, budget)


def _mien_stroke(elem, m: np.ndarray) -> Stroke:
    """A stroke written by ``sketch_to_svg``: centre line and widths from the data attributes."""
    pts = _apply(m, _points_attr(elem.get("data-mien-points")))
    if not np.isfinite(pts).all():
        raise ValueError(f"stroke {elem.get('data-mien-name')!r}: coordinates out of range once transformed")
    widths = np.array([float(x) for x in _NUM.findall(elem.get("data-mien-widths") or "")])
    if not np.isfinite(widths).all():
        raise ValueError(f"stroke {elem.get('data-mien-name')!r}: widths out of range")
    if len(widths) != len(pts):
        raise ValueError(f"stroke {elem.get('data-mien-name')!r}: {len(pts)} points but {len(widths)} widths")
    scale = math.sqrt(abs(np.linalg.det(m[:2, :2])))
    fill = next((c.get("fill") for c in elem if c.get("fill")), None)
    colour = _parse_colour(fill) or INK
    return Stroke(pts, widths * scale, colour, closed=elem.get("data-mien-closed") == "1",
                  filled=elem.get("data-mien-filled") == "1", name=elem.get("data-mien-name") or "")
