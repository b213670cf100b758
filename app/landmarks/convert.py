"""Converting shapes between layouts.

Where two layouts trace the same curves (ibug68, muct76 and face80 all outline
the jaw, brows, lids and lips), a point of one layout is placed on the other's
curve by arc length along the smooth curve of ``curves.py``.  Points a source
layout does not mark are *synthesised* by documented rules (the lower edge of
an iBUG brow, the alae of an iBUG nose); each rule says so where it lives.
Conversions without a direct rule go through face80 when both legs exist.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from app.landmarks.curves import resample_curve, smooth_curve
from app.landmarks.registry import get_layout

Converter = Callable[[np.ndarray], np.ndarray]
_CONVERTERS: dict[tuple[str, str], Converter] = {}


def _register(source: str, target: str):
    def wrap(func: Converter) -> Converter:
        _CONVERTERS[(source, target)] = func
        return func
    return wrap


def _arc(shape: np.ndarray, indices, n: int, closed: bool = False) -> np.ndarray:
    return resample_curve(shape[list(indices)], n, closed)


def _jaw(shape: np.ndarray, indices, n: int) -> np.ndarray:
    """Resample a jaw contour to ``n`` (odd) points, each half on its own so the chin stays the chin."""
    idx = list(indices)
    mid = len(idx) // 2
    half = (n + 1) // 2
    right = _arc(shape, idx[: mid + 1], half)
    left = _arc(shape, idx[mid:], half)
    return np.vstack([right, left[1:]])


def lower_brow_edge(upper: np.ndarray, eye_centre: np.ndarray, scale: float) -> np.ndarray:
    """Synthesised lower brow edge for layouts that mark only the upper edge.

    ``upper`` is the 5-point upper arc (end, 3 interior, end).  The 3 interior points
    are moved towards the eye along the curve normal by a brow thickness that
    tapers to the tail: 6 %, 8 % and 9 % of the outer-eye-corner distance (about
    5-8 mm on an adult; Farkas' brow height is 8-10 mm).  Order: as ``upper``.
    """
    interior = upper[1:4]
    tangent = upper[2:5] - upper[0:3]
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True) + 1e-12
    towards_eye = np.sign(((eye_centre - interior) * normal).sum(1, keepdims=True))
    thickness = scale * np.array([0.06, 0.08, 0.09])[:, None]
    return interior + towards_eye * normal * thickness


def _ala(alar_base: np.ndarray, subnasale: np.ndarray, tip: np.ndarray) -> np.ndarray:
    """Synthesised ala (outermost point of the nostril wing) for layouts without it.

    It lies lateral to the alar base and about half-way up to the tip.
    """
    return alar_base + 0.15 * (alar_base - subnasale) + 0.5 * (tip - subnasale)


def _contour_at_height(contour: np.ndarray, level_point: np.ndarray, frame) -> tuple[np.ndarray, np.ndarray]:
    """Where the two halves of the jaw contour cross the face-horizontal line through a point
    (horizontal in the face's eye ``frame``)."""
    dense = smooth_curve(contour, samples_per_segment=16)
    height = frame.apply(dense)[:, 1] - frame.apply(level_point[None])[0, 1]
    half = len(dense) // 2
    out = []
    for part_slice in (slice(0, half + 1), slice(half, None)):
        part, h = dense[part_slice], height[part_slice]
        sign_change = np.nonzero(np.diff(np.sign(h)) != 0)[0]
        if len(sign_change):
            k = sign_change[0]
            f = h[k] / (h[k] - h[k + 1] + 1e-12)
            out.append(part[k] + f * (part[k + 1] - part[k]))
        else:
            out.append(part[np.argmin(np.abs(h))])
    return out[0], out[1]


@_register("ibug68", "face80")
def _ibug68_to_face80(s: np.ndarray) -> np.ndarray:
    out = np.zeros((80, 2))
    d = get_layout("ibug68").eye_corner_distance(s)
    out[0:15] = _jaw(s, range(0, 17), 15)
    right_upper = s[17:22]                                   # outer -> inner
    out[15:20] = right_upper
    out[20:23] = lower_brow_edge(right_upper, s[36:42].mean(0), d)[::-1]   # inner -> outer
    left_upper = s[22:27]                                    # inner -> outer
    out[23:28] = left_upper
    out[28:31] = lower_brow_edge(left_upper, s[42:48].mean(0), d)[::-1]    # outer -> inner
    out[31:36] = _arc(s, (36, 37, 38, 39), 5)
    out[36:39] = _arc(s, (39, 40, 41, 36), 5)[1:4]
    out[39] = s[36:42].mean(0)
    out[40:45] = _arc(s, (42, 43, 44, 45), 5)
    out[45:48] = _arc(s, (45, 46, 47, 42), 5)[1:4]
    out[48] = s[42:48].mean(0)
    out[49:53] = s[27:31]
    out[54:59] = s[31:36]
    out[53] = _ala(s[31], s[33], s[30])
    out[59] = _ala(s[35], s[33], s[30])
    out[60:80] = s[48:68]
    return out


@_register("face80", "ibug68")
def _face80_to_ibug68(s: np.ndarray) -> np.ndarray:
    out = np.zeros((68, 2))
    out[0:17] = _jaw(s, range(0, 15), 17)
    out[17:22] = s[15:20]
    out[22:27] = s[23:28]
    out[27:31] = s[49:53]
    out[31:36] = s[54:59]
    out[36] = s[31]
    out[37:39] = _arc(s, range(31, 36), 4)[1:3]
    out[39] = s[35]
    out[40:42] = _arc(s, (35, 36, 37, 38, 31), 4)[1:3]
    out[42] = s[40]
    out[43:45] = _arc(s, range(40, 45), 4)[1:3]
    out[45] = s[44]
    out[46:48] = _arc(s, (44, 45, 46, 47, 40), 4)[1:3]
    out[48:68] = s[60:80]
    return out


@_register("muct76", "face80")
def _muct76_to_face80(s: np.ndarray) -> np.ndarray:
    out = np.zeros((80, 2))
    out[0:15] = _jaw(s, range(0, 15), 15)
    out[15:20] = _arc(s, (21, 22, 23, 24), 5)
    out[20:23] = _arc(s, (24, 25, 26, 21), 5)[1:4]
    out[23:28] = _arc(s, (18, 17, 16, 15), 5)
    out[28:31] = _arc(s, (15, 20, 19, 18), 5)[1:4]
    out[31:36] = _arc(s, (27, 68, 28, 69, 29), 5)
    out[36:39] = _arc(s, (29, 70, 30, 71, 27), 5)[1:4]
    out[39] = s[31]
    out[40:45] = _arc(s, (34, 73, 33, 72, 32), 5)
    out[45:48] = _arc(s, (32, 75, 35, 74, 34), 5)[1:4]
    out[48] = s[36]
    # MUCT has no nasion: the mid-point of the two bridge sides, level with the inner canthi.
    out[49] = 0.5 * (s[37] + s[45])
    out[52] = s[67]
    out[50] = out[49] + (out[52] - out[49]) / 3.0
    out[51] = out[49] + 2.0 * (out[52] - out[49]) / 3.0
    out[53], out[54], out[55], out[56], out[57], out[58], out[59] = s[39], s[40], s[46], s[41], s[47], s[42], s[43]
    out[60:72] = s[48:60]
    # MUCT marks no inner mouth corners: they are taken a tenth of the way from the
    # outer corners towards the mouth centre.
    out[72] = s[48] + 0.1 * (s[66] - s[48])
    out[76] = s[54] + 0.1 * (s[66] - s[54])
    out[73], out[74], out[75] = s[65], s[64], s[63]
    out[77], out[78], out[79] = s[62], s[61], s[60]
    return out


@_register("face80", "ar22")
def _face80_to_ar22(s: np.ndarray) -> np.ndarray:
    out = np.zeros((22, 2))
    take = {0: 39, 1: 48, 2: 60, 3: 66, 4: 15, 5: 19, 6: 23, 7: 27, 8: 0, 9: 31, 10: 35, 11: 40,
            12: 44, 13: 14, 14: 52, 15: 55, 16: 57, 17: 63, 18: 69, 19: 7}
    for i, j in take.items():
        out[i] = s[j]
    mouth_level = 0.5 * (s[60] + s[66])
    out[20], out[21] = _contour_at_height(s[0:15], mouth_level, get_layout("face80").eye_frame(s))
    return out


def _route(source: str, target: str) -> list[Converter] | None:
    if source == target:
        return []
    if (source, target) in _CONVERTERS:
        return [_CONVERTERS[(source, target)]]
    if (source, "face80") in _CONVERTERS and ("face80", target) in _CONVERTERS:
        return [_CONVERTERS[(source, "face80")], _CONVERTERS[("face80", target)]]
    return None


def can_convert(source, target) -> bool:
    return _route(get_layout(source).name, get_layout(target).name) is not None


def convert(shape: np.ndarray, source, target) -> np.ndarray:
    """Convert one shape ``(N, 2)`` or a batch ``(K, N, 2)`` from layout ``source`` to ``target``.

    Raises ``ValueError`` when no rule converts between the two layouts or the shape
    does not have the source layout's point count.
    """
    src, dst = get_layout(source), get_layout(target)
    x = np.asarray(shape, dtype=float)
    if x.ndim not in (2, 3) or x.shape[-2:] != (src.n_points, 2):
        raise ValueError(f"a {src.name} shape has {src.n_points} points (got array of shape {x.shape})")
    if not np.all(np.isfinite(x)):
        raise ValueError("shape contains NaN or infinite coordinates")
    route = _route(src.name, dst.name)
    if route is None:
        raise ValueError(f"no conversion from {src.name} to {dst.name} (the layouts share "
                         f"too few curves; use correspondence() for their common points)")
    batch = x.reshape(-1, src.n_points, 2)
    out = []
    for one in batch:
        for step in route:
            one = step(one)
        out.append(one)
    result = np.stack(out) if out else np.zeros((0, dst.n_points, 2))
    return result.reshape(x.shape[:-2] + (dst.n_points, 2))
