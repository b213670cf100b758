"""The editor for real work (issue 18) end to end under Xvfb with xdotool: files, framing, the
mixer, the canvas views, before/after, recovery after a bad argument, a large photo.

Each scenario (``tests/support/gui_work.py``) runs in its own process; skipped, with the reason,
when Xvfb or xdotool is not installed.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from app.paths import PROJECT_ROOT
from tests.support.scenario import run_scenario

pytestmark = pytest.mark.gui


run = run_scenario


def test_files_behave(display, tmp_path_factory):
    folder, state = tmp_path_factory.mktemp("files"), tmp_path_factory.mktemp("state-files")
    r = run("tests.support.gui_work", "files", display, state, folder)
    assert not Path(r["save_default_folder"]).resolve().is_relative_to(PROJECT_ROOT), \
        "the bundled sample's session is not suggested inside the installation"
    target = folder / "elsewhere" / "work.mien.json"
    assert r["saved_at"] == str(target) and not r["dirty_after_save"], "a typed absolute path is used as typed"
    assert r["keyframes_after_typing"] == 0, "the K of work.mien.json typed in the chooser is not a shortcut"
    assert r["session_mode"] == r["gif_mode"] == "0o644", "files get a normal write's mode (umask 022)"
    refusal = r["export_refusal"]
    assert refusal["title"] == "Cannot export" and "does not exist" in refusal["text"] and not refusal["job"]
    assert refusal["progress"] == 0.0 and refusal["overlay"] == "failed"
    assert r["progress_done"] == "done" and r["export_path_setting"] == str(folder / "out" / "anim.gif")
    assert not r["two_faces_shown"].endswith("…"), "a two-line message of two faces fits the bar"
    assert r["status_shown"].endswith("…") and len(r["status_shown"]) < 300 and not r["perf_beside_long"]
    assert r["perf_text_x"] is not None and r["perf_text_x"] < r["viewport_width"] - 100, \
        "the timing is back on the bar beside a short message"
    assert r["dirty_before_quit"] and "Save them before quitting?" in r["question"]
    assert r["running_after_cancel"], "Cancel keeps the editor open"
    assert r["returncode"] == 0 and "still_running" not in r, "Save on the close button's question quits"
    saved = json.loads(target.read_text())
    assert saved["settings"]["export_path"] == str(folder / "out" / "anim.gif"), "and the session was saved first"
    assert not list((state / "recovery").glob("*.mien.json")), "nothing left to recover"


def test_new_asks_and_discard_keeps_a_copy(display, tmp_path_factory):
    folder, state = tmp_path_factory.mktemp("new"), tmp_path_factory.mktemp("state-new")
    r = run("tests.support.gui_work", "new_session", display, state, folder)
    assert r["kept"] == "fear 1", "Cancel changes nothing"
    after = r["after_discard"]
    assert not after["photo"] and not after["dirty"] and "replaced" in after["status"]
    assert len(list((state / "recovery" / "replaced").glob("*.mien.json"))) == 1, "the discarded work is kept"
    assert r["open_dialog_at_once"]


def test_recovery_is_offered_after_a_bad_argument(display, tmp_path_factory):
    folder, state = tmp_path_factory.mktemp("badarg"), tmp_path_factory.mktemp("state-badarg")
    crashed = run("tests.support.gui_scenarios", "crash", display, state, folder, expect_ok=False)
    assert crashed["returncode"] == 3, crashed
    r = run("tests.support.gui_work", "recover_after_bad_argument", display, state, folder)
    assert "broken.png" in r["alert"] and not r["recovery_while_alert"], "the error first, alone"
    assert r["mix"] == "surprise 1", "then the crashed editor's work, recovered"


def test_framing_mixer_views_and_small_things(display, tmp_path_factory):
    folder, state = tmp_path_factory.mktemp("mix"), tmp_path_factory.mktemp("state-mix")
    r = run("tests.support.gui_work", "framing_and_mix", display, state, folder)
    assert r["face_fill"] > 0.6, "the face fills most of the canvas on open"
    assert r["near_miss"] == {"moved": 0.0, "controls": 0}, "a near miss neither pans nor grabs"
    assert abs(r["background_pan"][0] - 40) <= 2 and abs(r["background_pan"][1] - 20) <= 2, "the background pans"
    (happy, w_happy), (surprise, w_surprise) = r["mix"]
    assert (happy, surprise) == ("happy", "surprise") and w_happy > 0.3 and w_surprise > 0.2
    assert r["slider_values"] == pytest.approx([w_happy, w_surprise], abs=1e-6)
    assert r["keyframe"] == f"happy {w_happy:.2g} + surprise {w_surprise:.2g}"
    assert r["undo_status"] == "Undone: set mix weight" and [p[0] for p in r["after_undo"]] == ["happy"]
    assert r["redo_back"] and r["sliders_after_clear"] == [0.0, 0.0], "Clear mix puts every slider back"
    assert not r["rendered_curves"] and r["rendered_warped"] and r["rendered_sketch"]
    assert r["warped_vs_curves"] > 3, "the warped photo differs from the photo around the mouth"
    assert r["sketch_white"] > 0.4, "the sketch is drawn on paper"
    assert r["before_held"] and r["before_shows_neutral"] < 1e-6 and r["before_vs_after"] > 1
    assert r["after_shows_face"] < 1e-6, "letting go of \\ shows the expression again"
    assert r["hovered_on_point"] == 60 and r["hovered_after_leaving"] is None and not r["ring_shown"]
    p = r["preset_in_landmarks"]
    assert p["mode"] == "expression" and p["mix"] == "anger 1" and "Expression mode" in p["status"]


def test_action_unit_sliders(display, tmp_path_factory):
    folder, state = tmp_path_factory.mktemp("au"), tmp_path_factory.mktemp("state-au")
    r = run("tests.support.gui_work", "action_units", display, state, folder)
    (label, weight), = r["mix"]
    assert label == "au12" and weight > 0.3, r["mix"]
    assert r["corners_up_px"] > 1.0, "AU12, the lip corner puller, raises the mouth corners"


def test_a_large_photo_opens_framed_with_its_preview(display, tmp_path_factory):
    folder, state = tmp_path_factory.mktemp("large"), tmp_path_factory.mktemp("state-large")
    r = run("tests.support.gui_work", "large_photo", display, state, folder)
    assert r["source"] == "landmarker" and r["face_fill"] > 0.6
