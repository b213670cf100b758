"""The editor's states x actions (docs/editor.md, "Every dialog path leaves a true state"), end to
end: ``python -m tests.support.gui_states NAME OUT``, as ``tests/support/gui_scenarios.py`` -- the real window
under the X server in ``DISPLAY``, real xdotool input, a JSON report that
``tests/test_ui_states.py`` checks row by row.  Files go to ``$MIEN_SCENARIO_DIR``.
"""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import numpy as np

from app.testing.scripted import (
    click_commands, drag_commands, item_centre, run_xdo, scenario_main, screenshot,
    wait_frames, wait_idle, wait_until,
)
from tests.support.gui_scenarios import StoredLandmarksOnly
from tests.support.gui_work import _click, _type_into, _type_into_chooser, answer_and_close


def _dir() -> Path:
    return Path(os.environ["MIEN_SCENARIO_DIR"])


def _key(combo: str):
    return run_xdo([("key", combo)], pause=0.3)


def _row(app) -> dict:
    """What the user sees of the document: the unsaved mark, the title, the source line."""
    ed, dpg = app.editor, app.dpg
    return {"dirty": ed.dirty, "title_marked": dpg.get_value(app.title_text).endswith("*"),
            "source": dpg.get_value(app.tools.source), "mode": ed.state.mode,
            "photo": Path(ed.state.photo.path).name if ed.state.photo else None,
            "neutral": np.asarray(ed.state.neutral).round(3).tolist() if ed.state.ready else None,
            "chooser": app.dialogs.chooser_visible(), "question": app.dialogs.unsaved_visible()}


def _radio(dpg, tag, option: int, options: int):
    """A click on option ``option`` of a horizontal radio button group."""
    (x, y), (w, h) = dpg.get_item_rect_min(tag), dpg.get_item_rect_size(tag)
    return run_xdo(click_commands(int(x + 10 + option * w / options), int(y + h / 2)), pause=0.15)


def open_paths(app, report):
    """Mode switches, a landmark corrected with the mouse, and every path of Ctrl+O over unsaved
    work: Cancel, Discard then the chooser cancelled, Discard then another photo."""
    ed, dpg = app.editor, app.dpg
    yield from wait_idle(app)
    report["opened"] = _row(app)
    yield from _radio(dpg, app.tools.mode, 1, 2)
    yield from wait_until(lambda: ed.state.mode == "landmarks", 10, "Landmarks mode")
    report["landmarks_mode"] = _row(app)
    yield from _radio(dpg, app.tools.mode, 0, 2)
    yield from wait_until(lambda: ed.state.mode == "expression", 10, "Expression mode")
    yield from wait_frames(2)
    report["expression_mode"] = _row(app)
    yield from _radio(dpg, app.tools.mode, 1, 2)
    yield from wait_until(lambda: ed.state.mode == "landmarks", 10, "Landmarks mode again")
    x, y = app.screen_point(30)
    yield from run_xdo(drag_commands((x, y), (x + 12, y + 6), steps=8), pause=0.04)
    yield from wait_until(lambda: ed.gestures.current is None and ed.dirty, 10, "the landmark moved")
    yield from wait_frames(3)
    report["corrected"] = _row(app)
    # Ctrl+O over unsaved work, Cancel: nothing changed
    yield from _key("ctrl+o")
    yield from wait_until(app.dialogs.unsaved_visible, 10, "the unsaved-changes question")
    yield from _click(dpg, "unsaved_cancel")
    yield from wait_frames(5)
    report["open_cancel"] = _row(app)
    # Discard, then Cancel in the file chooser: the work is still there, still unsaved
    yield from _key("ctrl+o")
    yield from wait_until(app.dialogs.unsaved_visible, 10, "the question again")
    yield from _click(dpg, "unsaved_discard")
    yield from wait_until(app.dialogs.chooser_visible, 10, "the file chooser")
    report["chooser_folder"] = str(app.dialogs.open_chooser.folder)
    yield from wait_frames(10)
    yield from screenshot(app, _dir() / "chooser.png")
    report["chooser_entries"] = [dpg.get_item_label(i) for i in dpg.get_item_children(app.dialogs.open_chooser.list, 1)]
    yield from _click(dpg, "chooser_open_cancel")
    yield from wait_until(lambda: not app.dialogs.chooser_visible(), 10, "the chooser to close")
    yield from wait_frames(5)
    report["discard_then_cancel"] = _row(app)
    # Discard, then another photo: it opens, the work before is kept in the recovery folder
    other = _dir() / "other.png"
    shutil.copy(ed.state.photo.path, other)
    hand = Path(ed.state.photo.path).with_name(Path(ed.state.photo.path).stem + ".hand.face80.json")
    if hand.is_file():
        shutil.copy(hand, _dir() / "other.hand.face80.json")
    yield from _key("ctrl+o")
    yield from wait_until(app.dialogs.unsaved_visible, 10, "the question a third time")
    yield from _click(dpg, "unsaved_discard")
    yield from wait_until(app.dialogs.chooser_visible, 10, "the file chooser again")
    yield from _type_into_chooser(dpg, app.dialogs.open_chooser, str(other))
    yield from wait_until(lambda: ed.state.ready and ed.state.photo.path.endswith("other.png") and not ed.jobs,
                          30, "the other photo")
    yield from wait_until(app.dialogs.alert_visible, 10, "the note that the work was kept")
    report["kept_alert"] = dpg.get_value(app.dialogs.alert_text)
    yield from _click(dpg, "alert_ok")
    yield from wait_frames(5)
    report["discard_then_open"] = _row(app)


def export_over(app, report):
    """An export onto an existing GIF asks (Enter cancels, the file stays), Replace replaces, the
    field then proposes a new name; SVG frames into a folder of PNG frames ask and keep them;
    saving then exporting leaves the work saved."""
    ed, dpg = app.editor, app.dpg
    yield from wait_idle(app)
    app.act(ed.set_setting, export_fps=4.0, export_size=64)
    yield from _key("k")
    yield from wait_until(lambda: len(ed.state.keyframes) == 1, 10, "a keyframe")
    app.act(ed.files.save, str(_dir() / "work.mien.json"))
    report["saved_dirty"] = ed.dirty
    gif = _dir() / "anim.gif"
    gif.write_bytes(b"GIF89a an older file of the user's")
    yield from _type_into(dpg, app.output.path, str(gif))
    yield from _click(dpg, app.output.export)
    yield from wait_until(app.dialogs.replace_visible, 10, "the replace question")
    yield from wait_frames(3)
    report["question"] = dpg.get_value(app.dialogs.replace_text)
    yield from screenshot(app, _dir() / "replace.png")
    yield from _key("Return")
    yield from wait_until(lambda: not app.dialogs.replace_visible(), 10, "Enter to cancel")
    yield from wait_frames(5)
    report["after_enter"] = {"job": ed.export.job is not None, "bytes": gif.read_bytes().decode(errors="replace")}
    yield from _click(dpg, app.output.export)
    yield from wait_until(app.dialogs.replace_visible, 10, "the question again")
    yield from wait_frames(3)
    yield from _click(dpg, "replace_yes")
    yield from wait_until(lambda: ed.export.job is None and ed.export.last is not None, 60, "the export")
    yield from wait_frames(3)
    report["replaced"] = {"gif_frames": gif.read_bytes()[:6].decode(errors="replace"), "size": gif.stat().st_size,
                          "field": dpg.get_value(app.output.path), "dirty": ed.dirty}
    # SVG frames into a folder of PNG frames: asked, written beside them
    frames = _dir() / "frames"
    frames.mkdir()
    for i in range(3):
        shutil.copy(ed.state.photo.path, frames / f"frame_{i:04d}.png")
    app.act(ed.set_setting, export_format="svg")
    yield from _type_into(dpg, app.output.path, f"{frames}/")
    yield from _click(dpg, app.output.export)
    yield from wait_until(app.dialogs.replace_visible, 10, "the frames question")
    yield from wait_frames(3)                          # laid out for its longer text
    report["frames_question"] = dpg.get_value(app.dialogs.replace_text)
    yield from _click(dpg, "replace_yes")
    yield from wait_until(lambda: ed.export.job is None and (ed.export.error or ed.export.last is not None
                                                             and ed.export.last["kind"] == "svg"), 60, "the SVG export")
    report["frames_error"] = ed.export.error
    report["frames_after"] = sorted(os.listdir(frames))


def quit_discarding(app, report):
    """Quit with unsaved work, Discard: the window closes and no autosave is left to offer."""
    ed, dpg = app.editor, app.dpg
    yield from wait_idle(app)
    app.act(ed.apply_preset, "sadness", 1.0)
    yield from wait_until(lambda: ed.autosaver.saves >= 1, 20, "the autosave")
    yield from _key("ctrl+q")
    yield from wait_until(app.dialogs.unsaved_visible, 10, "the question")
    yield from answer_and_close(app, report, "unsaved_discard")


quit_discarding.options = {"autosave_delay": 0.3}

SCENARIOS = {f.__name__: f for f in (open_paths, export_over, quit_discarding)}

if __name__ == "__main__":
    sys.exit(scenario_main(SCENARIOS, editor_kwargs={"landmarker": StoredLandmarksOnly()}))
