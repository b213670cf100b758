"""Colours of the parts that are not skin: the mouth's inside, the teeth, the cups behind the eyes.

Albedo only (sRGB, BGR order); their darkness deep in the mouth comes from the
ambient occlusion measured with the jaw open (``shading.py``), as in a photo,
not from painting.  Teeth range from white to yellowish grey; the tongue and
gums are a wet pink, the back of the mouth a dark red.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.data.simulate.render.look import bgr


@dataclass(frozen=True)
class MouthColours:
    teeth: np.ndarray
    gums: np.ndarray
    socket: np.ndarray
    eye_socket: np.ndarray


def sample_mouth_colours(rng: np.random.Generator, skin: np.ndarray) -> MouthColours:
    teeth = np.array([0.86, 0.82, 0.70]) * rng.uniform(0.7, 1.0) + rng.uniform(0.0, 0.08)
    gums = np.array([0.70, 0.34, 0.34]) * rng.uniform(0.7, 1.0)
    socket = np.array([0.38, 0.13, 0.12]) * rng.uniform(0.5, 1.0)
    tone = float(np.mean(skin))        # darker skin, darker gums
    # The cups behind the eyes show only through the pupils: black, as the pupil is.
    return MouthColours(bgr(np.clip(teeth, 0, 1)), bgr(gums * (0.6 + 0.5 * tone)), bgr(socket),
                        np.full(3, 0.02, np.float32))
