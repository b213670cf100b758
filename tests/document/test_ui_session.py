"""Session files: round trip, relative photo paths, and every kind of broken file rejected in one line."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from app.document import commands, session
from app.document.session import SUFFIX, format_session, read_session, restore, save_session, state_to_dict


@pytest.fixture(scope="module")
def solver():
    from app.document.solver import ModelSolver

    return ModelSolver()


@pytest.fixture
def photo_copy(tmp_path):
    from app.paths import sample_photo

    target = tmp_path / "face.png"
    shutil.copy(sample_photo(), target)
    return target


@pytest.fixture
def made(photo_copy, solver):
    """A state with a corrected landmark, a preset, a user control and two keyframes."""
    from app.jobs.landmarks import sample_landmarks
    from app.document.session import read_photo_info

    neutral = sample_landmarks()[0]
    _, info = read_photo_info(photo_copy)
    s = commands.place_landmarks(commands.open_photo(info), neutral, "hand", solver)
    s = commands.move_landmark(commands.set_mode(s, "landmarks"), 7, neutral[7] + (0, 3))
    s = commands.finish_landmarks(commands.set_mode(s, "expression"), solver)
    s = commands.add_keyframe(s, duration=0.4)
    s = commands.apply_preset(s, "happy", 0.7, solver)
    s = commands.drag_control(s, 19, neutral[19] + (0, -5), solver)
    s = commands.add_keyframe(s, duration=1.5)
    s = commands.change_settings(s, export_fps=15.0, sketch_style="both", show_ghost=True)
    return s


def _same_controls(a, b):
    assert [c.index for c in a] == [c.index for c in b]
    for x, y in zip(a, b):
        assert x.position == pytest.approx(y.position, abs=1e-3)
        assert np.allclose(x.track, y.track, atol=1e-3)


def test_round_trip_keeps_everything(made, solver, tmp_path):
    path = tmp_path / f"work{SUFFIX}"
    save_session(path, made)
    loaded = read_session(path)
    assert loaded.warnings == () and loaded.photo_found
    back = restore(loaded, solver)
    assert np.allclose(back.neutral, made.neutral) and np.allclose(back.auto_landmarks, made.auto_landmarks)
    assert back.mix == made.mix
    _same_controls(back.controls, made.controls)
    assert back.settings == made.settings and back.method == made.method
    assert [k.name for k in back.keyframes] == [k.name for k in made.keyframes]
    assert [k.duration for k in back.keyframes] == [0.4, 1.5]
    for a, b in zip(back.keyframes, made.keyframes):
        assert np.allclose(a.face, b.face, atol=1e-3) and a.mix == b.mix
        _same_controls(a.controls, b.controls)
    assert np.allclose(back.face, made.face, atol=1e-3)
    doc = json.loads(path.read_text())
    assert doc["format"] == "mien-session" and doc["format_version"] == session.FORMAT_VERSION == 3
    assert doc["photo"]["path"] == "face.png", "the photo beside the session is stored relative"
    assert len(doc["photo"]["sha256"]) == 64


def test_a_mix_round_trips_and_a_version_1_preset_is_read_as_a_mix_of_one(made, solver, tmp_path):
    mixed = commands.set_mix_weight(made, "surprise", 0.4, solver)
    path = tmp_path / "mix.mien.json"
    save_session(path, mixed)
    assert restore(read_session(path), solver).mix.parts == (("happy", 0.7), ("surprise", 0.4))
    doc = state_to_dict(made, path)
    doc["format_version"] = 1
    doc["preset"] = {"label": "happy", "intensity": 0.7}
    doc.pop("mix")
    for key in doc["keyframes"]:
        key["preset"] = {"label": "anger", "intensity": 0.5}
        key.pop("mix")
    path.write_text(json.dumps(doc))
    old = restore(read_session(path), solver)
    assert old.mix.parts == (("happy", 0.7),) and all(k.mix.parts == (("anger", 0.5),) for k in old.keyframes)
    assert np.allclose(old.face, made.face, atol=1e-3), "the same face as before"


def test_a_mix_part_the_model_does_not_know_is_left_out_with_a_warning(made, solver, tmp_path):
    path = tmp_path / "other-model.mien.json"
    doc = state_to_dict(made, path)
    doc["mix"].append({"label": "au99", "weight": 0.5})
    path.write_text(json.dumps(doc))
    heard = []
    state = restore(read_session(path), solver, heard.append)
    assert state.mix.parts == (("happy", 0.7),) and heard == ["the expression model has no au99: left out of the mix"]


def test_session_and_photo_move_together(made, tmp_path, photo_copy):
    save_session(tmp_path / "a.mien.json", made)
    moved = tmp_path / "elsewhere"
    moved.mkdir()
    shutil.move(tmp_path / "a.mien.json", moved / "a.mien.json")
    shutil.move(photo_copy, moved / "face.png")
    loaded = read_session(moved / "a.mien.json")
    assert loaded.photo_found and loaded.state.photo.path == str((moved / "face.png").resolve())


def test_missing_or_changed_photo_loads_with_a_warning(made, tmp_path, photo_copy):
    path = tmp_path / "a.mien.json"
    save_session(path, made)
    photo_copy.write_bytes(photo_copy.read_bytes() + b"\0")
    loaded = read_session(path)
    assert loaded.photo_found and "SHA-256" in loaded.warnings[0]
    photo_copy.unlink()
    loaded = read_session(path)
    assert not loaded.photo_found and "not found" in loaded.warnings[0]
    assert np.allclose(loaded.state.neutral, made.neutral), "the user's landmarks survive a lost photo"


def _broken(made, tmp_path, change):
    doc = state_to_dict(made, tmp_path / "x.mien.json")
    change(doc)
    path = tmp_path / "x.mien.json"
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.parametrize("change, message", [
    (lambda d: d.update(format="something"), "not a Mien session"),
    (lambda d: d.update(format_version=99), "newer"),
    (lambda d: d.pop("landmarks"), "'landmarks' is missing"),
    (lambda d: d["landmarks"].update(neutral=[[1, 2]] * 79), "80"),
    (lambda d: d["controls"].append({"index": 200, "position": [1, 2]}), "does not exist"),
    (lambda d: d["controls"].append(dict(d["controls"][0])), "dragged twice"),
    (lambda d: d.update(method="magic"), "unknown method"),
    (lambda d: d["keyframes"][0].update(duration=-1), "duration"),
    (lambda d: d["keyframes"][0].update(face="none"), "face"),
    (lambda d: d["mix"][0].update(weight=7), "weight"),
    (lambda d: d["mix"].append(dict(d["mix"][0])), "twice"),
    (lambda d: d["mix"][0].update(label="12 smile!"), "unknown expression"),
    (lambda d: d.update(mix={"label": "happy"}), "must be a list"),
    (lambda d: d["settings"].update(export_fps="fast"), "number"),
    (lambda d: d["photo"].pop("sha256"), "sha256"),
])
def test_corrupt_sessions_are_rejected_in_one_line(made, tmp_path, change, message):
    path = _broken(made, tmp_path, change)
    with pytest.raises(ValueError, match=message) as info:
        read_session(path)
    assert "\n" not in str(info.value) and str(path) in str(info.value)


def test_not_json_truncated_nan_and_binary(made, tmp_path):
    text = format_session(made, tmp_path / "s.mien.json")
    cases = {"trunc.mien.json": text[: len(text) // 2], "nan.mien.json": text.replace("0.4,", "NaN,", 1)}
    for name, body in cases.items():
        (tmp_path / name).write_text(body)
        with pytest.raises(ValueError):
            read_session(tmp_path / name)
    (tmp_path / "bin.mien.json").write_bytes(b"\x89PNG\x00\xff")
    with pytest.raises(ValueError, match="not a Mien session"):
        read_session(tmp_path / "bin.mien.json")
    with pytest.raises(ValueError, match="no such"):
        read_session(tmp_path / "absent.mien.json")


def test_save_is_atomic_and_refuses_an_empty_state(made, tmp_path):
    from app.document.state import EditorState

    path = tmp_path / "keep.mien.json"
    save_session(path, made)
    before = path.read_bytes()
    with pytest.raises(ValueError, match="nothing to save"):
        save_session(path, EditorState())
    with pytest.raises(OSError):
        save_session(tmp_path / "no" / "dir.mien.json", made)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []
