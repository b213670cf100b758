"""The propagation methods: the paper's, its ablations and baselines, in one table.

Every place that lists methods (the propagator, the solve cache, the evaluation, the
editor's menu and its session files) reads this table.

==================  =========================================================================
``map-mp``           the paper's method: MAP with both priors + extended motion propagation
``map-global``       one MAP over the whole face, no propagation
``no-motion-prior``  ablation (Sect. 5): MAP without the motion prior
``no-shape-prior``   ablation: MAP without the shape prior
``hpca-mp``          baseline (Zhang et al. 2006): hierarchical PCA of shapes only + propagation
``tps``              a thin-plate-spline warp of the neutral through the controls
``controls-only``    only the dragged points move
==================  =========================================================================
"""

from __future__ import annotations

from dataclasses import dataclass
from app.errors import check_choice


@dataclass(frozen=True)
class Method:
    """One propagation method.

    Attributes
    ----------
    name : str
        The name used on the command line, in sessions and reports.
    label : str
        What a menu shows.
    node_kind : str or None
        The node solver it uses (``node_solver.METHOD_KINDS``); None for methods without priors.
    guarded : bool
        By default it returns the closest natural face to an unnatural drag (``naturalness``).
    single_node : bool
        One MAP at the root node instead of propagation over the tree.
    menu_position : int or None
        Where the editor's method menu offers it (None: not offered).
    """

    name: str
    label: str
    node_kind: str | None
    guarded: bool = False
    single_node: bool = False
    menu_position: int | None = None


METHOD_TABLE = (
    Method("map-mp", "map-mp (MAP + propagation)", "map", guarded=True, menu_position=0),
    Method("map-global", "map-global (one MAP, no propagation)", "map", guarded=True, single_node=True),
    Method("no-shape-prior", "no-shape-prior", "no-shape-prior", menu_position=3),
    Method("no-motion-prior", "no-motion-prior", "no-motion-prior", menu_position=4),
    Method("hpca-mp", "hpca-mp (hierarchical PCA)", "hpca", menu_position=1),
    Method("tps", "tps (thin-plate spline)", None, menu_position=2),
    Method("controls-only", "controls-only", None),
)
_BY_NAME = {m.name: m for m in METHOD_TABLE}
METHODS = tuple(_BY_NAME)
GUARDED = tuple(m.name for m in METHOD_TABLE if m.guarded)
EDITOR_METHODS = tuple(m.name for m in sorted((m for m in METHOD_TABLE if m.menu_position is not None),
                                              key=lambda m: m.menu_position))


def get_method(name: str) -> Method:
    """The method called ``name``; ``ValueError`` naming the known ones otherwise."""
    return _BY_NAME[check_choice(name, METHODS, "method")]
