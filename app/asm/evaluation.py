"""Measuring a landmarker on annotated photos: error on shared points, detector failures, speed.

Error of one face: the mean distance over the anatomical points face80 and the
annotation's layout both name (``correspondence``; none of them is a point
face80 synthesises when converting), divided by the annotation's outer-eye-corner
distance (the 300-W normalisation).  A face counts as a *detector failure* when
no detection lies on it (its centre inside the annotated shape's bounding box);
failures are counted and reported, and the error is the mean over the others.
The detector-start error is measured on the same faces, so the two are comparable.

For iBUG-68 annotations the error over the 17 points that Stasm, dlib and Mien all
place (``ANCHOR_POINTS``) is reported as well, the figure other landmarkers are
compared by.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from app.landmarks import correspondence, get_layout, layout_for_point_count


# The iBUG-68 points every landmarker compared with Mien places (chin, brow ends, nose tip and
# base, eye corners, mouth corners, lip centres, inner lip centres): the comparison figure.
ANCHOR_POINTS = {"ibug68": (8, 17, 21, 22, 26, 30, 33, 36, 39, 42, 45, 48, 51, 54, 57, 62, 66)}


def shared_points(layout: str) -> tuple[np.ndarray, np.ndarray]:
    """Indices ``(face80, other)`` of the anatomical points both layouts name."""
    pairs = correspondence("face80", layout)
    if len(pairs) < 5:
        raise ValueError(f"face80 and {layout} share only {len(pairs)} named points: too few to measure error")
    a, b = np.array(pairs).T
    return a, b


def anchor_columns(layout: str) -> np.ndarray | None:
    """Where the layout's ``ANCHOR_POINTS`` sit among its shared points (None without anchors)."""
    if layout not in ANCHOR_POINTS:
        return None
    _, other = shared_points(layout)
    where = {int(j): k for k, j in enumerate(other)}
    missing = [j for j in ANCHOR_POINTS[layout] if j not in where]
    if missing:
        raise ValueError(f"face80 does not name {layout} points {missing}")
    return np.array([where[j] for j in ANCHOR_POINTS[layout]])


def point_errors(points80: np.ndarray, truth: np.ndarray, layout: str) -> np.ndarray:
    """Per shared point: distance / the annotation's outer-eye-corner distance."""
    a, b = shared_points(layout)
    norm = get_layout(layout).eye_corner_distance(truth)
    return np.linalg.norm(np.asarray(points80)[a] - np.asarray(truth)[b], axis=1) / norm


def shape_error(points80: np.ndarray, truth: np.ndarray, layout: str) -> float:
    return float(point_errors(points80, truth, layout).mean())


@dataclass
class Evaluation:
    layout: str
    n_faces: int = 0
    failures: int = 0
    errors: list = field(default_factory=list)
    point_errors: list = field(default_factory=list)
    start_errors: list = field(default_factory=list)
    quality: list = field(default_factory=list)
    detect_ms: list = field(default_factory=list)
    search_ms: list = field(default_factory=list)
    names: list = field(default_factory=list)
    failed: list = field(default_factory=list)

    def per_point(self) -> dict:
        """Mean error of each shared point (named as in face80)."""
        a, _ = shared_points(self.layout)
        names = get_layout("face80").point_names
        e = np.mean(self.point_errors, axis=0) if self.point_errors else np.full(len(a), np.nan)
        return {names[i]: float(v) for i, v in zip(a, e)}

    def summary(self) -> dict:
        e, s = np.array(self.errors), np.array(self.start_errors)
        out = {"faces": self.n_faces, "detector_failures": self.failures,
               "failure_rate": self.failures / max(self.n_faces, 1), "shared_points": len(shared_points(self.layout)[0])}
        if len(e):
            out.update({"error_mean": float(e.mean()), "error_median": float(np.median(e)),
                        "error_p90": float(np.percentile(e, 90)),
                        "start_error_mean": float(s.mean()), "start_error_median": float(np.median(s)),
                        "improvement_over_start": float(1.0 - e.mean() / s.mean()),
                        "fraction_error_above_0.1": float(np.mean(e > 0.1)),
                        "quality_error_spearman": _spearman(np.array(self.quality), e),
                        "detect_ms_median": float(np.median(self.detect_ms)),
                        "search_ms_median": float(np.median(self.search_ms)),
                        "search_ms_p90": float(np.percentile(self.search_ms, 90))})
            columns = anchor_columns(self.layout)
            if columns is not None:
                anchors = np.asarray(self.point_errors)[:, columns].mean(1)
                out.update({"anchor_points": len(columns), "anchor_error_mean": float(anchors.mean()),
                            "anchor_error_median": float(np.median(anchors)),
                            "anchor_error_p90": float(np.percentile(anchors, 90))})
        return out


def _spearman(a: np.ndarray, b: np.ndarray) -> float:
    if len(a) < 3:
        return float("nan")
    ra, rb = np.argsort(np.argsort(a)), np.argsort(np.argsort(b))
    return float(np.corrcoef(ra, rb)[0, 1])


def evaluate_items(landmarker, items, layout: str | None = None, progress=None) -> Evaluation:
    """Evaluate on ``[(image or path, shape), ...]`` in one layout (guessed from the point count)."""
    from app.asm.image import working_image
    from app.asm.reference import ImagePyramid
    from app.asm.train import match_detection

    if not items:
        raise ValueError("nothing to evaluate")
    layout = layout or layout_for_point_count(len(items[0][1])).name
    result = Evaluation(layout)
    for k, (image, truth) in enumerate(items):
        truth = np.asarray(truth, float)
        result.n_faces += 1
        wi = working_image(image)
        t0 = time.perf_counter()
        detections = landmarker.detector.detect(wi.grey)
        t1 = time.perf_counter()
        result.detect_ms.append(1000 * (t1 - t0))          # every face, found or not
        d = match_detection(detections, truth * wi.scale)
        name = str(image) if not hasattr(image, "shape") else f"#{k}"
        if d is None:
            result.failures += 1
            result.failed.append(name)
            continue
        pyramid = ImagePyramid(wi.grey)
        t2 = time.perf_counter()
        fit = landmarker.fit_detection(wi, pyramid, d)
        t3 = time.perf_counter()
        result.search_ms.append(1000 * (t3 - t2))
        per_point = point_errors(fit.points, truth, layout)
        result.point_errors.append(per_point)
        result.errors.append(float(per_point.mean()))
        result.start_errors.append(shape_error(fit.start, truth, layout))
        result.quality.append(fit.quality)
        result.names.append(name)
        if progress and (k + 1) % 100 == 0:
            progress(f"evaluated {k + 1}/{len(items)} faces")
    return result


def evaluate_folder(landmarker, folder, limit: int | None = None, progress=None) -> Evaluation:
    from app.data.readers import read_photo_folder

    items = read_photo_folder(folder)
    if limit:
        items = items[:limit]
    return evaluate_items(landmarker, items, progress=progress)


def read_annotated(folder, layout: str | None = None) -> tuple[list, str]:
    """``([(photo path, shape), ...], layout)`` of a folder of photos with same-named shape files."""
    from app.data.readers import read_photo_folder

    lay = get_layout(layout) if layout else None
    items = read_photo_folder(folder, lay.n_points if lay else None)
    counts = {len(s) for _, s in items}
    if len(counts) != 1:
        raise ValueError(f"{folder}: shape files have different point counts {sorted(counts)}")
    name = lay.name if lay else layout_for_point_count(counts.pop()).name
    return items, name


def photo_group(path) -> str:
    """The photo a face comes from: 300-W names faces of one photo NAME_1, NAME_2, ..."""
    import re
    from pathlib import Path

    return re.sub(r"_\d+$", "", Path(path).stem)


def merge(results: list[Evaluation]) -> Evaluation:
    out = Evaluation(results[0].layout)
    for r in results:
        out.n_faces += r.n_faces
        out.failures += r.failures
        for name in ("errors", "point_errors", "start_errors", "quality", "detect_ms", "search_ms", "names",
                     "failed"):
            getattr(out, name).extend(getattr(r, name))
    return out


def cross_validate(items, layout: str, folds: int, seed: int = 0, progress=None, **train_kwargs) -> Evaluation:
    """Train on all folds but one, test on that one, for each fold; folds never split a photo."""
    from app.asm.landmarker import Landmarker

    groups = np.array([photo_group(p) for p, _ in items])
    unique = np.unique(groups)
    rng = np.random.default_rng(seed)
    rng.shuffle(unique)
    fold_of = {g: k % folds for k, g in enumerate(unique)}
    fold = np.array([fold_of[g] for g in groups])
    results = []
    for k in range(folds):
        train = [it for it, f in zip(items, fold) if f != k]
        test = [it for it, f in zip(items, fold) if f == k]
        if progress:
            progress(f"fold {k + 1}/{folds}: training on {len(train)} faces, testing on {len(test)}")
        lm = Landmarker.train([p for p, _ in train], [s for _, s in train], layout, seed=seed, **train_kwargs)
        results.append(evaluate_items(lm, test, layout))
    return merge(results)
