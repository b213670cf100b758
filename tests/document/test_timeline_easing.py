"""The timeline an animator expects (issue 28): easing per segment, keyframes dragged in time.

No window: the commands, the editor's ``timeline_edit``, the session file, the sampled frames
(``app.document.timeline.sample_faces``, what playback, the export and ``mien animate --session``
all use) and the command line itself.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from app.document import commands
from app.document.session import read_session, restore, save_session, state_to_dict
from app.document.timeline import keyframe_times, sample_faces
from app.sketch.keyframes import EASINGS, easing


@pytest.fixture(scope="module")
def solver():
    from app.document.solver import ModelSolver

    return ModelSolver()


@pytest.fixture
def photo_copy(tmp_path):
    from app.paths import sample_photo

    shutil.copy(sample_photo(), tmp_path / "face.png")
    return tmp_path / "face.png"


def _timeline(photo_copy, solver, durations=(1.0, 1.0, 0.5)):
    """neutral -> surprise -> happy, one keyframe per duration (the last ones repeat happy)."""
    from app.document.session import read_photo_info
    from app.jobs.landmarks import sample_landmarks

    _, info = read_photo_info(photo_copy)
    s = commands.place_landmarks(commands.open_photo(info), sample_landmarks()[0], "hand", solver)
    s = commands.add_keyframe(s, duration=durations[0])
    s = commands.add_keyframe(commands.apply_preset(s, "surprise", 1.0, solver), duration=durations[1])
    for d in durations[2:]:
        s = commands.add_keyframe(commands.apply_preset(s, "happy", 1.0, solver), duration=d)
    return s


def _fraction(face, a, b) -> float:
    """How far ``face`` is from ``a`` towards ``b`` (least squares over every point)."""
    d = (np.asarray(b) - np.asarray(a)).ravel()
    return float(np.dot((np.asarray(face) - np.asarray(a)).ravel(), d) / np.dot(d, d))


# -- the curves and the commands ------------------------------------------------------------
def test_hold_keeps_zero_until_the_end_and_ease_in_out_is_slow_at_both_ends():
    u = np.array([0.0, 0.25, 0.5, 0.75, 0.999, 1.0])
    assert np.asarray(easing("hold")(u)).tolist() == [0, 0, 0, 0, 0, 1]
    e = np.asarray(easing("ease-in-out")(u))
    assert e[1] < 0.25 and e[2] == pytest.approx(0.5) and e[3] > 0.75
    assert {"linear", "ease-in", "ease-out", "ease-in-out", "hold"} <= set(EASINGS)


def test_each_keyframe_has_its_easing(photo_copy, solver):
    s = _timeline(photo_copy, solver)
    assert [k.ease for k in s.keyframes] == ["ease-in-out"] * 3, "new keyframes: the session's default"
    s2 = commands.set_keyframe_ease(s, 1, "hold")
    assert [k.ease for k in s2.keyframes] == ["ease-in-out", "hold", "ease-in-out"]
    assert s.keyframes[1].ease == "ease-in-out", "the state before is untouched (frozen)"
    s3 = commands.update_keyframe(commands.select_keyframe(s2, 1), 1)
    assert s3.keyframes[1].ease == "hold", "Update keeps the keyframe's easing"
    with pytest.raises(ValueError, match="unknown easing 'bouncy'"):
        commands.set_keyframe_ease(s, 0, "bouncy")
    with pytest.raises(ValueError, match="no keyframe 4"):
        commands.set_keyframe_ease(s, 3, "linear")


def test_a_keyframe_moved_in_time_leaves_the_others_where_they_are(photo_copy, solver):
    s = _timeline(photo_copy, solver, (1.0, 1.0, 1.0, 0.5))           # keyframes at 0, 1, 2, 3
    moved = commands.set_keyframe_time(s, 2, 1.4)
    assert keyframe_times(moved.keyframes) == pytest.approx([0.0, 1.0, 1.4, 3.0])
    assert [k.duration for k in moved.keyframes] == pytest.approx([1.0, 0.4, 1.6, 0.5])
    last = commands.set_keyframe_time(s, 3, 4.25)
    assert keyframe_times(last.keyframes)[3] == 4.25 and last.keyframes[3].duration == 0.5, "the last keeps its hold"
    clamped = commands.set_keyframe_time(s, 2, 0.2)                     # dragged past the one before
    assert keyframe_times(clamped.keyframes)[2] == pytest.approx(1.0 + commands.MIN_DURATION)
    assert min(k.duration for k in clamped.keyframes) >= commands.MIN_DURATION
    clamped = commands.set_keyframe_time(s, 2, 9.0)                     # and past the one after
    assert keyframe_times(clamped.keyframes)[2:] == pytest.approx([3.0 - commands.MIN_DURATION, 3.0])
    with pytest.raises(ValueError, match="first keyframe"):
        commands.set_keyframe_time(s, 0, 0.5)


# -- the editor: one drag, one undo step ----------------------------------------------------
def test_a_drag_in_time_is_one_undo_step_and_easing_another(photo_copy, solver):
    from app.document.editor import Editor

    ed = Editor(solver=solver, background=False)
    ed.history = ed.history.push(_timeline(photo_copy, solver), "timeline")
    steps = len(ed.history.past)
    for seconds in (1.1, 1.25, 1.333, 1.52):
        assert ed.timeline_edit.drag_keyframe(1, seconds)
    ed.timeline_edit.end_drag()
    assert len(ed.history.past) == steps + 1, "the whole drag is one step"
    assert keyframe_times(ed.state.keyframes) == pytest.approx([0.0, 1.52, 2.0]), "snapped to 0.01 s"
    assert "Keyframe 2 at 1.52 s" in ed.status.text
    assert ed.timeline_edit.drag_keyframe(1, 0.8)                      # a new drag: a new step
    ed.timeline_edit.end_drag()
    assert len(ed.history.past) == steps + 2
    assert not ed.timeline_edit.drag_keyframe(0, 0.5) and "first keyframe" in ed.status.text
    assert ed.timeline_edit.set_ease(0, "hold") and ed.state.keyframes[0].ease == "hold"
    assert ed.timeline_edit.set_ease(0, "hold") and len(ed.history.past) == steps + 3, "the same easing: no step"
    ed.undo()
    assert ed.state.keyframes[0].ease == "ease-in-out" and ed.status.text == "Undone: set easing"
    ed.undo()
    assert keyframe_times(ed.state.keyframes) == pytest.approx([0.0, 1.52, 2.0])
    assert ed.status.text == "Undone: move keyframe in time"
    ed.undo()
    assert keyframe_times(ed.state.keyframes) == pytest.approx([0.0, 1.0, 2.0])
    assert ed.timeline_edit.type_duration(0, 45.0) and ed.state.keyframes[0].duration == 45.0
    assert ed.timeline_edit.type_duration(0, 4.5) and len(ed.history.past) == steps + 2, "each typed value a step"


# -- the session file -----------------------------------------------------------------------
def test_easing_round_trips_and_an_old_session_plays_as_it_did(photo_copy, solver, tmp_path):
    s = commands.set_keyframe_ease(commands.set_keyframe_ease(_timeline(photo_copy, solver), 0, "hold"), 1, "linear")
    path = tmp_path / "eased.mien.json"
    save_session(path, s)
    doc = json.loads(path.read_text())
    assert doc["format_version"] == 3 and [k["ease"] for k in doc["keyframes"]] == ["hold", "linear", "ease-in-out"]
    assert [k.ease for k in restore(read_session(path), solver).keyframes] == ["hold", "linear", "ease-in-out"]
    # a version-2 session has no easing per keyframe: its whole timeline was eased by settings.ease
    doc["format_version"] = 2
    for key in doc["keyframes"]:
        del key["ease"]
    for ease in ("ease-in-out", "linear"):
        doc["settings"]["ease"] = ease
        path.write_text(json.dumps(doc))
        old = read_session(path).state
        assert [k.ease for k in old.keyframes] == [ease] * 3


@pytest.mark.parametrize("value, message", [("bouncy", "keyframes[1].ease: unknown easing 'bouncy'"),
                                            (3, "keyframes[1].ease: unknown easing 3"),
                                            (None, "keyframes[1].ease: unknown easing None")])
def test_a_bad_easing_is_refused_in_one_line(photo_copy, solver, tmp_path, value, message):
    path = tmp_path / "bad.mien.json"
    doc = state_to_dict(_timeline(photo_copy, solver), path)
    doc["keyframes"][1]["ease"] = value
    path.write_text(json.dumps(doc))
    with pytest.raises(ValueError, match=re.escape(message)) as caught:
        read_session(path)
    assert "\n" not in str(caught.value)


# -- the frames: what playback, the export and `mien animate --session` show -----------------
def test_sampled_frames_follow_each_segments_easing(photo_copy, solver):
    s = commands.change_settings(_timeline(photo_copy, solver, (1.0, 1.0, 0.5)), export_fps=8.0)
    neutral, surprise, happy = (np.asarray(k.face) for k in s.keyframes)
    for interpolation in ("faces", "controls"):
        base = commands.change_settings(s, interpolation=interpolation)
        held = commands.set_keyframe_ease(commands.set_keyframe_ease(base, 0, "hold"), 1, "linear")
        faces = sample_faces(held, solver)                               # 20 frames: t = i / 8
        assert len(faces) == 20
        assert all(np.array_equal(f, neutral) for f in faces[:8]), "hold: the first face until the next key"
        assert np.allclose(faces[8], surprise, atol=1e-6), "then the next keyframe at once"
        linear = [_fraction(f, surprise, happy) for f in faces[8:16]]     # surprise -> happy, linear
        assert linear == pytest.approx(np.arange(8) / 8, abs=0.03 if interpolation == "controls" else 1e-9)
        eased = sample_faces(commands.set_keyframe_ease(base, 0, "ease-in-out"), solver)
        fraction = [_fraction(f, neutral, surprise) for f in eased[:8]]
        expected = np.asarray(easing("ease-in-out")(np.arange(8) / 8))
        assert fraction == pytest.approx(expected, abs=0.03 if interpolation == "controls" else 1e-9)
        assert fraction[1] < 0.125 / 2 and fraction[7] > 1 - 0.125 / 2, "slower than linear at both ends"


def _animate(session, out):
    done = subprocess.run([sys.executable, "-m", "app", "animate", "--session", str(session), "-o", f"{out}/"],
                          capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stderr
    import cv2

    return [cv2.imread(str(p)).astype(int) for p in sorted(out.glob("frame_*.png"))]


def test_mien_animate_session_honours_the_easing(photo_copy, solver, tmp_path):
    s = commands.change_settings(_timeline(photo_copy, solver, (1.0, 0.5)), export_fps=8.0, export_size=128)
    runs = {}
    for ease in ("hold", "linear", "ease-in-out"):
        path = tmp_path / f"{ease}.mien.json"
        save_session(path, commands.set_keyframe_ease(s, 0, ease))
        runs[ease] = _animate(path, tmp_path / ease)
    assert all(len(frames) == 12 for frames in runs.values())
    moved = {ease: [float(np.abs(f - frames[0]).mean()) for f in frames] for ease, frames in runs.items()}
    assert moved["hold"][1:8] == [0.0] * 7 and moved["hold"][8] > 0, "hold: frame 0's face until the next key"
    assert moved["linear"][1] > 0
    assert moved["ease-in-out"][1] < moved["linear"][1] / 2, "ease-in-out leaves the first face slowly"
    assert np.array_equal(runs["linear"][8], runs["ease-in-out"][8]), "and both arrive at the same keyframe"
