"""``ExpressionModel``: the two priors per tree node, and propagation of dragged controls.

>>> model = ExpressionModel().fit(neutral, expression, labels=labels)     # (K, N, 2) each
>>> face = model.propagate(my_neutral, {60: (x, y), 66: (x2, y2)})          # (N, 2)
>>> smile = model.expression(my_neutral, "happy", intensity=0.8)

``ExpressionModel.fit(neutral, expression, layout="face80", variance=0.95)`` also
works on the class itself and returns a new fitted model.
"""

from __future__ import annotations

import functools
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from app.animation.naturalness import closest_natural, is_natural, resolve_contacts
from app.animation.node_prior import NodePrior, fit_node_prior
from app.animation.node_solver import SolverSettings
from app.animation.normalization import (
    align_expressions, check_controls, check_face, mean_neutral_shape, node_transforms,
)
from app.animation.propagation import DEFAULT_MAX_SWEEPS, DEFAULT_TOLERANCE, propagate_explicit, sweep_schedule
from app.animation.solve_cache import KIND, SolveCache
from app.animation.tps import tps_warp
from app.npz import open_npz, save_npz
from app.geometry import fit_similarity
from app.landmarks import get_layout

FORMAT_VERSION = 1
METHODS = ("map-mp", "map-global", "no-motion-prior", "no-shape-prior", "hpca-mp", "tps", "controls-only")
MODES = ("full", "two-subtree")
# Methods that return the closest natural face to an unnatural drag (naturalness.py).
GUARDED = ("map-mp", "map-global")
SOLVERS = ("exact", "paper-gd")


class _ClassOrInstanceMethod:
    """``fit`` callable on an instance (sklearn style) or on the class (returns a new model)."""

    def __init__(self, func):
        self.func = func
        functools.update_wrapper(self, func)

    def __get__(self, instance, owner):
        if instance is None:
            def make_and_fit(*args, layout="face80", variance=0.95, **kwargs):
                return self.func(owner(layout=layout, variance=variance), *args, **kwargs)
            return make_and_fit
        return self.func.__get__(instance, owner)


class ExpressionModel:
    """Per-node motion and shape priors of a landmark layout (paper Sects. 3-5).

    Parameters
    ----------
    layout : str
        Landmark layout of the training and target faces.
    variance : float
        Fraction of variance each PCA prior keeps (the paper: 95 %).
    settings : SolverSettings
        Default likelihood variances and read-out (overridable per call).

    Attributes
    ----------
    layout_ : Layout
    mean_neutral_ : (N, 2) array, outer-eye-corner distance 1
    nodes_ : dict of NodePrior, one per tree node
    labels_ : tuple of the expression labels seen in training
    n_pairs_, n_subjects_ : int
    """

    def __init__(self, layout: str = "face80", variance: float = 0.95,
                 settings: SolverSettings | None = None, motion_mean: str = "data"):
        self.layout = layout
        self.variance = variance
        self.settings = settings or SolverSettings()
        self.motion_mean = motion_mean

    # -- training ------------------------------------------------------------
    @_ClassOrInstanceMethod
    def fit(self, neutral, expression, labels=None, intensity=None, subjects=None) -> "ExpressionModel":
        """Learn the priors from neutral/expression pairs (K, N, 2) in any image frame."""
        layout = get_layout(self.layout)
        neutral = np.asarray(neutral, dtype=float)
        expression = np.asarray(expression, dtype=float)
        if neutral.ndim != 3 or neutral.shape[1:] != (layout.n_points, 2) or expression.shape != neutral.shape:
            raise ValueError(f"training pairs must be two (K, {layout.n_points}, 2) arrays, got "
                             f"{neutral.shape} and {expression.shape}")
        if len(neutral) < 3:
            raise ValueError("at least 3 training pairs are needed")
        if not (np.all(np.isfinite(neutral)) and np.all(np.isfinite(expression))):
            raise ValueError("training pairs contain NaN or infinite coordinates")
        labels = np.asarray(labels if labels is not None else ["expression"] * len(neutral)).astype(str)
        expression = align_expressions(neutral, expression, layout)
        mean = mean_neutral_shape(neutral, layout)
        nodes = {}
        for name in layout.tree:
            idx = layout.node_indices(name)
            node_mean = mean[idx]
            for _ in range(3):        # a few Procrustes rounds, the reference kept at the global mean's pose
                t = node_transforms(neutral, idx, node_mean)
                aligned = t.apply(neutral[:, idx]).mean(0)
                node_mean = fit_similarity(aligned, mean[idx]).apply(aligned)
            t = node_transforms(neutral, idx, node_mean)
            nodes[name] = fit_node_prior(name, idx, t.apply(neutral[:, idx]), t.apply(expression[:, idx]),
                                         node_mean, labels, intensity, self.variance, self.motion_mean)
        self.layout_ = layout
        self.mean_neutral_ = mean
        self.nodes_ = nodes
        self.labels_ = tuple(sorted(set(labels.tolist())))
        self.n_pairs_ = len(neutral)
        self.n_subjects_ = len(set(subjects)) if subjects is not None else len(neutral)
        self._solves = SolveCache(nodes, layout.n_points)
        return self

    def fit_pairs(self, pairs) -> "ExpressionModel":
        """Fit on a ``PairsArchive`` (its layout must be the model's)."""
        if pairs.layout != get_layout(self.layout).name:
            raise ValueError(f"pairs are {pairs.layout}, the model is {self.layout}")
        return self.fit(pairs.neutral, pairs.expression, labels=pairs.label, intensity=pairs.intensity,
                        subjects=pairs.subject)

    def _check_fitted(self):
        if not hasattr(self, "nodes_"):
            raise ValueError("the expression model is not fitted yet")

    def mean_neutral(self) -> np.ndarray:
        """The mean neutral face (N, 2), centred between the eyes, eye-corner distance 1."""
        self._check_fitted()
        return self.mean_neutral_.copy()

    # -- solving -------------------------------------------------------------
    def _settings(self, options: dict) -> SolverSettings:
        fields = {k: options.pop(k) for k in list(options)
                  if k in ("sigma_control", "sigma_estimate", "sigma_x0", "keep_identity", "read_out")}
        return replace(self.settings, **fields) if fields else self.settings

    def propagate(self, neutral, controls, method: str = "map-mp", **options) -> np.ndarray:
        """The whole face (N, 2) given dragged ``controls`` {index: (x, y)} on ``neutral`` (N, 2).

        Parameters
        ----------
        neutral : (N, 2) array in image pixels (any size, position, in-plane rotation)
        controls : dict {point index: (x, y)} in the same pixels
        method : one of ``METHODS``
        mode : ``"full"`` (default) or ``"two-subtree"`` (upper/lower face as separate roots)
        solver : ``"exact"`` (default) or ``"paper-gd"`` (alternating gradient descent)
        natural : bool, default True for map-mp and map-global; return the closest natural face
            when the drag is unnatural (``naturalness.py``); False gives the raw linear MAP
        sigma_control, sigma_estimate, sigma_x0, keep_identity, read_out : see ``SolverSettings``
        tolerance, max_sweeps : stopping rule of the propagation
        """
        self._check_fitted()
        layout = self.layout_
        x0 = check_face(neutral, layout)
        ctrl = check_controls(controls, layout.n_points)
        if method not in METHODS:
            raise ValueError(f"unknown method {method!r} (known: {', '.join(METHODS)})")
        options = dict(options)
        mode = options.pop("mode", "full")
        solver = options.pop("solver", "exact")
        tolerance = float(options.pop("tolerance", DEFAULT_TOLERANCE))
        max_sweeps = int(options.pop("max_sweeps", DEFAULT_MAX_SWEEPS))
        natural = bool(options.pop("natural", method in GUARDED))
        settings = self._settings(options)
        if options:
            raise ValueError(f"unknown option {sorted(options)[0]!r} for propagate")
        if mode not in MODES:
            raise ValueError(f"unknown mode {mode!r} (known: {', '.join(MODES)})")
        if solver not in SOLVERS:
            raise ValueError(f"unknown solver {solver!r} (known: {', '.join(SOLVERS)})")
        if not ctrl:
            return x0.copy()
        if method == "controls-only":
            out = x0.copy()
            for i, p in ctrl.items():
                out[i] = p
            return out
        if method == "tps":
            idx = np.array(sorted(ctrl))
            return tps_warp(x0[idx], np.array([ctrl[i] for i in idx]), x0)
        scale = float(np.linalg.norm(np.subtract(*x0[layout.eye_corner_indices()])))
        if method == "map-global":
            # One MAP at the root node: a single solve, no propagation.
            roots = (layout.root,)
            tree = {layout.root: ()}
            max_sweeps = 1
        else:
            roots = (layout.root,) if mode == "full" else tuple(layout.tree[layout.root])
            tree = layout.tree
        control_nodes = {n for n in layout.leaves() if set(layout.components[n]) & set(ctrl)}
        if method == "map-global":
            control_nodes = {layout.root}
        idx = np.array(sorted(ctrl), dtype=np.intp)
        targets = np.array([ctrl[i] for i in idx])
        start = x0[idx]
        schedule = sweep_schedule(tree, roots, control_nodes)

        def solve(fraction: float = 1.0) -> np.ndarray:
            """The face for the controls moved ``fraction`` of the way from neutral to their targets."""
            moved = start + fraction * (targets - start)
            if solver == "paper-gd":
                frames = self._solves.frames(x0, tuple(dict.fromkeys(schedule.first + schedule.later)))
                return propagate_explicit(self.nodes_, schedule, frames, x0, dict(zip(idx.tolist(), moved)),
                                          KIND[method], settings, solver=solver, tolerance=tolerance,
                                          max_sweeps=max_sweeps, scale=scale)[0]
            return self._solves.compiled(x0, method, schedule, idx, settings, tolerance, max_sweeps,
                                         scale).solve(moved)

        if natural:
            bounds = self._solves.prior_bounds(x0)
            out, _ = closest_natural(lambda t: resolve_contacts(solve(t), layout),
                                     lambda face: is_natural(bounds, layout, x0, face))
        else:
            out = solve()
        if not np.all(np.isfinite(out)):
            raise ValueError("propagation did not produce a finite face (degenerate input?)")
        return out

    # -- presets -------------------------------------------------------------
    def expression(self, neutral, label: str, intensity: float = 1.0, method: str = "map-mp",
                   controls: str = "paper15", **options) -> np.ndarray:
        """One of the trained expressions, fitted to this person.

        The label's mean motion per unit intensity (root node, learned in ``fit``) is
        mapped into this person's frame and scaled by ``intensity``; its values at the
        ``controls`` set become the drags, and the MAP propagation makes the rest of
        the face follow this person's geometry.
        """
        self._check_fitted()
        x0 = check_face(neutral, self.layout_)
        label = str(label).strip().lower()
        from app.data.pairs import canonical_label

        label = canonical_label(label)
        root = self.nodes_[self.layout_.root]
        if label not in root.label_motion:
            raise ValueError(f"unknown expression {label!r} (known: {', '.join(sorted(root.label_motion))})")
        if not np.isfinite(intensity) or not 0.0 <= intensity <= 2.0:
            raise ValueError(f"intensity must be between 0 and 2, got {intensity!r}")
        if intensity == 0:
            return x0.copy()
        frame = node_transforms(x0, root.indices, root.mean_neutral)
        x0_node = frame.apply(x0[root.indices])
        target = frame.inverse().apply(x0_node + intensity * root.label_motion[label].reshape(-1, 2))
        idx = self.layout_.control_set(controls)
        drags = {int(i): target[np.searchsorted(root.indices, i)] for i in idx}
        return self.propagate(x0, drags, method=method, **options)

    # -- files ---------------------------------------------------------------
    def save(self, path: str | Path) -> None:
        self._check_fitted()
        meta = {"format": "mien-expression-model", "format_version": FORMAT_VERSION,
                "layout": self.layout_.name, "variance": self.variance, "labels": list(self.labels_),
                "n_pairs": self.n_pairs_, "n_subjects": self.n_subjects_,
                "settings": {k: getattr(self.settings, k) for k in
                             ("sigma_control", "sigma_estimate", "sigma_x0", "keep_identity", "read_out")},
                "nodes": list(self.nodes_)}
        arrays = {"meta": np.array(json.dumps(meta)), "mean_neutral": self.mean_neutral_}
        for node in self.nodes_.values():
            arrays.update(node.to_arrays())
        save_npz(path, arrays)

    @classmethod
    def load(cls, path: str | Path) -> "ExpressionModel":
        with open_npz(path, "expression model", ("meta", "mean_neutral")) as data:
            meta = json.loads(str(data["meta"]))
            if meta.get("format") != "mien-expression-model":
                raise ValueError("not an expression model")
            if int(meta.get("format_version", 0)) > FORMAT_VERSION:
                raise ValueError(f"model format {meta['format_version']} is newer than this Mien reads")
            model = cls(layout=meta["layout"], variance=float(meta["variance"]),
                        settings=SolverSettings(**meta["settings"]))
            model.layout_ = get_layout(meta["layout"])
            model.mean_neutral_ = np.asarray(data["mean_neutral"], dtype=float)
            model.nodes_ = {name: NodePrior.from_arrays(name, data) for name in meta["nodes"]}
            model.labels_ = tuple(meta["labels"])
            model.n_pairs_ = int(meta["n_pairs"])
            model.n_subjects_ = int(meta["n_subjects"])
            model._solves = SolveCache(model.nodes_, model.layout_.n_points)
        return model

    def clear_cache(self) -> None:
        """Forget compiled solves (benchmarks use it to time a first drag)."""
        self._check_fitted()
        self._solves.clear()

    def describe(self) -> dict:
        """What the model is: for the editor's model panel and ``mien model info``."""
        self._check_fitted()
        return {"layout": self.layout_.name, "pairs": self.n_pairs_, "subjects": self.n_subjects_,
                "labels": list(self.labels_), "variance": self.variance,
                "nodes": {n: {"points": len(p.indices), "motion_modes": p.motion.n_components,
                              "shape_modes": p.shape.n_components} for n, p in self.nodes_.items()}}
