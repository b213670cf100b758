"""The eyeballs: where they look, and their colours (sclera, limbus, iris, pupil).

The kit's ``eyeLook*`` shapes move only the lids and the skin round the eyes,
never the eyeballs (``../shared/notes/3d-face-rendering.md``), so a gaze is a
rigid turn of each eyeball about its centre (``turn_eyes``) together with those
shapes at the matching weight (``gaze_shapes``).  Colours are painted in the
eyeball's own map -- the distance from the eye's axis and the angle about it on
the generic neutral, a polar map that turns with the eye -- as the 2-D painter
paints its irises: streaks, a darker limbal ring, a pupil.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.data.simulate.render.look import Look
from app.data.simulate.render3d.head_mesh import HeadMesh

GAZE_SD_DEG = (9.0, 6.0)             # sideways (+ to the subject's left), down (+)
GAZE_LIMIT_DEG = (25.0, 20.0)
LOOK_SHAPE_DEG = 30.0                # an eyeLook* shape at weight 1 goes with a gaze this far


def sample_gaze(rng: np.random.Generator) -> np.ndarray:
    """Gaze (sideways, down) in degrees: mostly at the camera, sometimes away."""
    return np.clip(np.asarray(GAZE_SD_DEG) * rng.standard_normal(2), -np.asarray(GAZE_LIMIT_DEG),
                   np.asarray(GAZE_LIMIT_DEG))


def gaze_shapes(gaze: np.ndarray) -> dict[str, float]:
    """The kit's eyeLook* weights that go with ``gaze``: lids follow the eyes (a lower gaze
    lowers the upper lid).  To the subject's left the left eye looks out, the right one in."""
    side, down = float(gaze[0]) / LOOK_SHAPE_DEG, float(gaze[1]) / LOOK_SHAPE_DEG
    weights = {"eyeLookDown_L": max(down, 0.0), "eyeLookDown_R": max(down, 0.0),
               "eyeLookUp_L": max(-down, 0.0), "eyeLookUp_R": max(-down, 0.0),
               "eyeLookOut_L": max(side, 0.0), "eyeLookIn_R": max(side, 0.0),
               "eyeLookIn_L": max(-side, 0.0), "eyeLookOut_R": max(-side, 0.0)}
    return {k: min(v, 1.0) for k, v in weights.items() if v > 0}


def eye_centres(vertices: np.ndarray, mesh: HeadMesh) -> dict[str, np.ndarray]:
    """Each eyeball's centre in ``vertices``: the generic centre moved by the eyeball's mean shift
    (identity and expression move an eyeball as a whole; a turn about its centre keeps it)."""
    generic = mesh.kit.basis.neutral
    return {side: eye.centre + (vertices[eye.vertices] - generic[eye.vertices]).mean(0)
            for side, eye in mesh.eyes.items()}


def turn_eyes(vertices: np.ndarray, mesh: HeadMesh, gaze: np.ndarray) -> np.ndarray:
    """``vertices`` (canonical, not posed) with each eyeball turned about its centre towards ``gaze``."""
    from app.data.simulate.camera import head_rotation

    out = np.array(vertices, dtype=float)
    # Canonical y is down: a downward gaze turns the front of the eye (+z) towards +y.
    rotation = head_rotation(float(gaze[0]), -float(gaze[1]), 0.0)
    for side, centre in eye_centres(out, mesh).items():
        eye = mesh.eyes[side].vertices
        out[eye] = (out[eye] - centre) @ rotation.T + centre
    return out


@dataclass(frozen=True)
class EyeColours:
    sclera: np.ndarray
    iris: np.ndarray
    iris_radius_mm: float
    pupil_radius_mm: float
    streak_phases: np.ndarray
    redness: float


def sample_eye_colours(rng: np.random.Generator, look: Look) -> EyeColours:
    return EyeColours(look.sclera, look.iris, float(rng.uniform(5.6, 6.2)), float(rng.uniform(1.3, 2.6)),
                      rng.uniform(0.0, 2 * np.pi, 3), float(rng.uniform(0.0, 0.5)))


def eye_albedo(generic: np.ndarray, is_iris: np.ndarray, mesh: HeadMesh, colours: EyeColours) -> np.ndarray:
    """sRGB albedo (K, 3) of eyeball points given by their generic-neutral positions (K, 3)."""
    right = generic[:, 0] < 0
    centre = np.where(right[:, None], mesh.eyes["right"].centre, mesh.eyes["left"].centre)
    offset = generic[:, :2] - centre[:, :2]
    r = np.linalg.norm(offset, axis=1)
    angle = np.arctan2(offset[:, 1], offset[:, 0])
    streaks = sum(np.sin(f * angle + phase) for f, phase in zip((7, 13, 23), colours.streak_phases)) / 3.0
    iris_r, pupil_r = colours.iris_radius_mm, colours.pupil_radius_mm
    iris = colours.iris[None] * (1.0 + 0.25 * streaks[:, None] + 0.25 * (r / iris_r)[:, None])
    limbus = np.clip((r - 0.8 * iris_r) / (0.2 * iris_r), 0.0, 1.0)[:, None]
    iris = iris * (1.0 - 0.55 * limbus)
    iris = np.where((r < pupil_r)[:, None], 0.02, iris)
    # The sclera: greyer towards the eye corners, a little red in the far corners.
    side = np.clip((r - iris_r) / 8.0, 0.0, 1.0)[:, None]
    sclera = colours.sclera[None] * (1.0 - 0.15 * side)
    sclera = sclera * (1.0 - colours.redness * side * np.array([0.25, 0.2, 0.0], np.float32))
    ring = np.clip(1.0 - np.abs(r - iris_r - 0.3) / 0.8, 0.0, 1.0)[:, None]
    sclera = sclera * (1.0 - 0.35 * ring)
    inside_iris = is_iris & (r < iris_r + 0.3)
    return np.where(inside_iris[:, None], iris, sclera).astype(np.float32)
