"""The camera of a simulated photo: head pose, perspective projection, image scale and position.

Shared by every simulated person (the anthropometric faces, the ICT heads) and the
renderers.  Points are in the canonical frame (``identity.py``: millimetres, x to
the subject's left, y down, z towards the viewer, origin between the inner eye
corners); the head turns about a neck pivot behind the face and the camera sits
``distance_mm`` in front of the origin, looking along -z.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

CAMERA_DISTANCE_MM = 650.0
HEAD_CENTRE = np.array([0.0, 35.0, -85.0])   # rotation centre of the head (neck pivot), mm
POSE_SD_DEG = (5.0, 4.0, 3.0)          # yaw, pitch, roll of a person's neutral photo
POSE_CHANGE_SD_DEG = (1.0, 0.7, 1.0)   # head motion between the neutral and the expression photo
EYE_CORNER_PX = (70.0, 170.0)          # range of the outer-eye-corner distance in pixels
MEAN_EYE_CORNER_MM = 93.0


@dataclass(frozen=True)
class Camera:
    yaw: float
    pitch: float
    roll: float
    pixels_per_mm: float
    centre: np.ndarray  # image position of the canonical origin (between the inner canthi)
    distance_mm: float = CAMERA_DISTANCE_MM

    @property
    def rotation(self) -> np.ndarray:
        return head_rotation(self.yaw, self.pitch, self.roll)

    @property
    def eye(self) -> np.ndarray:
        """The camera's centre of projection in the posed canonical frame."""
        return np.array([0.0, 0.0, self.distance_mm])


def head_rotation(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """The 3 x 3 rotation of a head turned by ``yaw`` (about y), then pitched (about x), then
    rolled (about z), in degrees about the fixed camera axes: R = Rz Rx Ry."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_euler("yxz", [yaw, pitch, roll], degrees=True).as_matrix()


def pose(points3d: np.ndarray, camera: Camera) -> np.ndarray:
    """Canonical 3-D points turned with the head: (N, 3) in the camera's frame (same axes)."""
    return (np.asarray(points3d, dtype=float) - HEAD_CENTRE) @ camera.rotation.T + HEAD_CENTRE


def image_points(posed: np.ndarray, camera: Camera) -> np.ndarray:
    """Image pixels (N, 2) of posed points: perspective from ``camera.distance_mm``."""
    factor = camera.distance_mm / (camera.distance_mm - posed[:, 2])
    return posed[:, :2] * factor[:, None] * camera.pixels_per_mm + camera.centre


def project(points3d: np.ndarray, camera: Camera) -> np.ndarray:
    """Image pixels (N, 2) of canonical 3-D points seen by ``camera``."""
    return image_points(pose(points3d, camera), camera)


def sample_camera(rng: np.random.Generator, distance_mm: float = CAMERA_DISTANCE_MM) -> Camera:
    """A person's camera: head pose, image scale (70-170 px between the outer eye corners), position."""
    yaw, pitch, roll = np.asarray(POSE_SD_DEG) * rng.standard_normal(3)
    eye_corner_px = rng.uniform(*EYE_CORNER_PX)
    centre = np.array([320.0, 200.0]) + rng.normal(0.0, 25.0, 2)
    return Camera(float(yaw), float(pitch), float(roll), eye_corner_px / MEAN_EYE_CORNER_MM, centre, distance_mm)


def photo_camera(camera: Camera, rng: np.random.Generator, habit_deg: float = 0.0) -> Camera:
    """The camera of one photo: the person's pose plus the small head movement of a recording,
    and a habitual chin-down of ``habit_deg`` (positive pitch lifts the chin)."""
    change = np.asarray(POSE_CHANGE_SD_DEG) * rng.standard_normal(3)
    shift = rng.standard_normal(2) * 2.0
    return dataclasses.replace(camera, yaw=camera.yaw + change[0], pitch=camera.pitch + change[1] - habit_deg,
                               roll=camera.roll + change[2],
                               pixels_per_mm=camera.pixels_per_mm * (1.0 + 0.01 * rng.standard_normal()),
                               centre=camera.centre + shift)
