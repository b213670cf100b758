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
the training faces.  With ``keep_identity`` the person's out-of-subspace residual
rho = (I - Phi_E Phi_E^T)(x0 - m_E) is part of the person's shape model,
X_E = m_E + Phi_E b_E + rho: the shape prior still judges everything it can see,
and what it cannot see (this person's individuality) is carried through
unchanged.  With no controls the read-out is then x0 exactly.

Every method here is linear in (c, x0), so a node is compiled once per control
pattern into ``NodeOperator``: ``out = A_c (w * c) + A_x x0 + a``.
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
        ``"shape"`` (X_E*, Eq. 17) or ``"motion"`` (X_0 + X_rm*).
    """

    sigma_control: float = 0.004
    sigma_estimate: float = 0.01
    sigma_x0: float = 0.01
    keep_identity: bool = True
    read_out: str = "shape"

    def __post_init__(self):
        for name in ("sigma_control", "sigma_estimate", "sigma_x0"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if self.read_out not in ("shape", "motion"):
            raise ValueError(f"read_out must be 'shape' or 'motion', got {self.read_out!r}")


@dataclass(frozen=True, eq=False)
class Quadratic:
    """E(z) = sum_i |A_i z - (P_i c + Q_i x0 + r_i)|^2_{W_i} + z^T diag(prior) z, and the read-out."""

    hessian: np.ndarray        # H
    grad_c: np.ndarray         # g = grad_c @ (w * c) + grad_x @ x0 + grad_0
    grad_x: np.ndarray
    grad_0: np.ndarray
    out_z: np.ndarray          # out = out_z @ z + out_x @ x0 + out_0
    out_x: np.ndarray
    out_0: np.ndarray
    weights: np.ndarray        # w: the precision of each constraint coordinate
    blocks: tuple              # slices of z (b_rm, b_E) for the alternating descent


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

    # Residual blocks: (A, P, Q, r, weights) with residual A z - (P c + Q x0 + r).
    if kind == "map":
        mr_, me_ = phi_r.shape[1], phi_e.shape[1]
        a1 = np.hstack([phi_r, np.zeros((d, me_))])
        a2 = np.hstack([phi_r, -phi_e])
        if settings.keep_identity:
            q2, r2 = -proj_e, -m_r + proj_e @ m_e
        else:
            q2, r2 = -eye, m_e - m_r
        blocks = [(a1, eye, -eye, -m_r, w), (a2, None, q2, r2, np.full(d, w0))]
        prior = np.concatenate([1 / pr.eigenvalues_, 1 / pe.eigenvalues_])
        z_blocks = (slice(0, mr_), slice(mr_, mr_ + me_))
        if settings.read_out == "motion":
            out_z, out_x, out_0 = np.hstack([phi_r, np.zeros((d, me_))]), eye, m_r
        elif settings.keep_identity:
            out_z, out_x, out_0 = np.hstack([np.zeros((d, mr_)), phi_e]), eye - proj_e, proj_e @ m_e
        else:
            out_z, out_x, out_0 = np.hstack([np.zeros((d, mr_)), phi_e]), np.zeros((d, d)), m_e
    elif kind == "no-shape-prior":
        blocks = [(phi_r, eye, -eye, -m_r, w)]
        prior = 1 / pr.eigenvalues_
        z_blocks = (slice(0, phi_r.shape[1]),)
        out_z, out_x, out_0 = phi_r, eye, m_r
    elif kind == "no-motion-prior":
        me_ = phi_e.shape[1]
        a1 = np.hstack([eye, np.zeros((d, me_))])
        a2 = np.hstack([eye, -phi_e])
        if settings.keep_identity:
            q2, r2 = -proj_e, proj_e @ m_e
            out_z, out_x, out_0 = np.hstack([np.zeros((d, d)), phi_e]), eye - proj_e, proj_e @ m_e
        else:
            q2, r2 = -eye, m_e
            out_z, out_x, out_0 = np.hstack([np.zeros((d, d)), phi_e]), np.zeros((d, d)), m_e
        blocks = [(a1, eye, -eye, np.zeros(d), w), (a2, None, q2, r2, np.full(d, w0))]
        prior = np.concatenate([np.full(d, FREE_MOTION_RIDGE), 1 / pe.eigenvalues_])
        z_blocks = (slice(0, d), slice(d, d + me_))
    else:  # hpca: Zhang et al. 2006, a shape subspace fitted to the constraints; no motion prior
        blocks = [(phi_e, eye, np.zeros((d, d)), -m_e, w)]
        prior = 1 / pe.eigenvalues_
        z_blocks = (slice(0, phi_e.shape[1]),)
        out_z, out_x, out_0 = phi_e, np.zeros((d, d)), m_e

    n_z = blocks[0][0].shape[1]
    hessian = np.diag(prior)
    grad_c = np.zeros((n_z, d))
    grad_x = np.zeros((n_z, d))
    grad_0 = np.zeros(n_z)
    for a, p, q, r, wb in blocks:
        awt = a.T * wb                      # A^T W
        hessian = hessian + awt @ a
        if p is not None:
            # p is the identity wherever it occurs, and W is folded into the input: g_c = A^T (w * c).
            grad_c = grad_c + a.T
        grad_x = grad_x + awt @ q
        grad_0 = grad_0 + awt @ r
    return Quadratic(hessian, grad_c, grad_x, grad_0, out_z, out_x, out_0, w, z_blocks)


def compile_operator(quad: Quadratic) -> NodeOperator:
    """Exact minimiser of the quadratic, folded with the read-out into one linear map."""
    h_inv = np.linalg.inv(quad.hessian)
    h_inv = 0.5 * (h_inv + h_inv.T)
    return NodeOperator(a_c=quad.out_z @ h_inv @ quad.grad_c,
                        a_x=quad.out_z @ h_inv @ quad.grad_x + quad.out_x,
                        a_0=quad.out_z @ h_inv @ quad.grad_0 + quad.out_0,
                        weights=quad.weights)


def solve_gradient_descent(quad: Quadratic, c: np.ndarray, x0: np.ndarray, tol: float = 1e-10,
                           max_iter: int = 200000) -> np.ndarray:
    """The paper's solver: alternating gradient descent over the blocks (b_rm, then b_E).

    Each block takes steps of 1/L (L its largest curvature) until the energy stops
    decreasing; blocks alternate until the coefficients change by less than ``tol``.
    """
    g = quad.grad_c @ (quad.weights * c) + quad.grad_x @ x0 + quad.grad_0
    h = quad.hessian
    z = np.zeros(len(g))
    steps = [1.0 / np.linalg.eigvalsh(h[b, b]).max() for b in quad.blocks]
    for _ in range(max_iter):
        change = 0.0
        for block, step in zip(quad.blocks, steps):
            for _ in range(20):
                delta = step * (h[block] @ z - g[block])
                z[block] -= delta
                change = max(change, float(np.abs(delta).max()))
        if change < tol:
            break
    return quad.out_z @ z + quad.out_x @ x0 + quad.out_0
