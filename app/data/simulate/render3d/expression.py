"""What a rendered head's face does: an EMFACS expression of the person, laughs, talk, blinks, gaze.

The expression comes from the person's own style (``person.Person.expression``,
as in the expression database); photos show more than the six prototypes, so on
top of it some renders laugh with the jaw dropped and the teeth bared, some are
caught mid-word (the kit's mouth shapes at random small weights), some blink
or squint, and the eyes look about (``eyes.sample_gaze``, with the lids
following).  Frequencies as the 2-D renderer's: people smile in photos more
than they make any other face.
"""

from __future__ import annotations

import numpy as np

from app.data.pairs import EXPRESSIONS
from app.data.simulate.ict.facs import MAX_REVERSAL, MAX_WEIGHT
from app.data.simulate.ict.person import Person
from app.data.simulate.render3d.eyes import gaze_shapes, sample_gaze

_OTHERS = tuple(label for label in EXPRESSIONS if label != "happy")
LABEL_SHARES = {"neutral": 0.3, "happy": 0.3} | {label: 0.4 / len(_OTHERS) for label in _OTHERS}
LAUGH_SHARE = 0.35          # of the smiles: the jaw dropped, the upper lip raised off the teeth
TALK_SHARE = 0.25           # of all renders: the mouth caught in a word
TALK_SHAPES = ("jawOpen", "mouthFunnel", "mouthPucker", "mouthClose", "mouthLeft", "mouthRight",
               "mouthRollLower", "mouthRollUpper", "mouthShrugUpper", "mouthLowerDown_L", "mouthLowerDown_R",
               "mouthStretch_L", "mouthStretch_R", "mouthPress_L", "mouthPress_R", "jawForward")
BLINK_SHARE = 0.06


def _add(weights: dict, name: str, value: float) -> None:
    weights[name] = weights.get(name, 0.0) + float(value)


def sample_expression(rng: np.random.Generator, person: Person) -> tuple[str, float, dict, np.ndarray]:
    """``(label, intensity, the kit's shape weights, gaze (sideways, down) in degrees)``."""
    labels = list(LABEL_SHARES)
    label = str(rng.choice(labels, p=[LABEL_SHARES[k] for k in labels]))
    intensity = 0.0 if label == "neutral" else float(rng.uniform(0.2, 1.1))
    weights = {} if label == "neutral" else dict(person.expression(label, intensity, rng)[1])
    if label == "happy" and rng.random() < LAUGH_SHARE:
        _add(weights, "jawOpen", rng.uniform(0.15, 0.55) * intensity)
        for side in ("_L", "_R"):
            _add(weights, "mouthUpperUp" + side, rng.uniform(0.1, 0.6) * intensity)
            _add(weights, "cheekSquint" + side, rng.uniform(0.0, 0.4) * intensity)
    if rng.random() < TALK_SHARE:
        for name in rng.choice(TALK_SHAPES, size=int(rng.integers(1, 4)), replace=False):
            _add(weights, str(name), rng.uniform(0.05, 0.5))
    if rng.random() < BLINK_SHARE:
        closed = rng.uniform(0.3, 1.0)
        for side in ("_L", "_R"):
            _add(weights, "eyeBlink" + side, closed * rng.uniform(0.85, 1.0))
    gaze = sample_gaze(rng)
    for name, value in gaze_shapes(gaze).items():
        _add(weights, name, value)
    weights = {k: float(np.clip(v, -MAX_REVERSAL, MAX_WEIGHT)) for k, v in weights.items()}
    return label, intensity, weights, gaze
