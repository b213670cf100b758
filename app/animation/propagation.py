"""What a propagation did: the face, how far it follows the drags, whether it is natural.

``Propagator.propagate`` (``app.animation.propagator``) returns one; the sweeps that make the face
are ``app.animation.sweeps``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Propagation:
    """What a propagation did.

    Attributes
    ----------
    face : (N, 2) array, the propagated face in the neutral's pixels
    followed : float
        The share of the drag the face follows: 1 when the drag is natural, less when the
        guard held it back (the controls moved that fraction of the way to their targets).
    natural : bool or None
        Whether the face is natural for the neutral; None when the method is not guarded.
    reasons : tuple of str
        Why the whole drag was refused (``naturalness.REASONS``); empty when it was not.
    sweeps : int
        Propagation sweeps made (1 for the compiled fixed point and single-node methods).
    """

    face: np.ndarray
    followed: float = 1.0
    natural: bool | None = None
    reasons: tuple[str, ...] = ()
    sweeps: int = 0

    @property
    def held_back(self) -> bool:
        return self.followed < 1.0
