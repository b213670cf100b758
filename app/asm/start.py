"""The search's starting shape, predicted from the detector's five points.

Learned, not hand-set.  The detector is run on the training images; the model keeps
a five-point template (the Procrustes mean of the detections' eye centres, nose tip
and mouth corners) and, in the template's frame (the similarity taking a detection's
five points onto the template), a linear map from where the five points lie off the
template to the face's shape.  So the similarity from the template to a new
detection's points gives the start its scale, roll and position, and the points'
own configuration moves its parts: a nose tip off the eyes' midline says the head
is turned, and the contour shifts the other way, as in a turned head; wider mouth
corners widen the mouth.
"""

from __future__ import annotations

import numpy as np

from app.asm.detect import Detection
from app.geometry import fit_similarity, procrustes_mean

# Ridge of the linear map, as a fraction of the inputs' mean variance: it only matters for a
# small training set (ten inputs; thousands of renders pin the map down without it).
RIDGE = 0.01


class StartModel:
    """A five-point template and the linear map from the five points to the start shape.

    Attributes
    ----------
    template_ : (5, 2) the detector's five points of a typical face (centred, unit RMS radius)
    mean_ : (N, 2) the shape, in the template's frame, of a face whose five points are the template
    weights_ : (10, 2N) the shape's change per unit change of the five points (template frame)
    count_ : how many training detections they were learned from
    """

    def fit(self, detections: list[Detection | None], shapes: np.ndarray) -> "StartModel":
        """Learn from the detections of the training faces (None where the detector missed one)."""
        kept = [(np.asarray(d.points, float), np.asarray(s, float)) for d, s in zip(detections, shapes)
                if d is not None]
        if len(kept) < 3:
            raise ValueError(f"the face detector found only {len(kept)} of {len(shapes)} training faces: "
                             "too few to learn where a detection puts the shape")
        points = np.array([p for p, _ in kept])
        template, _ = procrustes_mean(points)
        to_template = fit_similarity(points, template)            # one similarity per face
        offsets = (to_template.apply(points) - template).reshape(len(kept), -1)
        targets = to_template.apply(np.array([s for _, s in kept])).reshape(len(kept), -1)
        x = offsets - offsets.mean(0)
        y = targets - targets.mean(0)
        gram = x.T @ x
        ridge = RIDGE * np.trace(gram) / len(gram)
        self.weights_ = np.linalg.solve(gram + ridge * np.eye(len(gram)), x.T @ y)
        self.mean_ = (targets.mean(0) - offsets.mean(0) @ self.weights_).reshape(-1, 2)
        self.template_ = template
        self.count_ = len(kept)
        return self

    def place(self, detection: Detection) -> np.ndarray:
        """The start shape of a detected face, in the detection's pixels."""
        points = np.asarray(detection.points, float)
        to_image = fit_similarity(self.template_, points)
        offsets = (to_image.inverse().apply(points) - self.template_).reshape(-1)
        return to_image.apply(self.mean_ + (offsets @ self.weights_).reshape(-1, 2))

    def to_arrays(self, prefix: str = "start_") -> dict:
        return {f"{prefix}template": self.template_, f"{prefix}mean": self.mean_,
                f"{prefix}weights": self.weights_, f"{prefix}count": np.array(self.count_)}

    @classmethod
    def from_arrays(cls, arrays, prefix: str = "start_") -> "StartModel":
        m = cls()
        m.template_ = np.asarray(arrays[f"{prefix}template"], float)
        m.mean_ = np.asarray(arrays[f"{prefix}mean"], float)
        m.weights_ = np.asarray(arrays[f"{prefix}weights"], float)
        m.count_ = int(arrays[f"{prefix}count"])
        n = len(m.mean_)
        if m.template_.shape != (5, 2) or m.mean_.shape != (n, 2) or m.weights_.shape != (10, 2 * n):
            raise ValueError(f"start model arrays have shapes {m.template_.shape}, {m.mean_.shape} and "
                             f"{m.weights_.shape}, expected (5, 2), (N, 2) and (10, 2N)")
        return m
