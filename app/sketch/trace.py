"""Vectorising a one-pixel-wide skeleton into polylines.

The skeleton is a graph of 8-connected pixels.  Paths run between "nodes"
(end points with one neighbour, junctions with three or more); every pixel of
degree two lies on exactly one path; cycles without any node become closed
loops.  Each path is returned as an ordered (K, 2) array of pixel centres
(x, y).
"""

from __future__ import annotations

import numpy as np

_OFFSETS = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]


def _neighbours(mask: np.ndarray):
    """Per skeleton pixel, the list of its 8-connected skeleton neighbours (as flat indices)."""
    h, w = mask.shape
    padded = np.pad(mask, 1)
    ys, xs = np.nonzero(mask)
    flat = ys * w + xs
    nbrs = {int(f): [] for f in flat}
    for dy, dx in _OFFSETS:
        hit = padded[ys + 1 + dy, xs + 1 + dx]
        for f, y, x in zip(flat[hit], ys[hit], xs[hit]):
            nbrs[int(f)].append(int((y + dy) * w + (x + dx)))
    return nbrs


def _prune_corner_links(nbrs: dict, w: int) -> None:
    """Drop diagonal links that shortcut an L-shaped corner (they make fake junctions).

    In an 8-connected skeleton a staircase step ``a-b-c`` with ``a`` and ``c`` also
    diagonal neighbours gives every pixel degree >= 2 through the shortcut; removing
    the diagonal ``a-c`` when both share a 4-connected neighbour keeps lines simple.
    """
    for p, ns in nbrs.items():
        py, px = divmod(p, w)
        for q in list(ns):
            qy, qx = divmod(q, w)
            if abs(qy - py) == 1 and abs(qx - px) == 1:
                # the two pixels completing the 2x2 square
                if (py * w + qx) in nbrs or (qy * w + px) in nbrs:
                    ns.remove(q)
                    if p in nbrs[q]:
                        nbrs[q].remove(p)


def trace_skeleton(mask: np.ndarray) -> list[np.ndarray]:
    """Polylines (x, y) covering every pixel of the boolean skeleton ``mask`` once."""
    mask = np.asarray(mask, dtype=bool)
    h, w = mask.shape
    nbrs = _neighbours(mask)
    _prune_corner_links(nbrs, w)
    degree = {p: len(ns) for p, ns in nbrs.items()}
    visited_edges: set[tuple[int, int]] = set()
    paths: list[list[int]] = []

    def walk(start: int, nxt: int) -> list[int]:
        path = [start, nxt]
        visited_edges.add((start, nxt))
        visited_edges.add((nxt, start))
        prev, cur = start, nxt
        while degree[cur] == 2:
            step = [q for q in nbrs[cur] if q != prev]
            if not step or (cur, step[0]) in visited_edges:
                break
            prev, cur = cur, step[0]
            visited_edges.add((prev, cur))
            visited_edges.add((cur, prev))
            path.append(cur)
            if cur == start:
                break
        return path

    nodes = [p for p, d in degree.items() if d != 2]
    for node in nodes:
        if degree[node] == 0:
            paths.append([node])
            continue
        for q in nbrs[node]:
            if (node, q) not in visited_edges:
                paths.append(walk(node, q))
    for p, d in degree.items():          # what remains are loops of degree-2 pixels
        if d == 2 and any((p, q) not in visited_edges for q in nbrs[p]):
            q = next(q for q in nbrs[p] if (p, q) not in visited_edges)
            paths.append(walk(p, q))
    out = []
    for path in paths:
        ys, xs = np.divmod(np.asarray(path), w)
        out.append(np.column_stack([xs, ys]).astype(float))
    return out


def _direction(path: np.ndarray, at_start: bool, reach: int = 6) -> np.ndarray:
    """Unit vector pointing out of the path at one end (from the inside towards the end)."""
    k = min(reach, len(path) - 1)
    end, inner = (path[0], path[k]) if at_start else (path[-1], path[-1 - k])
    v = end - inner
    n = np.linalg.norm(v)
    return v / n if n > 0 else v


def link_paths(paths: list[np.ndarray], max_turn_deg: float = 40.0) -> list[np.ndarray]:
    """Join paths that meet at a junction and continue each other smoothly.

    At every pixel where path ends meet, the pair of ends that is closest to a
    straight continuation (their outward directions opposite within
    ``max_turn_deg``) is joined, then the next best pair, and so on; chains of
    joined paths become one polyline.  Open paths only; loops are left as they are.
    """
    key = lambda p: (float(p[0]), float(p[1]))  # noqa: E731
    ends: dict[tuple[float, float], list[tuple[int, bool]]] = {}
    for i, p in enumerate(paths):
        if len(p) < 2 or np.array_equal(p[0], p[-1]):
            continue
        ends.setdefault(key(p[0]), []).append((i, True))
        ends.setdefault(key(p[-1]), []).append((i, False))
    cos_limit = -np.cos(np.radians(max_turn_deg))
    partner: dict[tuple[int, bool], tuple[int, bool]] = {}
    for members in ends.values():
        if len(members) < 2:
            continue
        dirs = {m: _direction(paths[m[0]], m[1]) for m in members}
        pairs = sorted((float(dirs[a] @ dirs[b]), a, b) for ia, a in enumerate(members)
                       for b in members[ia + 1:] if a[0] != b[0])
        for cos, a, b in pairs:
            if cos > cos_limit:
                break
            if a not in partner and b not in partner:
                partner[a], partner[b] = b, a
    used = [False] * len(paths)
    out = []

    def chain_from(i: int, forward: bool) -> list[np.ndarray]:
        """Follow partners from path ``i`` entered at its start (forward) or end."""
        pieces = []
        while True:
            used[i] = True
            pieces.append(paths[i] if forward else paths[i][::-1])
            nxt = partner.get((i, not forward))       # the end we leave by
            if nxt is None or used[nxt[0]]:
                return pieces
            i, forward = nxt[0], nxt[1]               # entering at its start means forward

    for i in range(len(paths)):
        if used[i]:
            continue
        if (i, True) in partner and (i, False) in partner:
            continue                                   # middle of a chain: start from an end
        if (i, True) in partner:
            pieces = chain_from(i, False)              # free end is the path's end: walk backwards
        else:
            pieces = chain_from(i, True)
        out.append(np.vstack([pieces[0]] + [p[1:] for p in pieces[1:]]))
    for i in range(len(paths)):                        # chains closed into rings
        if not used[i]:
            pieces = chain_from(i, True)
            out.append(np.vstack([pieces[0]] + [p[1:] for p in pieces[1:]]))
    return out


def bridge_gaps(paths: list[np.ndarray], max_gap: float, min_cos: float = 0.8) -> list[np.ndarray]:
    """Join paths whose ends face each other across a gap of at most ``max_gap`` pixels.

    A traced line breaks wherever its contrast dips for a pixel or two (a glasses rim
    crossing a highlight).  Two ends are joined when each one's outward direction
    points at the other (cosine above ``min_cos``); closest pairs first, each end once.
    """
    open_paths = [p for p in paths if len(p) >= 2 and not np.array_equal(p[0], p[-1])]
    loops = [p for p in paths if not (len(p) >= 2 and not np.array_equal(p[0], p[-1]))]
    if len(open_paths) < 2:
        return paths
    ends = np.array([p[0] for p in open_paths] + [p[-1] for p in open_paths], dtype=float)
    dirs = np.array([_direction(p, True) for p in open_paths] + [_direction(p, False) for p in open_paths])
    n = len(open_paths)
    # Every pair of ends at once: a few hundred ends, so the (2n, 2n) table is small.
    gap = ends[None, :, :] - ends[:, None, :]                       # gap[i, j] = ends[j] - ends[i]
    dist = np.sqrt((gap ** 2).sum(-1))
    with np.errstate(invalid="ignore", divide="ignore"):
        u = gap / dist[..., None]
    facing = ((dirs[:, None, :] * u).sum(-1) >= min_cos) & ((dirs[None, :, :] * -u).sum(-1) >= min_cos)
    i_idx, j_idx = np.nonzero(np.triu(facing & (dist <= max_gap) & (dist > 0), k=1))
    keep = i_idx % n != j_idx % n                                    # not the two ends of one path
    pairs = sorted(zip(dist[i_idx, j_idx][keep].tolist(), i_idx[keep].tolist(), j_idx[keep].tolist()))
    partner: dict[tuple[int, bool], tuple[int, bool]] = {}
    for _, i, j in pairs:
        a, b = (i % n, i < n), (j % n, j < n)
        if a not in partner and b not in partner:
            partner[a], partner[b] = b, a
    # follow the chains (as in link_paths, but the pieces do not share their end pixel)
    used = [False] * n
    out = list(loops)

    def chain(i: int, forward: bool) -> np.ndarray:
        pieces = []
        while True:
            used[i] = True
            pieces.append(open_paths[i] if forward else open_paths[i][::-1])
            nxt = partner.get((i, not forward))
            if nxt is None or used[nxt[0]]:
                return np.vstack(pieces)
            i, forward = nxt[0], nxt[1]

    for i in range(n):
        if used[i] or ((i, True) in partner and (i, False) in partner):
            continue
        out.append(chain(i, False) if (i, True) in partner else chain(i, True))
    for i in range(n):
        if not used[i]:
            out.append(chain(i, True))
    return out
