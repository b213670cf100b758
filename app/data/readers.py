"""Readers of real landmark sets: AR 22-point pairs, MUCT CSV, 300-W photo folders, CK+.

Each returns Mien's own types (a ``PairsArchive`` or arrays of shapes) and
raises ``ValueError`` with the offending file named when the data are malformed.
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

import numpy as np

from app.data.pairs import PairsArchive, canonical_label
from app.data.shapes_io import read_pts, read_shape

IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp")
AR_EXPRESSIONS = {"02": "happy", "03": "anger"}           # AR: -01 neutral, -02 smile, -03 anger
AR_REPEAT = "05"          # AR: -05 the neutral face again in the same session (lit from the left)
CKPLUS_EMOTIONS = {1: "anger", 2: "contempt", 3: "disgust", 4: "fear", 5: "happy", 6: "sadness",
                   7: "surprise"}


def _require_dir(path: Path, what: str) -> Path:
    if not path.is_dir():
        raise ValueError(f"{path}: not a folder ({what} expected)")
    return path


def read_ar22(folder: str | Path) -> PairsArchive:
    """Neutral/smile and neutral/anger pairs of the FGnet AR markup (``points_22/<person>/``)."""
    folder = _require_dir(Path(folder), "the AR 22-point markup")
    root = folder / "points_22" if (folder / "points_22").is_dir() else folder
    neutral, expression, subject, label = [], [], [], []
    for person_dir in sorted(p for p in root.iterdir() if p.is_dir()):
        person = person_dir.name
        neutral_file = person_dir / f"{person}-01.pts"
        if not neutral_file.is_file():
            continue
        base = read_pts(neutral_file, 22)
        for code, name in AR_EXPRESSIONS.items():
            f = person_dir / f"{person}-{code}.pts"
            if f.is_file():
                neutral.append(base)
                expression.append(read_pts(f, 22))
                subject.append(person)
                label.append(name)
    if not neutral:
        raise ValueError(f"{folder}: no AR pairs found (expected points_22/<person>/<person>-01.pts)")
    return PairsArchive(np.array(neutral), np.array(expression), np.array(subject), np.array(label), "ar22")


def read_ar22_repeats(folder: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The AR people marked neutral twice (``-01`` and ``-05``): first (K, 22, 2), second, subject.

    No expression between the two photos, so their difference is the floor under every
    pair: marking noise, head motion and how a neutral face varies.  Empty arrays when
    the folder has no ``-05`` files.
    """
    folder = _require_dir(Path(folder), "the AR 22-point markup")
    root = folder / "points_22" if (folder / "points_22").is_dir() else folder
    first, second, subject = [], [], []
    for person_dir in sorted(p for p in root.iterdir() if p.is_dir()):
        person = person_dir.name
        a, b = person_dir / f"{person}-01.pts", person_dir / f"{person}-{AR_REPEAT}.pts"
        if a.is_file() and b.is_file():
            first.append(read_pts(a, 22))
            second.append(read_pts(b, 22))
            subject.append(person)
    empty = np.zeros((0, 22, 2))
    return (np.array(first) if first else empty, np.array(second) if second else empty,
            np.array(subject, dtype=str))


def read_muct_csv(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """MUCT landmarks in OpenCV coordinates.

    Returns ``(names (K,), shapes (K, 76, 2), available (K, 76) bool)``; a point at
    (0, 0) is unavailable in MUCT's convention.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such MUCT CSV file")
    names, shapes = [], []
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if not header or header[0] != "name" or len(header) != 2 + 152:
            raise ValueError(f"{path}: not a MUCT 76-point CSV (header 'name,tag,x00,y00,...')")
        for line_no, row in enumerate(reader, start=2):
            if len(row) != len(header):
                raise ValueError(f"{path}:{line_no}: expected {len(header)} fields, found {len(row)}")
            try:
                shapes.append(np.array(row[2:], dtype=float).reshape(76, 2))
            except ValueError:
                raise ValueError(f"{path}:{line_no}: not a number among the coordinates") from None
            names.append(row[0])
    shapes_arr = np.array(shapes)
    available = ~np.all(shapes_arr == 0.0, axis=2)
    return np.array(names), shapes_arr, available


def photo_paths(folder: str | Path) -> list[Path]:
    """The photos of a folder (by their suffix), in name order."""
    folder = _require_dir(Path(folder), "photos")
    photos = [p for p in sorted(folder.iterdir()) if p.suffix.lower() in IMAGE_SUFFIXES and p.is_file()]
    if not photos:
        raise ValueError(f"{folder}: no photos ({', '.join(IMAGE_SUFFIXES)})")
    return photos


def read_photo_folder(folder: str | Path, n_points: int | None = None) -> list[tuple[Path, np.ndarray]]:
    """Photos with a same-named ``.pts`` (or ``.json``) shape beside them (300-W style)."""
    folder = _require_dir(Path(folder), "photos with .pts files")
    items = []
    for image in photo_paths(folder):
        for suffix in (".pts", ".json"):
            shape_file = image.with_suffix(suffix)
            if shape_file.is_file():
                items.append((image, read_shape(shape_file, n_points)[0]))
                break
    if not items:
        raise ValueError(f"{folder}: no photo with a .pts or .json shape beside it")
    return items


def _read_ckplus_landmarks(path: Path) -> np.ndarray:
    try:
        values = np.array(path.read_text().split(), dtype=float)
    except ValueError:
        raise ValueError(f"{path}: not a CK+ landmark file (numbers expected)") from None
    if values.size != 136:
        raise ValueError(f"{path}: expected 68 points, found {values.size / 2:g}")
    shape = values.reshape(68, 2)
    if not np.all(np.isfinite(shape)):
        raise ValueError(f"{path}: contains NaN coordinates")
    return shape


def read_ckplus(root: str | Path) -> PairsArchive:
    """CK+ as distributed: ``Landmarks/Sxxx/yyy/*_landmarks.txt`` and ``Emotion/Sxxx/yyy/*_emotion.txt``.

    Each labelled sequence gives one pair: its first frame (neutral) and its last
    frame (peak).  Landmarks are iBUG-68, 0-based image pixels (CK+ files are
    1-based Matlab coordinates, so 1 is subtracted).
    """
    root = _require_dir(Path(root), "the CK+ root folder")
    landmarks_root = root / "Landmarks"
    emotion_root = root / "Emotion"
    if not landmarks_root.is_dir() or not emotion_root.is_dir():
        raise ValueError(f"{root}: a CK+ root holds the folders Landmarks/ and Emotion/")
    neutral, expression, subject, label = [], [], [], []
    for emotion_file in sorted(emotion_root.glob("S*/*/*_emotion.txt")):
        seq_dir = landmarks_root / emotion_file.parent.relative_to(emotion_root)
        try:
            code = int(round(float(emotion_file.read_text().split()[0])))
        except (ValueError, IndexError):
            raise ValueError(f"{emotion_file}: not a CK+ emotion file") from None
        if code not in CKPLUS_EMOTIONS:
            raise ValueError(f"{emotion_file}: unknown CK+ emotion code {code}")
        frames = sorted(seq_dir.glob("*_landmarks.txt"), key=lambda p: _frame_number(p))
        if len(frames) < 2:
            continue
        neutral.append(_read_ckplus_landmarks(frames[0]) - 1.0)
        expression.append(_read_ckplus_landmarks(frames[-1]) - 1.0)
        subject.append(emotion_file.parent.parent.name)
        label.append(CKPLUS_EMOTIONS[code])
    if not neutral:
        raise ValueError(f"{root}: no labelled CK+ sequence with landmarks found")
    return PairsArchive(np.array(neutral), np.array(expression), np.array(subject), np.array(label), "ibug68")


def _frame_number(path: Path) -> int:
    numbers = re.findall(r"\d+", path.name)
    return int(numbers[-1]) if numbers else 0


def read_pts_pairs(folder: str | Path, layout: str | None = None) -> PairsArchive:
    """A folder of ``NAME_neutral.pts`` with ``NAME_<label>.pts`` beside it (``.json`` too)."""
    from app.landmarks import get_layout, layout_for_point_count

    folder = _require_dir(Path(folder), "NAME_neutral.pts / NAME_<label>.pts files")
    files = sorted(p for p in folder.iterdir() if p.suffix.lower() in (".pts", ".json"))
    by_subject: dict[str, dict[str, Path]] = {}
    for f in files:
        if "_" not in f.stem:
            raise ValueError(f"{f}: file names must be NAME_<label> (e.g. anna_neutral.pts, anna_happy.pts)")
        name, tag = f.stem.rsplit("_", 1)
        by_subject.setdefault(name, {})[tag.lower()] = f
    neutral, expression, subject, label = [], [], [], []
    expected = get_layout(layout).n_points if layout else None
    for name, tags in sorted(by_subject.items()):
        if "neutral" not in tags:
            continue
        base, _ = read_shape(tags["neutral"], expected)
        expected = len(base)
        for tag, f in sorted(tags.items()):
            if tag == "neutral":
                continue
            neutral.append(base)
            expression.append(read_shape(f, expected)[0])
            subject.append(name)
            label.append(canonical_label(tag))
    if not neutral:
        raise ValueError(f"{folder}: no NAME_neutral file with an expression beside it")
    layout_name = layout or layout_for_point_count(expected).name
    return PairsArchive(np.array(neutral), np.array(expression), np.array(subject), np.array(label), layout_name)
