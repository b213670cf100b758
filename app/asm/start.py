"""The search's starting shape, placed from a face detection.

Learned, not hand-set: the detector is run on the training images and the
model keeps the mean of the true shapes expressed in each detection's own frame
-- the box frame (origin at the box centre, unit = box side, rolled with the
detection) and, when two eyes were found, the eye frame (origin between the
eyes, unit = their distance, x along them).  A new detection places that mean
back into the photo.  Profile detections have a mean of their own when the
training set had enough of them.
"""

from __future__ import annotations

import numpy as np

from app.asm.detect import Detection


def _rot(angle_deg: float) -> np.ndarray:
    a = np.radians(angle_deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def box_frame(d: Detection) -> tuple[np.ndarray, float, np.ndarray]:
    """(origin, unit, rotation) of a detection's box frame."""
    return np.asarray(d.centre, float), float(d.size), _rot(d.angle)


def eye_frame(d: Detection) -> tuple[np.ndarray, float, np.ndarray]:
    e = np.asarray(d.eyes, float)
    v = e[1] - e[0]
    return e.mean(0), float(np.linalg.norm(v)), _rot(np.degrees(np.arctan2(v[1], v[0])))


def to_frame(points: np.ndarray, frame) -> np.ndarray:
    origin, unit, rot = frame
    return (np.asarray(points, float) - origin) @ rot / unit


def from_frame(points: np.ndarray, frame) -> np.ndarray:
    origin, unit, rot = frame
    return np.asarray(points, float) * unit @ rot.T + origin


class StartModel:
    """Mean shapes in the detector's box and eye frames.

    Attributes
    ----------
    box_mean_ : (N, 2) mean shape in the frontal box frame
    profile_mean_ : (N, 2) or None, in the profile box frame
    eye_mean_ : (N, 2) or None, in the eye frame
    counts_ : dict of how many training detections each mean was learned from
    """

    def __init__(self, min_count: int = 20):
        self.min_count = min_count

    def fit(self, detections: list[Detection], shapes: np.ndarray) -> "StartModel":
        box, prof, eye = [], [], []
        for d, s in zip(detections, shapes):
            if d is None:
                continue
            (prof if d.kind == "profile" else box).append(to_frame(s, box_frame(d)))
            if d.eyes is not None:
                eye.append(to_frame(s, eye_frame(d)))
        if len(box) < 3:
            raise ValueError(f"the face detector found only {len(box)} of {len(shapes)} training faces: "
                             "too few to learn where a detection puts the shape")
        self.box_mean_ = np.median(np.array(box), axis=0)
        self.profile_mean_ = np.median(np.array(prof), axis=0) if len(prof) >= self.min_count else None
        self.eye_mean_ = np.median(np.array(eye), axis=0) if len(eye) >= self.min_count else None
        self.counts_ = {"box": len(box), "profile": len(prof), "eyes": len(eye)}
        return self

    def place(self, d: Detection, use_eyes: bool = True) -> np.ndarray:
        if use_eyes and d.eyes is not None and self.eye_mean_ is not None:
            return from_frame(self.eye_mean_, eye_frame(d))
        if d.kind == "profile" and self.profile_mean_ is not None:
            return from_frame(self.profile_mean_, box_frame(d))
        return from_frame(self.box_mean_, box_frame(d))

    def to_arrays(self, prefix: str = "start_") -> dict:
        out = {f"{prefix}box": self.box_mean_,
               f"{prefix}counts": np.array([self.counts_["box"], self.counts_["profile"], self.counts_["eyes"]])}
        if self.profile_mean_ is not None:
            out[f"{prefix}profile"] = self.profile_mean_
        if self.eye_mean_ is not None:
            out[f"{prefix}eyes"] = self.eye_mean_
        return out

    @classmethod
    def from_arrays(cls, arrays, prefix: str = "start_") -> "StartModel":
        m = cls()
        m.box_mean_ = np.asarray(arrays[f"{prefix}box"], float)
        m.profile_mean_ = np.asarray(arrays[f"{prefix}profile"], float) if f"{prefix}profile" in arrays else None
        m.eye_mean_ = np.asarray(arrays[f"{prefix}eyes"], float) if f"{prefix}eyes" in arrays else None
        c = np.asarray(arrays[f"{prefix}counts"]).astype(int)
        m.counts_ = {"box": int(c[0]), "profile": int(c[1]), "eyes": int(c[2])}
        return m
