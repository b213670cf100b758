"""The headless job: photo -> landmarks -> sketch -> keyframed expression -> exported frames.

Each step is a function taking what it needs, so callers (the CLI, the editor's
session export, tests) can inject landmarks, a sketch, or a timeline of their
own.  Heavy modules are imported inside the functions.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from app.sketch.view import View, head_box

LANDMARK_SUFFIX = ".face80.json"     # a photo's landmarks may sit next to it: hopper.png -> hopper.face80.json


def sample_landmarks() -> tuple[np.ndarray, Path]:
    """The bundled sample's face80 landmarks: the landmarker's ``hopper.face80.json`` when it is
    there, else the hand-marked ``hopper.hand.face80.json``; and the file they came from."""
    from app.data.shapes_io import read_json_shape
    from app.paths import sample_photo

    auto = sidecar_landmarks(sample_photo())
    path = auto if auto.is_file() else auto.with_name("hopper.hand" + LANDMARK_SUFFIX)
    return read_json_shape(path, 80)[0], path


def read_photo(path: str | Path) -> np.ndarray:
    """BGR uint8 pixels of an image file (one-line ``ValueError`` when it cannot be read)."""
    import cv2

    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such photo")
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise ValueError(f"{path}: not an image OpenCV can read")
    return image


def sidecar_landmarks(photo_path: str | Path) -> Path:
    p = Path(photo_path)
    return p.with_name(p.stem + LANDMARK_SUFFIX)


def photo_landmarks(photo_path: str | Path, image: np.ndarray, landmarks_path: str | Path | None = None,
                    landmarker=None) -> tuple[np.ndarray, str]:
    """face80 landmarks of the photo and where they came from.

    In order: an explicit shape file (.json or .pts, any built-in layout, converted to
    face80); the photo's side file ``<stem>.face80.json``; the landmarker (given, or
    ``app.asm.Landmarker.default()``), whose ``NoFaceFound`` is a one-line error.
    """
    from app.data.shapes_io import read_shape
    from app.landmarks import convert, layout_for_point_count

    path = Path(landmarks_path) if landmarks_path else sidecar_landmarks(photo_path)
    if landmarks_path or path.is_file():
        points, layout = read_shape(path)
        if layout is None:
            layout = layout_for_point_count(len(points)).name
        if layout != "face80":
            points = convert(points, layout, "face80")
        _check_inside(points, image, path)
        return points, str(path)
    if landmarker is None:
        try:
            from app.asm import Landmarker
        except ImportError as exc:
            raise ValueError(f"automatic landmarks are not available ({exc}); pass --landmarks FILE") from None
        landmarker = Landmarker.default()
    fit = landmarker.fit(image)
    return np.asarray(fit.points, dtype=float), "landmarker"


def _check_inside(points: np.ndarray, image: np.ndarray, where) -> None:
    h, w = image.shape[:2]
    lo, hi = points.min(0), points.max(0)
    if lo[0] < -0.5 * w or lo[1] < -0.5 * h or hi[0] > 1.5 * w or hi[1] > 1.5 * h:
        raise ValueError(f"{where}: the landmarks lie outside the photo ({w} x {h}); wrong file?")


def animation_view(geometry: np.ndarray, photo_size, size: int) -> View:
    """A square ``size`` x ``size`` view of the head."""
    if int(size) < 16 or int(size) > 8192:
        raise ValueError(f"--size must be between 16 and 8192 pixels, got {size}")
    return View.fit(head_box(geometry, photo_size), (int(size), int(size)))


def load_or_draw_sketch(image: np.ndarray, neutral: np.ndarray, sketch_path: str | Path | None = None,
                        details: bool = True):
    """The sketch to animate: an SVG file's strokes, or one drawn from the photo.

    An SVG drawn over the photo at another size (same aspect) is scaled to the photo's pixels.
    """
    from app.sketch.extract import sketch_from_photo

    if not sketch_path:
        return sketch_from_photo(image, neutral, details=details)
    from app.sketch.svg import read_svg

    sketch = read_svg(sketch_path)
    h, w = image.shape[:2]
    sw, sh = sketch.size
    if (sw, sh) == (w, h):
        return sketch
    if abs(sw / sh - w / h) > 0.02 * (w / h):
        raise ValueError(f"{sketch_path}: the SVG is {sw} x {sh}, which does not fit the {w} x {h} photo")
    factor = np.array([w / sw, h / sh])
    strokes = [s.moved_to(s.points * factor) for s in sketch.strokes]
    import dataclasses

    strokes = [dataclasses.replace(s, widths=s.widths * float(factor.mean())) for s in strokes]
    return dataclasses.replace(sketch.with_strokes(strokes), size=(w, h))


def render_frames(image: np.ndarray, neutral: np.ndarray, geometries, view: View, style: str = "sketch",
                  sketch=None, background="white", frame_format: str = "png"):
    """A generator of frames (images, or SVG texts when ``frame_format == "svg"``) for ``geometries``."""
    from app.sketch.binding import SketchBinding
    from app.sketch.frames import FrameRenderer

    sketch = sketch if sketch is not None else load_or_draw_sketch(image, neutral)
    renderer = FrameRenderer(SketchBinding().fit(sketch, neutral), view, style, photo=image,
                             background=background)
    for g in geometries:
        yield renderer.svg(g) if frame_format == "svg" else renderer.image(g)


def expression_timeline(neutral: np.ndarray, label: str, intensity: float, frames: int, fps: float,
                        model=None):
    """neutral -> the model's ``label`` at ``intensity`` -> neutral (a loop), as a Timeline."""
    from app.sketch.keyframes import there_and_back

    if model is None:
        from app.animation import default_model

        model = default_model()
    target = model.expression(neutral, label, float(intensity))
    return there_and_back(neutral, np.asarray(target, dtype=float), frames, fps)


def check_label(label: str) -> str:
    """The canonical expression label (one-line error for an unknown one, before any work)."""
    from app.data.pairs import EXPRESSIONS, canonical_label

    canon = canonical_label(str(label))
    if canon not in EXPRESSIONS:
        raise ValueError(f"unknown expression {label!r} (known: {', '.join(EXPRESSIONS)})")
    return canon


def animate_photo(photo_path: str | Path, output: str | Path, expression: str, intensity: float = 1.0,
                  frames: int = 24, fps: float = 12.0, size: int = 512, style: str = "sketch",
                  frame_format: str = "png", landmarks_path: str | Path | None = None,
                  sketch_path: str | Path | None = None, details: bool = True, model=None,
                  progress=None) -> dict:
    """The whole headless job: photo -> landmarks -> sketch -> expression loop -> ``output``.

    ``output`` is a ``.gif``, an ``.mp4`` or a folder (PNG or SVG frames). Everything that
    can be checked cheaply (the label, the numbers, the output's folder) is checked before
    any work; errors are one-line ``ValueError``/``OSError``. ``model`` defaults to
    ``app.animation.default_model()``. Returns what was written (``kind``, ``frames``, ``path``,
    ``codec`` for MP4, ``landmarks``: where the landmarks came from).
    """
    from app.sketch.export import check_output_folder, export, output_kind
    from app.sketch.frames import STYLES

    label = check_label(expression)
    if not (0.0 <= float(intensity) <= 2.0):
        raise ValueError(f"--intensity must be between 0 and 2, got {intensity}")
    if not 1 <= int(frames) <= 10000:
        raise ValueError(f"--frames must be between 1 and 10000, got {frames}")
    if not (0.0 < float(fps) <= 120.0):
        raise ValueError(f"--fps must be in (0, 120], got {fps}")
    if style not in STYLES:
        raise ValueError(f"unknown style {style!r} (known: {', '.join(STYLES)})")
    kind = output_kind(output, frame_format)
    check_output_folder(output)

    image = read_photo(photo_path)
    neutral, source = photo_landmarks(photo_path, image, landmarks_path)
    view = animation_view(neutral, (image.shape[1], image.shape[0]), size)
    if model is None:
        try:
            from app.animation import default_model
        except ImportError as exc:
            raise ValueError(f"the expression model is not available ({exc})") from None
        model = default_model()
    timeline = expression_timeline(neutral, label, intensity, frames, fps, model)
    geometries = timeline.sample(frames, fps)
    drawing = load_or_draw_sketch(image, neutral, sketch_path, details=details)
    rendered = render_frames(image, neutral, geometries, view, style, sketch=drawing,
                             frame_format="svg" if kind == "svg" else "png")
    result = export(rendered, output, fps, kind=kind, progress=progress)
    result["landmarks"] = source
    result["label"] = label
    return result
