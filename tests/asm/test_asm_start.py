"""The start model: the start shape follows the five points' similarity and their configuration."""

from __future__ import annotations

import numpy as np
import pytest

from app.asm.detect import Detection
from app.asm.start import StartModel
from app.geometry import Similarity

FIVE = [39, 48, 52, 60, 66]      # face80's pupils, nose tip and mouth corners: where the five points sit


def _face(rng, smile: float, turn: float) -> np.ndarray:
    """A face80-sized toy shape: a fixed random layout whose mouth corners spread with ``smile``
    and whose contour and nose tip shift sideways with ``turn``."""
    base = np.random.default_rng(99).uniform(-1, 1, (80, 2))
    shape = base.copy()
    shape[[60, 66], 0] += np.array([-1.0, 1.0]) * smile
    shape[:15, 0] += turn
    shape[52, 0] += 0.5 * turn
    return shape + rng.normal(0.0, 0.01, shape.shape)


def _posed(shape, angle_deg, scale, shift) -> tuple[np.ndarray, Similarity]:
    a = np.radians(angle_deg)
    pose = Similarity(np.float64(scale * np.cos(a)), np.float64(scale * np.sin(a)), np.asarray(shift, float))
    return pose.apply(shape), pose


def _detection(shape) -> Detection:
    return Detection((0.0, 0.0, 1.0, 1.0), shape[FIVE].copy(), 0.9)


@pytest.fixture(scope="module")
def model():
    rng = np.random.default_rng(1)
    shapes, detections = [], []
    for _ in range(300):
        face = _face(rng, rng.uniform(0, 0.3), rng.uniform(-0.3, 0.3))
        posed, _ = _posed(face, rng.uniform(-30, 30), rng.uniform(50, 150), rng.uniform(100, 400, 2))
        shapes.append(posed)
        detections.append(_detection(posed))
    detections[5] = None                                     # a face the detector missed is left out
    return StartModel().fit(detections, np.array(shapes))


def test_scale_roll_and_position_come_from_the_five_points(model):
    face = _face(np.random.default_rng(2), 0.15, 0.0)
    for angle, scale, shift in ((0, 80, (200, 200)), (40, 120, (300, 150)), (-35, 60, (90, 400))):
        posed, pose = _posed(face, angle, scale, shift)
        start = model.place(_detection(posed))
        # Within a few percent of the face's size, whatever its pose (the toy faces' noise is 1 %).
        assert np.abs(start - posed).max() < 0.06 * scale


def test_the_five_points_configuration_moves_the_parts(model):
    """A wider mouth and a turned head (the nose tip off the eyes' midline) move the mouth and the
    contour of the start, which a similarity alone could not."""
    rng = np.random.default_rng(3)
    for smile, turn in ((0.0, -0.25), (0.3, 0.25)):
        posed, _ = _posed(_face(rng, smile, turn), 10, 100, (250, 250))
        start = model.place(_detection(posed))
        contour_error = np.abs(start[:15, 0] - posed[:15, 0]).mean()
        assert contour_error < 0.1 * abs(turn) * 100
        mouth = np.linalg.norm(start[66] - start[60])
        assert abs(mouth - np.linalg.norm(posed[66] - posed[60])) < 5.0


def test_arrays_round_trip(model):
    again = StartModel.from_arrays(model.to_arrays("start_"), "start_")
    d = _detection(_posed(_face(np.random.default_rng(4), 0.1, 0.1), 5, 90, (100, 100))[0])
    np.testing.assert_allclose(again.place(d), model.place(d))
    assert again.count_ == model.count_ == 299
    arrays = model.to_arrays("start_")
    arrays["start_weights"] = arrays["start_weights"][:, :-2]
    with pytest.raises(ValueError, match="expected"):
        StartModel.from_arrays(arrays, "start_")


def test_too_few_detections_is_a_clear_error():
    with pytest.raises(ValueError, match="found only 2 of 4"):
        face = _face(np.random.default_rng(5), 0, 0)
        StartModel().fit([None, _detection(face), None, _detection(face)], np.array([face] * 4))
