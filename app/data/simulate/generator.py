"""The simulated expression database: people x expressions x intensities, as face80 pairs.

A simulated person is an identity (``identity.py``), an expression style
(``prototypes.py``) and a camera: head pose, image scale and position.  An
expression adds the displacements of its action units (``actions.py``) to the
3-D neutral face; both faces are posed (the head moves a little between the two
photos, as real subjects do), projected by a weak-perspective camera into image
pixels, and marked with annotation noise.  Everything is drawn from one
``numpy.random.Generator`` seeded by the user: same seed, same archive.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.data.pairs import EXPRESSIONS, PairsArchive
from app.data.simulate.actions import action_displacement, enforce_anatomy
from app.data.simulate.identity import Identity, sample_identity
from app.data.simulate.prototypes import POSE_HABIT, Style, sample_style
from app.landmarks import get_layout

CAMERA_DISTANCE_MM = 650.0
POSE_SD_DEG = (5.0, 4.0, 3.0)          # yaw, pitch, roll of a person's neutral photo
POSE_CHANGE_SD_DEG = (1.0, 0.7, 1.0)   # head motion between the neutral and the expression photo
ANNOTATION_SD_MM = 0.55                # marking noise per coordinate on well-defined points
VAGUE_POINTS = np.r_[0:15, 15:31, 49:52]   # contour, brows, nose bridge: marked less precisely
VAGUE_FACTOR = 1.5
DEFAULT_INTENSITIES = (0.35, 0.7, 1.0)
# Action units that only appear once an expression is strong enough (lips part, jaw drops).
ONSET = {25: 0.25, 26: 0.35, 27: 0.45}


@dataclass(frozen=True)
class Camera:
    yaw: float
    pitch: float
    roll: float
    pixels_per_mm: float
    centre: np.ndarray  # image position of the canonical origin (between the inner canthi)


def head_rotation(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """The 3 x 3 rotation of a head turned by ``yaw`` (about y), then pitched (about x), then
    rolled (about z), in degrees about the fixed camera axes: R = Rz Rx Ry."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_euler("yxz", [yaw, pitch, roll], degrees=True).as_matrix()


HEAD_CENTRE = np.array([0.0, 35.0, -85.0])   # rotation centre of the head (neck pivot), mm


def project(points3d: np.ndarray, camera: Camera) -> np.ndarray:
    """Image pixels (N, 2) of canonical 3-D points seen by ``camera`` (weak perspective)."""
    rot = head_rotation(camera.yaw, camera.pitch, camera.roll)
    posed = (points3d - HEAD_CENTRE) @ rot.T + HEAD_CENTRE
    depth = CAMERA_DISTANCE_MM - posed[:, 2]
    factor = CAMERA_DISTANCE_MM / depth
    xy = posed[:, :2] * factor[:, None]
    return xy * camera.pixels_per_mm + camera.centre


@dataclass(frozen=True)
class SimulatedPerson:
    """One simulated subject: who they are, how they emote, how they were photographed."""

    identity: Identity
    style: Style
    camera: Camera

    def expression_points3d(self, label: str, intensity: float, rng: np.random.Generator) -> np.ndarray:
        """The 3-D face making ``label`` at ``intensity`` (0 neutral, 1 full apex)."""
        face = self.identity.points3d
        if intensity <= 0:
            return face.copy()
        total = np.zeros_like(face)
        for au, (level, side) in self.style.action_units(label, rng).items():
            onset = ONSET.get(au, 0.0)
            response = max(0.0, (intensity - onset) / (1.0 - onset)) if onset else intensity
            total += self.style.warp(au, action_displacement(face, au, level * response, side), face)
        return enforce_anatomy(face, face + total)

    def photo_camera(self, rng: np.random.Generator, label: str | None = None,
                     intensity: float = 0.0) -> Camera:
        """The camera of one photo: the person's pose plus a small head movement."""
        change = np.asarray(POSE_CHANGE_SD_DEG) * rng.standard_normal(3)
        habit = POSE_HABIT.get(label, 0.0) * intensity if label else 0.0
        c = self.camera
        shift = rng.standard_normal(2) * 2.0
        # Positive pitch lifts the chin; the habits are given as chin-down degrees.
        return Camera(c.yaw + change[0], c.pitch + change[1] - habit, c.roll + change[2],
                      c.pixels_per_mm * (1.0 + 0.01 * rng.standard_normal()), c.centre + shift)


def sample_camera(rng: np.random.Generator) -> Camera:
    yaw, pitch, roll = np.asarray(POSE_SD_DEG) * rng.standard_normal(3)
    eye_corner_px = rng.uniform(70.0, 170.0)
    centre = np.array([320.0, 200.0]) + rng.normal(0.0, 25.0, 2)
    return Camera(float(yaw), float(pitch), float(roll), eye_corner_px / 93.0, centre)


def sample_person(rng: np.random.Generator) -> SimulatedPerson:
    return SimulatedPerson(sample_identity(rng), sample_style(rng), sample_camera(rng))


def annotate(points2d: np.ndarray, camera: Camera, rng: np.random.Generator) -> np.ndarray:
    """Add the marking noise a human annotator would (larger on vague points).

    An annotator never marks a lid or lip through its opposite: where noise would
    cross an opposing pair (a closed mouth, a closed eye), both get the pair's mean.
    """
    sd = np.full(len(points2d), ANNOTATION_SD_MM * camera.pixels_per_mm)
    sd[VAGUE_POINTS] *= VAGUE_FACTOR
    marked = points2d + rng.standard_normal(points2d.shape) * sd[:, None]
    layout = get_layout("face80")
    frame = layout.eye_frame(marked).apply(marked)
    for name in ("right_lids", "left_lids", "inner_lips"):
        for upper, lower in layout.opposing[name]:
            if frame[upper, 1] > frame[lower, 1]:
                marked[upper] = marked[lower] = 0.5 * (marked[upper] + marked[lower])
    return marked


def simulate_database(people: int = 80, seed: int = 0, intensities=DEFAULT_INTENSITIES,
                      labels=EXPRESSIONS) -> PairsArchive:
    """face80 neutral/expression pairs: every person x label x intensity (deterministic for a seed)."""
    if people < 1:
        raise ValueError("--people must be at least 1")
    intensities = tuple(float(i) for i in intensities)
    if not intensities or any(not 0.0 < i <= 1.5 for i in intensities):
        raise ValueError("intensities must lie in (0, 1.5]")
    unknown = [lab for lab in labels if lab not in EXPRESSIONS]
    if unknown:
        raise ValueError(f"unknown expression {unknown[0]!r} (known: {', '.join(EXPRESSIONS)})")
    rng = np.random.default_rng(seed)
    neutral, expression, subject, label_out, intensity_out = [], [], [], [], []
    for p in range(people):
        person = sample_person(rng)
        for label in labels:
            for level in intensities:
                cam_n = person.photo_camera(rng)
                cam_e = person.photo_camera(rng, label, level)
                face_e = person.expression_points3d(label, level, rng)
                neutral.append(annotate(project(person.identity.points3d, cam_n), cam_n, rng))
                expression.append(annotate(project(face_e, cam_e), cam_e, rng))
                subject.append(f"sim{seed}-{p:04d}")
                label_out.append(label)
                intensity_out.append(level)
    return PairsArchive(np.array(neutral), np.array(expression), np.array(subject),
                        np.array(label_out), "face80", np.array(intensity_out))
