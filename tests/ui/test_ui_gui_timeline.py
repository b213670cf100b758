"""Typed numbers and the timeline (issue 28) end to end under Xvfb with xdotool.

Each scenario (``tests/support/gui_timeline.py``) runs in its own process; skipped, with the reason,
when Xvfb or xdotool is not installed.
"""

from __future__ import annotations

import pytest

from tests.support.scenario import run_scenario
from app.sketch.keyframes import easing
from app.ui.timeline_panel import CURVE_BOTTOM, CURVE_TOP

pytestmark = pytest.mark.gui


def run(name, display, tmp_path_factory):
    return run_scenario("tests.support.gui_timeline", name, display, tmp_path_factory.mktemp(f"state-{name}"),
                        tmp_path_factory.mktemp(name), timeout=150)


def test_numbers_take_what_is_typed(display, tmp_path_factory):
    r = run("typed_numbers", display, tmp_path_factory)
    assert r["enter"] == 45.0 and r["shown_after_enter"] == "45.00", "45 typed and Enter: 45 s, not 4"
    assert r["focus_out"] == 2.5, "a click elsewhere applies what was typed"
    assert r["tab"] == 0.75, "and so does Tab"
    assert r["steps"] == 3, "one undo step per typed value"
    assert r["escape"] == {"duration": 0.75, "shown": "0.75", "steps": 3}, "Escape gives the old value back"
    assert r["keys_in_field"] == {"keyframes": 3, "playing": False, "duration": 3.0}, \
        "Space and Delete typed in a field are not the window's shortcuts"
    assert r["not_a_number"] == {"duration": 3.0, "shown": "3.00"}
    assert r["fps"] == 24.0 and r["size"] == 720
    refused = r["size_refused"]
    assert refused["size"] == 720 and refused["shown"] == "720" and "16..8192" in refused["status"]
    assert r["weight"] == pytest.approx(1.25), "a mixer weight typed after Ctrl+click"


def test_a_keyframe_dragged_in_time_with_easing(display, tmp_path_factory):
    r = run("drag_in_time", display, tmp_path_factory)
    assert r["ease_after_combo"] == ["ease-in-out", "hold", "ease-in-out"], "hold chosen in the second card"
    assert r["ease_linear"] == "linear" and r["eases"] == ["ease-in-out", "hold", "ease-in-out"]
    assert r["grab"] == 1
    assert r["times"] == pytest.approx([0.0, 1.5, 2.0]), "the keyframe moved; the next one stayed"
    assert r["steps"] == 1 and r["dragging_after"] is None, "the whole drag is one undo step"
    assert "Keyframe 2 at 1.50 s" in r["status"]
    assert r["first_after_drag"] == 0.0, "the first keyframe starts the timeline"
    u = [0.15, 0.3, 0.5, 0.7, 0.85]
    px = 1.0 / (CURVE_BOTTOM - CURVE_TOP - 4)            # one pixel of the curve's height
    eased = r["curve"]["ease-in-out"]
    assert eased == pytest.approx([float(easing("ease-in-out")(v)) for v in u], abs=1.5 * px), \
        "the track draws the segment's easing curve"
    assert eased[1] < 0.3 - 1.5 * px and eased[3] > 0.7 + 1.5 * px, "slower than a straight line at both ends"
    assert r["curve"]["hold"] == pytest.approx([0.0] * 5, abs=1.5 * px), "and hold as a flat line until the next key"
    undone = r["undone"]
    assert undone["times"] == pytest.approx([0.0, 1.0, 2.0]) and undone["status"] == "Undone: move keyframe in time"
    assert all(r["hold_frames_equal"]), "the hold keeps the surprise face for its whole second"
