"""Where a photo's landmarks come from when it is opened.

In order: the automatic landmarker (``app.asm``) on the largest face; landmarks
stored next to the photo (``<stem>.face80.json``, the hand-marked
``<stem>.hand.face80.json``); the model's mean face in the middle of the photo, to
be corrected by hand.  Each step that fails says why, so the status line can tell
the user what happened.  The landmarker's placement also lists every face it
found, so that a click on another one (``face_to_pick``) fits that face instead.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app.sketch.pipeline import LANDMARK_SUFFIX, sidecar_landmarks

MEAN_FACE = "mean face"


@dataclass(frozen=True)
class Placement:
    """Landmarks for a photo, their ``source`` and a sentence for the status line."""

    points: np.ndarray
    source: str
    message: str
    found: bool          # True when the landmarks were found or stored, False for the mean face
    faces: tuple = ()    # every face the landmarker's detector found (``Detection``, photo pixels)


def face_to_pick(faces, landmarks, position):
    """The face (a ``Detection``) under ``position`` (photo pixels) when it is not the one the
    ``landmarks`` shown are on, which the editor then fits instead; None when the click is not on
    another face."""
    from app.asm.detect import face_at

    face = face_at(list(faces), position)
    if face is None or landmarks is None:
        return face
    shown = face_at(list(faces), np.asarray(landmarks, float).mean(0))
    return None if shown is face else face


def side_files(photo_path: str | Path) -> list[Path]:
    auto = sidecar_landmarks(photo_path)
    return [auto, auto.with_name(Path(photo_path).stem + ".hand" + LANDMARK_SUFFIX)]


def _read_side_file(path: Path, image: np.ndarray) -> np.ndarray:
    from app.data.shapes_io import read_shape
    from app.landmarks import convert, layout_for_point_count

    points, layout = read_shape(path)
    layout = layout or layout_for_point_count(len(points)).name
    if layout != "face80":
        points = convert(points, layout, "face80")
    h, w = image.shape[:2]
    lo, hi = points.min(0), points.max(0)
    if lo[0] < -0.5 * w or lo[1] < -0.5 * h or hi[0] > 1.5 * w or hi[1] > 1.5 * h:
        raise ValueError(f"{path.name}: the landmarks lie outside the photo")
    return np.asarray(points, dtype=float)


def place_landmarks(image: np.ndarray, photo_path: str | Path, mean_face, landmarker=None,
                    at=None) -> Placement:
    """The best landmarks available for ``image`` (BGR), never raising for a missing face.

    ``mean_face(width, height) -> (80, 2)`` places the fallback; ``landmarker`` defaults
    to ``app.asm.Landmarker.default()`` when that can be loaded; ``at`` (photo pixels)
    asks for the face there instead of the largest.
    """
    reasons = []
    try:
        if landmarker is None:
            from app.asm import Landmarker

            landmarker = Landmarker.default()
        fit = landmarker.fit(image) if at is None else landmarker.fit(image, at=at)
        points = np.asarray(fit.points, dtype=float)
        if points.shape == (80, 2) and np.all(np.isfinite(points)):
            quality = getattr(fit, "quality", None)
            extra = f" (quality {quality:.2f})" if isinstance(quality, float) else ""
            faces = tuple(landmarker.detect(image))
            if at is not None:
                extra = f" on the face you clicked{extra}"
            elif len(faces) > 1:
                extra += f"; {len(faces)} faces in the photo: click another in Landmarks mode to use it"
            return Placement(points, "landmarker", f"Landmarks found by the landmarker{extra}", True, faces)
        reasons.append("the landmarker returned no usable shape")
    except ImportError as exc:
        reasons.append(f"no landmarker ({exc})")
    except Exception as exc:  # noqa: BLE001 -- NoFaceFound, a missing model: all mean "not found here"
        name = type(exc).__name__
        if name == "NoFaceFound":
            reasons.append("no face found")
        elif "missing" in str(exc):
            reasons.append("no landmarker model installed")
        else:
            reasons.append(f"landmarker failed: {str(exc)[:80]}")
    for path in side_files(photo_path):
        if path.is_file():
            try:
                return Placement(_read_side_file(path, image), path.name,
                                 f"Landmarks read from {path.name} ({reasons[0]})", True)
            except (ValueError, OSError) as exc:
                reasons.append(str(exc))
    h, w = image.shape[:2]
    return Placement(np.asarray(mean_face(w, h), dtype=float), MEAN_FACE,
                     f"{reasons[0][:1].upper()}{reasons[0][1:]}: placed the mean face, drag its points onto "
                     "the face (Landmarks mode)", False)
