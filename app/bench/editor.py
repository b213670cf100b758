"""Benchmark of the editor: mouse move -> updated geometry, frame rate while dragging, start-up.

Targets (issue 6): mouse move -> updated geometry <= 5 ms (excluding the GL present),
>= 25 frames per second under Xvfb while dragging, start to first frame <= 3 s.

* ``geometry`` -- headless: the editor's drag command (propagation through the
  model) plus the canvas scene (feature curves, squares, tracks) for 200 mouse
  positions along a loop of the sample's mouth corner (out and up, then back
  through the inside); no window involved.
* ``window`` -- the real window under a private Xvfb, driven by xdotool: the
  time from a mouse-move callback to the canvas items updated (the same path
  plus the Dear PyGui item updates), frames per second between mouse down and
  up, frames per second while a GIF export runs, and the time from process
  start to the first rendered frame.  Skipped (with the reason) without Xvfb.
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
    ed.open(sample_photo())
    view = CanvasView.fit((ed.state.photo.width, ed.state.photo.height), (620, 570))
    neutral = np.asarray(ed.state.neutral)
    ed.solver.warm_up(neutral, ("map-mp",))
    command, scene = [], []
    ed.pointer_down(neutral[60], "left", 6.0)
    for k in range(moves):
        angle = 2 * np.pi * k / moves
        target = neutral[60] + (-14 * np.sin(angle), -9 * (1 - np.cos(angle)))
        t = time.perf_counter()
        ed.pointer_move(target)
        t1 = time.perf_counter()
        build_scene(ed.state, view)
        t2 = time.perf_counter()
        command.append((t1 - t) * 1000)
        scene.append((t2 - t1) * 1000)
    ed.pointer_up()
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
    ed.start_export(out)
    yield from wait_until(lambda: ed.export_job is None, 120, "the export")
    report["export_s"] = time.perf_counter() - t0
    report["export_fps"] = (app.frames - f0) / report["export_s"]
    report["export_frames"] = (ed.last_export or {}).get("frames")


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
            "export_s": r["export_s"], "screen": "1280x800 (Xvfb, Mesa llvmpipe)"}


def run(quick: bool = False) -> dict:
    load_before = os.getloadavg()[0]      # other jobs on the machine slow software OpenGL and the solver
    out = {"geometry": geometry(60 if quick else 200)}
    out["window"] = window()
    out["load_average_1min"] = {"before": load_before, "after": os.getloadavg()[0]}
    return out


if __name__ == "__main__":
    from app.testing.scripted import scenario_main

    sys.exit(scenario_main({"window": _window_scenario}))
