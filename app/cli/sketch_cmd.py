"""Handlers of ``mien sketch`` and ``mien animate``."""

from __future__ import annotations

import os
import sys
from pathlib import Path


def _check_output_folder(output: str) -> None:
    """Fail before any work when the output's folder is missing or read-only."""
    target = Path(str(output).rstrip("/\\") or ".")
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise OSError(f"cannot write {output}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise OSError(f"cannot write {output}: folder {folder} is not writable")


def sketch(args) -> int:
    from app.atomic import atomic_path
    from app.sketch.extract import sketch_from_photo
    from app.sketch.pipeline import photo_landmarks, read_photo
    from app.sketch.render import render
    from app.sketch.svg import sketch_to_svg
    from app.sketch.view import View

    suffix = Path(args.output).suffix.lower()
    if suffix not in (".svg", ".png"):
        raise ValueError(f"cannot write {args.output}: the sketch is written as .svg or .png")
    if args.size is not None and not 16 <= args.size <= 8192:
        raise ValueError(f"--size must be between 16 and 8192 pixels, got {args.size}")
    _check_output_folder(args.output)
    image = read_photo(args.photo)
    neutral, source = photo_landmarks(args.photo, image, args.landmarks)
    drawing = sketch_from_photo(image, neutral, details=args.details)
    w, h = drawing.size
    if args.size:
        scale = args.size / max(w, h)
        view = View.fit((0, 0, w, h), (max(1, round(w * scale)), max(1, round(h * scale))))
    else:
        view = View.identity((w, h))
    if suffix == ".svg":
        from app.atomic import write_text

        write_text(args.output, sketch_to_svg(drawing, view, args.background))
    else:
        import cv2

        with atomic_path(args.output) as tmp:
            if not cv2.imwrite(str(tmp), render(drawing, view, args.background)):
                raise OSError(f"could not encode {args.output} as PNG")
    print(f"wrote {args.output} ({len(drawing)} strokes, {view.size[0]}x{view.size[1]}; landmarks: {source})")
    return 0


def animate(args) -> int:
    from app.sketch.export import export, output_kind
    from app.sketch.frames import STYLES
    from app.sketch.pipeline import (animation_view, check_label, expression_timeline,
                                     load_or_draw_sketch, photo_landmarks, read_photo, render_frames)
    from app.sketch.progress import ProgressBar

    # Everything that can be checked cheaply is checked before any work.
    label = check_label(args.expression)
    if not (0.0 <= args.intensity <= 2.0):
        raise ValueError(f"--intensity must be between 0 and 2, got {args.intensity}")
    if args.frames < 1 or args.frames > 10000:
        raise ValueError(f"--frames must be between 1 and 10000, got {args.frames}")
    if not (0.0 < args.fps <= 120.0):
        raise ValueError(f"--fps must be in (0, 120], got {args.fps}")
    if args.style not in STYLES:
        raise ValueError(f"unknown style {args.style!r}")
    kind = output_kind(args.output, args.frame_format)
    _check_output_folder(args.output)

    image = read_photo(args.photo)
    neutral, source = photo_landmarks(args.photo, image, args.landmarks)
    view = animation_view(neutral, (image.shape[1], image.shape[0]), args.size)
    try:
        from app.animation import default_model
    except ImportError as exc:
        raise ValueError(f"the expression model is not available ({exc})") from None
    timeline = expression_timeline(neutral, label, args.intensity, args.frames, args.fps, default_model())
    geometries = timeline.sample(args.frames, args.fps)
    drawing = load_or_draw_sketch(image, neutral, args.sketch_svg, details=args.details)
    frames = render_frames(image, neutral, geometries, view, args.style, sketch=drawing,
                           frame_format="svg" if kind == "svg" else "png")
    bar = ProgressBar(len(geometries), f"{label} {args.style}", stream=sys.stderr)
    try:
        result = export(frames, args.output, args.fps, kind=kind, progress=bar)
    finally:
        bar.close()
    extra = f", {result['codec']}" if "codec" in result else ""
    print(f"wrote {args.output} ({result['frames']} frames, {args.size}x{args.size}, {args.fps:g} fps{extra}; "
          f"landmarks: {source})")
    return 0
