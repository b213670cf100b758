"""What a natural face is, and the closest natural face to an unnatural drag (Figs. 6, 8).

A face is *natural* when

* at every node of the tree, its motion lies within the motion prior's learned
  range: no coefficient exceeds ``BOUND_MARGIN`` times the largest
  ``|b_i| / sqrt(lambda_i)`` that any training motion reached at that node, and
* it is anatomically ordered: brows above the eyes, lids and lips not crossed,
  the jaw not folded (``app.landmarks.plausibility``).

The linear MAP meets every control, natural or not.  When its answer is not
natural, the posterior is *tempered*: the control variance S_IC at the controls
is scaled up by a factor found by bisection (in log scale) until the face is
natural again.  Natural drags are untouched; an unnatural one yields the
natural face that is closest to meeting it along that path.
"""

from __future__ import annotations

import numpy as np

from app.landmarks.plausibility import violations

BOUND_MARGIN = 1.25
MAX_TEMPER = 1e4          # beyond this the controls are as weak as the neutral evidence
TEMPER_STEPS = 8


def node_extremities(nodes: dict, frames, neutral: np.ndarray, face: np.ndarray) -> dict[str, float]:
    """Per node: max |b_i| / sqrt(lambda_i) of the face's motion, relative to the node's bound."""
    out = {}
    for name, node in nodes.items():
        t = frames.forward[name]
        motion = (t.apply(face[node.indices]) - t.apply(neutral[node.indices])).reshape(-1)
        out[name] = float(node.motion_extremity(motion)) / node.motion_bound
    return out


def is_natural(nodes: dict, frames, layout, neutral: np.ndarray, face: np.ndarray) -> bool:
    if any(v > BOUND_MARGIN for v in node_extremities(nodes, frames, neutral, face).values()):
        return False
    return not any(violations(face, layout).values())


def closest_natural(solve, natural, start: float = 1.0) -> tuple[np.ndarray, float]:
    """Smallest tempering factor f >= ``start`` whose face ``solve(f)`` is ``natural``.

    ``solve(f)`` propagates with the control variance scaled by ``f``; returns the face
    and the factor used.
    """
    face = solve(start)
    if natural(face):
        return face, start
    lo, hi = np.log(start), np.log(MAX_TEMPER)
    best, best_f = None, MAX_TEMPER
    for _ in range(TEMPER_STEPS):
        mid = 0.5 * (lo + hi)
        candidate = solve(float(np.exp(mid)))
        if natural(candidate):
            hi, best, best_f = mid, candidate, float(np.exp(mid))
        else:
            lo = mid
    if best is None:
        best = solve(MAX_TEMPER)
    return best, best_f
