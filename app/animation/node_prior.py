"""The priors of one node of the face tree (paper Sect. 3-4).

Each node holds, in its own normalised frame (see ``normalization.py``):

* the node's mean neutral shape (the target of the node's similarity transform);
* the expression **motion** prior P(X_rm) = G(m_rm, Phi_rm Lambda_rm Phi_rm^T) (Eq. 6);
* the expression **shape** prior P(X_E) = G(m_E, Phi_E Lambda_E Phi_E^T) (Eq. 5);
* per expression label, the mean motion at full intensity (for the presets);
* the motion bound: the largest |b_i| / sqrt(lambda_i) any training motion reached
  (what "natural" means for this node; see ``naturalness.py``).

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
    motion_bound: float = np.inf  # max over training motions of max_i |b_i| / sqrt(lambda_i)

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
        arrays[f"{prefix}motion_bound"] = np.array(self.motion_bound)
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
                   float(arrays[f"{prefix}motion_bound"]))

    def motion_extremity(self, motion: np.ndarray) -> np.ndarray:
        """max_i |b_i| / sqrt(lambda_i) of node-frame motions (..., 2n)."""
        b = self.motion.project(motion)
        return np.abs(b / np.sqrt(self.motion.eigenvalues_)).max(axis=-1)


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
    bound = float(node.motion_extremity(motion).max())
    return NodePrior(node.name, node.indices, node.mean_neutral, node.motion, node.shape, label_motion, bound)
