"""Evaluation protocols of the paper's experiments (Sect. 5): accuracy, Fig. 7 sweep, wild drags.

Accuracy: train on the training folds (never a test subject), place the controls
at the test pair's true expression positions (the expression aligned to its
neutral by the eye corners), predict every point, and score the mean distance
over the points that are not controls divided by the neutral's outer-eye-corner
distance (NME, a fraction).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from app.animation.methods import METHODS
from app.animation.model import ExpressionModel
from app.animation.normalization import align_expressions
from app.data.pairs import PairsArchive
from app.landmarks import get_layout
from app.landmarks.plausibility import CHECKS, violations

DEFAULT_METHODS = METHODS
# Order in which controls are added for ``--controls N`` and the Fig. 7 sweep: the points a
# user drags first (mouth, then brows, lids, chin), as far as the layout has them.
CONTROL_RANKING = ("mouth_right", "mouth_left", "upper_lip_top", "lower_lip_bottom",
                   "right_brow_middle", "left_brow_middle", "right_upper_lid", "left_upper_lid",
                   "right_lower_lid", "left_lower_lid", "right_brow_outer", "left_brow_outer",
                   "right_brow_inner", "left_brow_inner", "chin")


def ranked_controls(layout, n: int | None = None) -> np.ndarray:
    """The first ``n`` controls of the layout's ``paper15`` set in ``CONTROL_RANKING`` order."""
    lay = get_layout(layout)
    paper = [int(i) for i in lay.control_set("paper15")]
    ranked = [lay.anatomy[name] for name in CONTROL_RANKING if name in lay.anatomy and lay.anatomy[name] in paper]
    ranked += [i for i in paper if i not in ranked]
    if n is None:
        return np.array(ranked)
    if not 1 <= n <= len(ranked):
        raise ValueError(f"--controls must be between 1 and {len(ranked)} for layout {lay.name}")
    return np.array(ranked[:n])


def resolve_controls(layout, spec: str) -> np.ndarray:
    lay = get_layout(layout)
    if spec == "all":
        return np.arange(lay.n_points)
    if spec.isascii() and spec.isdigit():                  # not "²", which int() refuses
        from app.limits import MAX_CONTROLS, whole_number

        return ranked_controls(lay, whole_number("--controls", spec, 1, MAX_CONTROLS))
    return lay.control_set(spec)


def nme(predicted: np.ndarray, truth: np.ndarray, neutral: np.ndarray, layout, scored: np.ndarray) -> float:
    """Mean distance over ``scored`` points / the neutral's outer-eye-corner distance."""
    iod = get_layout(layout).eye_corner_distance(neutral)
    return float(np.linalg.norm(predicted[scored] - truth[scored], axis=1).mean() / iod)


def subject_folds(subjects: np.ndarray, folds: str | int) -> list[np.ndarray]:
    """Test-subject groups: one per subject (``"subject"``, scikit-learn's ``LeaveOneGroupOut``)
    or K groups of whole subjects (``GroupKFold``, shuffled with seed 0)."""
    from sklearn.model_selection import GroupKFold, LeaveOneGroupOut

    subjects = np.asarray(subjects)
    unique = np.unique(subjects)
    if folds == "subject":
        splitter = LeaveOneGroupOut()
    else:
        k = int(folds)
        if not 2 <= k <= len(unique):
            raise ValueError(f"--folds must be 'subject' or between 2 and {len(unique)} (the number of subjects)")
        splitter = GroupKFold(n_splits=k, shuffle=True, random_state=0)
    return [np.unique(subjects[test]) for _, test in splitter.split(np.zeros(len(subjects)), groups=subjects)]


@dataclass
class EvaluationResult:
    layout: str
    controls: np.ndarray
    errors: dict = field(default_factory=dict)          # method -> list of NME per test pair

    def summary(self) -> dict:
        return {"n_pairs": len(next(iter(self.errors.values()), [])),
                "controls": [int(i) for i in self.controls],
                "methods": {m: {"nme_mean": float(np.mean(e)), "nme_median": float(np.median(e))}
                            for m, e in self.errors.items()}}


def _score_pairs(model: ExpressionModel, test: PairsArchive, methods, controls: np.ndarray,
                 result: EvaluationResult, options: dict) -> None:
    lay = get_layout(test.layout)
    truth = align_expressions(test.neutral, test.expression, lay)
    scored = np.setdiff1d(np.arange(lay.n_points), controls)
    if len(scored) == 0:
        scored = np.arange(lay.n_points)      # every point is a control: how well they are met
    for k in range(len(test)):
        drags = {int(i): truth[k, i] for i in controls}
        for method in methods:
            out = model.propagate(test.neutral[k], drags, method=method, **options.get(method, {}))
            result.errors.setdefault(method, []).append(nme(out, truth[k], test.neutral[k], lay, scored))


def convert_pairs(pairs: PairsArchive, layout: str) -> PairsArchive:
    """The archive in another layout (``app.landmarks.convert``), or itself."""
    from app.landmarks import convert

    if pairs.layout == get_layout(layout).name:
        return pairs
    return pairs.with_shapes(convert(pairs.neutral, pairs.layout, layout),
                             convert(pairs.expression, pairs.layout, layout), get_layout(layout).name)


def fit_model(pairs: PairsArchive, variance: float = 0.95) -> ExpressionModel:
    return ExpressionModel(layout=pairs.layout, variance=variance).fit_pairs(pairs)


def cross_validate(pairs: PairsArchive, methods=DEFAULT_METHODS, controls: np.ndarray | None = None,
                   folds: str | int = "subject", options: dict | None = None,
                   progress: Callable[[int, int], None] | None = None, variance: float = 0.95) -> EvaluationResult:
    """Leave-subjects-out evaluation on one archive."""
    controls = ranked_controls(pairs.layout) if controls is None else np.asarray(controls)
    result = EvaluationResult(pairs.layout, controls)
    groups = subject_folds(pairs.subject, folds)
    for g, test_subjects in enumerate(groups):
        test_mask = np.isin(pairs.subject, test_subjects)
        model = fit_model(pairs.select(~test_mask), variance)
        _score_pairs(model, pairs.select(test_mask), methods, controls, result, options or {})
        if progress:
            progress(g + 1, len(groups))
    return result


def train_test(train: PairsArchive, test: PairsArchive, methods=DEFAULT_METHODS,
               controls: np.ndarray | None = None, options: dict | None = None,
               variance: float = 0.95) -> EvaluationResult:
    """Train on one archive (converted to the test layout if needed), test on another."""
    if set(train.subject) & set(test.subject):
        raise ValueError("the training and test archives share subjects; use --folds on one archive instead")
    train = convert_pairs(train, test.layout)
    controls = ranked_controls(test.layout) if controls is None else np.asarray(controls)
    result = EvaluationResult(test.layout, controls)
    _score_pairs(fit_model(train, variance), test, methods, controls, result, options or {})
    return result


# -- naturalness: random unnatural drags -----------------------------------------------------

WILD_KINDS = ("brow_through_eye", "lower_lip_over_upper", "lid_through_lid", "chin_over_mouth", "fling")


def wild_drag(neutral: np.ndarray, layout, rng: np.random.Generator) -> tuple[str, dict[int, np.ndarray]]:
    """One random unnatural drag on ``neutral``: what it is, and its controls {index: (x, y)}."""
    lay = get_layout(layout)
    iod = lay.eye_corner_distance(neutral)
    down = lay.eye_frame(neutral).inverse().apply_vectors(np.array([[0.0, 1.0]]))[0] / iod   # unit, face-down
    a = lay.anatomy
    kinds = [k for k in WILD_KINDS if _wild_possible(k, lay)]
    kind = kinds[rng.integers(len(kinds))]
    if kind == "brow_through_eye":
        side = rng.choice(["right", "left"])
        brow = a.get(f"{side}_brow_middle", a[f"{side}_brow_inner"])
        eye_low = a.get(f"{side}_lower_lid", a.get(f"{side}_pupil", a[f"{side}_eye_inner"]))
        target = neutral[eye_low] + down * rng.uniform(0.05, 0.25) * iod
        return kind, {brow: target}
    if kind == "lower_lip_over_upper":
        top = neutral[a["upper_lip_top"]]
        return kind, {a["lower_lip_bottom"]: top - down * rng.uniform(0.05, 0.2) * iod}
    if kind == "lid_through_lid":
        side = rng.choice(["right", "left"])
        lower = neutral[a[f"{side}_lower_lid"]]
        return kind, {a[f"{side}_upper_lid"]: lower + down * rng.uniform(0.03, 0.12) * iod}
    if kind == "chin_over_mouth":
        return kind, {a["chin"]: neutral[a["upper_lip_top"]] - down * rng.uniform(0.0, 0.15) * iod}
    # fling: one to three random controls thrown far in random directions
    count = int(rng.integers(1, 4))
    idx = rng.choice(lay.control_set("paper15"), size=count, replace=False)
    drags = {}
    for i in idx:
        angle = rng.uniform(0, 2 * np.pi)
        drags[int(i)] = neutral[i] + rng.uniform(0.3, 0.8) * iod * np.array([np.cos(angle), np.sin(angle)])
    return kind, drags


def _wild_possible(kind: str, lay) -> bool:
    need = {"brow_through_eye": ("right_brow_inner", "left_brow_inner"),
            "lower_lip_over_upper": ("upper_lip_top", "lower_lip_bottom"),
            "lid_through_lid": ("right_upper_lid", "right_lower_lid", "left_upper_lid", "left_lower_lid"),
            "chin_over_mouth": ("chin", "upper_lip_top"), "fling": ()}[kind]
    return all(n in lay.anatomy for n in need)


def wild_test(model: ExpressionModel, neutrals: np.ndarray, n_drags: int, methods=DEFAULT_METHODS,
              seed: int = 0, options: dict | None = None) -> dict:
    """Fraction of implausible outputs per method over ``n_drags`` random unnatural drags.

    An output is implausible when it fails a check of ``app.landmarks.plausibility`` that its
    neutral passes, or goes further through it than the neutral (the relative test; the
    guard's own test is separate, with the prior bounds and contacts, so this measures it).
    """
    rng = np.random.default_rng(seed)
    lay = model.layout_
    counts = {m: {c: 0 for c in CHECKS} | {"implausible": 0} for m in methods}
    kinds: dict[str, int] = {}
    for _ in range(n_drags):
        neutral = neutrals[rng.integers(len(neutrals))]
        kind, drags = wild_drag(neutral, lay, rng)
        kinds[kind] = kinds.get(kind, 0) + 1
        for method in methods:
            out = model.propagate(neutral, drags, method=method, **(options or {}).get(method, {}))
            bad = violations(out, lay, neutral=neutral)       # what the drag did, not the photo
            for check, failed in bad.items():
                counts[method][check] += int(failed)
            counts[method]["implausible"] += int(any(bad.values()))
    return {"n_drags": n_drags, "kinds": kinds,
            "methods": {m: {k: v / n_drags for k, v in c.items()} for m, c in counts.items()}}
