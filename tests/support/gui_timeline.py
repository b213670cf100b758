"""End-to-end scenarios of the timeline and the number fields (issue 28), one per process.

``python -m tests.support.gui_timeline NAME OUT``, as ``tests/support/gui_scenarios.py``: the real window under
the X server in ``DISPLAY``, real xdotool input, a JSON report that
``tests/test_ui_gui_timeline.py`` checks.  Files go to ``$MIEN_SCENARIO_DIR``.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from app.testing.scripted import (
    click_commands, drag_commands, item_centre, run_xdo, scenario_main, screenshot, wait_frames, wait_idle,
    wait_until,
)
from app.ui import theme
from app.ui.timeline_panel import CURVE_BOTTOM, CURVE_TOP, DIAMOND_Y, EASE_LABELS
from tests.support.gui_scenarios import StoredLandmarksOnly, _png


def _dir() -> Path:
    return Path(os.environ["MIEN_SCENARIO_DIR"])


def _three_keyframes(app):
    """neutral (1 s) -> surprise (1 s) -> happy (0.5 s)."""
    ed = app.editor
    ed.timeline_edit.add_keyframe()
    ed.apply_preset("surprise", 1.0)
    ed.timeline_edit.add_keyframe()
    ed.apply_preset("happy", 1.0)
    ed.timeline_edit.add_keyframe()
    app.act(ed.timeline_edit.type_duration, 2, 0.5)


def _type(dpg, field, keys, leave):
    """Click ``field``, type ``keys`` (xdotool ``type``), then ``leave`` it (a list of xdotool commands)."""
    yield from run_xdo(click_commands(*item_centre(dpg, field)), pause=0.15)
    yield from wait_until(lambda: dpg.is_item_active(field), 10, "the field to take the keys")
    yield from run_xdo([("type", "--delay", 120, keys), ("sleep", 0.3)] + leave, pause=0.2)
    yield from wait_frames(4)


def typed_numbers(app, report):
    """Durations, fps, size and a mixer weight typed with the keyboard: several digits, left
    with Enter, with a click elsewhere or with Tab; Escape gives the old value back; Delete and
    Space typed in a field are the field's."""
    ed, dpg = app.editor, app.dpg
    yield from wait_idle(app)
    _three_keyframes(app)
    yield from wait_frames(3)
    steps = len(ed.history.past)
    (tx, ty), (tw, th) = dpg.get_item_rect_min("timeline_track"), dpg.get_item_rect_size("timeline_track")
    away = [("mousemove", int(tx + tw - 4), int(ty + th - 4)), ("sleep", 0.2), ("click", 1), ("sleep", 0.3)]
    yield from _type(dpg, "duration_0", "45", [("key", "Return")])
    report["enter"] = ed.state.keyframes[0].duration
    report["shown_after_enter"] = dpg.get_value("duration_0")
    yield from _type(dpg, "duration_1", "2.5", away)
    report["focus_out"] = ed.state.keyframes[1].duration
    yield from _type(dpg, "duration_2", "0.75", [("key", "Tab")])
    report["tab"] = ed.state.keyframes[2].duration
    report["steps"] = len(ed.history.past) - steps
    yield from _type(dpg, "duration_2", "9", [("key", "Escape")])
    report["escape"] = {"duration": ed.state.keyframes[2].duration, "shown": dpg.get_value("duration_2"),
                        "steps": len(ed.history.past) - steps}
    # Delete and Space in a field edit the field: no keyframe deleted, nothing played
    yield from _type(dpg, "duration_1", "3", [("key", "space"), ("key", "Delete"), ("key", "Return")])
    report["keys_in_field"] = {"keyframes": len(ed.state.keyframes), "playing": ed.player.playback is not None,
                               "duration": ed.state.keyframes[1].duration}
    yield from _type(dpg, "duration_1", "abc", [("key", "Return")])
    report["not_a_number"] = {"duration": ed.state.keyframes[1].duration, "shown": dpg.get_value("duration_1")}
    yield from _type(dpg, "export_fps", "24", away)
    report["fps"] = ed.state.settings.export_fps
    yield from _type(dpg, "export_size", "720", [("key", "Return")])
    report["size"] = ed.state.settings.export_size
    yield from _type(dpg, "export_size", "9", [("key", "Return")])   # too small: refused, the old size shown
    report["size_refused"] = {"size": ed.state.settings.export_size, "shown": dpg.get_value("export_size"),
                              "status": ed.status.text}
    # a mixer weight: Ctrl+click types into the slider
    x, y = item_centre(dpg, "weight_happy")
    yield from run_xdo([("mousemove", x, y), ("sleep", 0.2), ("keydown", "ctrl"), ("sleep", 0.15),
                        ("click", 1), ("sleep", 0.15), ("keyup", "ctrl"), ("sleep", 0.3)], pause=0.15)
    yield from wait_until(lambda: dpg.is_item_active("weight_happy"), 10, "the slider to take the keys")
    yield from run_xdo([("key", "ctrl+a"), ("type", "--delay", 120, "1.25"), ("sleep", 0.3), ("key", "Return"),
                        ("sleep", 0.3)], pause=0.2)
    yield from wait_frames(4)
    report["weight"] = ed.state.mix.weight("happy") if ed.state.mix else None


def drag_in_time(app, report):
    """Easing chosen in the cards' combos, a keyframe's diamond dragged along the track: the
    keyframe moves, the next stays, one undo step; the curves drawn are the easings."""
    ed, dpg = app.editor, app.dpg
    yield from wait_idle(app)
    _three_keyframes(app)
    yield from wait_frames(3)
    # the easing of keyframe 1 -> 2 chosen in its card: the combo opened, "hold" clicked
    yield from _pick(dpg, "ease_1", "hold")
    report["ease_after_combo"] = [k.ease for k in ed.state.keyframes]
    yield from _pick(dpg, "ease_0", "linear")
    report["ease_linear"] = ed.state.keyframes[0].ease
    yield from _pick(dpg, "ease_0", "ease in-out")
    report["eases"] = [k.ease for k in ed.state.keyframes]
    steps = len(ed.history.past)
    panel = app.timeline
    x0, y0 = dpg.get_item_rect_min(panel.track)
    scale = panel._scale(ed.state.keyframes)
    start = (int(x0 + scale.x(1.0)), int(y0 + DIAMOND_Y))      # the second keyframe's diamond
    end = (int(x0 + scale.x(1.5)), start[1] + 4)
    report["grab"] = panel.keyframe_at((start[0] - x0, start[1] - y0))
    yield from run_xdo(drag_commands(start, end, steps=12, hold=0.2), pause=0.05)
    yield from wait_frames(4)
    from app.document.timeline import keyframe_times

    report["times"] = keyframe_times(ed.state.keyframes)
    report["steps"] = len(ed.history.past) - steps
    report["status"] = ed.status.text
    report["dragging_after"] = ed.timeline_edit.dragging
    # a press on the first keyframe's diamond does not move it
    first = (int(x0 + scale.x(0.0)), start[1])
    yield from run_xdo(drag_commands(first, (first[0] + 60, first[1]), steps=6, hold=0.2), pause=0.05)
    yield from wait_frames(3)
    report["first_after_drag"] = keyframe_times(ed.state.keyframes)[0]
    yield from wait_frames(6)
    shot = _dir() / "timeline.png"
    yield from screenshot(app, shot)
    # the curves in the screenshot: where the curve's colour is in columns of each segment
    image = _png(shot)
    times = keyframe_times(ed.state.keyframes)
    scale = panel._scale(ed.state.keyframes)
    report["curve"] = {}
    for k in (0, 1):
        a, b = times[k], times[k + 1]
        heights = []
        for u in (0.15, 0.3, 0.5, 0.7, 0.85):
            x = int(round(x0 + scale.x(a + u * (b - a))))
            column = image[int(y0) + CURVE_TOP:int(y0) + CURVE_BOTTOM + 1, x]
            ys = np.nonzero(np.all(np.abs(column - np.asarray(theme.CURVE[:3])) <= 60, axis=-1))[0] + CURVE_TOP
            low, high = CURVE_BOTTOM - 2, CURVE_TOP + 2              # where the curve's 0 and 1 are drawn
            heights.append(None if len(ys) == 0 else float((low - ys.mean()) / (low - high)))
        report["curve"][ed.state.keyframes[k].ease] = heights
    with_undo = keyframe_times(ed.state.keyframes)
    yield from run_xdo([("mousemove", *item_centre(dpg, app.canvas.drawlist)), ("key", "ctrl+z")], pause=0.3)
    yield from wait_frames(3)
    report["undone"] = {"times": keyframe_times(ed.state.keyframes), "status": ed.status.text,
                        "before": with_undo}
    # what Play shows: the hold keeps the surprise face for the whole second after it
    from app.document.timeline import sample_faces

    faces = sample_faces(ed.state, ed.solver, fps=8.0)
    report["hold_frames_equal"] = [bool(np.array_equal(f, faces[8])) for f in faces[8:16]]


def _pick(dpg, combo, label):
    """Open ``combo`` and click ``label`` in its list.  The cards are at the bottom of the window, so
    the list opens above the combo, one row per item (rows and margin measured on Dear PyGui
    2.3.1 from a screenshot of the 1280 x 800 window)."""
    labels = list(EASE_LABELS.values())
    (x, y), (w, h) = dpg.get_item_rect_min(combo), dpg.get_item_rect_size(combo)
    yield from run_xdo(click_commands(int(x + w / 2), int(y + h / 2)), pause=0.15)
    yield from wait_frames(4)
    row = h - 2
    centre = y - 18 - row * (len(labels) - 1 - labels.index(label))
    yield from run_xdo(click_commands(int(x + 20), int(centre)), pause=0.15)
    yield from wait_frames(4)


SCENARIOS = {f.__name__: f for f in (typed_numbers, drag_in_time)}

if __name__ == "__main__":
    sys.exit(scenario_main(SCENARIOS, editor_kwargs={"landmarker": StoredLandmarksOnly()}))
