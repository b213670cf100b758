"""``Propagator``: one method's way of answering drags with a trained model, and its result.

The model (``ExpressionModel``) holds what was learned; a propagator holds how it is used
-- the method, the tree mode, the guard, the solver settings -- and what it compiled for
the faces it has seen; a ``Propagation`` says what it did.  As in menpofit: model, fitter,
result.

>>> propagator = Propagator(model, "map-mp")
>>> result = propagator.propagate(neutral, {60: (x, y)})
>>> result.face, result.followed, result.reasons      # (N, 2), 0.35, ('brow_crosses_eye',)

The propagation is the paper's MAP (Eq. 15) over the face tree (Sect. 4.2), compiled once
per face and control pattern into an affine map of the control displacements
(``propagation.CompiledPropagation``), so a mouse move costs one matrix-vector product;
guarded methods then run the naturalness test (``naturalness.natural_along``: the line search in
closed form, ``line_solve``, on the conditions that can fail for the drag, ``line_screen``).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from app.animation.methods import get_method
from app.animation.naturalness import NaturalFace, judge_drag, natural_along
from app.animation.node_solver import SolverSettings
from app.animation.normalization import check_controls, check_face
from app.animation.propagation import Propagation
from app.animation.sweeps import DEFAULT_MAX_SWEEPS, DEFAULT_TOLERANCE, propagate_explicit, sweep_schedule
from app.animation.solve_cache import SolveCache
from app.animation.tps import tps_warp
from app.errors import check_choice

MODES = ("full", "two-subtree")
SOLVERS = ("exact", "paper-gd")
LINE_SEARCHES = ("exact", "grid")   # the guard's line search: closed form, or the reference grid
SETTING_NAMES = ("sigma_control", "sigma_estimate", "sigma_x0", "keep_identity", "read_out")
PART_PASSES = 2     # rounds of moving held-back parts on one at a time (``_part_by_part``)
SPECULATED = 3      # parts whose lines are solved in one batch from every start they can leave
NO_MOVE = 1e-4      # a part moved on by less than this share of its drag did not move (invisible)
# The parts together stop this share of their way inside the boundary before they are moved on
# one at a time: on the boundary, the part that stopped them pushes the rest back at once (the
# grid search's resolution, where its answers stopped, kept that room).
JOINT_MARGIN = 1.0 / 1024


class Propagator:
    """Propagates dragged controls through a fitted ``ExpressionModel`` with one method.

    Parameters
    ----------
    model : ExpressionModel, fitted
    method : str, one of ``methods.METHODS``
    mode : ``"full"`` (default) or ``"two-subtree"`` (upper/lower face as separate roots)
    natural : bool or None
        Return the closest natural face when a drag is unnatural; None: the method's default
        (on for ``map-mp`` and ``map-global``).  Never for ``tps`` and ``controls-only``.
    solver : ``"exact"`` (default) or ``"paper-gd"`` (the paper's alternating gradient descent)
    settings : SolverSettings, default the model's
    tolerance, max_sweeps : stopping rule of the propagation
    line_search : ``"exact"`` (default: the closed form, ``line_solve``) or ``"grid"`` (the
        reference search on grids of fractions, kept to compare with)
    """

    def __init__(self, model, method: str = "map-mp", mode: str = "full", natural: bool | None = None,
                 solver: str = "exact", settings: SolverSettings | None = None,
                 tolerance: float = DEFAULT_TOLERANCE, max_sweeps: int = DEFAULT_MAX_SWEEPS,
                 line_search: str = "exact"):
        model._check_fitted()
        self.model = model
        self.method = get_method(method)
        check_choice(mode, MODES, "mode")
        check_choice(solver, SOLVERS, "solver")
        check_choice(line_search, LINE_SEARCHES, "line search")
        self.mode = mode
        self.solver = solver
        self.exact_lines = line_search == "exact"
        self.natural = (self.method.guarded if natural is None else bool(natural)) and self.method.node_kind is not None
        self.settings = settings or model.settings
        self.tolerance = float(tolerance)
        self.max_sweeps = 1 if self.method.single_node else int(max_sweeps)
        self._cache = SolveCache(model.nodes_, model.layout_)
        self._schedules: dict = {}
        self._last_neutral: tuple = (None, None, 1.0)
        leaves = model.layout_.leaves()
        self._leaf_of = np.zeros(model.layout_.n_points, dtype=np.intp)     # each point's part of the face
        for k, leaf in enumerate(leaves):
            self._leaf_of[list(model.layout_.components[leaf])] = k

    @classmethod
    def from_options(cls, model, method: str = "map-mp", **options) -> "Propagator":
        """A propagator from the keyword options of ``ExpressionModel.propagate`` (the solver
        settings ``sigma_control`` ... ``read_out`` among them, overriding the model's)."""
        fields = {k: options.pop(k) for k in list(options) if k in SETTING_NAMES}
        allowed = ("mode", "natural", "solver", "tolerance", "max_sweeps", "line_search")
        unknown = [k for k in options if k not in allowed]
        if unknown:
            raise ValueError(f"unknown option {sorted(unknown)[0]!r} for propagate")
        settings = replace(model.settings, **fields) if fields else None
        return cls(model, method, settings=settings, **options)

    def clear_cache(self) -> None:
        """Forget compiled solves (benchmarks use it to time a first drag)."""
        self._cache.clear()

    def _schedule(self, controls: np.ndarray):
        key = controls.tobytes()
        schedule = self._schedules.get(key)
        if schedule is None:
            layout = self.model.layout_
            if self.method.single_node:            # one MAP at the root node: a single solve
                schedule = sweep_schedule({layout.root: ()}, (layout.root,), {layout.root})
            else:
                roots = (layout.root,) if self.mode == "full" else tuple(layout.tree[layout.root])
                used = set(controls.tolist())
                control_nodes = {n for n in layout.leaves() if set(layout.components[n]) & used}
                schedule = sweep_schedule(layout.tree, roots, control_nodes)
            if len(self._schedules) > 256:
                self._schedules.clear()
            schedule = self._schedules.setdefault(key, schedule)
        return schedule

    def _checked_neutral(self, neutral) -> tuple[np.ndarray, float]:
        """The neutral, validated, and its eye-corner distance (remembered for the last face:
        a drag sends the same neutral on every mouse move)."""
        layout = self.model.layout_
        x = np.asarray(neutral, dtype=float)
        key = x.tobytes() if x.shape == (layout.n_points, 2) else None
        if key is None or key != self._last_neutral[0]:
            x = check_face(x, layout)
            x.setflags(write=False)
            self._last_neutral = (key, x, layout.eye_corner_distance(x))
        return self._last_neutral[1], self._last_neutral[2]

    def propagate(self, neutral, controls) -> Propagation:
        """Propagate ``controls`` {point index: (x, y)} dragged on ``neutral`` (N, 2), both in pixels."""
        x0, scale = self._checked_neutral(neutral)
        idx, targets = check_controls(controls, len(x0))
        if not len(idx):
            return Propagation(x0.copy(), natural=True if self.natural else None)
        if self.method.node_kind is None:
            return Propagation(self._without_priors(x0, idx, targets))
        schedule = self._schedule(idx)
        if self.solver == "paper-gd":
            names = tuple(dict.fromkeys(schedule.first + schedule.later))
            frames = self._cache.frames(x0, names)

            def solve(moved):
                moved = x0[idx] if moved is None else moved
                return propagate_explicit(self.model.nodes_, schedule, frames, x0, dict(zip(idx.tolist(), moved)),
                                          self.method.node_kind, self.settings, solver="paper-gd",
                                          tolerance=self.tolerance, max_sweeps=self.max_sweeps, scale=scale)
        else:
            compiled = self._cache.compiled(x0, self.method.name, schedule, idx, self.settings, self.tolerance,
                                            self.max_sweeps, scale)

            def solve(moved):
                if moved is None:
                    return compiled.at_rest(), compiled.sweeps
                return compiled.solve(moved), compiled.sweeps
        face, sweeps = solve(targets)
        if not self.natural:
            result = Propagation(face, sweeps=sweeps)
        else:
            result = self._closest_natural(x0, idx, targets, face, solve, sweeps)
        if not np.all(np.isfinite(result.face)):
            raise ValueError("propagation did not produce a finite face (degenerate input?)")
        return result

    def _closest_natural(self, x0, idx, targets, face, solve, sweeps) -> Propagation:
        """The guard: the drag as far as it keeps the face natural.

        The controls are grouped by the part of the face they sit on (the tree's leaves).
        With one group, every control moves the same fraction of the way.  With several,
        each part's drag is first followed as far as it stays natural on its own, then all of
        them together as far as they stay natural together -- so a brow pulled into the eye
        stops while the mouth dragged with it follows in full.  Where the parts move each
        other (the priors lower a brow with the other brow's and the lids' drags), together
        they stop short of every part's own fraction; each part held back is then moved on,
        the others kept where they are, as far as the whole face stays natural
        (``_part_by_part``).  Every step is a search along a line of the affine propagation;
        the better of the answers is kept.
        """
        test = self._cache.naturalness(x0)
        resolved, reasons = judge_drag(face, test)
        if not reasons:
            return Propagation(resolved, 1.0, True, (), sweeps)
        at_rest, _ = solve(None)
        rest = x0[idx]
        wanted = ((targets - rest) ** 2).sum(1)
        best, share = None, np.zeros(len(idx))
        groups = self._leaf_of[idx]
        parts = np.unique(groups)
        # Every part alone and the whole drag start at rest: one batch of lines.
        ends = [solve(np.where((groups == g)[:, None], targets, rest))[0] for g in parts] if len(parts) > 1 else []
        # Every line below runs through the faces of the parts moved their own shares of the way:
        # only the conditions that can fail on them are solved (``line_screen``).
        basis = np.stack([at_rest] + [e - at_rest for e in (ends or [face])])
        from app.animation.line_screen import screened          # only for a drag held back

        line = screened(test.line, basis) if self.exact_lines and test.line.exact else None
        lines = natural_along(np.repeat(at_rest[None], len(ends) + 1, 0), np.stack(ends + [face]), test,
                              self.exact_lines, line)
        whole = NaturalFace(lines[-1].face, lines[-1].followed, reasons, lines[-1].natural)
        if len(parts) > 1:
            fractions = np.ones(len(idx))
            for g, alone in zip(parts, lines):
                fractions[groups == g] = alone.followed
            joint, _ = solve(rest + fractions[:, None] * (targets - rest))
            together = natural_along(at_rest[None], joint[None], test, self.exact_lines, line)[0]
            if together.natural and self.exact_lines and JOINT_MARGIN < together.followed < 1.0:
                t = together.followed - JOINT_MARGIN
                inside = (line.faces_at(at_rest[None], joint[None], np.array([t]))[0] if line is not None
                          else test.resolve_contacts((at_rest + t * (joint - at_rest))[None])[0][0])
                together = NaturalFace(inside, t)
            if together.natural:
                best, share = self._part_by_part(together, together.followed * fractions, groups, basis, test,
                                                 line)
        if best is None or share.min() < 1.0:         # every part as far as the whole stays natural
            if best is None or whole.followed * wanted.sum() > share @ wanted:
                best, share = whole, np.full(len(idx), whole.followed)
        followed = float(share @ wanted / wanted.sum()) if wanted.sum() > 0 else 1.0
        return Propagation(best.face, min(followed, 1.0 - 1e-9), best.natural, reasons, sweeps)

    def _part_by_part(self, found, share, groups, basis, test, line):
        """Move each part held back further on, one at a time with the others kept, as far as
        the face stays natural (``PART_PASSES`` rounds over the parts); ``found`` is the natural
        face of the controls at ``share`` of their way; the face of shares s is ``basis[0] +
        sum_g s_g basis[g]`` (the parts' own drags, in the order of ``groups``' parts).  Returns
        the face and the shares.

        A part that moves changes where the next ones start.  Most go all the way or not at all,
        so the lines of the next ``SPECULATED`` parts are solved as one batch from every start
        those outcomes can give (``_speculated``), and read in order; only a part that stops
        part of the way sends the parts after it to a new batch from there -- the answer is the
        one part after part would give.  A move on of less than ``NO_MOVE`` of a part's drag is none:
        on the boundary where the last part stopped the next ones can only creep, and each creep
        would cost a batch (half the moves, measured; at most 0.01 px for a drag of 100 px).  A
        part tried from the shares as they still are is not tried again: it would not move."""
        share = share.copy()
        depth = SPECULATED if self.exact_lines else 1         # the grid's lines are dear: one at a time
        parts, first = np.unique(groups, return_index=True)
        tried = set()           # parts that cannot move from the shares as they are: tried from them
        for _ in range(PART_PASSES):
            pending = [g for g in parts if share[groups == g].min() < 1.0]
            while pending:
                while pending and pending[0] in tried:          # nothing moved since: it would not
                    pending = pending[1:]
                if not pending:
                    break
                head, pending = pending[:depth], pending[depth:]
                shares, plans = self._speculated(share, groups, head)
                faces = basis[0] + (shares[:, first] @ basis[1:].reshape(len(parts), -1)).reshape((-1,) + basis[0].shape)
                steps = natural_along(faces[plans[:, 0]], faces[plans[:, 1]], test, self.exact_lines, line)
                at = 0                          # the start the outcomes so far gave: parts at their ends
                for j, g in enumerate(head):
                    step, part = steps[(1 << j) - 1 + at], groups == g
                    if g in tried:
                        continue
                    if step.natural and step.followed >= 1.0:
                        found, share[part], at, tried = step, 1.0, at | (1 << j), set()
                    elif step.natural and step.followed * (1.0 - share[part].min()) > NO_MOVE:
                        found, tried = step, {g}        # stopped where it cannot go on from
                        share[part] += step.followed * (1.0 - share[part])
                        pending = head[j + 1:] + pending
                        break
                    else:
                        tried.add(g)
            if not [g for g in parts if share[groups == g].min() < 1.0 and g not in tried]:
                break
        return found, share

    @staticmethod
    def _speculated(share, groups, head):
        """The shares of every start ``head``'s parts can leave (each part before at its end or
        where it was: bit j of the start's number set when head[j] went all the way) and the line
        of each part from each start before it: (shares (S, C), plans (L, 2) indices into them:
        start, end), line ``2^j - 1 + start`` for part j."""
        starts = np.arange(1 << len(head))
        at_end = (starts[:, None] >> np.arange(len(head))) & 1                  # (S, len(head))
        in_part = groups[None, :] == np.asarray(head)[:, None]                   # (len(head), C)
        shares = np.where(at_end @ in_part > 0, 1.0, share)
        plans = [(start, start | (1 << j)) for j in range(len(head)) for start in range(1 << j)]
        return shares, np.array(plans, np.intp)

    def _without_priors(self, x0: np.ndarray, idx: np.ndarray, targets: np.ndarray) -> np.ndarray:
        if self.method.name == "tps":
            return tps_warp(x0[idx], targets, x0)
        out = x0.copy()                 # controls-only
        out[idx] = targets
        return out
