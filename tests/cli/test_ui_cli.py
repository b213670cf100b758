"""``mien edit`` and ``mien animate --session`` from the command line (no display needed)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pytest


def run_mien(*args, env=None):
    return subprocess.run([sys.executable, "-m", "app", *args], capture_output=True, text=True, env=env,
                          timeout=120)


@pytest.fixture
def session(tmp_path):
    """A saved session of the sample: neutral (0.5 s) then surprise (0.5 s), 8 fps."""
    from app.paths import sample_photo
    from app.jobs.landmarks import sample_landmarks
    from app.document import commands
    from app.document.session import read_photo_info
    from app.document.session import save_session
    from app.document.solver import ModelSolver

    shutil.copy(sample_photo(), tmp_path / "face.png")
    solver = ModelSolver()
    _, info = read_photo_info(tmp_path / "face.png")
    s = commands.place_landmarks(commands.open_photo(info), sample_landmarks()[0], "hand", solver)
    s = commands.add_keyframe(s, duration=0.5)
    s = commands.add_keyframe(commands.apply_preset(s, "surprise", 1.0, solver), duration=0.5)
    s = commands.change_settings(s, export_fps=8.0, export_size=96)
    save_session(tmp_path / "s.mien.json", s)
    return tmp_path / "s.mien.json"


def test_animate_a_session(session, tmp_path):
    from PIL import Image

    out = run_mien("animate", "--session", str(session), "-o", str(tmp_path / "s.gif"))
    assert out.returncode == 0, out.stderr
    gif = Image.open(tmp_path / "s.gif")
    assert gif.n_frames == 8 and gif.size == (96, 96), "the session's own fps and size"
    out = run_mien("animate", "--session", str(session), "--fps", "4", "--size", "64", "-o", str(tmp_path / "f/"))
    assert out.returncode == 0, out.stderr
    assert sorted(p.name for p in (tmp_path / "f").iterdir()) == [f"frame_{i:04d}.png" for i in range(4)]


def test_animate_session_errors_are_one_line(session, tmp_path):
    bad = tmp_path / "bad.mien.json"
    bad.write_text("{")
    for args in (("--session", str(bad), "-o", str(tmp_path / "x.gif")),
                 ("--session", str(session), "-o", str(tmp_path / "no" / "x.gif")),
                 ("--session", str(session), "-o", str(tmp_path / "x.avi")),
                 ("-o", str(tmp_path / "x.gif"))):
        out = run_mien("animate", *args)
        assert out.returncode == 2 and out.stderr.count("\n") == 1 and "Traceback" not in out.stderr, out.stderr
    (tmp_path / "face.png").unlink()
    out = run_mien("animate", "--session", str(session), "-o", str(tmp_path / "x.gif"))
    assert out.returncode == 2 and "not found" in out.stderr
    assert not any(p.suffix == ".gif" for p in tmp_path.iterdir())


def test_edit_needs_a_display(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    out = run_mien("edit", env=env)
    assert out.returncode == 2 and "needs a display" in out.stderr and out.stderr.count("\n") == 1
    out = run_mien("edit", str(tmp_path / "missing.png"), env=env)
    assert out.returncode == 2 and "no such photo or session" in out.stderr
    out = run_mien("edit", "--size", "20x20", env=env)
    assert out.returncode == 2 and "--size" in out.stderr
