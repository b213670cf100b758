"""The priors of one node of the face tree (paper Sect. 3-4).

Each node holds, in its own normalised frame (see ``normalization.py``):

* the node's mean neutral shape (the target of the node's similarity transform);
* the expression **motion** prior P(X_rm) = G(m_rm, Phi_rm Lambda_rm Phi_rm^T) (Eq. 6);
* the expression **shape** prior P(X_E) = G(m_E, Phi_E Lambda_E Phi_E^T) (Eq. 5);
* per expression label, the mean motion at full intensity (for the presets);
* the motion range: per motion mode, the lowest and highest b_i / sqrt(lambda_i) any
  training motion reached, widened to include zero (what "natural" means for this
  node; see ``naturalness.py``).  A Gaussian is symmetric, the range is not: the jaw
  drops far but cannot rise through the mouth.

Vectors are the node's points flattened as (x0, y0, x1, y1, ...).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.pca import PCAModel


@dataclass(frozen=True, eq=False)
class NodePrior:
    name: str
    indices: np.ndarray          # global point indices of the node, sorted
    mean_neutral: np.ndarray     # (n, 2) in the node frame
    motion: PCAModel
    shape: PCAModel
    label_motion: dict           # label -> (2n,) mean motion per unit intensity
    motion_low: np.ndarray | None = None   # (m,) min over training of b_i / sqrt(lambda_i), <= 0
    motion_high: np.ndarray | None = None  # (m,) max over training of b_i / sqrt(lambda_i), >= 0

    @property
    def dim(self) -> int:
        return 2 * len(self.indices)

    def to_arrays(self) -> dict:
        prefix = f"node/{self.name}/"
        arrays = {f"{prefix}indices": self.indices, f"{prefix}mean_neutral": self.mean_neutral}
        arrays.update(self.motion.to_arrays(f"{prefix}motion/"))
        arrays.update(self.shape.to_arrays(f"{prefix}shape/"))
        for label, motion in self.label_motion.items():
            arrays[f"{prefix}label/{label}"] = motion
        arrays[f"{prefix}motion_low"] = self.motion_low
        arrays[f"{prefix}motion_high"] = self.motion_high
        return arrays

    @classmethod
    def from_arrays(cls, name: str, arrays) -> "NodePrior":
        prefix = f"node/{name}/"
        labels = {key[len(prefix) + 6:]: np.asarray(arrays[key], dtype=float)
                  for key in arrays if key.startswith(f"{prefix}label/")}
        return cls(name, np.asarray(arrays[f"{prefix}indices"], dtype=np.intp),
                   np.asarray(arrays[f"{prefix}mean_neutral"], dtype=float),
                   PCAModel.from_arrays(arrays, f"{prefix}motion/"),
                   PCAModel.from_arrays(arrays, f"{prefix}shape/"), labels,
                   np.asarray(arrays[f"{prefix}motion_low"], dtype=float),
                   np.asarray(arrays[f"{prefix}motion_high"], dtype=float))

    def motion_coefficients(self, motion: np.ndarray) -> np.ndarray:
        """b_i / sqrt(lambda_i) of node-frame motions (..., 2n)."""
        return self.motion.project(motion) / np.sqrt(self.motion.eigenvalues_)


def fit_node_prior(name: str, indices: np.ndarray, neutral_n: np.ndarray, expression_n: np.ndarray,
                   mean_neutral: np.ndarray, labels: np.ndarray, intensity: np.ndarray | None,
                   variance: float, motion_mean: str = "data") -> NodePrior:
    """Learn a node's priors from node-frame neutrals and expressions (K, n, 2).

    ``motion_mean="zero"`` centres the motion prior on no motion instead of the
    average training motion (see ``ExpressionModel``).
    """
    k = len(neutral_n)
    motion = (expression_n - neutral_n).reshape(k, -1)
    shapes = expression_n.reshape(k, -1)
    scale = np.ones(k) if intensity is None else np.maximum(np.asarray(intensity, dtype=float), 1e-3)
    label_motion = {}
    for label in np.unique(labels):
        sel = labels == label
        # Mean motion per unit intensity: a least-squares slope through the origin.
        label_motion[str(label)] = (motion[sel] * scale[sel, None]).sum(0) / np.sum(scale[sel] ** 2)
    node = NodePrior(name, np.asarray(indices, dtype=np.intp), mean_neutral,
                     PCAModel(variance, center=motion_mean == "data").fit(motion),
                     PCAModel(variance).fit(shapes), label_motion)
    z = node.motion_coefficients(motion)
    return NodePrior(node.name, node.indices, node.mean_neutral, node.motion, node.shape, label_motion,
                     np.minimum(z.min(0), 0.0), np.maximum(z.max(0), 0.0))
