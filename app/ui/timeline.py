"""The session's keyframes as an animation: times, faces per frame, the exported file.

Keyframe ``k`` starts at the sum of the durations before it; the last one is held
for its own duration, so the animation lasts the sum of all durations.  With
``interpolation == "controls"`` (the default) the drags are interpolated and every
frame is re-solved by the model, as while dragging (the in-betweens are natural
faces too); with ``"faces"`` the landmarks move linearly from face to face.
Both go through ``app.sketch.keyframes.Timeline``; frames are rendered and
written by ``app.sketch`` (``FrameRenderer``, ``export``: atomic files).
"""

from __future__ import annotations

import numpy as np

from app.ui.state import EditorState, KeyframeSpec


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


def _drags(key: KeyframeSpec, neutral, solver) -> dict:
    drags = {}
    if key.preset is not None:
        drags.update(solver.preset_controls(neutral, key.preset.label, key.preset.intensity))
    drags.update({c.index: c.position for c in key.controls})
    return drags


def build_timeline(state: EditorState, solver):
    """An ``app.sketch.keyframes.Timeline`` of the state's keyframes."""
    from app.sketch.keyframes import Keyframe, Timeline

    if not state.keyframes:
        raise ValueError("the timeline is empty: add a keyframe first (Add keyframe)")
    if state.neutral is None:
        raise ValueError("no landmarks yet")
    times = keyframe_times(state.keyframes)
    keys = []
    if state.settings.interpolation == "faces":
        keys = [Keyframe(t, geometry=np.asarray(k.face)) for t, k in zip(times, state.keyframes)]
    else:
        for t, k in zip(times, state.keyframes):
            drags = _drags(k, state.neutral, solver)
            keys.append(Keyframe(t, controls=drags) if drags else Keyframe(t, geometry=np.asarray(state.neutral)))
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


def output_for_format(path: str, fmt: str) -> str:
    """The output name for an export format: ``name.gif``, ``name.mp4``, or a ``name/`` frame folder."""
    import os

    base = str(path).rstrip("/\\")
    if base.lower().endswith((".gif", ".mp4")):
        base = base[:-4]
    return base + os.sep if fmt in ("png", "svg") else f"{base}.{fmt}"


def render_and_write(state: EditorState, photo, binding, faces, output: str, progress=None) -> dict:
    """Render ``faces`` in the session's style and size and write ``output`` (atomic)."""
    from app.sketch.export import check_output_folder, export
    from app.sketch.frames import FrameRenderer
    from app.sketch.pipeline import animation_view

    s = state.settings
    kind = s.export_format
    check_output_folder(output)
    h, w = photo.shape[:2]
    view = animation_view(np.asarray(state.neutral), (w, h), s.export_size)
    renderer = FrameRenderer(binding, view, s.sketch_style, photo=photo)
    frames = (renderer.svg(f) if kind == "svg" else renderer.image(f) for f in faces)
    return export(frames, output, s.export_fps, kind=kind, progress=progress)


def export_state(state: EditorState, photo, solver, output: str, binding=None, report=None) -> dict:
    """The whole export of a state: solve every frame, render, write.  ``report(done, total)``."""
    if photo is None:
        raise ValueError("the photo is missing: relink it (File > Open photo…) before exporting")
    n = frame_count(state)
    total = 2 * n + 1
    tick = (lambda done: report(done, total)) if report else None
    faces = sample_faces(state, solver, progress=tick)
    if binding is None:
        from app.sketch.binding import SketchBinding
        from app.sketch.extract import sketch_from_photo

        binding = SketchBinding().fit(sketch_from_photo(photo, np.asarray(state.neutral)), np.asarray(state.neutral))
    if report:
        report(n + 1, total)
    return render_and_write(state, photo, binding, faces, output,
                            progress=(lambda done: report(n + 1 + done, total)) if report else None)


def export_session(session_path: str, output: str, fps: float | None = None, size: int | None = None,
                   style: str | None = None, frame_format: str = "png", report=None, solver=None) -> dict:
    """A saved session's timeline to ``output`` (``.gif``, ``.mp4`` or a frame folder), headless.

    ``fps``, ``size`` and ``style`` override the session's export settings when given.
    """
    from dataclasses import replace

    from app.sketch.export import check_output_folder, output_kind
    from app.ui.editor import read_photo_file
    from app.ui.session import read_session, restore

    kind = output_kind(output, frame_format)
    check_output_folder(output)
    loaded = read_session(session_path)
    if not loaded.photo_found:
        raise ValueError(f"{session_path}: {loaded.warnings[0]}")
    if solver is None:
        from app.ui.solver import ModelSolver

        solver = ModelSolver()
    state = restore(loaded, solver)
    if not state.keyframes:
        raise ValueError(f"{session_path}: the session's timeline is empty (add keyframes in `mien edit`)")
    changes = {"export_format": kind}
    if fps is not None:
        changes["export_fps"] = float(fps)
    if size is not None:
        changes["export_size"] = int(size)
    if style is not None:
        changes["sketch_style"] = style
    state = state.evolve(settings=replace(state.settings, **changes))
    photo, _ = read_photo_file(state.photo.path)
    return export_state(state, photo, solver, str(output), report=report)
