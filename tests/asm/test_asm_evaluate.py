"""The landmarker evaluation's figures: the shared-point error and the 17-point anchor error."""

from __future__ import annotations

import numpy as np

from app.asm.evaluation import ANCHOR_POINTS, Evaluation, point_errors, shared_points
from app.landmarks import get_layout


def _exact_face():
    """An iBUG-68 truth with outer eye corners 100 px apart and a face80 shape on its shared points."""
    rng = np.random.default_rng(4)
    ibug = get_layout("ibug68")
    truth = rng.uniform(100, 300, (ibug.n_points, 2))
    i, j = ibug.outer_eye_corners()
    truth[i], truth[j] = (150.0, 200.0), (250.0, 200.0)
    points80 = rng.uniform(100, 300, (80, 2))
    ours, theirs = shared_points("ibug68")
    points80[ours] = truth[theirs]
    return points80, truth


def _evaluation(per_point_errors) -> Evaluation:
    result = Evaluation("ibug68")
    for per_point in per_point_errors:
        result.point_errors.append(per_point)
        result.errors.append(float(per_point.mean()))
        result.start_errors.append(1.0)
        result.quality.append(0.5)
        result.detect_ms.append(1.0)
        result.search_ms.append(1.0)
    return result


def test_anchor_error_is_the_mean_over_the_17_anchor_points():
    points80, truth = _exact_face()
    moved = points80.copy()
    moved[52] += (10.0, 0.0)           # face80's nose tip: iBUG 30, one of the 17
    moved[0] += (0.0, 20.0)            # face80's first contour point: iBUG 0, shared but not an anchor
    exact, errors = point_errors(points80, truth, "ibug68"), point_errors(moved, truth, "ibug68")
    assert np.allclose(exact, 0.0)
    assert np.isclose(errors.mean(), (0.1 + 0.2) / 28)                  # both moves count in the 28
    s = _evaluation([exact, errors]).summary()
    assert s["anchor_points"] == len(ANCHOR_POINTS["ibug68"]) == 17
    # Only the nose tip's 0.1 reaches the 17-point figure: (0 + 0.1 / 17) / 2 over the two faces.
    assert np.isclose(s["anchor_error_mean"], 0.1 / 17 / 2)
    assert np.isclose(s["error_mean"], 0.3 / 28 / 2)


def test_layouts_without_anchors_report_no_anchor_error():
    result = _evaluation([np.zeros(28)])
    result.layout = "muct76"
    result.point_errors = [np.zeros(len(shared_points("muct76")[0]))]
    assert "anchor_error_mean" not in result.summary() and "error_mean" in result.summary()
