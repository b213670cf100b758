"""Built-in layouts by name, and the shared anatomical points of two layouts."""

from __future__ import annotations

from functools import lru_cache

from app.landmarks import ar22, face80, ibug68, muct76
from app.landmarks.layout import Layout
from app.errors import check_choice

_BUILDERS = {"face80": face80.build, "ibug68": ibug68.build, "muct76": muct76.build, "ar22": ar22.build}
DEFAULT_LAYOUT = "face80"


def layout_names() -> tuple[str, ...]:
    return tuple(_BUILDERS)


@lru_cache(maxsize=None)
def _build(name: str) -> Layout:
    return _BUILDERS[name]()


def get_layout(name: str | Layout = DEFAULT_LAYOUT) -> Layout:
    """A built-in layout by name (``face80``, ``ibug68``, ``muct76``, ``ar22``); a Layout passes through."""
    if isinstance(name, Layout):
        return name
    return _build(check_choice(name, _BUILDERS, "layout"))


def layout_for_point_count(n_points: int) -> Layout:
    """The built-in layout with ``n_points`` points (each built-in count is unique)."""
    for name in _BUILDERS:
        layout = get_layout(name)
        if layout.n_points == n_points:
            return layout
    raise ValueError(f"no built-in layout has {n_points} points (known: "
                     + ", ".join(f"{n} {get_layout(n).n_points}" for n in _BUILDERS) + ")")


def correspondence(a: str | Layout, b: str | Layout) -> list[tuple[int, int]]:
    """``(index_in_a, index_in_b)`` for every anatomical point both layouts name."""
    la, lb = get_layout(a), get_layout(b)
    return [(ia, lb.anatomy[name]) for name, ia in la.anatomy.items() if name in lb.anatomy]
