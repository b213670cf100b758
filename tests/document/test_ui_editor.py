"""The editor behind the window (no display): gestures, undo, files, errors, autosave, export."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path
import sys

import numpy as np
import pytest

from app.document import commands, recovery
from app.document.preview import PREVIEW_SIZE
from app.document.editor import Editor
from tests.support.editing import FixedLandmarker, NoLandmarker, make_editor


def test_open_places_the_stored_landmarks_and_draws_the_sketch(editor):
    s = editor.state
    assert s.ready and s.landmark_source == "hopper.hand.face80.json"
    assert "no face found" in editor.status.text
    assert editor.preview.assets is not None and editor.preview.assets.strokes > 10
    rgba = editor.preview.render(s.face, "sketch")
    assert rgba.shape == (PREVIEW_SIZE * PREVIEW_SIZE * 4,) and 0 <= rgba.min() and rgba.max() <= 1
    assert not editor.dirty and not editor.history.can_undo


def test_landmarker_is_preferred_and_mean_face_is_the_fallback(solver, photo, tmp_path):
    from app.jobs.landmarks import sample_landmarks

    points = sample_landmarks()[0] + 3.0
    ed = make_editor(solver, landmarker=FixedLandmarker(points))
    ed.files.open(photo)
    assert ed.state.landmark_source == "landmarker" and np.allclose(ed.state.neutral, points)
    (tmp_path / "hopper.hand.face80.json").unlink()
    ed = make_editor(solver)
    ed.files.open(photo)
    assert ed.state.landmark_source == "mean face" and ed.status.level == "warning"
    assert "mean face" in ed.status.text and "no face found" in ed.status.text.lower()
    lo, hi = ed.state.neutral.min(0), ed.state.neutral.max(0)
    assert 0 < lo[0] and hi[0] < 400 and 0 < lo[1] and hi[1] < 440, "the mean face sits inside the photo"


def test_drag_gesture_propagates_and_undo_restores_the_neutral(editor):
    neutral = np.asarray(editor.state.neutral)
    start = neutral[60]
    assert editor.gestures.pointer_down(start + (1.0, 0.5), "left", radius=6)
    for k in range(1, 25):
        editor.gestures.pointer_move(start + (-0.6 * k, -0.4 * k))
    editor.gestures.pointer_up()
    s = editor.state
    assert [c.index for c in s.controls] == [60]
    moved = np.hypot(*(np.asarray(s.face) - neutral).T)
    assert moved[60] > 10 and np.all(moved[[61, 62, 70, 71, 73, 79]] > 0.5)
    assert len(editor.gestures.move_ms) == 24 and editor.dirty
    assert len(editor.history.past) == 1, "one drag is one undo step"
    editor.undo()
    assert editor.state.controls == () and np.allclose(editor.state.face, neutral)
    editor.redo()
    assert np.allclose(editor.state.face, s.face)
    assert not editor.gestures.pointer_down((5, 5), "left", radius=6), "empty canvas: nothing grabbed"


def test_right_click_and_delete_remove_controls(editor):
    n = np.asarray(editor.state.neutral)
    for i, d in ((60, (-8, 0)), (66, (8, 0))):
        shown = np.asarray(editor.state.face[i])
        editor.gestures.pointer_down(shown, "left", 6)
        editor.gestures.pointer_move(shown + d)
        editor.gestures.pointer_up()
    assert editor.gestures.pointer_down(editor.state.face[60], "right", 6)
    assert [c.index for c in editor.state.controls] == [66]
    editor.gestures.delete()
    assert editor.state.controls == ()
    editor.do(commands.add_keyframe)
    editor.gestures.delete()
    assert editor.state.keyframes == ()


def test_landmark_drag_is_one_step_and_moves_one_point(editor):
    n = np.asarray(editor.state.neutral)
    editor.set_mode("landmarks")
    editor.gestures.pointer_down(n[7], "left", 6)
    for k in range(5):
        editor.gestures.pointer_move(n[7] + (0, k + 1))
    editor.gestures.pointer_up()
    moved = np.hypot(*(np.asarray(editor.state.neutral) - n).T)
    assert np.count_nonzero(moved > 1e-9) == 1 and moved[7] == pytest.approx(5)
    editor.undo()
    assert np.allclose(editor.state.neutral, n)


def test_unreadable_photo_and_corrupt_session_are_reported_not_raised(editor, tmp_path):
    before = editor.state
    bad = tmp_path / "broken.png"
    bad.write_bytes(b"not a png")
    assert not editor.files.open(bad)
    title, message = editor.alerts.popleft()
    assert "photo" in title.lower() and "broken.png" in message and editor.status.level == "error"
    (tmp_path / "bad.mien.json").write_text('{"format": "mien-session", "format_version": 1, "photo": 3}')
    assert not editor.files.open(tmp_path / "bad.mien.json")
    title, message = editor.alerts.popleft()
    assert "session" in title.lower() and "'photo' must be an object" in message
    assert editor.state is before, "a failed open keeps the work on screen"


def test_save_and_open_round_trip(editor, solver, tmp_path):
    editor.apply_preset("surprise", 0.9)
    editor.do(commands.add_keyframe)
    assert not editor.files.save(), "no name yet: the view asks for one"
    assert editor.files.save(tmp_path / "mine")
    assert (tmp_path / "mine.mien.json").is_file() and not editor.dirty
    other = make_editor(solver)
    assert other.files.open(tmp_path / "mine.mien.json")
    assert other.state.mix == editor.state.mix and len(other.state.keyframes) == 1
    assert np.allclose(other.state.face, editor.state.face, atol=1e-3)
    assert other.photo is not None and other.preview.assets is not None
    assert str((tmp_path / "mine.mien.json").resolve()) in recovery.recent_files()


def test_autosave_and_recovery_after_a_crash(solver, photo, state_dir):
    ed = make_editor(solver, autosave=True)
    ed.files.open(photo)
    ed.apply_preset("anger", 1.0)
    assert ed.files.autosave(), "due at once with a zero delay"
    saved = ed.autosaver.path
    assert saved.is_file() and json.loads(saved.read_text())["mix"][0]["label"] == "anger"
    assert recovery.find_recoverable() == [], "a running editor's autosave is not offered"
    # the editor "crashes": its file stays under a pid that no longer runs
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True).stdout.strip()
    crashed = saved.with_name(f"{dead}.mien.json")
    saved.rename(crashed)
    found = recovery.find_recoverable()
    assert [f.path for f in found] == [crashed]
    fresh = make_editor(solver, autosave=True)
    assert fresh.files.recover(found[0])
    assert fresh.state.mix.name == "anger 1" and fresh.dirty and not crashed.exists()
    fresh.close()
    assert fresh.autosaver.path.is_file(), "closing with unsaved work keeps the autosave"


def test_declined_recovery_is_kept_aside(solver, photo, state_dir):
    ed = make_editor(solver, autosave=True)
    ed.files.open(photo)
    ed.apply_preset("fear", 1.0)
    ed.files.autosave()
    ed.autosaver.path.rename(ed.autosaver.path.with_name("999999999.mien.json"))
    item = recovery.find_recoverable()[0]
    kept = recovery.decline(item)
    assert kept.is_file() and kept.parent.name == "declined" and recovery.find_recoverable() == []


def test_clean_exit_removes_the_autosave(solver, photo, tmp_path):
    ed = make_editor(solver, autosave=True)
    ed.files.open(photo)
    ed.apply_preset("happy", 1.0)
    ed.files.autosave()
    assert ed.files.save(tmp_path / "done.mien.json")
    ed.close()
    assert not ed.autosaver.path.exists()


def test_export_gif_from_the_timeline(editor, tmp_path):
    from PIL import Image

    editor.set_setting(export_fps=8.0, export_size=128)
    editor.do(commands.add_keyframe, duration=0.5)
    editor.apply_preset("happy", 1.0)
    editor.do(commands.add_keyframe, duration=0.5)
    assert editor.export.start(str(tmp_path / "anim.gif"))
    editor.pump()
    assert editor.export.last is not None, editor.status
    gif = Image.open(tmp_path / "anim.gif")
    assert gif.n_frames == 8 and gif.size == (128, 128)
    first, last = np.asarray(gif.convert("L")), None
    gif.seek(7)
    last = np.asarray(gif.convert("L"))
    assert np.abs(first.astype(int) - last).max() > 50, "the face changes along the animation"


def test_failed_and_empty_exports_are_reported(editor, tmp_path, monkeypatch):
    assert not editor.export.start(str(tmp_path / "x.gif"))
    assert "empty" in editor.alerts.popleft()[1]
    editor.do(commands.add_keyframe)
    calls = []
    monkeypatch.setattr(editor.solver, "propagate", lambda *a, **k: calls.append(a))   # nothing solved
    assert not editor.export.start(str(tmp_path / "missing" / "x.gif"))
    title, message = editor.alerts.popleft()
    assert title == "Cannot export" and "does not exist" in message and "\n" not in message
    assert editor.export.job is None and editor.export.error and calls == [], "checked before any rendering"
    assert not (tmp_path / "missing").exists()
    (tmp_path / "taken.gif").mkdir()
    assert not editor.export.start(str(tmp_path / "taken.gif")) and "folder" in editor.alerts.popleft()[1]
    monkeypatch.undo()
    assert editor.export.start(str(tmp_path / "fine")) and editor.export.error is None
    assert editor.state.settings.export_path == str(tmp_path / "fine.gif"), "the export path is in the session"
    editor.pump()
    while editor.export.job is not None:
        editor.pump()
    editor.files.new()
    assert editor.state.settings.export_path == "", "a new session does not export over the last one's file"


def test_opening_over_unsaved_work_keeps_a_copy(editor, photo, state_dir):
    editor.apply_preset("sadness", 1.0)
    assert editor.dirty
    editor.files.open(photo)
    title, message = editor.alerts.popleft()
    kept = list((state_dir / "recovery" / "replaced").glob("*.mien.json"))
    assert title == "Unsaved work kept" and len(kept) == 1 and str(kept[0]) in message
    assert json.loads(kept[0].read_text())["mix"][0]["label"] == "sadness"
    editor.files.open(photo)                       # nothing unsaved now: nothing more kept
    assert len(list(kept[0].parent.iterdir())) == 1 and not editor.alerts


def test_a_session_whose_photo_is_missing_opens_and_relinks(editor, solver, photo, tmp_path):
    editor.apply_preset("happy", 0.6)
    editor.do(commands.add_keyframe)
    assert editor.files.save(tmp_path / "s.mien.json")
    moved = shutil.move(photo, tmp_path / "moved.png")
    other = make_editor(solver)
    assert other.files.open(tmp_path / "s.mien.json")
    title, message = other.alerts.popleft()
    assert "not found" in message and other.photo is None and other.state.ready
    assert other.preview.assets is None
    other.export.start(str(tmp_path / "x.gif"))
    other.pump()
    assert "photo is missing" in other.alerts.popleft()[1] and not (tmp_path / "x.gif").exists()
    assert other.files.open(moved)
    assert other.photo is not None and other.state.photo.path == str(Path(moved).resolve())
    assert other.state.mix.name == "happy 0.6" and len(other.state.keyframes) == 1, "the work stays"
    assert other.preview.assets is not None and "Relinked" in other.status.text


def test_a_slider_pull_or_a_duration_drag_is_one_undo_step(editor):
    editor.apply_preset("happy", 0.5)
    for v in (0.6, 0.7, 0.8, 0.9):
        editor.set_mix_weight("happy", v)
    assert len(editor.history.past) == 2, "the click, then the whole pull of the slider"
    editor.end_slider()
    editor.set_mix_weight("happy", 1.0)
    assert len(editor.history.past) == 3, "a new pull of the same slider is a new step"
    editor.undo()
    assert "set mix weight" in editor.status.text
    editor.do(commands.add_keyframe)
    for d in (1.1, 1.2, 1.3):
        editor.do(commands.set_keyframe_duration, 0, d, merge=("duration", 0))
    assert len(editor.history.past) == 4 and editor.state.keyframes[0].duration == 1.3
    editor.undo()
    assert editor.state.keyframes[0].duration == 1.0
    assert editor.status.text == "Undone: set keyframe duration"
    editor.undo()
    editor.undo()
    assert editor.state.mix.parts == (("happy", 0.5),)
    editor.undo()
    assert editor.state.mix is None and editor.status.text == "Undone: apply preset"
    editor.redo()
    assert editor.status.text == "Redone: apply preset"


def test_a_reused_process_id_never_costs_the_crashed_run_its_work(solver, photo, state_dir):
    # Containers start every process with the same id: an editor that crashed and the next one
    # share it.  The next one must still offer the crashed run's work and never delete it.
    crashed = recovery.Autosaver(delay=0.0)
    ed = Editor(solver=solver, autosaver=crashed, landmarker=NoLandmarker(), background=False)
    ed.files.open(photo)
    ed.apply_preset("surprise", 1.0)
    assert ed.files.autosave()
    crashed._lock.close()                       # what the OS does when the process dies
    crashed._lock = None
    nxt = recovery.Autosaver(delay=0.0)
    assert nxt.path != crashed.path and nxt.run.split("-")[0] == crashed.run.split("-")[0]
    found = recovery.find_recoverable(own=nxt.path)
    assert [f.path for f in found] == [crashed.path]
    nxt.discard()
    nxt.release()
    assert crashed.path.is_file(), "the next run's clean exit leaves the crashed run's autosave alone"
    running = recovery.Autosaver(delay=0.0)
    running.changed()
    assert running.maybe_save(lambda: "{}", {}, force=True)
    assert running.path not in [f.path for f in recovery.find_recoverable(own=nxt.path)], \
        "a live run's autosave is never offered to another"
