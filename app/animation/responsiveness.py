"""Does a simple user action take effect?  The presets and three small natural drags on a face.

The question a user asks of the editor on their own photo: when I apply Happy, does the
face smile; when I pull a mouth corner up a little, does it follow?  A model that judges
every face absolutely refuses both on a detected neutral that is a hair off (a brow marked
a millimetre into the eye), so this is measured on faces placed by the landmarker.

* A **preset** takes effect when it moves the face at least ``PRESET_SHARE`` as far as it
  moves the model's own mean face (mean point displacement, in eye-corner distances).
* A **FACS action unit** at intensity 1 (the editor's sliders; models trained on pairs that
  record their action units) is held to the same share of what it does to the mean face.
* A **drag** is a point pulled ``DRAG_LENGTH`` eye-corner distances in a natural direction
  (a mouth corner up and out, an inner brow up, the chin down); it takes effect when the
  point follows at least ``DRAG_SHARE`` of the way (its displacement projected on the drag).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.landmarks import get_layout

PRESET_SHARE = 0.5
DRAG_SHARE = 0.7
DRAG_LENGTH = 0.05
_UP_OUT = np.array([1.0, -1.0]) / np.sqrt(2.0)  # in the eye frame: x towards the subject's left, y down
# Small natural drags: (name, anatomical point, direction in the eye frame of a subject's-left point).
SIMPLE_DRAGS = (
    ("mouth corner up and out (right)", "mouth_right", _UP_OUT * (-1, 1)),
    ("mouth corner up and out (left)", "mouth_left", _UP_OUT),
    ("inner brow up (right)", "right_brow_inner", np.array([0.0, -1.0])),
    ("inner brow up (left)", "left_brow_inner", np.array([0.0, -1.0])),
    ("chin down", "chin", np.array([0.0, 1.0])),
)


@dataclass(frozen=True)
class ActionResult:
    """How far one action took effect: ``share`` of what it should do (1 = fully)."""

    action: str
    share: float
    required: float

    @property
    def took_effect(self) -> bool:
        return bool(self.share >= self.required)


def mean_motion(face: np.ndarray, neutral: np.ndarray, layout) -> float:
    """Mean point displacement of ``face`` from ``neutral``, in the neutral's eye-corner distances."""
    lay = get_layout(layout)
    return float(np.linalg.norm(face - neutral, axis=1).mean() / lay.eye_corner_distance(neutral))


def drag_targets(neutral: np.ndarray, layout) -> list[tuple[str, int, np.ndarray]]:
    """The simple drags on ``neutral``: (name, point index, target position in pixels)."""
    lay = get_layout(layout)
    frame = lay.eye_frame(neutral)
    back = frame.inverse()
    out = []
    for name, point, direction in SIMPLE_DRAGS:
        if point not in lay.anatomy:
            continue
        index = lay.anatomy[point]
        moved = frame.apply(neutral[index][None]) + DRAG_LENGTH * direction
        out.append((name, index, back.apply(moved)[0]))
    return out


def preset_reference(model, labels=None) -> dict[str, float]:
    """How far each preset moves the model's mean face (the yardstick of ``PRESET_SHARE``)."""
    mean = model.mean_neutral()
    return {label: mean_motion(model.expression(mean, label), mean, model.layout_)
            for label in (labels or model.labels_)}


def action_unit_face(model, neutral: np.ndarray, au: int, propagate=None) -> np.ndarray:
    """``neutral`` with action unit ``au`` at intensity 1, as the editor's slider makes it."""
    targets = model.au_targets(neutral, {au: 1.0})
    return (propagate or model.propagate)(neutral, targets) if targets else np.asarray(neutral, dtype=float)


def action_unit_reference(model) -> dict[int, float]:
    """How far each learned action unit moves the model's mean face (none for a model
    trained on pairs without action units)."""
    mean = model.mean_neutral()
    return {au: mean_motion(action_unit_face(model, mean, au), mean, model.layout_)
            for au in getattr(model, "action_units_", ())}


def respond(model, neutral: np.ndarray, reference: dict[str, float], propagate=None,
            au_reference: dict[int, float] | None = None) -> list[ActionResult]:
    """Every preset of ``reference``, every action unit of ``au_reference`` and every simple
    drag, applied to ``neutral``.

    ``propagate(neutral, controls) -> face`` is the solver under test for drags and action
    units (default: the model's own ``propagate``); presets go through ``model.expression``.
    """
    lay = model.layout_
    propagate = propagate or model.propagate
    results = []
    for label, yardstick in reference.items():
        moved = mean_motion(model.expression(neutral, label), neutral, lay)
        results.append(ActionResult(f"preset {label}", moved / yardstick if yardstick > 0 else 1.0, PRESET_SHARE))
    for au, yardstick in (au_reference or {}).items():
        moved = mean_motion(action_unit_face(model, neutral, au, propagate), neutral, lay)
        results.append(ActionResult(f"action unit AU{au}", moved / yardstick if yardstick > 0 else 1.0, PRESET_SHARE))
    for name, index, target in drag_targets(neutral, lay):
        face = propagate(neutral, {index: target})
        wanted = target - neutral[index]
        share = float(np.dot(face[index] - neutral[index], wanted) / np.dot(wanted, wanted))
        results.append(ActionResult(f"drag {name}", share, DRAG_SHARE))
    return results


def responsiveness(model, neutrals, progress=None) -> dict:
    """Share of (face, action) cases that did not take effect, overall and per action."""
    reference, au_reference = preset_reference(model), action_unit_reference(model)
    per_action: dict[str, list[float]] = {}
    failed = total = 0
    for k, neutral in enumerate(neutrals):
        for r in respond(model, np.asarray(neutral, dtype=float), reference, au_reference=au_reference):
            per_action.setdefault(r.action, []).append(r.share)
            failed += not r.took_effect
            total += 1
        if progress:
            progress(k + 1, len(neutrals))
    required = {a: (DRAG_SHARE if a.startswith("drag") else PRESET_SHARE) for a in per_action}
    return {"faces": len(neutrals), "cases": total, "failed": failed,
            "failed_share": failed / total if total else 0.0,
            "actions": {a: {"failed_share": float(np.mean(np.asarray(s) < required[a])),
                            "median_share": float(np.median(s))} for a, s in per_action.items()}}
