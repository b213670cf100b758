"""The ``Layout``: what each landmark of a face shape means.

A layout names the points, groups them into the paper's seven components
(Sect. 3: left/right eye ``LE``/``RE``, left/right brow ``LB``/``RB``, nose
``NS``, mouth ``MS``, contour ``FC``), arranges the components in the
hierarchical face tree used by motion propagation (Sect. 4.2), lists the
curves a drawing passes through, names the anatomical points shared between
layouts, gives the left/right mirror map, and offers named control sets.

"Left" and "right" are the subject's: the subject's right eye is on the left
of the image, as in the iBUG 300-W convention.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from app.geometry import Similarity, fit_similarity, similarity_from_two_points

COMPONENTS = ("LE", "RE", "LB", "RB", "NS", "MS", "FC")
# Where the outer eye corners sit in a face's eye frame (``Layout.eye_frame``).
_FRAME_RIGHT, _FRAME_LEFT = np.array([-0.5, 0.0]), np.array([0.5, 0.0])

# The face tree of Sect. 4.2.  The nose sits in the lower face: its moving parts
# (alae, nostrils, tip) move with the upper lip (AU9 nose wrinkler, AU10 upper-lip
# raiser), while the bridge top barely moves with the brows; placing it with the
# mouth lets a drag of the upper lip flare the nostrils and lets nose controls
# shape the mouth.  The contour goes to the lower face with the jaw (AU26/27).
STANDARD_TREE = {
    "FACE": ("UF", "LF"),
    "UF": ("LB", "RB", "LE", "RE"),
    "LF": ("NS", "MS", "FC"),
    "LE": (), "RE": (), "LB": (), "RB": (), "NS": (), "MS": (), "FC": (),
}


def mirror_from_pairs(n_points: int, pairs) -> list[int]:
    """The mirror map of ``n_points`` points given the left/right ``(a, b)`` pairs (others map to themselves)."""
    mirror = list(range(n_points))
    for a, b in pairs:
        mirror[a], mirror[b] = b, a
    return mirror


@dataclass(frozen=True)
class Curve:
    """Landmarks a drawn feature curve passes through, in order."""

    name: str
    indices: tuple[int, ...]
    closed: bool = False


@dataclass(frozen=True, eq=False)
class Layout:
    """An immutable landmark layout (see the module docstring).

    Attributes
    ----------
    name : str
    n_points : int
    point_names : tuple of str, one per point
    components : dict
        Component name (``LE``, ``RE``, ``LB``, ``RB``, ``NS``, ``MS``, ``FC``) to point indices.
    tree : dict
        Node name to the names of its child nodes; leaves (components) map to ``()``.
    curves : tuple of Curve
    anatomy : dict
        Anatomical name (``"left_eye_outer"``, ``"nose_tip"``, ...) to point index.
    mirror : ndarray of int, shape (n_points,)
        ``mirror[i]`` is the point that ``i`` becomes when the face is flipped left/right.
    control_sets : dict
        Name to point indices; every layout has ``"paper15"`` (Sect. 5.4) and ``"all"``.
    opposing : dict
        Name to ``(upper, lower)`` index pairs that may meet but never cross
        (``"right_lids"``, ``"left_lids"``, ``"inner_lips"``, ``"outer_lips"``).
    root : str
        The tree's root node.
    """

    name: str
    point_names: tuple[str, ...]
    components: dict
    tree: dict
    curves: tuple[Curve, ...]
    anatomy: dict
    mirror: np.ndarray
    control_sets: dict
    opposing: dict = field(default_factory=dict)
    root: str = "FACE"
    description: str = ""
    _node_cache: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        n = len(self.point_names)
        mirror = np.asarray(self.mirror, dtype=np.intp)
        mirror.setflags(write=False)
        object.__setattr__(self, "mirror", mirror)
        control_sets = dict(self.control_sets)
        control_sets.setdefault("all", tuple(range(n)))
        object.__setattr__(self, "control_sets", control_sets)
        self._validate()

    @property
    def n_points(self) -> int:
        return len(self.point_names)

    # -- tree ---------------------------------------------------------------
    def leaves(self) -> tuple[str, ...]:
        """The tree's leaf nodes (the components), in the order of ``components``."""
        return tuple(c for c in self.components if not self.tree.get(c))

    def node_indices(self, node: str) -> np.ndarray:
        """Sorted point indices of a tree node: its own points or the union of its leaves."""
        cached = self._node_cache.get(node)
        if cached is not None:
            return cached
        if node in self.components:
            indices = np.asarray(sorted(self.components[node]), dtype=np.intp)
        elif node in self.tree:
            parts = [self.node_indices(child) for child in self.tree[node]]
            indices = np.unique(np.concatenate(parts))
        else:
            raise ValueError(f"layout {self.name!r} has no tree node {node!r}")
        indices.setflags(write=False)
        self._node_cache[node] = indices
        return indices

    def parent(self, node: str) -> str | None:
        for candidate, children in self.tree.items():
            if node in children:
                return candidate
        return None

    def control_set(self, name: str) -> np.ndarray:
        if name not in self.control_sets:
            known = ", ".join(sorted(self.control_sets))
            raise ValueError(f"layout {self.name!r} has no control set {name!r} (known: {known})")
        return np.asarray(self.control_sets[name], dtype=np.intp)

    def anatomical(self, *names: str) -> np.ndarray:
        """Indices of named anatomical points, in the order given."""
        missing = [n for n in names if n not in self.anatomy]
        if missing:
            raise ValueError(f"layout {self.name!r} has no anatomical point {missing[0]!r}")
        return np.asarray([self.anatomy[n] for n in names], dtype=np.intp)

    def _named_points(self, *names: str) -> np.ndarray:
        """``anatomical(*names)``, built once (read-only): frames are built on every drag."""
        key = ("named",) + names
        cached = self._node_cache.get(key)
        if cached is None:
            cached = self.anatomical(*names)
            cached.setflags(write=False)
            self._node_cache[key] = cached
        return cached

    def outer_eye_corners(self) -> np.ndarray:
        """Outer eye corners (right, left): the normaliser of every error measure here."""
        return self._named_points("right_eye_outer", "left_eye_outer")

    def eye_corners(self) -> np.ndarray:
        """All four eye corners (right outer, right inner, left inner, left outer).

        They do not move with expression, so they align an expression onto its neutral (Sect. 5).
        """
        return self._named_points("right_eye_outer", "right_eye_inner", "left_eye_inner", "left_eye_outer")

    def align_by_eye_corners(self, shapes: np.ndarray, onto: np.ndarray) -> np.ndarray:
        """``shapes`` (K, N, 2) moved onto ``onto`` (K, N, 2) by the least-squares similarity of
        their four eye corners: an expression onto its neutral, head motion removed (Sect. 5)."""
        corners = self.eye_corners()
        shapes = np.asarray(shapes, dtype=float)
        return fit_similarity(shapes[..., corners, :], np.asarray(onto, dtype=float)[..., corners, :]).apply(shapes)

    def eye_corner_distance(self, shape: np.ndarray):
        """Distance between the outer eye corners of a shape (N, 2) -> float, or a batch (..., N, 2) -> array."""
        right, left = self.outer_eye_corners()
        shape = np.asarray(shape, dtype=float)
        distance = np.linalg.norm(shape[..., left, :] - shape[..., right, :], axis=-1)
        return float(distance) if distance.ndim == 0 else distance

    def eye_frame(self, shape: np.ndarray) -> Similarity:
        """The similarity into the face's own frame: origin between the outer eye corners, x from
        the subject's right corner to the left one, y down (image-like), unit their distance.

        Every test and measure that must hold at any scale and in-plane rotation runs in it.
        Works on one shape (N, 2) or a batch (K, N, 2); raises ``ValueError`` when the two
        corners coincide.
        """
        right, left = self.outer_eye_corners()
        shape = np.asarray(shape, dtype=float)
        return similarity_from_two_points(shape[..., right, :], shape[..., left, :], _FRAME_RIGHT, _FRAME_LEFT)

    # -- checks -------------------------------------------------------------
    def _validate(self) -> None:
        n = self.n_points
        if len(set(self.point_names)) != n:
            raise ValueError(f"layout {self.name}: point names are not unique")
        missing = [c for c in COMPONENTS if c not in self.components]
        if missing:
            raise ValueError(f"layout {self.name}: components {missing} missing")
        covered = np.zeros(n, dtype=int)
        for name, idx in self.components.items():
            covered[list(idx)] += 1
        if not np.all(covered == 1):
            raise ValueError(f"layout {self.name}: every point must be in exactly one component")
        if self.mirror.shape != (n,) or not np.array_equal(self.mirror[self.mirror], np.arange(n)):
            raise ValueError(f"layout {self.name}: mirror map must be an involution over {n} points")
        for name, idx in list(self.anatomy.items()) + [
            (k, i) for k, v in self.control_sets.items() for i in v
        ]:
            if not 0 <= int(idx) < n:
                raise ValueError(f"layout {self.name}: index {idx} of {name} out of range")
        for curve in self.curves:
            if any(not 0 <= i < n for i in curve.indices):
                raise ValueError(f"layout {self.name}: curve {curve.name} out of range")
        if self.root not in self.tree:
            raise ValueError(f"layout {self.name}: root {self.root} not in tree")
        leaves = set(self._leaves_below(self.root))
        if leaves != set(self.components):
            raise ValueError(f"layout {self.name}: the tree must reach every component exactly")

    def _leaves_below(self, node: str) -> list[str]:
        children = self.tree.get(node, ())
        if not children:
            return [node]
        return [leaf for child in children for leaf in self._leaves_below(child)]
