"""Benchmark of the editor: mouse move -> updated geometry, frame rate while dragging, start-up.

Targets (issues 6 and 18): mouse move -> updated geometry <= 5 ms (excluding the GL present),
>= 25 frames per second under Xvfb while dragging, start to first frame <= 3 s, the sketch
preview of a 4000 x 3000 photo <= 2 s after opening it.

* ``geometry`` -- headless: the editor's drag command (propagation through the
  model) plus the canvas scene (feature curves, squares, tracks) for 200 mouse
  positions along a loop of the sample's mouth corner (out and up, then back
  through the inside); no window involved.
* ``window`` -- the real window under a private Xvfb, driven by xdotool: the
  time from a mouse-move callback to the canvas items updated (the same path
  plus the Dear PyGui item updates), frames per second between mouse down and
  up, frames per second while a GIF export runs, the same drag over the photo warped to
  the face, the time from process start to the first rendered frame, and from opening a
  4000 x 3000 photo (the sample enlarged) to its sketch preview on screen.  Skipped (with
  the reason) without Xvfb.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time

import numpy as np


def _ms(values) -> dict:
    a = np.asarray(values, dtype=float)
    if a.size == 0:
        return {"n": 0}
    return {"median_ms": float(np.median(a)), "p95_ms": float(np.percentile(a, 95)),
            "p99_ms": float(np.percentile(a, 99)), "n": int(a.size)}


def geometry(moves: int = 200) -> dict:
    from app.paths import sample_photo
    from app.ui.canvas_view import CanvasView
    from app.document.editor import Editor
    from app.ui.scene import build_scene

    from app.asm import NoFaceFound

    class _NoLandmarker:        # the sample's stored landmarks, whatever app.asm holds
        def fit(self, image):
            raise NoFaceFound("benchmark: use the stored landmarks")

    ed = Editor(landmarker=_NoLandmarker(), background=False)
    ed.files.open(sample_photo())
    view = CanvasView.framing((ed.state.photo.width, ed.state.photo.height), (620, 570))
    neutral = np.asarray(ed.state.neutral)
    ed.solver.warm_up(neutral, ("map-mp",))
    command, scene = [], []
    ed.gestures.pointer_down(neutral[60], "left", 6.0)
    for k in range(moves):
        angle = 2 * np.pi * k / moves
        target = neutral[60] + (-14 * np.sin(angle), -9 * (1 - np.cos(angle)))
        t = time.perf_counter()
        ed.gestures.pointer_move(target)
        t1 = time.perf_counter()
        build_scene(ed.state, view)
        t2 = time.perf_counter()
        command.append((t1 - t) * 1000)
        scene.append((t2 - t1) * 1000)
    ed.gestures.pointer_up()
    total = np.add(command, scene)
    half = moves // 2
    # The first half of the loop pulls the corner out and up (a smile); the second half pushes it
    # inwards, where the model's naturalness guard re-solves at tempered settings (new solves to compile).
    return {"command (drag + propagate)": _ms(command), "scene (curves, squares)": _ms(scene),
            "move -> geometry": _ms(total), "move -> geometry, outward half": _ms(total[:half]),
            "move -> geometry, inward half": _ms(total[half:])}


def _window_scenario(app, report):
    """Runs inside the editor process (``python -m app.bench.editor window OUT``)."""
    from app.document import commands
    from app.testing.scripted import drag_commands, fps_between, run_xdo, wait_frames, wait_idle, wait_until

    ed = app.editor
    yield from wait_idle(app)
    t0, f0 = time.perf_counter(), app.frames
    yield from wait_frames(60)
    report["idle_fps"] = (app.frames - f0) / (time.perf_counter() - t0)
    fps, moves = [], []
    for rep in range(3):
        app.update_ms.clear()
        start = app.screen_point(60)
        end = (start[0] - 28 + 4 * rep, start[1] - 16)
        xdo = yield from run_xdo(drag_commands(start, end, steps=40, hold=0.2), pause=0.03)
        fps.append(fps_between(xdo))
        moves += list(app.update_ms)
        yield from wait_frames(3)
        app.act(ed.undo)
        yield from wait_frames(3)
    report["drag_fps"] = fps
    report["move_ms"] = moves
    ed.do(commands.add_keyframe, duration=1.0)
    ed.apply_preset("surprise", 1.0)
    ed.do(commands.add_keyframe, duration=1.0)
    ed.set_setting(export_fps=12.0, export_size=512)
    out = os.path.join(tempfile.mkdtemp(prefix="mien-bench-"), "bench.gif")
    f0, t0 = app.frames, time.perf_counter()
    ed.export.start(out)
    yield from wait_until(lambda: ed.export.job is None, 120, "the export")
    report["export_s"] = time.perf_counter() - t0
    report["export_fps"] = (app.frames - f0) / report["export_s"]
    report["export_frames"] = (ed.export.last or {}).get("frames")
    # dragging over the photo warped to the face (the canvas re-rendered while the mouse moves)
    ed.set_canvas_view("warped")
    yield from wait_frames(5)
    app.update_ms.clear()
    start = app.screen_point(66)
    xdo = yield from run_xdo(drag_commands(start, (start[0] + 26, start[1] - 16), steps=40, hold=0.2), pause=0.03)
    report["warped_drag_fps"] = fps_between(xdo)
    report["warped_move_ms"] = list(app.update_ms)
    report["warped_render_ms"] = ed.preview.last_canvas_ms
    ed.set_canvas_view("curves")
    # a 4000 x 3000 photo: from Open to the sketch preview on screen
    big = os.path.join(tempfile.mkdtemp(prefix="mien-bench-"), "large.jpg")
    large_photo(big)
    t0 = time.perf_counter()
    app.act(app.actions.open_path, big)
    yield from wait_until(lambda: ed.preview.assets is not None and app.redraw.preview_key is not None
                          and app.redraw.preview_key[2] == id(ed.preview.assets), 60, "the large photo's preview")
    report["large_preview_s"] = time.perf_counter() - t0
    report["large_source"] = ed.state.landmark_source


def large_photo(path: str, size=(4000, 3000)) -> None:
    """The bundled sample enlarged into a ``size`` photo (a phone camera's), written to ``path``."""
    import cv2

    from app.images import read_photo
    from app.paths import sample_photo

    sample = read_photo(sample_photo())
    w, h = size
    k = 0.9 * h / sample.shape[0]
    face = cv2.resize(sample, (round(sample.shape[1] * k), round(sample.shape[0] * k)), interpolation=cv2.INTER_CUBIC)
    canvas = np.empty((h, w, 3), np.uint8)
    canvas[:] = face[:, :8].reshape(-1, 3).mean(0)
    y, x = (h - face.shape[0]) // 2, (w - face.shape[1]) // 2
    canvas[y:y + face.shape[0], x:x + face.shape[1]] = face
    if not cv2.imwrite(path, canvas, [cv2.IMWRITE_JPEG_QUALITY, 92]):
        raise OSError(f"could not write {path}")


def window() -> dict:
    from app.paths import PROJECT_ROOT
    from app.testing.scripted import run_in_subprocess
    from app.testing.xvfb import Xvfb, missing_tools

    missing = missing_tools(("Xvfb", "xdotool"))
    if missing:
        return {"skipped": f"{' and '.join(missing)} not installed (apt-get install xvfb xauth xdotool)"}
    with tempfile.TemporaryDirectory(prefix="mien-bench-state-") as state:
        server = Xvfb()
        with server:
            r = run_in_subprocess("app.bench.editor", "window", server.env(MIEN_STATE_DIR=state), timeout=240,
                                  cwd=PROJECT_ROOT)
    if not r.get("ok"):
        raise RuntimeError(f"the editor benchmark failed: {r.get('error')} {r.get('stderr', '')[-500:]}")
    return {"start to first frame_s": r["first_frame_s"], "move -> canvas updated": _ms(r["move_ms"]),
            "fps while dragging": {"median": float(np.median(r["drag_fps"])), "runs": r["drag_fps"]},
            "fps idle": r["idle_fps"], "fps during a 24-frame GIF export": r["export_fps"],
            "export_s": r["export_s"],
            "canvas warped to the face": {"move -> canvas updated": _ms(r["warped_move_ms"]),
                                          "fps while dragging": r["warped_drag_fps"],
                                          "last render_ms": r["warped_render_ms"]},
            "4000x3000 photo: open -> sketch preview_s": r["large_preview_s"],
            "4000x3000 photo landmarks": r["large_source"],
            "screen": "1280x800 (Xvfb, Mesa llvmpipe)"}


def run(quick: bool = False) -> dict:
    load_before = os.getloadavg()[0]      # other jobs on the machine slow software OpenGL and the solver
    out = {"geometry": geometry(60 if quick else 200)}
    out["window"] = window()
    out["load_average_1min"] = {"before": load_before, "after": os.getloadavg()[0]}
    return out


if __name__ == "__main__":
    from app.testing.scripted import scenario_main

    sys.exit(scenario_main({"window": _window_scenario}))
