"""Reading and writing single shapes: iBUG ``.pts`` and Mien's JSON shape format.

JSON shape::

    {"format": "mien-shape", "version": 1, "layout": "face80",
     "points": [[x0, y0], [x1, y1], ...]}

Coordinates are 0-based image pixels, x to the right, y down.  Every reader
raises ``ValueError`` naming the file and the problem (wrong point count,
text where numbers belong, NaN, empty file).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from app.atomic import write_text
from app.json_text import parse_json
from app.landmarks.registry import get_layout, layout_names
from app.limits import MAX_JSON_INT_DIGITS

JSON_FORMAT = "mien-shape"
JSON_VERSION = 1


def validate_shape(points: np.ndarray, where: str, n_points: int | None = None) -> np.ndarray:
    """Check a shape array: (N, 2), finite, and N as expected when given."""
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) == 0:
        raise ValueError(f"{where}: expected N x 2 coordinates, got array of shape {p.shape}")
    if n_points is not None and len(p) != n_points:
        raise ValueError(f"{where}: expected {n_points} points, found {len(p)}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"{where}: contains NaN or infinite coordinates")
    return p


MAX_SHAPE_BYTES = 10_000_000        # a shape file is a few kB; anything larger is not one


def _read_text(path: Path) -> str:
    from app.images import require_regular_file

    require_regular_file(path, "a shape file")
    if path.stat().st_size > MAX_SHAPE_BYTES:
        raise ValueError(f"{path}: too large to be a shape file")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ValueError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if not data.strip():
        raise ValueError(f"{path}: file is empty")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a text file") from None


def read_pts(path: str | Path, n_points: int | None = None) -> np.ndarray:
    """Read an iBUG ``.pts`` file (``version: 1``, ``n_points: N``, ``{`` x y lines ``}``)."""
    path = Path(path)
    text = _read_text(path)
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    declared = None
    body: list[str] = []
    in_body = False
    for ln in lines:
        low = ln.lower()
        if low.startswith("version"):
            continue
        if low.startswith("n_points"):
            declared = ln.split(":", 1)[1].strip() if ":" in ln else ""
            if not declared.isdigit() or len(declared) > MAX_JSON_INT_DIGITS:
                raise ValueError(f"{path}: malformed 'n_points' line (not a whole number of at most "
                                 f"{MAX_JSON_INT_DIGITS} digits): {ln[:40]!r}")
            declared = int(declared)
            continue
        if ln == "{":
            in_body = True
            continue
        if ln == "}":
            in_body = False
            continue
        if in_body:
            body.append(ln)
        else:
            raise ValueError(f"{path}: unexpected line outside the point block: {ln!r}")
    if declared is None:
        raise ValueError(f"{path}: not a .pts file (no 'n_points' header)")
    rows = []
    for ln in body:
        parts = ln.replace(",", " ").split()
        if len(parts) != 2:
            raise ValueError(f"{path}: expected 'x y' per line, found {ln!r}")
        try:
            rows.append((float(parts[0]), float(parts[1])))
        except ValueError:
            raise ValueError(f"{path}: not a number in line {ln!r}") from None
    if len(rows) != declared:
        raise ValueError(f"{path}: header says {declared} points, file has {len(rows)}")
    return validate_shape(np.array(rows, dtype=float).reshape(-1, 2), str(path), n_points)


def format_pts(points: np.ndarray) -> str:
    p = validate_shape(points, "shape")
    body = "\n".join(f"{x:.3f} {y:.3f}" for x, y in p)
    return f"version: 1\nn_points: {len(p)}\n{{\n{body}\n}}\n"


def write_pts(path: str | Path, points: np.ndarray) -> None:
    write_text(path, format_pts(points))


def read_json_shape(path: str | Path, n_points: int | None = None) -> tuple[np.ndarray, str | None]:
    """Read a Mien JSON shape; returns ``(points, layout name or None)``."""
    path = Path(path)
    text = _read_text(path)
    doc = parse_json(text, path, "a shape file")
    if isinstance(doc, list):
        doc = {"points": doc}
    if not isinstance(doc, dict) or "points" not in doc:
        raise ValueError(f"{path}: a shape file needs a 'points' list")
    if doc.get("format", JSON_FORMAT) != JSON_FORMAT:
        raise ValueError(f"{path}: format {doc.get('format')!r} is not {JSON_FORMAT!r}")
    version = doc.get("version", JSON_VERSION)
    if not isinstance(version, int) or isinstance(version, bool):
        raise ValueError(f"{path}: the shape's 'version' must be a whole number")
    if version > JSON_VERSION:
        raise ValueError(f"{path}: shape format version {version!r} is newer than this Mien reads")
    if version < 1:
        raise ValueError(f"{path}: shape format version {version!r} is none Mien wrote (they start at 1)")
    if not _numbers_only(doc["points"]):
        # NumPy would read "12.5" and true as numbers: a file that holds them is not one Mien wrote
        raise ValueError(f"{path}: 'points' must be a list of [x, y] numbers (no text, no true/false)")
    try:
        points = np.array(doc["points"], dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{path}: 'points' must be a list of [x, y] numbers of sensible size") from None
    layout = str(doc["layout"]) if doc.get("layout") else None
    if n_points is None and layout in layout_names():
        n_points = get_layout(layout).n_points          # the file's own word on its count of points
    return validate_shape(points, str(path), n_points), layout


def _numbers_only(value) -> bool:
    """Whether a JSON value is numbers in lists only (any nesting: the shape is checked after)."""
    if isinstance(value, list):
        return all(_numbers_only(v) for v in value)
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def format_json_shape(points: np.ndarray, layout: str | None = None, **extra) -> str:
    p = validate_shape(points, "shape")
    doc = {"format": JSON_FORMAT, "version": JSON_VERSION}
    if layout:
        doc["layout"] = layout
    doc.update(extra)
    doc["points"] = [[round(float(x), 3), round(float(y), 3)] for x, y in p]
    return json.dumps(doc, indent=1) + "\n"


def write_json_shape(path: str | Path, points: np.ndarray, layout: str | None = None, **extra) -> None:
    write_text(path, format_json_shape(points, layout, **extra))


def read_shape(path: str | Path, n_points: int | None = None) -> tuple[np.ndarray, str | None]:
    """Read ``.pts`` or ``.json`` by extension; returns ``(points, layout name or None)``."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".pts":
        return read_pts(path, n_points), None
    if suffix == ".json":
        return read_json_shape(path, n_points)
    raise ValueError(f"{path}: unknown shape file type {suffix!r} (use .pts or .json)")


def write_shape(path: str | Path, points: np.ndarray, layout: str | None = None) -> None:
    suffix = Path(path).suffix.lower()
    if suffix == ".pts":
        write_pts(path, points)
    elif suffix == ".json":
        write_json_shape(path, points, layout)
    else:
        raise ValueError(f"{path}: unknown shape file type {suffix!r} (use .pts or .json)")
