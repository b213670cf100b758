"""Simulated people of the ICT kit making the EMFACS expressions: the ``ict`` source.

A person is a random head of the kit (identity weights ~ N(0, 1)), an expression
style as the anthropometric people have (``prototypes.py``: the EMFACS variant
per expression, an expressiveness, a gain and a left/right asymmetry per action
unit -- here with each action unit's own spread, ``AU_GAIN_SD``,
``ASYMMETRY_SD``), a personal mix of each action unit's related shapes
(``facs.PERSONAL_MIX``) and a perspective camera at a portrait distance.  A pair
is the same head photographed neutral and making the expression, with the small
head motion of a recording in between and the annotators' marking noise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.data.simulate.actions import enforce_anatomy
from app.data.simulate.camera import Camera, sample_camera
from app.data.simulate.ict.extract import KitRows, default_rows
from app.data.simulate.ict.facs import sample_mix, shape_weights
from app.data.simulate.ict.person import Head, face80_image, face80_points3d, sample_identity
from app.data.simulate.photo import annotate, habit_camera
from app.data.simulate.prototypes import Style, sample_style

DISTANCE_MM = (600.0, 1500.0)     # camera distance: portraits, from close to across a room
# Head-pose habits (degrees of pitch, + chin down) of expressions.  The anthropometric source's
# were calibrated on its face's depths; the kit's real depths (lips further in front of the eye
# corners) turn the same pitch into more image motion, so these are calibrated on their own.
POSE_HABIT = {"anger": 0.4, "sadness": 0.3, "surprise": -0.2}
# A person's spread of an action unit's gain (log-normal sd) and of its left/right split:
# mouth opening varies most between people, smiles are among the most symmetric actions,
# brow and lip-stretch actions among the least (where not given: the prototypes' defaults).
AU_GAIN_SD = {1: 0.30, 2: 0.30, 4: 0.30, 5: 0.35, 6: 0.35, 7: 0.35, 9: 0.35, 10: 0.35, 12: 0.25, 15: 0.35,
              16: 0.40, 17: 0.35, 20: 0.40, 23: 0.40, 24: 0.40, 25: 0.45, 26: 0.45, 27: 0.45}
ASYMMETRY_SD = {1: 0.10, 2: 0.15, 4: 0.12, 5: 0.08, 6: 0.08, 7: 0.10, 9: 0.10, 10: 0.12, 12: 0.08, 15: 0.12,
                16: 0.10, 17: 0.05, 20: 0.15, 23: 0.10, 24: 0.10, 25: 0.05, 26: 0.03, 27: 0.03}


@dataclass(frozen=True)
class IctPerson:
    """One simulated subject of the ICT source."""

    rows: KitRows
    identity: np.ndarray
    style: Style
    mix: dict
    camera: Camera
    motion_scale: float

    def head(self, expression: dict, camera: Camera) -> Head:
        return Head(self.identity, expression, camera, self.motion_scale)

    def photograph(self, label: str, intensity: float, rng: np.random.Generator):
        """A neutral and an expression photo's landmarks (80, 2) each, and the action units shown."""
        basis, table = self.rows.basis, self.rows.table
        cam_n = habit_camera(self.camera, rng)
        cam_e = habit_camera(self.camera, rng, label, intensity, POSE_HABIT)
        units = self.style.expressed(label, intensity, rng)
        neutral_rows = self.head({}, cam_n).shape(basis)
        expression_rows = self.head(shape_weights(units, self.mix), cam_e).shape(basis)
        # Linear shapes can press tissue through itself at combinations; keep it in order.
        face = enforce_anatomy(face80_points3d(neutral_rows, table), face80_points3d(expression_rows, table))
        neutral = annotate(face80_image(neutral_rows, table, cam_n), cam_n, rng)
        expression = annotate(face80_image(expression_rows, table, cam_e, face), cam_e, rng)
        return neutral, expression, units


def sample_ict_person(rng: np.random.Generator, rows: KitRows) -> IctPerson:
    identity = sample_identity(rng, rows.basis)
    style = sample_style(rng, AU_GAIN_SD, ASYMMETRY_SD)
    mix = sample_mix(rng)
    camera = sample_camera(rng, float(rng.uniform(*DISTANCE_MM)))
    neutral = rows.basis.identity_shape(identity)[rows.table.point_rows]
    generic = rows.basis.neutral[rows.table.point_rows]
    scale = _eye_corner_distance(neutral) / _eye_corner_distance(generic)
    return IctPerson(rows, identity, style, mix, camera, scale)


def _eye_corner_distance(points3d: np.ndarray) -> float:
    return float(np.linalg.norm(points3d[31, :2] - points3d[44, :2]))


def person_sampler(rows: KitRows | None = None):
    """``sample(rng) -> IctPerson`` on the shipped extract (or ``rows``)."""
    rows = default_rows() if rows is None else rows
    return lambda rng: sample_ict_person(rng, rows)
