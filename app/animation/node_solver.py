"""MAP at one node: the quadratic of Eq. 15, solved exactly or by the paper's gradient descent.

Notation (node frame, vectors of length D = 2n):

* ``c``  the constraints: dragged targets at control coordinates, the current
  estimate of every other coordinate (Sect. 4.2: propagation starts "from the
  current positions");
* ``x0`` the target person's neutral;
* ``X_rm = m_rm + Phi_rm b_rm`` (motion prior, Eq. 6), ``X_E = m_E + Phi_E b_E``
  (shape prior, Eq. 5).

Energy (negative log posterior, Eqs. 11-15) of the paper's method::

    E = (c - x0 - X_rm)^T S_IC^-1 (c - x0 - X_rm)              likelihood of C   (Eq. 12)
      + (x0 - X_E + X_rm)^T S_IX0^-1 (x0 - X_E + X_rm)         likelihood of X_0 (Eq. 13)
      + b_rm^T Lambda_rm^-1 b_rm + b_E^T Lambda_E^-1 b_E        priors            (Eqs. 7-8)

``S_IC`` is diagonal: ``sigma_control^2`` at controls, ``sigma_estimate^2`` elsewhere;
``S_IX0 = sigma_x0^2 I``.  E is quadratic in z = (b_rm, b_E), so its minimiser solves
H z = g exactly (Eq. 16); the paper minimises it by alternating gradient descent
instead, which ``solve_gradient_descent`` reproduces.

Identity.  With few training people the shape subspace cannot represent a new
person, and the paper's read-out X_E* = m_E + Phi_E b_E (Eq. 17) drifts towards
the training faces; its prior b_E^T Lambda_E^-1 b_E also pulls every face towards
the mean face.  With ``keep_identity``:

* the person's out-of-subspace residual rho = (I - Phi_E Phi_E^T)(x0 - m_E) is
  part of the person's shape model, X_E = m_E + Phi_E b_E + rho, so what the
  subspace cannot see (this person's individuality) is carried through unchanged;
* the shape prior is measured around the person's own point a0 = Phi_E^T (x0 - m_E):
  (b_E - a0)^T Lambda_E^-1 (b_E - a0).  It keeps the shape covariance -- changes
  along directions in which faces rarely vary are expensive -- but no longer pulls
  the person towards the mean face.

Both the paper's form and this one are available (``keep_identity=False`` / True).

Every method here is linear in (c, x0), so a node is compiled once per control
pattern into ``NodeOperator``: ``out = A_c (w * c) + A_x x0 + a``; patterns are
Woodbury updates of the node's control-free solve (``NodeBase``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.animation.node_prior import NodePrior

METHOD_KINDS = ("map", "no-shape-prior", "no-motion-prior", "hpca")
FREE_MOTION_RIDGE = 1e-6     # keeps the free motion of ``no-motion-prior`` well posed


@dataclass(frozen=True)
class SolverSettings:
    """Variances of the likelihoods (in eye-corner distances) and read-out choices.

    Attributes
    ----------
    sigma_control : float
        Standard deviation of ``S_IC`` at control coordinates: small, so natural
        drags are met within a fraction of a millimetre.
    sigma_estimate : float
        Standard deviation of ``S_IC`` at the other coordinates, whose constraint is
        the current estimate.
    sigma_x0 : float
        Standard deviation of ``S_IX0``: how closely X_0 + X_rm must be an expression
        shape the shape prior finds likely.
    keep_identity : bool
        Carry the person's out-of-subspace residual (see the module docstring).
    read_out : str
        ``"motion"`` (X_0 + X_rm*, the default: keeps the person exactly and meets natural
        controls most closely) or ``"shape"`` (X_E*, Eq. 17, with the identity residual
        when ``keep_identity``).  Both are MAP quantities of the same solve; they differ
        by the X_0 likelihood's residual, of the order of ``sigma_x0``.
    """

    sigma_control: float = 0.004
    sigma_estimate: float = 0.01
    sigma_x0: float = 0.01
    keep_identity: bool = True
    read_out: str = "motion"

    def __post_init__(self):
        for name in ("sigma_control", "sigma_estimate", "sigma_x0"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if self.read_out not in ("shape", "motion"):
            raise ValueError(f"read_out must be 'shape' or 'motion', got {self.read_out!r}")


@dataclass(frozen=True, eq=False)
class Quadratic:
    """E(z) = |A_1 z - (c + q_1 x0 + r_1)|^2_W + |A_2 z - (Q_2 x0 + r_2)|^2_{w0} + z^T diag(prior) z.

    Block 1 is the likelihood of the constraints C (weights W = S_IC^-1, the only part a
    control pattern changes), block 2 the likelihood of X_0 (absent for some methods).
    The gradient at z = 0 is ``g = A_1^T (w * (c + q_1 x0 + r_1)) + grad_x x0 + grad_0``
    and the read-out ``out = out_z z + out_x x0 + out_0``.
    """

    hessian: np.ndarray        # H = A_1^T W A_1 + w0 A_2^T A_2 + diag(prior)
    constraint_rows: np.ndarray  # A_1, (D, n_z)
    q1: float                  # block 1 target: c + q1 * x0 + r1
    r1: np.ndarray
    grad_x: np.ndarray         # block 2's part of g: grad_x @ x0 + grad_0
    grad_0: np.ndarray
    out_z: np.ndarray
    out_x: np.ndarray
    out_0: np.ndarray
    weights: np.ndarray        # w: the precision of each constraint coordinate
    blocks: tuple              # slices of z (b_rm, b_E) for the alternating descent

    def gradient(self, c: np.ndarray, x0: np.ndarray) -> np.ndarray:
        return (self.constraint_rows.T @ (self.weights * (c + self.q1 * x0 + self.r1))
                + self.grad_x @ x0 + self.grad_0)


@dataclass(frozen=True, eq=False)
class NodeOperator:
    """The compiled exact solution: ``out = A_c (w * c) + A_x x0 + a``."""

    a_c: np.ndarray
    a_x: np.ndarray
    a_0: np.ndarray
    weights: np.ndarray

    def apply(self, c: np.ndarray, x0: np.ndarray) -> np.ndarray:
        return self.a_c @ (self.weights * c) + self.a_x @ x0 + self.a_0


def constraint_weights(dim: int, control_coords: np.ndarray, settings: SolverSettings) -> np.ndarray:
    w = np.full(dim, 1.0 / settings.sigma_estimate ** 2)
    w[control_coords] = 1.0 / settings.sigma_control ** 2
    return w


def build_quadratic(node: NodePrior, kind: str, control_coords: np.ndarray,
                    settings: SolverSettings) -> Quadratic:
    """The node's energy for method ``kind`` with constraints strong at ``control_coords``."""
    if kind not in METHOD_KINDS:
        raise ValueError(f"unknown node method {kind!r}")
    d = node.dim
    eye = np.eye(d)
    w = constraint_weights(d, control_coords, settings)
    w0 = 1.0 / settings.sigma_x0 ** 2
    pr, pe = node.motion, node.shape
    phi_r, phi_e = pr.components_, pe.components_
    m_r, m_e = pr.mean_, pe.mean_
    proj_e = phi_e @ phi_e.T

    # Block 1 (constraints): A_1 z - (c + q1 x0 + r1); block 2 (X_0): A_2 z - (Q_2 x0 + r_2).
    coupling = None
    if kind == "map":
        mr_, me_ = phi_r.shape[1], phi_e.shape[1]
        a1 = np.hstack([phi_r, np.zeros((d, me_))])
        q1, r1 = -1.0, -m_r
        a2 = np.hstack([phi_r, -phi_e])
        if settings.keep_identity:
            coupling = (a2, -proj_e, -m_r + proj_e @ m_e)
        else:
            coupling = (a2, -eye, m_e - m_r)
        prior = np.concatenate([1 / pr.eigenvalues_, 1 / pe.eigenvalues_])
        z_blocks = (slice(0, mr_), slice(mr_, mr_ + me_))
        if settings.read_out == "motion":
            out_z, out_x, out_0 = np.hstack([phi_r, np.zeros((d, me_))]), eye, m_r
        elif settings.keep_identity:
            out_z, out_x, out_0 = np.hstack([np.zeros((d, mr_)), phi_e]), eye - proj_e, proj_e @ m_e
        else:
            out_z, out_x, out_0 = np.hstack([np.zeros((d, mr_)), phi_e]), np.zeros((d, d)), m_e
    elif kind == "no-shape-prior":
        a1, q1, r1 = phi_r, -1.0, -m_r
        prior = 1 / pr.eigenvalues_
        z_blocks = (slice(0, phi_r.shape[1]),)
        out_z, out_x, out_0 = phi_r, eye, m_r
    elif kind == "no-motion-prior":
        me_ = phi_e.shape[1]
        a1, q1, r1 = np.hstack([eye, np.zeros((d, me_))]), -1.0, np.zeros(d)
        a2 = np.hstack([eye, -phi_e])
        if settings.keep_identity:
            coupling = (a2, -proj_e, proj_e @ m_e)
            out_z, out_x, out_0 = np.hstack([np.zeros((d, d)), phi_e]), eye - proj_e, proj_e @ m_e
        else:
            coupling = (a2, -eye, m_e)
            out_z, out_x, out_0 = np.hstack([np.zeros((d, d)), phi_e]), np.zeros((d, d)), m_e
        prior = np.concatenate([np.full(d, FREE_MOTION_RIDGE), 1 / pe.eigenvalues_])
        z_blocks = (slice(0, d), slice(d, d + me_))
    else:  # hpca: Zhang et al. 2006, a shape subspace fitted to the constraints; no motion prior
        a1, q1, r1 = phi_e, 0.0, -m_e
        prior = 1 / pe.eigenvalues_
        z_blocks = (slice(0, phi_e.shape[1]),)
        out_z, out_x, out_0 = phi_e, np.zeros((d, d)), m_e

    hessian = np.diag(prior) + (a1.T * w) @ a1
    n_z = a1.shape[1]
    grad_x, grad_0 = np.zeros((n_z, d)), np.zeros(n_z)
    if settings.keep_identity and kind in ("map", "no-motion-prior"):
        # The shape prior measured around this person: (b_E - a0)^T Lambda_E^-1 (b_E - a0) with
        # a0 = Phi_E^T (x0 - m_E), so it judges the change of shape and does not pull the
        # person towards the mean face.
        e_block = z_blocks[1]
        grad_x[e_block] += phi_e.T / pe.eigenvalues_[:, None]
        grad_0[e_block] -= (phi_e.T @ m_e) / pe.eigenvalues_
    if coupling is not None:
        a2, q2, r2 = coupling
        hessian = hessian + w0 * (a2.T @ a2)
        grad_x, grad_0 = grad_x + w0 * (a2.T @ q2), grad_0 + w0 * (a2.T @ r2)
    return Quadratic(hessian, a1, q1, r1, grad_x, grad_0, out_z, out_x, out_0, w, z_blocks)


def compile_operator(quad: Quadratic) -> NodeOperator:
    """Exact minimiser of the quadratic, folded with the read-out into one linear map."""
    h_inv = np.linalg.inv(quad.hessian)
    h_inv = 0.5 * (h_inv + h_inv.T)
    left = quad.out_z @ h_inv
    a_c = left @ quad.constraint_rows.T
    return NodeOperator(a_c=a_c,
                        a_x=a_c * quad.weights[None, :] * quad.q1 + left @ quad.grad_x + quad.out_x,
                        a_0=a_c @ (quad.weights * quad.r1) + left @ quad.grad_0 + quad.out_0,
                        weights=quad.weights)


@dataclass(frozen=True, eq=False)
class NodeBase:
    """A node's quadratic with no controls, ready for control patterns (Woodbury).

    Controls raise the precision of some constraint coordinates from ``w_est`` to
    ``w_ctrl``: H = H_base + U diag(delta) U^T with U the constraint rows of those
    coordinates.  The inverse follows from H_base^-1 by the Woodbury identity, and so
    does every product the operator needs, so a new pattern (or a tempered control
    variance) costs rank-2k updates of precomputed matrices, not an inverse.
    """

    quad: Quadratic
    hessian_inv: np.ndarray     # H_base^-1
    left: np.ndarray            # L = out_z H_base^-1                 (D, n_z)
    left_constraints: np.ndarray  # L A_1^T                           (D, D)
    left_grad_x: np.ndarray     # L grad_x                            (D, D)
    left_grad_0: np.ndarray     # L grad_0                            (D,)


def node_base(node: NodePrior, kind: str, settings: SolverSettings) -> NodeBase:
    quad = build_quadratic(node, kind, np.zeros(0, dtype=np.intp), settings)
    h_inv = np.linalg.inv(quad.hessian)
    h_inv = 0.5 * (h_inv + h_inv.T)
    left = quad.out_z @ h_inv
    return NodeBase(quad, h_inv, left, left @ quad.constraint_rows.T, left @ quad.grad_x, left @ quad.grad_0)


def pattern_operator(base: NodeBase, control_coords: np.ndarray, sigma_control: float) -> NodeOperator:
    """The node's exact operator with controls at ``control_coords`` (Woodbury update of ``base``).

    With V = H^-1 U and S = (delta^-1 + U^T V)^-1, the new out_z H^-1 is L - (L U) S V^T,
    so each product with it is the base product minus a rank-r correction.
    """
    quad = base.quad
    weights = quad.weights.copy()
    a_c, g_x, g_0 = base.left_constraints, base.left_grad_x, base.left_grad_0
    w_ctrl = 1.0 / sigma_control ** 2
    if len(control_coords):
        weights[control_coords] = w_ctrl
        # A control as loose as an estimate changes nothing (and would divide by zero below).
        control_coords = control_coords[~np.isclose(quad.weights[control_coords], w_ctrl, rtol=1e-12, atol=0.0)]
    if len(control_coords):
        u = quad.constraint_rows[control_coords].T                  # (n_z, r)
        v = base.hessian_inv @ u                                    # H^-1 U
        delta = w_ctrl - quad.weights[control_coords]
        core = np.linalg.inv(np.diag(1.0 / delta) + u.T @ v)        # (delta^-1 + U^T H^-1 U)^-1
        correction = (base.left @ u) @ core                         # (D, r)
        a_c = a_c - correction @ (v.T @ quad.constraint_rows.T)
        g_x = g_x - correction @ (v.T @ quad.grad_x)
        g_0 = g_0 - correction @ (v.T @ quad.grad_0)
    return NodeOperator(a_c=a_c,
                        a_x=a_c * weights[None, :] * quad.q1 + g_x + quad.out_x,
                        a_0=a_c @ (weights * quad.r1) + g_0 + quad.out_0,
                        weights=weights)


def solve_gradient_descent(quad: Quadratic, c: np.ndarray, x0: np.ndarray, tol: float = 1e-9,
                           max_iter: int = 100000) -> np.ndarray:
    """The paper's solver: alternating gradient descent over the blocks (b_rm, then b_E).

    Each block takes steps of 1/L (L its largest curvature) for a few iterations, then
    the other block; the blocks alternate until the gradient norm has fallen below
    ``tol`` times its initial value.
    """
    g = quad.gradient(c, x0)
    h = quad.hessian
    z = np.zeros(len(g))
    steps = [1.0 / np.linalg.eigvalsh(h[b, b]).max() for b in quad.blocks]
    start = np.linalg.norm(g) or 1.0
    for _ in range(max_iter):
        for block, step in zip(quad.blocks, steps):
            for _ in range(10):
                z[block] -= step * (h[block] @ z - g[block])
        if np.linalg.norm(h @ z - g) <= tol * start:
            break
    return quad.out_z @ z + quad.out_x @ x0 + quad.out_0
