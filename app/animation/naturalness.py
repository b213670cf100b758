"""What a natural face is, and the closest natural face to an unnatural drag (Figs. 6, 8).

A face is *natural* when

* at every node of the tree, its motion lies within the motion prior's learned
  range: every normalised coefficient ``b_i / sqrt(lambda_i)`` lies within
  ``BOUND_MARGIN`` times the lowest and highest values training motions reached
  at that node (a one-sided mode such as the jaw drop stays one-sided; models
  learned from fewer pairs get a wider margin, ``bound_margin``), and
* it is anatomically ordered: brows above the eyes, lids and lips not crossed,
  the jaw not folded (``app.landmarks.plausibility``).

Where the MAP presses closed lips or lids slightly through each other (an upper
inner-lip point a hair below its lower partner), the two points are put where
they touch -- their midpoint -- as real tissue would (``resolve_contacts``); the
outer lip line, the brows and the jaw get no such help.

The linear MAP meets every control, natural or not.  When its answer is not
natural, the drag is followed only as far as the face stays natural: the largest
fraction of the way from the neutral positions to the targets, found by
bisection.  Natural drags are untouched; an unnatural one yields the natural face
closest to it along the drag.  Because the propagation is an affine map of the
control displacements (``CompiledPropagation``), each step of the search is one
matrix-vector product and a test: a few milliseconds for the whole search.
"""

from __future__ import annotations

import numpy as np

from app.landmarks import get_layout
from app.landmarks.plausibility import face_frame, violations

CONTACTS = ("inner_lips", "right_lids", "left_lids")

BOUND_MARGIN = 1.25
# The extremes of n Gaussian samples grow like sqrt(2 ln n): a model learned from few
# pairs has seen narrower ranges, so its margin widens by sqrt(ln N_REF / ln n).
MARGIN_REFERENCE_SAMPLES = 5000
FRACTION_STEPS = 10       # bisection steps: the fraction of the drag is found to 0.1 %


def bound_margin(n_samples: int) -> float:
    """How far beyond the training range a coefficient may go, for a prior learned from n samples."""
    n = max(int(n_samples), 3)
    return BOUND_MARGIN * max(1.0, float(np.sqrt(np.log(MARGIN_REFERENCE_SAMPLES) / np.log(n))))


class PriorBounds:
    """The prior half of the test for one neutral face, as one linear map.

    For node n with frame x -> M x + t, its motion coefficients are
    b = Phi^T ((I x M) (face - neutral)[n] - mean) (the translation cancels), so all
    nodes' normalised coefficients b_i / sqrt(lambda_i) are ``K @ (face - neutral) - o``
    for a stacked matrix K built once per face.
    """

    def __init__(self, nodes: dict, frames, n_points: int):
        rows, offsets, lows, highs = [], [], [], []
        for name, node in nodes.items():
            t = frames.forward[name]
            a, b = float(t.a), float(t.b)
            m = np.array([[a, -b], [b, a]])
            scale = 1.0 / np.sqrt(node.motion.eigenvalues_)
            phi_t = node.motion.components_.T * scale[:, None]              # (m, D)
            k_node = (phi_t.reshape(len(scale), -1, 2) @ m).reshape(len(scale), -1)
            full = np.zeros((len(scale), 2 * n_points))
            cols = np.ravel(np.column_stack([2 * node.indices, 2 * node.indices + 1]))
            full[:, cols] = k_node
            rows.append(full)
            offsets.append(phi_t @ node.motion.mean_)
            margin = bound_margin(node.motion.n_samples_)
            lows.append(margin * node.motion_low)
            highs.append(margin * node.motion_high)
        self.matrix = np.vstack(rows)
        self.offset = np.concatenate(offsets)
        self.low = np.concatenate(lows)
        self.high = np.concatenate(highs)

    def within(self, neutral: np.ndarray, face: np.ndarray) -> bool:
        z = self.matrix @ (face - neutral).reshape(-1) - self.offset
        return bool(np.all((z >= self.low) & (z <= self.high)))


def resolve_contacts(face: np.ndarray, layout) -> np.ndarray:
    """Opposing inner-lip and lid points that crossed are moved to where they touch."""
    lay = get_layout(layout)
    pairs = np.array([p for name in CONTACTS for p in lay.opposing.get(name, ())], dtype=np.intp).reshape(-1, 2)
    if not len(pairs):
        return face
    frame = face_frame(face, lay)
    crossed = frame[pairs[:, 0], 1] > frame[pairs[:, 1], 1]
    if not np.any(crossed):
        return face
    out = face.copy()
    upper, lower = pairs[crossed, 0], pairs[crossed, 1]
    middle = 0.5 * (face[upper] + face[lower])
    out[upper] = middle
    out[lower] = middle
    return out


def is_natural(bounds: PriorBounds, layout, neutral: np.ndarray, face: np.ndarray) -> bool:
    if not bounds.within(neutral, face):
        return False
    return not any(violations(face, layout).values())


def closest_natural(solve, natural, steps: int = FRACTION_STEPS) -> tuple[np.ndarray, float]:
    """The face of the largest fraction t in [0, 1] of the drag for which ``solve(t)`` is ``natural``.

    ``solve(t)`` propagates with every control moved the fraction t of the way from its
    neutral position to its target.  Found by bisection; returns the face and t.
    """
    face = solve(1.0)
    if natural(face):
        return face, 1.0
    lo, hi = 0.0, 1.0
    best, best_t = None, 0.0
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        candidate = solve(mid)
        if natural(candidate):
            lo, best, best_t = mid, candidate, mid
        else:
            hi = mid
    if best is None:
        best = solve(0.0)
    return best, best_t
