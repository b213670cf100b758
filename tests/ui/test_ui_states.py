"""Every row of the editor's state table (docs/editor.md) under Xvfb with real input: after
Cancel nothing changed, the unsaved mark is set by edits and only by edits, exports ask before
replacing anything.  Each scenario (``tests/support/gui_states.py``) runs in its own process; skipped,
with the reason, when Xvfb or xdotool is not installed."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.support.scenario import run_scenario as run

pytestmark = pytest.mark.gui


def test_open_paths_leave_true_states(display, tmp_path_factory):
    folder, state = tmp_path_factory.mktemp("open"), tmp_path_factory.mktemp("state-open")
    r = run("tests.support.gui_states", "open_paths", display, state, folder)
    opened = r["opened"]
    assert not opened["dirty"] and not opened["title_marked"]
    for row in ("landmarks_mode", "expression_mode"):
        assert not r[row]["dirty"] and not r[row]["title_marked"], f"{row}: a mode switch is no edit"
    corrected = r["corrected"]
    assert corrected["dirty"] and corrected["title_marked"], "a landmark moved is an edit"
    assert corrected["source"] == opened["source"] + " (corrected)"
    assert corrected["neutral"] != opened["neutral"]
    cancel = r["open_cancel"]
    assert cancel == {**corrected, "chooser": False, "question": False}, "Cancel changes nothing"
    after = r["discard_then_cancel"]
    assert after["neutral"] == corrected["neutral"] and after["dirty"] and after["title_marked"], \
        "Discard, then Cancel in the chooser: the work is still on screen, still unsaved"
    assert not after["chooser"] and not after["question"]
    assert Path(r["chooser_folder"]) == Path(opened_photo_folder(r)), "the chooser opens in the photo's folder"
    entries = [e.split()[-1] for e in r["chooser_entries"]]
    assert "hopper.png" in entries and "hopper.hand.face80.json" in entries
    assert not any(e.startswith(".") for e in entries)
    assert "kept in" in r["kept_alert"] and len(list((state / "recovery" / "replaced").glob("*.mien.json"))) == 1
    assert r["discard_then_open"]["photo"] == "other.png" and not r["discard_then_open"]["dirty"]


def opened_photo_folder(report) -> str:
    from app.paths import sample_photo

    return str(sample_photo().parent)


def test_exports_ask_before_replacing(display, tmp_path_factory):
    folder, state = tmp_path_factory.mktemp("export"), tmp_path_factory.mktemp("state-export")
    r = run("tests.support.gui_states", "export_over", display, state, folder)
    assert not r["saved_dirty"]
    assert r["question"].startswith("anim.gif already exists") and r["question"].endswith("Replace it?")
    assert r["after_enter"] == {"job": False, "bytes": "GIF89a an older file of the user's"}, \
        "Enter answers Cancel: the file stays"
    replaced = r["replaced"]
    assert replaced["gif_frames"] == "GIF89a" and replaced["size"] > 100, "Replace replaced it"
    assert replaced["field"] == str(folder / "anim-2.gif"), "the next export is proposed a new name"
    assert not replaced["dirty"], "an export is no edit"
    assert "holds 3 PNG frames" in r["frames_question"] and "go beside them" in r["frames_question"]
    assert r["frames_error"] is None, r["frames_error"]
    pngs = [n for n in r["frames_after"] if n.endswith(".png")]
    svgs = [n for n in r["frames_after"] if n.endswith(".svg")]
    assert pngs == [f"frame_{i:04d}.png" for i in range(3)] and svgs, "the PNG frames are kept"


def test_quit_with_discard_leaves_nothing_to_recover(display, tmp_path_factory):
    folder, state = tmp_path_factory.mktemp("quit"), tmp_path_factory.mktemp("state-quit")
    r = run("tests.support.gui_states", "quit_discarding", display, state, folder)
    assert r["returncode"] == 0 and "still_running" not in r, "Discard quits"
    assert not list((state / "recovery").glob("*.mien.json")), "no autosave is offered back"
    assert len(list((state / "recovery" / "replaced").glob("*.mien.json"))) == 1, "but a copy is kept"
