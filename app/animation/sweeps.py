"""Extended motion propagation over the face tree (paper Sect. 4.2; Zhang et al. 2006).

The face is a tree: leaves (brows, eyes, nose, mouth, contour) under the upper
and lower face under the whole face.  Each node has its own priors and solves
its own MAP (``node_solver``).  Propagation starts at the leaves that hold
controls, goes up to the root and back down to every leaf, and repeats from the
current positions until no point moves by more than ``tolerance`` (in
eye-corner distances).  In two-subtree mode the upper and lower face are roots
of their own and the whole-face node is not used (the paper's speed-up).

All node solves are linear, so for one neutral face and one set of control
indices a sweep is an affine map of the state.  ``CompiledPropagation`` builds
the sweep's matrices once (per face and control pattern: on mouse-down in the
editor) and then each propagation is a few matrix-vector products (every mouse
move).  The explicit path (``propagate_explicit``) runs the same sweeps node by
node with any node solver, e.g. the paper's gradient descent; tests check that
both agree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.animation.node_solver import (
    NodeOperator, SolverSettings, build_quadratic, compile_operator, solve_gradient_descent,
)
from app.geometry import Similarity

DEFAULT_TOLERANCE = 1e-3      # eye-corner distances (about 0.1 mm): far below what anyone sees
DEFAULT_MAX_SWEEPS = 100
NOMINAL_DRAG = 0.25           # eye-corner distances: the compiled map is converged for drags this large


@dataclass(frozen=True)
class Schedule:
    """The order of node solves: the first sweep and every later sweep."""

    first: tuple[str, ...]
    later: tuple[str, ...]


def sweep_schedule(tree: dict, roots: tuple[str, ...], control_nodes: set[str]) -> Schedule:
    """Up from the leaves (first sweep: only those holding controls and their ancestors), then down."""

    def leaves_below(node):
        kids = tree.get(node, ())
        return [node] if not kids else [leaf for k in kids for leaf in leaves_below(k)]

    def levels(root):
        out, frontier = [], [root]
        while frontier:
            out.append(frontier)
            frontier = [k for n in frontier for k in tree.get(n, ())]
        return out

    up_first, up_all, down = [], [], []
    for root in roots:
        if not set(leaves_below(root)) & control_nodes and root not in control_nodes:
            continue        # no control reaches this tree (two-subtree mode): nothing to propagate
        lv = levels(root)
        for level in reversed(lv):
            for node in level:
                below = set(leaves_below(node))
                if below & control_nodes:
                    up_first.append(node)
                up_all.append(node)
        for level in lv[1:]:
            down.extend(level)
    first = tuple(up_first) + tuple(down)
    later = tuple(up_all) + tuple(down)
    return Schedule(first, later)


class NodeFrames:
    """Per node: the similarity from the target neutral's node points to the node's mean neutral."""

    def __init__(self, transforms: dict[str, Similarity]):
        self.forward = transforms
        self._backward: dict[str, Similarity] = {}

    def backward(self, name: str) -> Similarity:
        if name not in self._backward:
            self._backward[name] = self.forward[name].inverse()
        return self._backward[name]


def _to_vec(points: np.ndarray) -> np.ndarray:
    return points.reshape(-1)


def propagate_explicit(nodes: dict, schedule: Schedule, frames: NodeFrames, neutral: np.ndarray,
                       controls: dict[int, np.ndarray], kind: str, settings: SolverSettings,
                       solver: str = "exact", tolerance: float = DEFAULT_TOLERANCE,
                       max_sweeps: int = DEFAULT_MAX_SWEEPS, scale: float = 1.0) -> tuple[np.ndarray, int]:
    """Run the sweeps node by node.  Returns the face and the number of sweeps made."""
    state = neutral.copy()
    ctrl_idx = np.array(sorted(controls), dtype=np.intp)
    ctrl_pos = np.array([controls[i] for i in ctrl_idx], dtype=float).reshape(-1, 2)
    state[ctrl_idx] = ctrl_pos
    sweeps = 0
    for sweep in range(max_sweeps):
        before = state.copy()
        for name in (schedule.first if sweep == 0 else schedule.later):
            node = nodes[name]
            fwd, back = frames.forward[name], frames.backward(name)
            local_ctrl = np.nonzero(np.isin(node.indices, ctrl_idx))[0]
            coords = np.ravel(np.column_stack([2 * local_ctrl, 2 * local_ctrl + 1]))
            # Constraints: the dragged targets at controls, the current estimate elsewhere.
            source = state.copy()
            source[ctrl_idx] = ctrl_pos
            c = fwd.apply(source[node.indices])
            x0 = fwd.apply(neutral[node.indices])
            quad = build_quadratic(node, kind, coords, settings)
            if solver == "paper-gd":
                out = solve_gradient_descent(quad, _to_vec(c), _to_vec(x0))
            else:
                out = compile_operator(quad).apply(_to_vec(c), _to_vec(x0))
            state[node.indices] = back.apply(out.reshape(-1, 2))
        sweeps = sweep + 1
        if np.abs(state - before).max() / scale < tolerance:
            break
    return state, sweeps


@dataclass(frozen=True, eq=False)
class NodeStep:
    """What a node solve needs that depends only on the control pattern."""

    name: str
    rows: np.ndarray          # state rows of the node's coordinates (2 per point)
    operator: NodeOperator
    weighted_a_c: np.ndarray  # A_c W, (D, D)
    local_control: np.ndarray  # positions (in ``rows``) of control coordinates
    control_slot: np.ndarray  # for each of those, its row among the pattern's control rows


class PropagationPattern:
    """Everything about a propagation that depends on which points are controls, not where.

    Built once per control pattern (and method/mode/settings) and shared by every face.
    """

    def __init__(self, operators: dict[str, NodeOperator], nodes: dict, schedule: Schedule,
                 control_indices: np.ndarray, n_points: int):
        self.schedule = schedule
        self.control_indices = np.asarray(control_indices, dtype=np.intp)
        self.n_points = n_points
        self.control_rows = np.ravel(np.column_stack([2 * self.control_indices, 2 * self.control_indices + 1]))
        self.names = tuple(dict.fromkeys(schedule.first + schedule.later))
        self.steps = {}
        for name in self.names:
            idx = nodes[name].indices
            rows = np.ravel(np.column_stack([2 * idx, 2 * idx + 1]))
            local = np.nonzero(np.isin(rows, self.control_rows))[0]
            slot = np.searchsorted(self.control_rows, rows[local])
            op = operators[name]
            self.steps[name] = NodeStep(name, rows, op, op.a_c * op.weights[None, :], local, slot)


def _sweep(pattern: PropagationPattern, jacobians: dict, names, state: np.ndarray,
           control_block: np.ndarray) -> np.ndarray:
    """One pass of node solves over ``state`` (rows: coordinates; columns: an affine basis), in place.

    Each node reads its rows with the control coordinates replaced by ``control_block``
    (the targets), writes its answer, and adds its constant to the last column.
    Returns which rows were written.
    """
    written = np.zeros(state.shape[0], dtype=bool)
    for name in names:
        step = pattern.steps[name]
        jac, const = jacobians[name]
        src = state[step.rows]
        if len(step.local_control):
            src[step.local_control] = control_block[step.control_slot]
        new = jac @ src
        new[:, -1] += const
        state[step.rows] = new
        written[step.rows] = True
    return written


class CompiledPropagation:
    """The propagation for one neutral face and one control pattern, as an affine map.

    The state is tracked as ``face = neutral-based constant + A @ displacements`` (the
    controls' (dx, dy) from their neutral positions).  The paper repeats the sweeps
    until the change is below a threshold; here the state they converge to is solved
    directly (``_fixed_point``), once per face and pattern.  Solving for new targets is
    then one matrix-vector product: a mouse move costs microseconds.  A single sweep
    (``max_sweeps=1``: ``map-global``) and the explicit node-by-node path keep the
    iteration (``_sweeps``).

    Each node's operator is moved into image coordinates once per face:
    ``J = (I x M^-1) A_c W (I x M)`` with ``M`` the node frame's 2x2 similarity, so a
    node solve inside a sweep is a single matrix product.
    """

    def __init__(self, pattern: PropagationPattern, nodes: dict, frames: NodeFrames, neutral: np.ndarray,
                 tolerance: float = DEFAULT_TOLERANCE, max_sweeps: int = DEFAULT_MAX_SWEEPS,
                 scale: float = 1.0):
        self.pattern = pattern
        n = pattern.n_points
        k2 = len(pattern.control_rows)
        flat_neutral = neutral.reshape(-1)
        # Columns: one per control coordinate displacement, and the constant.
        control_block = np.zeros((k2, k2 + 1))
        control_block[:, :-1] = np.eye(k2)
        control_block[:, -1] = flat_neutral[pattern.control_rows]
        state = np.zeros((2 * n, k2 + 1))
        state[:, -1] = flat_neutral
        state[pattern.control_rows] = control_block
        self.neutral_targets = neutral[pattern.control_indices]
        jacobians = {name: self._node_jacobian(pattern.steps[name], nodes[name].indices,
                                               frames.forward[name], neutral)
                     for name in pattern.names}
        schedule = pattern.schedule
        if max_sweeps > 1 and schedule.later:
            state = self._fixed_point(pattern, jacobians, control_block, state)
        else:
            state = self._sweeps(pattern, jacobians, control_block, state, tolerance, max_sweeps, scale)
        self.a = state[:, :-1].copy()
        self.b = state[:, -1].copy()

    def _sweeps(self, pattern, jacobians, control_block, state, tolerance, max_sweeps, scale):
        """Sweep after sweep until an update changes the face by less than ``tolerance``."""
        schedule = pattern.schedule
        self.sweeps = 0
        for sweep in range(max_sweeps):
            before = state.copy()
            _sweep(pattern, jacobians, schedule.first if sweep == 0 else schedule.later, state, control_block)
            self.sweeps = sweep + 1
            delta = np.abs(state - before)
            change = delta[:, :-1].max(initial=0.0) * NOMINAL_DRAG + delta[:, -1].max() / scale
            if change < tolerance:
                break
        return state

    def _fixed_point(self, pattern, jacobians, control_block, state):
        """Where the sweeps converge, solved directly.

        A later sweep is an affine map of the state, S -> G S + F.  One sweep run on the
        identity (no constants, controls read as zero) gives G, one on zero (constants and
        control targets) gives F -- both in a single pass over a widened state -- and the
        limit of the iteration solves (I - G) S = F on the rows the sweep writes; rows no
        node writes (a subtree without controls) keep their initial value.  This is the
        state the paper's repeated propagation tends to, without stopping early.
        """
        dim = state.shape[0]
        cols = control_block.shape[1]
        widened = np.zeros((dim, dim + cols))
        widened[:, :dim] = np.eye(dim)
        block = np.zeros((control_block.shape[0], dim + cols))
        block[:, dim:] = control_block
        written = _sweep(pattern, jacobians, pattern.schedule.later, widened, block)
        g, f = widened[:, :dim], widened[:, dim:]
        rows = np.nonzero(written)[0]
        kept = np.nonzero(~written)[0]
        result = state.copy()
        rhs = f[rows] + g[np.ix_(rows, kept)] @ state[kept]
        result[rows] = np.linalg.solve(np.eye(len(rows)) - g[np.ix_(rows, rows)], rhs)
        self.sweeps = 1
        return result

    @staticmethod
    def _node_jacobian(step: NodeStep, indices: np.ndarray, frame: Similarity, neutral: np.ndarray):
        op = step.operator
        a, b = float(frame.a), float(frame.b)
        m = np.array([[a, -b], [b, a]])
        m_inv = np.array([[a, b], [-b, a]]) / (a * a + b * b)
        t = np.asarray(frame.t, dtype=float)
        n = len(indices)
        left = np.matmul(m_inv, step.weighted_a_c.reshape(n, 2, 2 * n)).reshape(2 * n, n, 2)
        jac = np.matmul(left, m).reshape(2 * n, 2 * n)            # (I x M^-1) A_c W (I x M)
        x0v = (neutral[indices] @ m.T + t).reshape(-1)
        const_node = step.weighted_a_c.reshape(2 * n, n, 2).sum(1) @ t + op.a_x @ x0v + op.a_0
        const = ((const_node.reshape(n, 2) - t) @ m_inv.T).reshape(-1)
        return jac, const

    def at_rest(self) -> np.ndarray:
        """The face (N, 2) with every control at its neutral position."""
        return self.b.reshape(self.pattern.n_points, 2)

    def solve(self, targets: np.ndarray) -> np.ndarray:
        """The face (N, 2) for control targets (K, 2) in the order of the pattern's controls."""
        displacement = (np.asarray(targets, dtype=float) - self.neutral_targets).reshape(-1)
        return (self.a @ displacement + self.b).reshape(self.pattern.n_points, 2)
