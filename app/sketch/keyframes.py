"""Keyframed face animation: geometries (or control drags) at times, eased in between.

A ``Keyframe`` holds either a whole face ``geometry`` (N, 2) or ``controls``
(landmark index -> dragged position), which a ``solver`` turns into a face --
e.g. ``lambda neutral, controls: model.propagate(neutral, controls)`` with the
expression model.  A ``Timeline`` interpolates between consecutive keyframes
with an easing curve (``EASINGS``; each keyframe names the easing of the segment that leaves
it, ``hold`` keeps its face until the next keyframe):

* geometry keyframes: the landmarks move linearly (in eased time) from one face
  to the next;
* control keyframes: the drags are interpolated and the face is re-solved at
  every frame, as the paper's editor does while a point is dragged.  A control a
  keyframe does not drag takes that keyframe's solved position, so it glides
  to and from where the model put it.

Frames are sampled at ``fps`` from time 0; ``there_and_back`` builds the usual
loop for a GIF (neutral -> expression -> neutral).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from app.errors import check_choice

Solver = Callable[[np.ndarray, dict], np.ndarray]


def _linear(u):
    return u


def _ease_in(u):
    return u ** 3


def _ease_out(u):
    return 1 - (1 - u) ** 3


def _ease_in_out(u):
    return np.where(u < 0.5, 4 * u ** 3, 1 - (-2 * u + 2) ** 3 / 2)


def _smooth(u):
    return u * u * (3 - 2 * u)


def _hold(u):
    # the segment's first face until the next keyframe, which then appears at once
    return np.where(u < 1, 0.0, 1.0)


# Every easing curve of Mien: the editor's playback, its export, ``mien animate`` and the
# timeline's drawing all read them here.
EASINGS: dict[str, Callable] = {"linear": _linear, "ease-in": _ease_in, "ease-out": _ease_out,
                                "ease-in-out": _ease_in_out, "smoothstep": _smooth, "hold": _hold}


def easing(name: str) -> Callable:
    return EASINGS[check_choice(name, EASINGS, "easing")]


@dataclass(frozen=True, eq=False)
class Keyframe:
    """A face at ``time`` seconds: a ``geometry`` (N, 2) or ``controls`` {index: (x, y)}.

    ``ease`` names the easing of the segment that starts at this keyframe (default:
    the timeline's).
    """

    time: float
    geometry: np.ndarray | None = None
    controls: dict | None = None
    ease: str | None = None

    def __post_init__(self):
        if (self.geometry is None) == (self.controls is None):
            raise ValueError("a keyframe needs either a geometry or controls (not both)")
        if not np.isfinite(self.time) or self.time < 0:
            raise ValueError(f"keyframe time must be a finite number >= 0, got {self.time!r}")
        if self.geometry is not None:
            g = np.asarray(self.geometry, dtype=float)
            if g.ndim != 2 or g.shape[1] != 2 or not np.all(np.isfinite(g)):
                raise ValueError(f"keyframe geometry must be a finite N x 2 array, got {g.shape}")
            object.__setattr__(self, "geometry", g)
        else:
            ctrl = {int(k): np.asarray(v, dtype=float).reshape(2) for k, v in self.controls.items()}
            if not all(np.all(np.isfinite(v)) for v in ctrl.values()):
                raise ValueError("keyframe controls contain NaN or infinite positions")
            object.__setattr__(self, "controls", ctrl)
        if self.ease is not None:
            easing(self.ease)


@dataclass(eq=False)
class Timeline:
    """Keyframes in time order, sampled into face geometries.

    Parameters
    ----------
    keyframes : sequence of Keyframe (sorted here by time; times must differ)
    neutral : (N, 2), needed with control keyframes (the face the solver starts from)
    solver : callable ``(neutral, controls) -> (N, 2)``, needed with control keyframes
    ease : default easing name
    """

    keyframes: list
    neutral: np.ndarray | None = None
    solver: Solver | None = None
    ease: str = "ease-in-out"
    _solved: list = field(default_factory=list, init=False, repr=False)

    def __post_init__(self):
        keys = sorted(self.keyframes, key=lambda k: k.time)
        if not keys:
            raise ValueError("a timeline needs at least one keyframe")
        times = [k.time for k in keys]
        if len(set(times)) != len(times):
            raise ValueError("two keyframes have the same time")
        easing(self.ease)
        self.keyframes = keys
        if any(k.controls is not None for k in keys):
            if self.solver is None or self.neutral is None:
                raise ValueError("control keyframes need a neutral geometry and a solver")
            self.neutral = np.asarray(self.neutral, dtype=float)
        # every keyframe's face, and its controls (dragged or as solved)
        self._solved = [k.geometry if k.geometry is not None else self._solve(k.controls) for k in keys]
        shapes = {g.shape for g in self._solved}
        if len(shapes) != 1:
            raise ValueError(f"keyframe geometries differ in shape: {sorted(shapes)}")

    @property
    def duration(self) -> float:
        return self.keyframes[-1].time

    def _solve(self, controls: dict) -> np.ndarray:
        g = np.asarray(self.solver(self.neutral, controls), dtype=float)
        if g.shape != self.neutral.shape or not np.all(np.isfinite(g)):
            raise ValueError(f"the solver returned an invalid face (shape {g.shape})")
        return g

    def _controls_of(self, k: int, names) -> dict:
        key = self.keyframes[k]
        given = key.controls or {}
        return {i: given[i] if i in given else self._solved[k][i] for i in names}

    def geometry_at(self, t: float) -> np.ndarray:
        """The face at time ``t`` (held before the first and after the last keyframe)."""
        keys = self.keyframes
        if t <= keys[0].time:
            return self._solved[0].copy()
        if t >= keys[-1].time:
            return self._solved[-1].copy()
        k = int(np.searchsorted([kf.time for kf in keys], t, side="right")) - 1
        a, b = keys[k], keys[k + 1]
        u = (t - a.time) / (b.time - a.time)
        e = float(easing(a.ease or self.ease)(np.float64(u)))
        if e <= 0.0 or e >= 1.0:               # held, or arrived: the keyframe's own face, not re-solved
            return self._solved[k if e <= 0.0 else k + 1].copy()
        if a.controls is None and b.controls is None:
            return (1 - e) * self._solved[k] + e * self._solved[k + 1]
        names = sorted(set(a.controls or {}) | set(b.controls or {}))
        ca, cb = self._controls_of(k, names), self._controls_of(k + 1, names)
        return self._solve({i: (1 - e) * ca[i] + e * cb[i] for i in names})

    def frame_times(self, frames: int, fps: float) -> np.ndarray:
        if frames < 1:
            raise ValueError(f"--frames must be at least 1, got {frames}")
        if not np.isfinite(fps) or fps <= 0:
            raise ValueError(f"--fps must be positive, got {fps}")
        return np.arange(frames) / float(fps)

    def sample(self, frames: int, fps: float) -> list[np.ndarray]:
        """``frames`` faces at ``i / fps`` seconds."""
        return [self.geometry_at(float(t)) for t in self.frame_times(frames, fps)]


def there_and_back(neutral: np.ndarray, target: np.ndarray, frames: int, fps: float,
                   hold: float = 0.2) -> Timeline:
    """neutral -> ``target`` -> neutral over ``frames / fps`` seconds, a seamless loop.

    ``hold`` is the fraction of the loop spent at the target (eased in and out around it).
    """
    if frames < 1:
        raise ValueError(f"--frames must be at least 1, got {frames}")
    if not np.isfinite(fps) or fps <= 0:
        raise ValueError(f"--fps must be positive, got {fps}")
    if not 0.0 <= hold < 1.0:
        raise ValueError(f"hold must lie in [0, 1), got {hold}")
    duration = frames / float(fps)
    ramp = 0.5 * (1.0 - hold) * duration
    keys = [Keyframe(0.0, geometry=neutral), Keyframe(ramp, geometry=target)]
    if hold > 0:
        keys.append(Keyframe(ramp + hold * duration, geometry=target))
    keys.append(Keyframe(duration, geometry=neutral))
    return Timeline(keys)
