"""The training renders' geometry: where photo annotators put the points."""

from __future__ import annotations

import numpy as np

from app.data.simulate.render import face as render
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


def test_photo_labels_move_the_labels_down_and_leave_the_painting(monkeypatch):
    from app.landmarks import get_layout

    drops = dict(render.LABEL_DROP_MM)
    shifted = render.render_face(np.random.default_rng(7), eye_corner_px=93.0)
    monkeypatch.setattr(render, "LABEL_DROP_MM", {})
    painted = render.render_face(np.random.default_rng(7), eye_corner_px=93.0)
    assert np.array_equal(shifted.image, painted.image)
    names = get_layout("face80").point_names
    moved = {names[i] for i in np.flatnonzero(np.abs(shifted.points - painted.points).max(1) > 1e-6)}
    assert moved == set(drops)
    # About 1 px per mm at a 93 px eye-corner distance, down the (slightly turned) face.
    sub = names.index("subnasale")
    step = shifted.points[sub] - painted.points[sub]
    assert 0.7 * drops["subnasale"] < np.linalg.norm(step) < 1.3 * drops["subnasale"] and step[1] > 0
