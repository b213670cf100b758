"""The session's keyframes as an animation: times, faces per frame, the exported file.

Keyframe ``k`` starts at the sum of the durations before it; the last one is held
for its own duration, so the animation lasts the sum of all durations.  Each segment is
eased by the easing of the keyframe it leaves (``KeyframeSpec.ease``).  With
``interpolation == "controls"`` (the default) the drags are interpolated and every
frame is re-solved by the model, as while dragging (the in-betweens are natural
faces too); with ``"faces"`` the landmarks move linearly from face to face.
Both go through ``app.sketch.keyframes.Timeline``; ``app.document.export`` renders
and writes them.
"""

from __future__ import annotations

import numpy as np

from app.document.state import EditorState


def keyframe_times(keyframes) -> list[float]:
    times, t = [], 0.0
    for k in keyframes:
        times.append(t)
        t += k.duration
    return times


def duration(keyframes) -> float:
    return float(sum(k.duration for k in keyframes))


def frame_count(state: EditorState) -> int:
    return max(1, int(round(duration(state.keyframes) * state.settings.export_fps)))


def build_timeline(state: EditorState, solver):
    """An ``app.sketch.keyframes.Timeline`` of the state's keyframes."""
    from app.document.commands import keyframe_drags
    from app.sketch.keyframes import Keyframe, Timeline

    if not state.keyframes:
        raise ValueError("the timeline is empty: add a keyframe first (Add keyframe)")
    if state.neutral is None:
        raise ValueError("no landmarks yet")
    times = keyframe_times(state.keyframes)
    keys = []
    if state.settings.interpolation == "faces":
        keys = [Keyframe(t, geometry=np.asarray(k.face), ease=k.ease) for t, k in zip(times, state.keyframes)]
    else:
        for t, k in zip(times, state.keyframes):
            drags = keyframe_drags(k, state.neutral, solver)
            keys.append(Keyframe(t, controls=drags, ease=k.ease) if drags
                        else Keyframe(t, geometry=np.asarray(state.neutral), ease=k.ease))
    method = state.method
    return Timeline(keys, neutral=np.asarray(state.neutral),
                    solver=lambda neutral, controls: solver.propagate(neutral, controls, method).face,
                    ease=state.settings.ease)


def sample_faces(state: EditorState, solver, fps: float | None = None, progress=None) -> list[np.ndarray]:
    """One face per frame at ``fps`` (the export's by default) over the whole timeline."""
    fps = float(fps or state.settings.export_fps)
    timeline = build_timeline(state, solver)
    n = max(1, int(round(duration(state.keyframes) * fps)))
    faces = []
    for i in range(n):
        faces.append(timeline.geometry_at(i / fps))
        if progress is not None:
            progress(i + 1)
    return faces
