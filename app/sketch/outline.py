"""The outline of a variable-width pen stroke, as polygons a filler can paint.

A stroke of centre line ``P`` and widths ``W`` covers the band between the two
offset curves ``P +- n W/2`` (``n`` the unit normal, mitred at the joins),
closed by round caps.  One polygon for a long stroke would overlap itself
wherever the stroke turns back (a closed lip line that is flat while the mouth
is shut, a loop), and polygon fillers (OpenCV, SVG's default) paint overlaps by
the even-odd rule, i.e. leave holes.  So the band is cut into pieces that turn
by less than about ``MAX_TURN``; each piece runs one segment into the next, so
their union has no seam.

All strokes of a frame are computed together -- offsets, caps, the cut into
pieces and the order of every polygon's vertices are array arithmetic over all
vertices at once -- because a frame must render in a few milliseconds.
"""

from __future__ import annotations

import numpy as np

MAX_TURN = np.radians(110.0)  # turning allowed inside one piece (one more join where pieces overlap)
MAX_MITER = 2.0               # longest miter, in half-widths
CAP_POINTS = 5                # vertices of a round cap (between the two sides)
_EPS = 1e-9
_CAP_ANGLES = np.linspace(0.0, np.pi, CAP_POINTS + 2)[1:-1]


def _prepare(points_list, widths_list, closed_list):
    """Concatenate the strokes (closed ones go round once more by a segment), dropping repeated vertices."""
    pts, hws, closed_flags = [], [], []
    for p, w, closed in zip(points_list, widths_list, closed_list):
        if closed and len(p) > 2:
            p = np.concatenate([p, p[:2]])
            w = np.concatenate([w, w[:2]])
        pts.append(p)
        hws.append(w)
    p, h = np.concatenate(pts).astype(float), 0.5 * np.concatenate(hws).astype(float)
    s = np.repeat(np.arange(len(pts)), [len(q) for q in pts])
    keep = np.ones(len(p), bool)
    keep[1:] = (np.abs(np.diff(p, axis=0)).sum(1) > 1e-3) | (s[1:] != s[:-1])
    return p[keep], h[keep], s[keep]


def _ranges(starts: np.ndarray, lengths: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """Concatenation of the integer ranges ``start + step * arange(length)``."""
    total = int(lengths.sum())
    block = np.repeat(np.arange(len(lengths)), lengths)
    offsets = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    pos = np.arange(total) - offsets[block]
    return starts[block] + steps[block] * pos


def outlines(points_list, widths_list, closed_list) -> list[list[np.ndarray]]:
    """Polygons of many strokes at once: for each stroke, a list of (M, 2) polygons whose union it is."""
    n_strokes = len(points_list)
    result: list[list[np.ndarray]] = [[] for _ in range(n_strokes)]
    if n_strokes == 0:
        return result
    p, h, sid = _prepare(points_list, widths_list, closed_list)
    starts = np.flatnonzero(np.r_[True, sid[1:] != sid[:-1]])
    ends = np.r_[starts[1:], len(p)] - 1                      # last vertex of each run
    closed = np.asarray(closed_list, bool)[sid[starts]] & (ends - starts >= 3)

    seg = np.diff(p, axis=0) if len(p) > 1 else np.zeros((0, 2))
    length = np.sqrt((seg ** 2).sum(1))
    tangent = seg / np.maximum(length, _EPS)[:, None]
    n_seg = np.vstack([np.column_stack([-tangent[:, 1], tangent[:, 0]]), [[0.0, 1.0]]])
    after = n_seg[: len(p)].copy()                            # normal of the segment leaving vertex i
    before = np.vstack([n_seg[:1], n_seg[: len(p) - 1]])      # normal of the segment entering vertex i
    first = np.zeros(len(p), bool)
    first[starts] = True
    last = np.zeros(len(p), bool)
    last[ends] = True
    before[first] = after[first]
    after[last] = before[last]
    bis = before + after
    bis_len = np.sqrt((bis ** 2).sum(1))
    flat = bis_len < 1e-6                                     # a full turn-back: keep the incoming normal
    bis = np.where(flat[:, None], before, bis / np.maximum(bis_len, 1e-6)[:, None])
    cos_half = np.abs((bis * after).sum(1))
    offset = bis * (h / np.maximum(cos_half, 1.0 / MAX_MITER))[:, None]
    left, right = p + offset, p - offset

    # round caps: the end cap runs from the left side round the tip to the right side,
    # the start cap from the right side round the back to the left
    cos_a, sin_a = np.cos(_CAP_ANGLES)[None, :, None], np.sin(_CAP_ANGLES)[None, :, None]
    tan_end = np.column_stack([before[ends, 1], -before[ends, 0]])[:, None]
    tan_start = np.column_stack([after[starts, 1], -after[starts, 0]])[:, None]
    end_caps = p[ends, None] + h[ends, None, None] * (cos_a * before[ends, None] + sin_a * tan_end)
    start_caps = p[starts, None] - h[starts, None, None] * (cos_a * after[starts, None] + sin_a * tan_start)

    # cut into pieces by accumulated turning (interior vertices only)
    turn = np.zeros(len(p))
    inner = ~first & ~last
    cross = before[:, 0] * after[:, 1] - before[:, 1] * after[:, 0]
    turn[inner] = np.abs(np.arctan2(cross[inner], (before[inner] * after[inner]).sum(1)))
    cum = np.cumsum(turn)
    run = np.repeat(np.arange(len(starts)), ends - starts + 1)
    cum -= (cum[starts] - turn[starts])[run]                  # per stroke, from zero
    piece_key = np.floor(cum / MAX_TURN).astype(np.int64)
    is_seg_start = ~last                                      # vertex i starts segment i of its stroke
    new_piece = first.copy()
    new_piece[1:] |= (piece_key[1:] != piece_key[:-1])
    new_piece &= is_seg_start
    a = np.flatnonzero(new_piece)                             # first vertex of every piece
    stroke_of = run[a]
    next_a = np.r_[a[1:], len(p)]
    same_stroke = next_a <= ends[stroke_of]
    b = np.where(same_stroke, next_a + 1, ends[stroke_of])    # one segment into the next piece
    with_start_cap = (a == starts[stroke_of]) & ~closed[stroke_of]
    with_end_cap = (b == ends[stroke_of]) & ~closed[stroke_of]

    # vertex order of every piece: left a..b, end cap, right b..a, start cap -- as indices into one table
    n_v, n_runs = len(p), len(starts)
    table = np.vstack([left, right, end_caps.reshape(-1, 2), start_caps.reshape(-1, 2)])
    side_len = b - a + 1
    zero = np.zeros_like(a)
    block_starts = np.column_stack([a, 2 * n_v + stroke_of * CAP_POINTS, n_v + b,
                                    2 * n_v + n_runs * CAP_POINTS + stroke_of * CAP_POINTS])
    block_lengths = np.column_stack([side_len, np.where(with_end_cap, CAP_POINTS, zero), side_len,
                                     np.where(with_start_cap, CAP_POINTS, zero)])
    block_steps = np.tile([1, 1, -1, 1], (len(a), 1))
    order = _ranges(block_starts.ravel(), block_lengths.ravel(), block_steps.ravel())
    vertices = table[order]
    bounds = np.concatenate([[0], np.cumsum(block_lengths.sum(1))]).tolist()
    for k, lo, hi in zip(sid[a].tolist(), bounds[:-1], bounds[1:]):
        result[k].append(vertices[lo:hi])
    dots = np.flatnonzero(ends == starts)                     # single-vertex strokes: a disc
    if len(dots):
        angle = np.linspace(0.0, 2 * np.pi, 2 * CAP_POINTS + 2, endpoint=False)
        circle = np.column_stack([np.cos(angle), np.sin(angle)])
        for r in dots.tolist():
            result[sid[starts[r]]].append(p[starts[r]] + h[starts[r]] * circle)
    return result


def stroke_outlines(points: np.ndarray, widths: np.ndarray, closed: bool = False) -> list[np.ndarray]:
    """Polygons whose union is one stroke (see ``outlines``)."""
    return outlines([np.asarray(points, float)], [np.asarray(widths, float)], [closed])[0]
