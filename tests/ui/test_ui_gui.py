"""The editor window end to end under a private Xvfb, with real mouse and keyboard input (xdotool).

Each scenario (``tests/support/gui_scenarios.py``) runs in its own process -- one Dear PyGui
context per process, and a crash cannot hide the other results.  Skipped, with the
reason, when Xvfb or xdotool is not installed (the ``display`` fixture, tests/conftest.py).
"""

from __future__ import annotations

import numpy as np
import pytest

from app.paths import PROJECT_ROOT
from tests.support.scenario import run_scenario

pytestmark = pytest.mark.gui


@pytest.fixture(scope="module")
def state_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("state")


def run(name, display, state_dir, folder):
    return run_scenario("tests.support.gui_scenarios", name, display, state_dir, folder, timeout=100)


def test_drag_a_mouth_corner_with_the_mouse(display, tmp_path_factory):
    folder = tmp_path_factory.mktemp("drag")
    r = run("drag", display, tmp_path_factory.mktemp("state-drag"), folder)
    assert r["returncode"] == 0
    assert r["controls"] == [60]
    assert np.hypot(*np.subtract(r["control_screen"], r["end_screen"])) <= 2.5, "the control is where the mouse let go"
    moved = np.array(r["mouth_moved_px"])
    assert moved[0] > 15, "the dragged corner moved"
    others = np.delete(moved, [0, 12])                     # the corner and its inner twin
    assert np.count_nonzero(others > 0.5) >= 14, f"the other mouth points follow: {others}"
    assert r["far_moved_px"] < moved[0] / 2
    assert r["control_items"] and all(abs(w - h) < 1e-6 and w > 4 for w, h in r["control_items"]), \
        "controls are drawn as squares"
    sq = r["square"]
    assert sq["pixels"] >= 40 and abs(sq["width"] - sq["height"]) <= 1 and sq["fill"] > 0.8, sq
    assert r["mouth_region_diff"] > 2.0, "the screenshot changed around the mouth"
    assert r["background_diff"] < 0.01, "and not in the photo's corner"
    assert r["after_undo_controls"] == [] and r["after_undo_max_px"] < 1e-6, "Ctrl+Z restores the neutral"
    assert r["undo_mouth_diff"] < r["mouth_region_diff"] / 4
    assert r["after_redo_controls"] == [60], "Ctrl+Shift+Z redoes"
    assert r["after_delete_controls"] == [], "Delete removes the last control"
    assert r["zoom"] > 1.2, "the wheel zooms in"
    assert len(r["move_ms"]) >= 5


def test_preset_keyframes_save_reload_and_export(display, tmp_path_factory):
    folder = tmp_path_factory.mktemp("session")
    r = run("session", display, tmp_path_factory.mktemp("state-session"), folder)
    assert r["preset"] == "happy 1", "the Happy button was clicked"
    assert r["keyframes"] == ["happy 1", "neutral"], "K added two keyframes"
    assert r["playing"] and r["play_shows_other_face"] and r["stopped"], "Space plays and stops the timeline"
    assert r["saved"] and r["dirty_before_ctrl_s"] and not r["dirty_after_ctrl_s"] and r["saved_duration"] == 0.7
    assert r["reloaded_keyframes"] == r["keyframes"]
    assert r["kept_title"] == "Unsaved work kept", "opening over unsaved work keeps a copy and says so"
    assert r["reloaded_face_diff"] < 1e-3 and r["reloaded_preset"] is None and not r["reloaded_dirty"]
    e = r["export"]
    assert e["kind"] == "gif" and e["frames"] == 14 and r["progress"] == pytest.approx(1.0)
    from PIL import Image

    gif = Image.open(folder / "timeline.gif")
    assert gif.n_frames == 14 and gif.size == (160, 160), "(0.7 s + 1 s) at 8 fps"
    assert r["export_fps"] > 3, "the window kept rendering during the export"


def test_errors_are_shown_and_survived(display, tmp_path_factory):
    folder = tmp_path_factory.mktemp("errors")
    r = run("errors", display, tmp_path_factory.mktemp("state-errors"), folder)
    seen = r["seen"]
    assert "session" in seen["session"]["title"].lower() and "'path' must be text" in seen["session"]["text"]
    assert "photo" in seen["photo"]["title"].lower() and "not a readable image" in seen["photo"]["text"]
    assert seen["export"]["title"] == "Cannot export" and "does not exist" in seen["export"]["text"]
    assert r["still_ready"], "the work on screen survives every failed open"
    assert r["blank_source"] == "mean face" and "mean face" in r["blank_status"]
    assert r["frames_advance"] >= 5


def test_crash_then_recovery(display, state_dir, tmp_path_factory):
    from app.testing.scripted import run_in_subprocess

    folder = tmp_path_factory.mktemp("crash")
    env = display.env(MIEN_STATE_DIR=state_dir, MIEN_SCENARIO_DIR=folder)
    crashed = run_in_subprocess("tests.support.gui_scenarios", "crash", env, timeout=100, cwd=PROJECT_ROOT)
    assert crashed["returncode"] == 3 and crashed["preset"] == "surprise 1", crashed
    r = run("recover", display, state_dir, folder)
    assert "closed without saving" in r["dialog_text"]
    assert r["preset"] == "surprise 1" and r["dirty"], "the crashed editor's work is back, still unsaved"


def test_a_held_back_drag_is_shown(display, tmp_path_factory):
    folder = tmp_path_factory.mktemp("held")
    r = run("held", display, tmp_path_factory.mktemp("state-held"), folder)
    assert 0.0 < r["followed"] < 0.9
    assert r["level"] == "warning" and "followed" in r["status"] and "the brow would cross the eye" in r["status"]
    assert np.hypot(*np.subtract(r["control_screen"], r["end_screen"])) <= 2.5, "the square stays under the mouse"
    assert np.hypot(*np.subtract(r["control_screen"], r["point_screen"])) > 10, "the point stopped short"
    assert len(r["links"]) == 1, r["links"]
    (x0, y0), (x1, y1) = r["links"][0]
    assert np.allclose([x0, y0], r["control_canvas"], atol=1.5) and np.allclose([x1, y1], r["point_canvas"], atol=1.5)
    assert r["link_pixels"] >= 3, "the link is drawn"
