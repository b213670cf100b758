"""The editor a person can trust (issue 28), without a window: the unsaved mark set by edits and
only by edits, the landmarks' source, exports that ask before replacing and propose new names."""

from __future__ import annotations

import os

import numpy as np
import pytest

from app.document import commands


def test_the_view_is_not_an_edit(editor):
    assert not editor.dirty
    editor.set_mode("landmarks")
    editor.set_mode("expression")
    editor.set_setting(show_ghost=True, canvas_view="sketch", mirror=True)
    assert not editor.dirty, "switching modes and views changes no work"
    editor.export.set_path("/tmp/somewhere.gif")
    assert not editor.dirty, "typing where to export is no edit"
    editor.set_setting(export_fps=24.0)
    assert editor.dirty, "an export setting is part of the work"


def test_edits_set_the_mark_and_undo_clears_it(editor):
    editor.apply_preset("happy", 1.0)
    assert editor.dirty
    editor.undo()
    assert not editor.dirty, "back to the saved work"
    editor.do(commands.add_keyframe)
    editor.timeline_edit.select_keyframe(0)
    assert editor.dirty


def test_the_landmark_source_says_corrected(editor):
    source = editor.state.landmark_source
    editor.set_mode("landmarks")
    p = np.asarray(editor.state.neutral)[30]
    assert editor.gestures.pointer_down(p, radius=4.0)
    editor.gestures.pointer_move(p + (3.0, 2.0))
    editor.gestures.pointer_up()
    assert editor.state.landmark_source == f"{source} (corrected)" and editor.dirty
    editor.reset_landmarks()
    assert editor.state.landmark_source == source
    editor.undo()
    assert editor.state.landmark_source.endswith("(corrected)"), "undo brings the correction back"


def _exported(editor, output, **kw):
    assert editor.export.start(output, **kw), editor.status
    while editor.export.job is not None:
        editor.pump()
    assert editor.export.last is not None, editor.status


def test_exports_ask_before_replacing_and_propose_a_new_name(editor, tmp_path):
    editor.set_setting(export_fps=4.0, export_size=64)
    editor.do(commands.add_keyframe, duration=0.5)
    gif = tmp_path / "anim.gif"
    assert editor.export.question(str(gif)) is None
    editor.files.save(tmp_path / "work.mien.json")
    _exported(editor, str(gif))
    assert not editor.dirty and editor.state.settings.export_path == str(gif), "an export is no edit"
    assert editor.export.destination() == str(tmp_path / "anim-2.gif"), "the next export gets a new name"
    question = editor.export.question(str(gif))
    assert question.startswith("anim.gif already exists") and "Replace it?" in question
    before = gif.read_bytes()
    assert not editor.export.start(str(gif)), "not replaced without asking"
    assert "replaced only once you confirm" in editor.alerts.popleft()[1] and gif.read_bytes() == before
    _exported(editor, str(gif), replace=True)


def test_a_frame_export_beside_other_frames_keeps_them(editor, tmp_path):
    editor.set_setting(export_fps=4.0, export_size=64, export_format="png")
    editor.do(commands.add_keyframe, duration=0.5)
    folder = tmp_path / "frames"
    _exported(editor, f"{folder}/")
    pngs = sorted(os.listdir(folder))
    editor.set_setting(export_format="svg")
    question = editor.export.question(f"{folder}/")
    assert f"holds {len(pngs)} PNG frames" in question and "go beside them" in question
    assert not editor.export.start(f"{folder}/")
    editor.alerts.clear()
    _exported(editor, f"{folder}/", replace=True)
    names = sorted(os.listdir(folder))
    assert [n for n in names if n.endswith(".png")] == pngs and any(n.endswith(".svg") for n in names)


def test_a_typed_export_path_is_kept_until_used(editor, tmp_path):
    editor.export.set_path(str(tmp_path / "mine"))
    assert editor.export.destination() == str(tmp_path / "mine.gif")
    editor.set_setting(export_format="mp4")
    assert editor.export.destination() == str(tmp_path / "mine.mp4"), "the format's extension follows"
    editor.export.set_path("")
    assert editor.export.destination().endswith("_expression.mp4")


@pytest.mark.parametrize("existing, proposed", [("a.gif", "a-2.gif"), ("a-2.gif", "a-3.gif"), ("f/", "f-2/")])
def test_next_free_name(tmp_path, existing, proposed):
    from app.document.places import next_free_name

    target = tmp_path / existing.rstrip("/")
    target.mkdir() if existing.endswith("/") else target.write_text("")
    assert next_free_name(f"{tmp_path}/{existing}") == f"{tmp_path}/{proposed}"
    assert next_free_name(str(tmp_path / "free.gif")) == str(tmp_path / "free.gif")


def test_landmarks_placed_by_hand_are_saved_for_every_command(solver, tmp_path):
    """No face found: the mean face, corrected by hand, saved beside the photo, read by the
    next editor and by every command (the side file comes before the landmarker)."""
    import shutil

    from app.paths import sample_photo
    from tests.support.editing import NoLandmarker, make_editor

    photo = tmp_path / "nobody.png"
    shutil.copy(sample_photo(), photo)
    ed = make_editor(solver, landmarker=NoLandmarker())
    assert ed.files.open(photo) and ed.state.landmark_source == "mean face"
    assert "File > Save landmarks" in ed.status.text, "the message says what to do"
    ed.set_mode("landmarks")
    p = np.asarray(ed.state.neutral)[60]
    assert ed.gestures.pointer_down(p, radius=4.0)
    ed.gestures.pointer_move(p + (5.0, 0.0))
    ed.gestures.pointer_up()
    assert ed.files.save_landmarks() and "every command reads them" in ed.status.text
    again = make_editor(solver, landmarker=NoLandmarker())
    assert again.files.open(photo) and again.state.landmark_source == "nobody.face80.json"
    assert np.allclose(again.state.neutral, ed.state.neutral, atol=1e-3)


def test_the_expression_lines_setting_is_kept_in_the_session(editor, tmp_path, solver):
    from tests.support.editing import make_editor

    assert editor.state.settings.expression_lines
    editor.set_setting(expression_lines=False)
    assert editor.dirty, "it changes what is exported"
    assert editor.files.save(tmp_path / "lines.mien.json")
    again = make_editor(solver)
    assert again.files.open(tmp_path / "lines.mien.json") and not again.state.settings.expression_lines
