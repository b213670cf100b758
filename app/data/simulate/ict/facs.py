"""FACS action units as weights of the ICT kit's expression shapes.

The kit's README maps action units to its shapes (ARKit names; ``_L``/``_R`` are
the subject's sides): AU1 browInnerUp, AU2 browOuterUp, AU4 browDown, AU5 eyeWide,
AU6 cheekSquint, AU7 eyeSquint, AU9 noseSneer, AU10 mouthShrugUpper, AU12
mouthSmile, AU15 mouthFrown, AU16 mouthLowerDown, AU17 mouthShrugLower, AU20
mouthStretch, AU24 mouthPress, AU27 jawOpen.  Three action units the EMFACS
prototypes need have no shape of their own and are mixed from neighbours:
AU23 lip tightener (the lips pressed and drawn in: mouthPress and some
mouthPucker), AU25 lips part (the lower lip drawn down, the upper lifted:
mouthLowerDown and mouthShrugUpper) and AU26 jaw drop (a relaxed jawOpen, a third
of AU27's).

``AMPLITUDE`` scales each action unit's shapes so that intensity 1 is a
prototype's apex; those of AU 4, 6, 12, 17, 23, 24, 25 and 26 were calibrated
against the mean smile and anger motion of the AR pairs (``mien data calibrate
--source ict``), as the anthropometric source's were; the others are 1, the
shape as scanned.  ``PERSONAL_MIX`` is how one person's action differs from the
scanned performer's: a share (uniform, up to the number given) of related
shapes mixed into it, drawn once per person.
"""

from __future__ import annotations

import numpy as np

SIDES = ("_R", "_L")   # the order of a style's (right, left) side weights
ACTION_UNIT_SHAPES: dict[int, dict[str, float]] = {
    1: {"browInnerUp": 1.0}, 2: {"browOuterUp": 1.0},
    4: {"browDown": 1.0, "browInnerUp": -0.85, "browOuterUp": -0.25}, 5: {"eyeWide": 1.0},
    6: {"cheekSquint": 1.0}, 7: {"eyeSquint": 1.0}, 9: {"noseSneer": 1.0}, 10: {"mouthShrugUpper": 1.0},
    12: {"mouthSmile": 1.0}, 15: {"mouthFrown": 1.0}, 16: {"mouthLowerDown": 1.0},
    17: {"mouthShrugLower": 1.0, "mouthRollLower": -1.0},
    20: {"mouthStretch": 1.0}, 23: {"mouthPress": 0.5, "mouthPucker": 0.4}, 24: {"mouthPress": 1.0},
    25: {"mouthLowerDown": 0.8, "mouthShrugUpper": 0.4}, 26: {"jawOpen": 0.3}, 27: {"jawOpen": 0.9},
}
AMPLITUDE = {1: 1.0, 2: 1.0, 4: 0.3, 5: 1.0, 6: 0.3, 7: 1.0, 9: 1.0, 10: 1.0, 12: 0.75, 15: 1.0, 16: 1.0,
             17: 0.4, 20: 1.0, 23: 1.25, 24: 0.2, 25: 0.5, 26: 1.25, 27: 1.0}
PERSONAL_MIX: dict[int, dict[str, float]] = {
    1: {"browOuterUp": 0.2}, 2: {"browInnerUp": 0.2}, 4: {"eyeSquint": 0.2, "noseSneer": 0.1},
    5: {"browInnerUp": 0.1}, 6: {"cheekRaiser": 0.3, "eyeSquint": 0.1}, 7: {"cheekSquint": 0.15},
    9: {"mouthUpperUp": 0.2}, 10: {"mouthUpperUp": 0.3},
    12: {"mouthDimple": 0.2, "mouthStretch": 0.15},
    15: {"mouthStretch": 0.15, "mouthLowerDown": 0.15}, 16: {"mouthFunnel": 0.1},
    17: {"mouthPress": 0.2, "mouthRollLower": 0.1}, 20: {"mouthFrown": 0.2, "mouthLowerDown": 0.15},
    23: {"mouthRollLower": 0.15, "mouthRollUpper": 0.15}, 24: {"mouthRollLower": 0.15, "mouthRollUpper": 0.15},
    25: {"mouthUpperUp": 0.2}, 26: {"jawForward": 0.1}, 27: {"mouthStretch": 0.2},
}
MAX_WEIGHT = 1.5    # the kit's shapes are scanned at weight 1; a little beyond is still a face
MAX_REVERSAL = 1.0  # ... and a little of a shape's reverse (a brow lowered, a lip everted)


def shape_names() -> tuple[str, ...]:
    """Every kit shape an action unit or a personal mix uses, with its sides."""
    bases = {name for table in (ACTION_UNIT_SHAPES, PERSONAL_MIX) for shapes in table.values() for name in shapes}
    return tuple(sorted(n for base in bases for n in sided(base)))


def sided(base: str) -> tuple[str, ...]:
    """The kit's names of a shape: ``(base_R, base_L)`` for a sided one, ``(base,)`` otherwise."""
    return tuple(base + s for s in SIDES) if base in SIDED_SHAPES else (base,)


SIDED_SHAPES = {"browDown", "browInnerUp", "browOuterUp", "cheekSquint", "cheekRaiser", "eyeSquint", "eyeWide",
                "noseSneer", "mouthSmile", "mouthFrown", "mouthLowerDown", "mouthStretch", "mouthPress",
                "mouthDimple", "mouthUpperUp"}


def sample_mix(rng: np.random.Generator) -> dict[int, dict[str, float]]:
    """One person's mix: {au: {shape: share}} (see ``PERSONAL_MIX``)."""
    return {au: {shape: float(rng.uniform(0.0, most)) for shape, most in mix.items()}
            for au, mix in sorted(PERSONAL_MIX.items())}


def shape_weights(units: dict, mix: dict | None = None) -> dict[str, float]:
    """The kit's shape weights of action units ``{au: (level, (right, left))}`` (``Style.expressed``)."""
    weights: dict[str, float] = {}
    for au, (level, side) in units.items():
        shapes = dict(ACTION_UNIT_SHAPES[au])
        for shape, share in (mix or {}).get(au, {}).items():
            shapes[shape] = shapes.get(shape, 0.0) + share
        for base, share in shapes.items():
            names = sided(base)
            sides = side if len(names) == 2 else (0.5 * (side[0] + side[1]),)
            for name, s in zip(names, sides):
                weights[name] = weights.get(name, 0.0) + AMPLITUDE[au] * level * share * s
    return {name: float(np.clip(w, -MAX_REVERSAL, MAX_WEIGHT)) for name, w in weights.items()}
