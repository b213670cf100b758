"""Pictures of landmark data: pair grids and people x expressions grids (OpenCV, no display)."""

from __future__ import annotations

import numpy as np

from app.data.pairs import EXPRESSIONS, PairsArchive
from app.geometry import fit_similarity
from app.landmarks import get_layout
from app.landmarks.draw import draw_shape

TILE = 220
NEUTRAL_GREY = (175, 175, 175)


def _frame(shape: np.ndarray, size: int = TILE, margin: float = 0.12):
    """Similarity placing ``shape`` upright and centred in a ``size`` square tile."""
    lo, hi = shape.min(0), shape.max(0)
    scale = size * (1 - 2 * margin) / max((hi - lo).max(), 1e-9)
    centre = 0.5 * (lo + hi)
    return lambda p: (np.asarray(p) - centre) * scale + size / 2


def _label(tile: np.ndarray, text: str) -> None:
    import cv2

    cv2.putText(tile, text, (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (40, 40, 40), 1, cv2.LINE_AA)


def align_to_neutral(pairs: PairsArchive) -> np.ndarray:
    """Expressions aligned to their neutrals by the eye corners (as the model sees them)."""
    layout = get_layout(pairs.layout)
    corners = layout.anatomical("right_eye_outer", "right_eye_inner", "left_eye_inner", "left_eye_outer")
    return fit_similarity(pairs.expression[:, corners], pairs.neutral[:, corners]).apply(pairs.expression)


def pair_tile(neutral: np.ndarray, expression: np.ndarray, layout: str, text: str = "",
              show_neutral: bool = True) -> np.ndarray:
    to_tile = _frame(np.vstack([neutral, expression]))
    tile = np.full((TILE, TILE, 3), 255, np.uint8)
    if show_neutral:
        tile = draw_shape(tile, to_tile(neutral), layout, colour=NEUTRAL_GREY, radius=0.8)
    tile = draw_shape(tile, to_tile(expression), layout, radius=1.2)
    if text:
        _label(tile, text)
    return tile


def pairs_grid(pairs: PairsArchive, max_pairs: int = 24, columns: int = 6,
               neutral_only: bool = False) -> np.ndarray:
    """Tiles of the first ``max_pairs`` pairs: neutral grey, expression in colour."""
    n = min(len(pairs), max(1, max_pairs))
    aligned = align_to_neutral(pairs.select(np.arange(n))) if not neutral_only else pairs.neutral[:n]
    tiles = []
    for k in range(n):
        text = "" if neutral_only else f"{pairs.subject[k]} {pairs.label[k]}"
        if pairs.intensity is not None and not neutral_only:
            text += f" {pairs.intensity[k]:.2f}"
        tiles.append(pair_tile(pairs.neutral[k], aligned[k], pairs.layout, text, not neutral_only))
    return _assemble(tiles, columns)


def _assemble(tiles: list[np.ndarray], columns: int) -> np.ndarray:
    columns = min(columns, len(tiles))
    rows = -(-len(tiles) // columns)
    blank = np.full_like(tiles[0], 255)
    tiles = tiles + [blank] * (rows * columns - len(tiles))
    grid = np.vstack([np.hstack(tiles[r * columns:(r + 1) * columns]) for r in range(rows)])
    grid[::TILE, :] = 225
    grid[:, ::TILE] = 225
    return grid


def people_by_expression_grid(pairs: PairsArchive, people: int = 5, intensity: float = 1.0) -> np.ndarray:
    """Rows: people; columns: neutral then the six expressions at ``intensity``."""
    tiles = []
    for subject in pairs.subjects[:people]:
        mine = pairs.select(pairs.subject == subject)
        if mine.intensity is not None:
            mine = mine.select(np.isclose(mine.intensity, intensity))
        aligned = align_to_neutral(mine)
        base = mine.neutral[0]
        tiles.append(pair_tile(base, base, pairs.layout, f"{subject} neutral", show_neutral=False))
        for label in EXPRESSIONS:
            k = np.nonzero(mine.label == label)[0]
            if len(k):
                tiles.append(pair_tile(mine.neutral[k[0]], aligned[k[0]], pairs.layout, label))
            else:
                tiles.append(np.full((TILE, TILE, 3), 255, np.uint8))
    return _assemble(tiles, 1 + len(EXPRESSIONS))
