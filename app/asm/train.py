"""Training a landmarker from photos (or renders) and their face80 shapes.

Three models are learned from the same faces, each mirrored left-right as well
(a flipped face is another plausible face): the point distribution model, the
per-level appearance models (sampled in the search frame under small random
pose errors, as search will see them) and the detector-to-shape start model
(the face detector is run on every training image; a mirrored face's detection
is its detection mirrored).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from app.asm.appearance import PatchExperts, ProfileModel
from app.asm.descriptors import curve_normals
from app.asm.detect import Detection, FaceDetector, default_detector
from app.asm.reference import ImagePyramid, ReferenceFrame
from app.asm.shape_model import ShapeModel
from app.asm.start import StartModel
from app.geometry import Similarity
from app.landmarks import get_layout


@dataclass
class TrainOptions:
    local: str = "patch"              # "patch" (orientation patch experts) or "profile" (Cootes)
    eye_corner_px: float = 72.0
    n_levels: int = 3
    mirror: bool = True
    # Roll sd (deg) and log-scale sd of the training warps: search warps by the current, wrong,
    # shape, so the experts must know faces a little turned and scaled in the frame.
    pose_jitter: tuple = (8.0, 0.1)
    seed: int = 0
    extra: dict = field(default_factory=dict)


def mirror_shape(shape: np.ndarray, width: int, layout="face80") -> np.ndarray:
    """The shape of the left-right flipped image (points renumbered by the layout's mirror map)."""
    lay = get_layout(layout)
    s = np.asarray(shape, float)[lay.mirror].copy()
    s[:, 0] = (width - 1) - s[:, 0]
    return s


def match_detection(detections: list[Detection], shape: np.ndarray) -> Detection | None:
    """The detection of this face: the largest whose centre lies inside the shape's bounding box
    (as ``Landmarker.fit`` takes the largest face)."""
    lo, hi = shape.min(0), shape.max(0)
    inside = [d for d in detections if np.all(d.centre > lo) and np.all(d.centre < hi)]
    return max(inside, key=lambda d: d.size) if inside else None


def _jitter(pose: Similarity, centre: np.ndarray, rng, roll_sd: float, scale_sd: float) -> Similarity:
    """``pose`` followed by a small random roll and scale about ``centre`` (level pixels)."""
    a = np.radians(rng.normal(0.0, roll_sd))
    s = float(np.exp(rng.normal(0.0, scale_sd)))
    ca, sa = s * np.cos(a), s * np.sin(a)
    c = np.asarray(centre, float)
    t = c - np.array([ca * c[0] - sa * c[1], sa * c[0] + ca * c[1]])
    return Similarity(np.float64(ca), np.float64(sa), t).compose(pose)


def _samples(greys, shapes, mirror: bool):
    import cv2

    for g, s in zip(greys, shapes):
        yield g, s
        if mirror:
            yield cv2.flip(g, 1), mirror_shape(s, g.shape[1])


def train_models(greys: list[np.ndarray], shapes: np.ndarray, options: TrainOptions,
                 detections: list[Detection | None] | None = None, detector: FaceDetector | None = None,
                 progress=None):
    """Learn ``(shape_model, frame, local_model, start_model)`` from grey images and face80 shapes."""
    shapes = np.asarray(shapes, dtype=float)
    if len(greys) != len(shapes):
        raise ValueError(f"{len(greys)} images but {len(shapes)} shapes")
    if len(greys) < 10:
        raise ValueError(f"training needs at least 10 annotated faces, got {len(greys)}")
    layout = get_layout("face80")
    all_shapes = list(shapes)
    if options.mirror:
        all_shapes += [mirror_shape(s, g.shape[1]) for g, s in zip(greys, shapes)]
    shape_model = ShapeModel().fit(np.array(all_shapes))
    frame = ReferenceFrame(shape_model.mean_, layout.outer_eye_corners(), options.eye_corner_px,
                           options.n_levels)
    if options.local == "patch":
        local = PatchExperts(options.n_levels, layout.n_points, **options.extra).begin()
    elif options.local == "profile":
        local = ProfileModel(options.n_levels, layout.n_points, **options.extra).begin()
    else:
        raise ValueError(f"unknown local appearance model {options.local!r} (use patch or profile)")
    rng = np.random.default_rng(options.seed)
    roll_sd, scale_sd = options.pose_jitter
    total = len(greys) * (2 if options.mirror else 1)
    for k, (grey, shape) in enumerate(_samples(greys, shapes, options.mirror)):
        pyramid = ImagePyramid(grey)
        for level in range(options.n_levels):
            pose = frame.pose(shape, level)
            centre = pose.apply(shape).mean(0)
            pose = _jitter(pose, centre, rng, roll_sd, scale_sd)
            image = frame.warp(pyramid, pose, level)
            pts = pose.apply(shape)
            if local.kind == "patch":
                local.accumulate(level, local.features(image), pts, rng)
            else:
                local.accumulate(level, image, pts, curve_normals(pts, layout))
        if progress and (k + 1) % 200 == 0:
            progress(f"appearance: {k + 1}/{total} faces")
    local.finish()
    if detections is None:
        detector = detector or default_detector()
        detections = []
        for k, (g, s) in enumerate(zip(greys, shapes)):
            detections.append(match_detection(detector.detect(g), s))
            if progress and (k + 1) % 200 == 0:
                progress(f"detector: {k + 1}/{len(greys)} faces")
    if options.mirror:
        detections = list(detections) + [None if d is None else d.mirrored(g.shape[1])
                                          for d, g in zip(detections, greys)]
    start = StartModel().fit(detections, all_shapes)
    return shape_model, frame, local, start
