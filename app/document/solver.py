"""The expression model as the editor uses it: thread-safe, timed, warmed up.

The model caches compiled solves in plain dicts, so the editor's threads (the
view, a background export, the warm-up) take turns through one lock.  The time
of the last solve is kept for the status bar.
"""

from __future__ import annotations

import threading
import time

import numpy as np

PRESET_CONTROLS = "paper15"     # the points a preset drags (the paper's 15 controls, Sect. 5.4)


def _action_unit(label: str) -> int | None:
    """12 for a mix's "au12", None for an expression's label."""
    return int(label[2:]) if label.startswith("au") and label[2:].isdigit() else None


class ModelSolver:
    """``propagate`` and ``mix_controls`` for ``app.document.commands``.

    Parameters
    ----------
    model : ExpressionModel, default ``app.animation.default_model()``
    """

    def __init__(self, model=None):
        if model is None:
            from app.animation import default_model

            model = default_model()
        self.model = model
        self.lock = threading.RLock()
        self.last_ms = 0.0

    def propagate(self, neutral, controls: dict, method: str):
        """The ``app.animation.Propagation`` of ``controls`` on ``neutral`` by ``method``."""
        with self.lock:
            t = time.perf_counter()
            out = self.model.propagator(method).propagate(neutral, controls)
            self.last_ms = (time.perf_counter() - t) * 1000.0
        return out

    def mix_controls(self, neutral, mix) -> dict:
        """The drags that stand for a ``Mix`` of trained expressions and action units on this
        face.  Each part's motion, mapped into this person's frame and scaled by its weight, is
        added to the face as it is (``ExpressionModel.preset_targets``, ``au_targets``); the
        motions of the parts add up, as shape keys do.  Every part is read at the same points —
        the paper's 15 controls and the points the mix's action units move most
        (``ExpressionModel.au_controls``) — so the sum is each point's whole motion.  The targets
        are affine in the weight (the person's frame does not depend on it), so the sum is taken
        over the parts' displacements.  They are the mix's full targets: when a part of the face
        cannot follow them, the propagation holds it back and says so, as for the user's own drags."""
        neutral = np.asarray(neutral, dtype=float)
        total: dict[int, np.ndarray] = {}
        with self.lock:
            units = {_action_unit(label): weight for label, weight in mix.parts if _action_unit(label)}
            controls = self.model.au_controls(units, PRESET_CONTROLS) if units else PRESET_CONTROLS
            for label, weight in mix.parts:
                unit = _action_unit(label)
                targets = (self.model.au_targets(neutral, {unit: float(weight)}, controls) if unit
                           else self.model.preset_targets(neutral, label, float(weight), controls))
                for i, p in targets.items():
                    total[int(i)] = total.get(int(i), 0.0) + (np.asarray(p, dtype=float) - neutral[int(i)])
        return {i: tuple(float(v) for v in neutral[i] + d) for i, d in sorted(total.items())}

    def action_units(self) -> tuple[str, ...]:
        """The FACS action units the model has learned mean motions for, as a mix names them
        ("au1", "au12", …); none for a model trained on pairs that record no action units."""
        return tuple(f"au{n}" for n in sorted(getattr(self.model, "action_units_", ())))

    def labels(self) -> tuple[str, ...]:
        from app.animation import model_labels

        return model_labels(self.model)

    def describe(self) -> dict:
        return self.model.describe()

    def mean_face(self, width: int, height: int) -> np.ndarray:
        """The model's mean neutral face, placed in the middle of a ``width`` x ``height`` photo."""
        mean = self.model.mean_neutral()
        scale = 0.22 * min(width, height * 0.9)      # outer eye corners ~ a fifth of the photo apart
        return mean * scale + np.array([0.5 * width, 0.42 * height])

    def warm_up(self, neutral, methods) -> None:
        """Compile each method's solves for this face once, so the first drag is not slow."""
        neutral = np.asarray(neutral, dtype=float)
        for method in methods:
            with self.lock:
                self.model.propagate(neutral, {60: neutral[60] + (0.5, -0.5)}, method=method)
        if len(neutral) == 80:
            # a brow pulled through its eye: the guard's line search is made (and its code loaded)
            # now, not on the first drag the guard holds back
            with self.lock:
                self.model.propagate(neutral, {19: neutral[39] + 0.5 * (neutral[39] - neutral[19])})
