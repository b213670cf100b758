"""``mien landmark``: the landmarker's points of a photo written to a shape file (and an overlay).

One photo or, through ``app.jobs.batch``, each photo of a folder; the photo is read by the
one decoder (``app.images``), so an EXIF-rotated phone photo is fitted upright.
"""

from __future__ import annotations

from pathlib import Path

from app.jobs.batch import PhotoJob
from app.jobs.landmarks import LOW_QUALITY, named

SHAPE_SUFFIXES = (".json", ".pts")


def shape_target(path, k: int | None = None) -> Path:
    """The shape file for face ``k`` (None: the only face) of an output name."""
    path = Path(path)
    if path.suffix.lower() not in SHAPE_SUFFIXES:
        raise ValueError(f"output {path} must end in .json or .pts")
    return path if k is None else path.with_name(f"{path.stem}_{k}{path.suffix}")


def _landmarker(model):
    from app.asm import Landmarker

    return Landmarker.load(model) if model else Landmarker.default()


def write_landmarks(photo, target=None, model=None, show=None, all_faces: bool = False) -> list[str]:
    """Fit the photo's largest face (or every face), write the points and the overlay.

    Returns a line per face and per file written.  ``NoFaceFound`` and unreadable files
    are one-line errors.
    """
    import cv2

    from app.atomic import atomic_path
    from app.data.shapes_io import write_json_shape, write_pts
    from app.images import read_photo
    from app.landmarks.draw import draw_shape
    from app.outputs import check_outputs

    if target is not None:
        shape_target(target)
    if show and Path(show).suffix.lower() not in (".png", ".jpg", ".jpeg"):
        raise ValueError(f"--show {show} must end in .png or .jpg")
    inputs = (photo, model)
    first = shape_target(target, 1 if all_faces else None) if target is not None else None
    check_outputs({"-o": first, "--show": show}, inputs)
    image = read_photo(photo)
    lm = _landmarker(model)
    try:
        fits = lm.fit(image, all_faces=True) if all_faces else [lm.fit(image)]
    except ValueError as exc:                      # NoFaceFound, a photo too small: say which photo
        raise type(exc)(named(photo, exc)) from None
    lines = []
    for k, fit in enumerate(fits, start=1):
        x, y, w, h = fit.box
        notes = ""
        if getattr(fit, "turned", 0):
            notes += f"; the photo lies turned: {fit.turned} degrees clockwise bring the face upright"
        if fit.quality < LOW_QUALITY:           # app.jobs.landmarks.describe_quality says why
            notes += "; the fit looks unreliable: check the points (--show)"
        lines.append(f"face {k}: quality {fit.quality:.2f} of 1, detector score {fit.score:.2f}, "
                     f"box x={x:.0f} y={y:.0f} w={w:.0f} h={h:.0f}{notes}")
        if target is not None:
            out = shape_target(target, k if all_faces else None)
            check_outputs({"-o": out, "--show": show}, inputs)       # out_2.json ... too
            if out.suffix.lower() == ".pts":
                write_pts(out, fit.points)
            else:
                write_json_shape(out, fit.points, "face80", source="mien landmark", quality=round(fit.quality, 3))
            lines.append(f"wrote {out}")
    if show:
        canvas = image.copy()
        thick = max(1, round(max(canvas.shape[:2]) / 500))
        for fit in fits:
            canvas = draw_shape(canvas, fit.points, radius=1.2 * thick, thickness=thick)
            x, y, w, h = (int(round(v)) for v in fit.box)
            cv2.rectangle(canvas, (x, y), (x + w, y + h), (255, 255, 255), thick)
        with atomic_path(show) as tmp:
            if not cv2.imwrite(str(tmp), canvas):
                raise OSError(f"could not write {show}")
        lines.append(f"wrote {show}")
    return lines


def batch_target(base: str) -> str:
    """A batch's output name for a photo (``base``: its stem, or its whole name when stems clash,
    ``app.jobs.output_names``): ``base.face80.json``, the side file ``mien animate`` reads."""
    from app.jobs.landmarks import SIDE_SUFFIX

    return base + SIDE_SUFFIX


def landmark_into(photo, target, model=None) -> str:
    """A batch's job: the largest face's points into ``target``; the line for the log."""
    lines = write_landmarks(photo, target, model)
    return lines[0].split(",")[0].replace("face 1: ", "") + f" -> {Path(target).name}"


def load_landmarker(model=None) -> None:
    """What every photo of a batch needs, loaded once per worker (``Landmarker`` caches it)."""
    _landmarker(model)


LANDMARK_JOB = PhotoJob(landmark_into, load=load_landmarker, files=("model",))
