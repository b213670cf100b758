"""The training renders' geometry: where photo annotators put the points."""

from __future__ import annotations

import numpy as np

from app.asm.render import face as render
from app.data.simulate.generator import sample_person


def test_photo_convention_moves_brow_ends_and_inner_eye_corners_outwards_or_inwards():
    person = sample_person(np.random.default_rng(4))
    p = person.identity.points3d
    q = render.photo_convention(p)
    moved = np.abs(q - p).max(1) > 1e-9
    for idx, inner, outer in render.BROWS:
        side = np.sign(p[outer, 0] - p[inner, 0])           # + towards the brow's outer end
        assert np.isclose((q[outer, 0] - p[outer, 0]) * side, render.BROW_OUTER_SHIFT_MM)
        assert np.isclose((q[inner, 0] - p[inner, 0]) * side, render.BROW_INNER_SHIFT_MM)
    for idx, inner, outer in render.EYES:
        side = np.sign(p[outer, 0] - p[inner, 0])
        # The inner corner moves towards the outer one (laterally); the outer corner stays.
        assert np.isclose((q[inner, 0] - p[inner, 0]) * side, render.EYE_INNER_SHIFT_MM)
        assert np.allclose(q[outer], p[outer])
    changed = set(np.flatnonzero(moved))
    allowed = {i for group in (render.BROWS, render.EYES) for idx, _, _ in group for i in idx}
    assert changed <= allowed and len(changed) > 8
    assert np.allclose(q[:, 1:], p[:, 1:])                  # only x moves

