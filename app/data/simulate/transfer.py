"""Expression geometries for a real face from the simulator, for tests, benchmarks and pictures.

To test and measure the sketch without the expression model, an expression of a given
neutral face is made by transferring a simulated person's motion: the simulated neutral and expression faces are
projected with the same camera, the motion (expression - neutral) is rotated and
scaled by the similarity that takes the simulated eye corners onto the target's,
and added to the target's landmarks.
"""

from __future__ import annotations

import numpy as np

from app.geometry import similarity_from_two_points
from app.landmarks import get_layout
from app.errors import check_choice


def simulated_motion(label: str, intensity: float = 1.0, seed: int = 0):
    """``(neutral, expression)`` (80, 2) of one simulated person, same camera, no marking noise."""
    from app.data.pairs import EXPRESSIONS
    from app.data.simulate.camera import project
    from app.data.simulate.generator import sample_person

    check_choice(label, EXPRESSIONS, "expression")
    rng = np.random.default_rng(seed)
    person = sample_person(rng)
    camera = person.camera
    neutral = project(person.identity.points3d, camera)
    expression = project(person.expression_points3d(label, float(intensity), rng), camera)
    return neutral, expression


def transfer_expression(target_neutral: np.ndarray, label: str, intensity: float = 1.0,
                        seed: int = 0) -> np.ndarray:
    """``target_neutral`` (80, 2) plus a simulated person's ``label`` motion, aligned by the outer eye corners."""
    target = np.asarray(target_neutral, dtype=float)
    neutral, expression = simulated_motion(label, intensity, seed)
    a, b = get_layout("face80").outer_eye_corners()
    align = similarity_from_two_points(neutral[a], neutral[b], target[a], target[b])
    return target + align.apply_vectors(expression - neutral)
