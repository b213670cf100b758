"""``Landmarker``: find faces in a photo and place the 80 face80 landmarks on each.

    from app.asm import Landmarker, NoFaceFound
    lm = Landmarker.default()          # the shipped model (trained on rendered faces only)
    fit = lm.fit("photo.jpg")          # the largest face; NoFaceFound if there is none
    fit.points, fit.quality, fit.box

A model is a detector-to-shape start model, a point distribution model, a
search frame and per-level appearance models (see the modules of ``app.asm``);
it is saved as one ``.npz`` file.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from functools import lru_cache
from pathlib import Path

import numpy as np

from app.asm.appearance import PatchExperts, ProfileModel
from app.asm.detect import Detection, FaceDetector
from app.asm.image import WorkingImage, working_image
from app.asm.reference import ImagePyramid, ReferenceFrame
from app.asm.search import DEFAULT_SCHEDULE, AsmSearch
from app.asm.shape_model import ShapeModel
from app.asm.start import StartModel

FORMAT = "mien-asm"
FORMAT_VERSION = 1
DEFAULT_MODEL = "face80_sim.npz"


ROLL_ALTERNATIVES = (-15.0, 15.0)   # degrees, extra starts when no eyes were found
# Fits that look worse than this get a second look at the face's other detector boxes.  Right
# fits of the shipped model score 0.45-0.6 and wrong ones (a box on an eye, a box far too big)
# under 0.35 on HELEN; a real-trained model scores right fits higher still.
RETRY_BELOW = 0.35
ACCEPT_ABOVE = 0.45                 # about the median quality of right fits of the shipped model
RESCUE_SCALES = (0.7, 1.5, 2.2, 3.0)  # box sides tried around a wrong-looking detection
RESCUE_SHIFT = 0.25                   # and shifted by this fraction of the side (scales > 1)
RESCUE_SEARCHES = 3                   # screened boxes searched in full
# The cascades fail most on faces that fill the frame, and then fire on an eye or the mouth:
# also boxes of these fractions of the image's shorter side, on a 3 x 3 grid, that contain
# the detection.
FRAME_SIDES = (0.6, 0.9)
FRAME_CENTRES = (0.35, 0.5, 0.65)


def rescue_boxes(d: Detection, image_shape: tuple[int, int]) -> list[Detection]:
    """Boxes around ``d`` at other sizes and places, and frame-filling boxes over it (upright,
    without eyes)."""
    out = []
    for scale in RESCUE_SCALES:
        side = d.size * scale
        shifts = (-RESCUE_SHIFT, 0.0, RESCUE_SHIFT) if scale > 1 else (0.0,)
        for dy in shifts:
            for dx in shifts:
                out.append(Detection(np.asarray(d.centre, float) + side * np.array([dx, dy]), side, d.angle,
                                     "frontal"))
    h, w = image_shape[:2]
    for fraction in FRAME_SIDES:
        side = fraction * min(h, w)
        for cy in FRAME_CENTRES:
            for cx in FRAME_CENTRES:
                centre = np.array([cx * w, cy * h])
                if np.all(np.abs(centre - np.asarray(d.centre, float)) < side / 2):
                    out.append(Detection(centre, side, 0.0, "frontal"))
    return out


def _rolled(shape: np.ndarray, degrees: float) -> np.ndarray:
    a = np.radians(degrees)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    c = shape.mean(0)
    return (shape - c) @ rot.T + c


class NoFaceFound(ValueError):
    """No face was found in the image (the caller may place the mean shape by hand)."""


@dataclass(frozen=True)
class Fit:
    """One face's landmarks.

    Attributes
    ----------
    points : (80, 2) float, original image pixels, face80 layout
    quality : float in [0, 1]; see ``Landmarker.quality`` for how it is computed
    box : (x, y, w, h) of the detector's face box the fit came from, original pixels
    start : (80, 2) the shape the search started from (the detector-start estimate)
    second_look : the box is not the first detection's but one a second look found
    """

    points: np.ndarray
    quality: float
    box: tuple
    start: np.ndarray
    layout: str = "face80"
    second_look: bool = False


def default_model_path() -> Path:
    from app.paths import assets_dir

    return assets_dir() / "asm" / DEFAULT_MODEL


class Landmarker:
    """An Active Shape Model landmarker (see the module docstring)."""

    layout = "face80"

    def __init__(self, shape_model: ShapeModel, frame: ReferenceFrame, local, start: StartModel,
                 schedule=DEFAULT_SCHEDULE, detector: FaceDetector | None = None, info: dict | None = None):
        self.shape_model = shape_model
        self.frame = frame
        self.local = local
        self.start = start
        self.schedule = tuple(tuple(int(v) for v in s) for s in schedule)
        self.detector = detector or FaceDetector()
        self.info = dict(info or {})
        self.retry_below = RETRY_BELOW
        self.accept_above = ACCEPT_ABOVE
        self.search = AsmSearch(shape_model, frame, local, self.layout, self.schedule)

    # -- construction ---------------------------------------------------------
    @classmethod
    def default(cls) -> "Landmarker":
        """The shipped model (``assets/asm/face80_sim.npz``), loaded once per process."""
        return _load_cached(str(default_model_path()))

    @classmethod
    def train(cls, images, shapes, layout: str = "face80", *, local: str = "patch", eye_corner_px: float = 72.0,
              n_levels: int = 3, mirror: bool = True, seed: int = 0, detections=None, progress=None,
              info: dict | None = None, **extra) -> "Landmarker":
        """Train on photos (arrays or paths) and their shapes in any layout that converts to face80."""
        from app.asm.image import working_image as _working
        from app.asm.train import TrainOptions, train_models
        from app.landmarks import convert, get_layout

        shapes = np.asarray(shapes, dtype=float)
        lay = get_layout(layout)
        if shapes.ndim != 3 or shapes.shape[1:] != (lay.n_points, 2):
            raise ValueError(f"{layout} shapes must be (K, {lay.n_points}, 2), got {shapes.shape}")
        shapes80 = convert(shapes, lay.name, "face80") if lay.name != "face80" else shapes
        greys = []
        for k, img in enumerate(images):
            wi = _working(img, max_side=100000)
            greys.append(wi.grey)
        options = TrainOptions(local=local, eye_corner_px=eye_corner_px, n_levels=n_levels, mirror=mirror,
                               seed=seed, extra=extra)
        shape_model, frame, local_model, start = train_models(greys, shapes80, options, detections,
                                                              progress=progress)
        schedule = tuple((lv, it) for lv, it in DEFAULT_SCHEDULE if lv < n_levels)
        meta = {"trained_on": len(greys), "source_layout": lay.name, "local": local, "mirror": mirror}
        meta.update(info or {})
        return cls(shape_model, frame, local_model, start, schedule, info=meta)

    # -- fitting ---------------------------------------------------------------
    def fit(self, image_or_path, all_faces: bool = False):
        """Landmarks of the largest face (a ``Fit``), or of every face (a list, largest first).

        Raises ``NoFaceFound`` (a ``ValueError``) when the detector finds no face and
        ``ValueError`` for anything that is not a usable image.
        """
        wi = working_image(image_or_path)
        detections = self.detector.detect(wi.grey)
        if not detections:
            where = f"{image_or_path}" if isinstance(image_or_path, (str, Path)) else "the image"
            raise NoFaceFound(f"no face found in {where} (place the landmarks by hand)")
        pyramid = ImagePyramid(wi.grey)
        chosen = detections if all_faces else detections[:1]
        fits = [self.fit_detection(wi, pyramid, d) for d in chosen]
        return fits if all_faces else fits[0]

    def fit_detection(self, wi: WorkingImage, pyramid: ImagePyramid, detection: Detection,
                      start: np.ndarray | None = None) -> Fit:
        """Fit one detected face.

        A Haar box is sometimes on part of the face only (an eye, the mouth) or far too
        big.  When the fit looks wrong (quality under ``retry_below``), boxes of other sizes
        and places around the detection, and frame-filling ones over it, are screened by one
        coarse iteration each, the most promising are searched in full, and the best of them
        replaces the fit if it looks right (quality at least ``accept_above``).
        """
        fit = self._fit_box(wi, pyramid, detection, start)
        if start is not None or fit.quality >= self.retry_below:
            return fit
        boxes = rescue_boxes(detection, wi.grey.shape)
        looks = [self.search.glance(pyramid, self.start.place(box)) for box in boxes]
        for k in np.argsort(looks)[::-1][:RESCUE_SEARCHES]:
            other = self._fit_box(wi, pyramid, boxes[k])
            if other.quality >= max(self.accept_above, fit.quality):
                fit = replace(other, second_look=True)
        return fit

    def _fit_box(self, wi: WorkingImage, pyramid: ImagePyramid, detection: Detection,
                 start: np.ndarray | None = None) -> Fit:
        alternatives = ()
        if start is None:
            start = self.start.place(detection)
            box_start = self.start.place(detection, use_eyes=False)
            if detection.eyes is None:
                # Without eyes the box says nothing about the head's roll: also try it rolled.
                alternatives = [_rolled(start, a) for a in ROLL_ALTERNATIVES]
            else:
                alternatives = [box_start]
        trace = self.search.run(pyramid, np.asarray(start, float), alternatives)
        return Fit(points=wi.to_original(trace.points), quality=self.quality(trace),
                   box=wi.box_to_original(detection.box), start=wi.to_original(start))

    def quality(self, trace) -> float:
        """Fit quality in [0, 1]: how right the landmarks look times how plausible the shape is.

        Appearance: the median over landmarks of the final local confidence (for patch
        experts, the expert's score at its best candidate, trained to be 1 on the true
        position and 0 away from it), clipped to [0, 1].  Plausibility:
        ``exp(-max(0, m2 - M) / (2 M))`` with ``m2`` the squared Mahalanobis distance of the
        shape coefficients and ``M`` their number (m2 ~ M for a typical face).
        """
        appearance = float(np.clip(np.median(trace.confidence), 0.0, 1.0))
        m = self.shape_model.pca_.n_components
        plausibility = float(np.exp(-max(0.0, trace.mahalanobis2 - m) / (2.0 * m)))
        return appearance * plausibility

    # -- files -------------------------------------------------------------
    def save(self, path) -> None:
        from app.atomic import atomic_path

        arrays = {"format": np.array(FORMAT), "format_version": np.array(FORMAT_VERSION),
                  "layout": np.array(self.layout), "local_kind": np.array(self.local.kind),
                  "schedule": np.array(self.schedule, dtype=int),
                  "frame": np.array([self.frame.eye_corner_px, self.frame.n_levels]),
                  "info": np.array(json.dumps(self.info))}
        arrays.update(self.shape_model.to_arrays("shape_"))
        arrays.update(self.local.to_arrays("local_"))
        arrays.update(self.start.to_arrays("start_"))
        with atomic_path(path, suffix=".npz") as tmp:
            np.savez_compressed(tmp, **arrays)

    @classmethod
    def load(cls, path) -> "Landmarker":
        p = Path(path)
        if not p.is_file():
            raise ValueError(f"{p}: no such landmarker model file")
        try:
            with np.load(p, allow_pickle=False) as z:
                arrays = {k: z[k] for k in z.files}
        except Exception as exc:  # zip or npy errors of a damaged file
            raise ValueError(f"{p}: not a landmarker model ({type(exc).__name__})") from None
        if str(arrays.get("format", "")) != FORMAT:
            raise ValueError(f"{p}: not a Mien landmarker model")
        if int(arrays["format_version"]) > FORMAT_VERSION:
            raise ValueError(f"{p}: model format version {int(arrays['format_version'])} is newer than this Mien")
        try:
            shape_model = ShapeModel.from_arrays(arrays, "shape_")
            kind = str(arrays["local_kind"])
            local = (PatchExperts if kind == "patch" else ProfileModel).from_arrays(arrays, "local_")
            start = StartModel.from_arrays(arrays, "start_")
            eye_px, n_levels = np.asarray(arrays["frame"], dtype=float)
            info = json.loads(str(arrays["info"]))
            schedule = [tuple(int(v) for v in s) for s in np.asarray(arrays["schedule"])]
        except KeyError as exc:
            raise ValueError(f"{p}: landmarker model is missing {exc.args[0]!r}") from None
        from app.landmarks import get_layout

        frame = ReferenceFrame(shape_model.mean_, get_layout("face80").outer_eye_corners(), float(eye_px),
                               int(n_levels))
        return cls(shape_model, frame, local, start, schedule, info=info)


@lru_cache(maxsize=4)
def _load_cached(path: str) -> Landmarker:
    if not Path(path).is_file():
        raise ValueError(f"{path}: the default landmarker model is missing; rebuild it with "
                         "`mien asm train --simulated -o assets/asm/face80_sim.npz`")
    return Landmarker.load(path)
