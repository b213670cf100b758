"""Everything a trained model compiles to answer drags fast, kept in one least-recently-used cache.

* node bases: each node's control-free solve (kept for the model's life);
* patterns: the node operators for one set of control indices (shared by every face);
* per face: the node frames, the compiled propagation of each pattern, the naturalness test.

A drag in the editor keeps the face and the control indices fixed, so after the
first mouse move every answer is a matrix-vector product.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import replace

import numpy as np

from app.animation.methods import get_method
from app.animation.naturalness import NaturalnessTest, PriorBounds
from app.animation.node_solver import SolverSettings, node_base, pattern_operator
from app.animation.sweeps import CompiledPropagation, NodeFrames, PropagationPattern, Schedule
from app.geometry import Similarity, fit_similarity

CACHE_SIZE = 64          # compiled entries kept (faces x control patterns, patterns, frames)


class SolveCache:
    def __init__(self, nodes: dict, layout):
        self.nodes = nodes
        self.layout = layout
        self.n_points = layout.n_points
        self._lru: OrderedDict = OrderedDict()
        self._bases: dict = {}

    def clear(self) -> None:
        """Forget every compiled face and pattern (the node bases stay: they never change)."""
        self._lru.clear()

    # -- the LRU ------------------------------------------------------------------------------
    def _get(self, key):
        value = self._lru.get(key)
        if value is not None:
            self._lru.move_to_end(key)
        return value

    def _put(self, key, value):
        if len(self._lru) >= CACHE_SIZE:
            self._lru.popitem(last=False)
        self._lru[key] = value
        return value

    # -- what is cached --------------------------------------------------------------------------
    def frames(self, neutral: np.ndarray, names) -> NodeFrames:
        """Every node's similarity onto its mean neutral, fitted in one batched call."""
        names = tuple(names)
        targets = self._get(("frame-targets", names))
        if targets is None:
            weights = np.zeros((len(names), self.n_points))
            goal = np.zeros((len(names), self.n_points, 2))
            for i, name in enumerate(names):
                node = self.nodes[name]
                weights[i, node.indices] = 1.0
                goal[i, node.indices] = node.mean_neutral
            targets = self._put(("frame-targets", names), (weights, goal))
        weights, goal = targets
        t = fit_similarity(np.broadcast_to(neutral, goal.shape), goal, weights)
        return NodeFrames({name: Similarity(t.a[i], t.b[i], t.t[i]) for i, name in enumerate(names)})

    def node_base(self, name: str, kind: str, settings: SolverSettings):
        key = (name, kind, replace(settings, sigma_control=1.0))
        if key not in self._bases:
            self._bases[key] = node_base(self.nodes[name], kind, settings)
        return self._bases[key]

    def pattern(self, method: str, schedule: Schedule, controls: np.ndarray,
                settings: SolverSettings) -> PropagationPattern:
        """Node operators for one control pattern: Woodbury updates of the node bases."""
        key = ("pattern", method, schedule, controls.tobytes(), settings)
        pattern = self._get(key)
        if pattern is None:
            kind = get_method(method).node_kind
            operators = {}
            for name in dict.fromkeys(schedule.first + schedule.later):
                local = np.nonzero(np.isin(self.nodes[name].indices, controls))[0]
                coords = np.ravel(np.column_stack([2 * local, 2 * local + 1]))
                operators[name] = pattern_operator(self.node_base(name, kind, settings), coords,
                                                   settings.sigma_control)
            pattern = self._put(key, PropagationPattern(operators, self.nodes, schedule, controls,
                                                        self.n_points))
        return pattern

    def compiled(self, neutral: np.ndarray, method: str, schedule: Schedule, controls: np.ndarray,
                 settings: SolverSettings, tolerance: float, max_sweeps: int, scale: float) -> CompiledPropagation:
        key = ("compiled", neutral.tobytes(), method, schedule, controls.tobytes(), settings, tolerance, max_sweeps)
        compiled = self._get(key)
        if compiled is None:
            pattern = self.pattern(method, schedule, controls, settings)
            compiled = self._put(key, CompiledPropagation(pattern, self.nodes, self.frames(neutral, pattern.names),
                                                          neutral, tolerance, max_sweeps, scale))
        return compiled

    def naturalness(self, neutral: np.ndarray) -> NaturalnessTest:
        """The naturalness test of drags on this neutral (its prior bounds and its own overlaps)."""
        key = ("naturalness", neutral.tobytes())
        test = self._get(key)
        if test is None:
            bounds = PriorBounds(self.nodes, self.frames(neutral, tuple(self.nodes)), self.n_points)
            test = self._put(key, NaturalnessTest(bounds, self.layout, neutral))
        return test
