"""Nothing the user made is lost or silently broken; every bad input gets one clear line.

The fuzz corpus (``tests/support/fuzz_corpus.py``) runs in-process through the command line's own
entry point; the kill and signal tests run ``mien`` in a subprocess; the full-disk test
mounts a small tmpfs where this machine lets us (and is skipped, with the reason, elsewhere).
"""

from __future__ import annotations

import os
import shutil
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from app.cli.main import main
from app.paths import PROJECT_ROOT, sample_photo

HAND = sample_photo().with_name("hopper.hand.face80.json")


def _mien(*args, timeout=120, **kwargs):
    return subprocess.run([sys.executable, "-m", "app", *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, cwd=PROJECT_ROOT, **kwargs)


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob(".*") if ".mien-" in p.name)


def test_the_fuzz_corpus_gets_a_result_or_one_line(tmp_path, capfd, monkeypatch):
    from tests.support.fuzz_corpus import cases

    monkeypatch.setenv("MIEN_STATE_DIR", str(tmp_path / "state"))
    runs = cases(tmp_path / "corpus")
    assert len(runs) >= 200
    slow, bad = [], []
    for name, argv in runs:
        start = time.perf_counter()
        code = main(argv)
        took = time.perf_counter() - start
        out, err = capfd.readouterr()
        lines = [line for line in err.splitlines() if line.strip() and "[#" not in line and "[-" not in line]
        if code not in (0, 2) or "Traceback" in err or (code == 2 and len(lines) != 1):
            bad.append((name, code, err[-300:]))
        if code == 2 and not lines[-1].startswith("mien: error: "):
            bad.append((name, code, lines))
        if "\x1b" in err or any(not line.startswith("mien:") for line in lines):
            bad.append((name, "stray or unsafe stderr", err[-200:]))
        if took > 20:
            slow.append((name, round(took, 1)))
    assert bad == [] and slow == [], "\n".join(map(str, bad + slow))
    assert _leftovers(tmp_path) == []
    assert not (tmp_path / "state" / "logs").exists(), "no internal error was logged"


def test_an_exif_rotated_photo_gets_the_points_of_the_upright_one(tmp_path):
    from PIL import Image

    upright = Image.open(sample_photo()).convert("RGB")
    stored = upright.transpose(Image.Transpose.ROTATE_90)              # the sensor's pixels, turned
    exif = Image.Exif()
    exif[0x0112] = 6                                                   # "rotate 90 clockwise to view"
    phone = tmp_path / "phone.jpg"
    stored.save(phone, quality=95, exif=exif)
    plain = tmp_path / "plain.jpg"
    upright.save(plain, quality=95)
    for path in (phone, plain):
        assert _mien("landmark", path, "-o", path.with_suffix(".json")).returncode == 0
    from app.data.shapes_io import read_json_shape

    a, b = (read_json_shape(p.with_suffix(".json"))[0] for p in (phone, plain))
    assert np.abs(a - b).max() < 1.5


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes here")
def test_a_named_pipe_is_refused_not_waited_on(tmp_path):
    fifo = tmp_path / "photo.png"
    os.mkfifo(fifo)
    for argv in (["landmark", fifo], ["sketch", fifo, "-o", tmp_path / "s.svg"],
                 ["animate", "--session", fifo, "-o", tmp_path / "s.gif"]):
        r = _mien(*argv, timeout=60)
        assert r.returncode == 2 and "not a regular file" in r.stderr, (argv, r.stderr)


def test_outputs_get_the_mode_of_a_normal_write(tmp_path):
    old = os.umask(0o022)
    try:
        r = _mien("animate", sample_photo(), "--landmarks", HAND, "--expression", "happy", "--frames", "2",
                  "--size", "32", "-o", tmp_path / "a.gif")
        assert r.returncode == 0, r.stderr
        assert _mien("landmark", sample_photo(), "-o", tmp_path / "p.json").returncode == 0
    finally:
        os.umask(old)
    for name in ("a.gif", "p.json"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o644


def test_a_read_only_target_is_refused(tmp_path):
    target = tmp_path / "kept.gif"
    target.write_bytes(b"GIF89a mine")
    target.chmod(0o444)
    args = ["animate", sample_photo(), "--landmarks", HAND, "--expression", "happy", "--frames", "2", "--size", "32"]
    r = _mien(*args, "-o", target)
    assert r.returncode == 2 and "read-only" in r.stderr and target.read_bytes() == b"GIF89a mine"


def test_a_folder_named_like_a_video_gets_no_frames(tmp_path):
    (tmp_path / "out.mp4").mkdir()
    r = _mien("animate", sample_photo(), "--landmarks", HAND, "--expression", "happy", "--frames", "2",
              "--size", "32", "-o", tmp_path / "out.mp4")
    assert r.returncode == 2 and "is a folder" in r.stderr and not any((tmp_path / "out.mp4").iterdir())


def _export_args(output, frames=400, size=512):
    return ["animate", sample_photo(), "--landmarks", HAND, "--expression", "surprise", "--frames", frames,
            "--size", size, "-o", output]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_a_killed_export_never_costs_the_earlier_file(tmp_path, sig):
    target = tmp_path / "x.gif"
    first = _mien(*_export_args(target, frames=3, size=64))
    assert first.returncode == 0, first.stderr
    before = target.read_bytes()
    process = subprocess.Popen([sys.executable, "-m", "app", *map(str, _export_args(target))], cwd=PROJECT_ROOT,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 60
    while time.time() < deadline and not any(".mien-" in p.name for p in tmp_path.iterdir()):
        time.sleep(0.05)                                       # wait until it writes its temporary file
    process.send_signal(sig)
    process.wait(timeout=60)
    assert target.read_bytes() == before, "the earlier output is intact"
    if sig == signal.SIGTERM:
        assert process.returncode == 143 and _leftovers(tmp_path) == []
    else:
        from app import atomic

        leftovers = [p for p in tmp_path.iterdir() if ".mien-" in p.name]
        for p in leftovers:                                    # a kill -9 leaves it; the next write sweeps it
            old = time.time() - atomic.STALE_AFTER - 10
            os.utime(p, (old, old))
        assert _mien(*_export_args(target, frames=3, size=64)).returncode == 0
        assert _leftovers(tmp_path) == []


@pytest.fixture
def small_disk(tmp_path):
    mount = tmp_path / "disk"
    mount.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=320k", "tmpfs", str(mount)], capture_output=True,
                          text=True) if shutil.which("mount") else None
    if done is None or done.returncode != 0:
        pytest.skip("cannot mount a small tmpfs here (needs root in a machine that allows it): "
                    f"{done.stderr.strip() if done else 'no mount command'}")
    yield mount
    subprocess.run(["umount", str(mount)], capture_output=True)


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_a_full_disk_keeps_the_earlier_file_and_says_so(small_disk, suffix):
    target = small_disk / f"out{suffix}"
    assert _mien(*_export_args(target, frames=3, size=64)).returncode == 0
    before = target.read_bytes()
    free = shutil.disk_usage(small_disk).free
    (small_disk / "filler").write_bytes(b"\0" * max(0, free - 24 * 1024))
    r = _mien(*_export_args(target, frames=48, size=512))
    assert r.returncode == 2 and "No space left" in r.stderr and str(target) in r.stderr, r.stderr
    assert target.read_bytes() == before and _leftovers(small_disk) == []


def test_a_sessions_photo_outside_its_folder_needs_permission(tmp_path):
    from app.document import commands
    from app.document.session import read_photo_info, save_session
    from app.document.solver import ModelSolver
    from app.jobs.landmarks import sample_landmarks

    _, info = read_photo_info(sample_photo())
    solver = ModelSolver()
    state = commands.place_landmarks(commands.open_photo(info), sample_landmarks()[0], "hand", solver)
    state = commands.add_keyframe(state, duration=0.2)
    session = tmp_path / "shared.mien.json"
    save_session(session, state)
    r = _mien("animate", "--session", session, "--size", "32", "-o", tmp_path / "x.gif")
    assert r.returncode == 2 and "outside the session's folder" in r.stderr and not (tmp_path / "x.gif").exists()
    r = _mien("animate", "--session", session, "--allow-outside-photo", "--size", "32", "-o", tmp_path / "x.gif")
    assert r.returncode == 0 and "warning" not in r.stderr, r.stderr
    # The photo beside the session, changed since: the export goes on and says so.
    photo = tmp_path / "hopper.png"
    shutil.copy(sample_photo(), photo)
    _, info = read_photo_info(photo)
    save_session(session, state.evolve(photo=info))
    import cv2

    cv2.imwrite(str(photo), cv2.imread(str(photo))[:, ::-1])
    r = _mien("animate", "--session", session, "--size", "32", "-o", tmp_path / "y.gif")
    assert r.returncode == 0 and "warning:" in r.stderr and "changed since the session was saved" in r.stderr


def test_a_bug_is_one_line_and_a_log_not_a_traceback(tmp_path, monkeypatch, capsys):
    import app.cli.sketch_cmd as sketch_cmd

    monkeypatch.setenv("MIEN_STATE_DIR", str(tmp_path))
    monkeypatch.setattr(sketch_cmd, "sketch", lambda args: {}["missing"])
    code = main(["sketch", str(sample_photo()), "-o", str(tmp_path / "x.svg")])
    err = capsys.readouterr().err
    assert code == 70 and "internal error (KeyError" in err and "Traceback" not in err, "1 is a batch's partial failure"
    logs = list((tmp_path / "logs").iterdir())
    assert len(logs) == 1 and "Traceback" in logs[0].read_text()


def _tiff_of_nine_samples() -> bytes:
    """A TIFF header of 9 samples per pixel, which Pillow logs (logger.error) before refusing it."""
    import struct

    entries = [(256, 4, 10), (257, 4, 10), (258, 3, 8), (259, 3, 1), (262, 3, 2), (273, 4, 122), (277, 3, 9),
               (278, 4, 10), (279, 4, 16)]
    ifd = struct.pack("<H", len(entries)) + b"".join(
        struct.pack("<HHII", tag, kind, 1, value) if kind == 4 else struct.pack("<HHIHH", tag, kind, 1, value, 0)
        for tag, kind, value in entries) + b"\0\0\0\0"
    return b"II*\0" + struct.pack("<I", 8) + ifd + bytes(16)


def test_system_errors_and_library_logs_are_one_line_of_mien(tmp_path, capsys, monkeypatch):
    """No "[Errno 36] File name too long: '…'" and no line a library logs beside Mien's own
    (issue 29's prober: an output name of 300 characters, ``mien demo -o`` a file, a TIFF Pillow
    logs about)."""
    monkeypatch.setenv("MIEN_STATE_DIR", str(tmp_path / "state"))
    tiff = tmp_path / "nine.tif"
    tiff.write_bytes(_tiff_of_nine_samples())
    long_name = tmp_path / ("x" * 300 + ".svg")
    for argv, words in ((["sketch", str(sample_photo()), "--landmarks", str(HAND), "-o", str(long_name)],
                         "File name too long"),
                        (["demo", "-o", str(HAND)], "File exists"),
                        (["landmark", str(tiff)], "not a readable image")):
        assert main(argv) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("mien: error: ") and words in lines[0], lines
        assert "Errno" not in lines[0] and "'" not in lines[0], lines[0]
        assert len(lines[0]) < 300, "the file's name clipped, the reason kept"


@pytest.mark.parametrize("change, words", [
    (lambda doc: doc["points"][5].__setitem__(0, "12.5"), "numbers (no text"),
    (lambda doc: doc["points"][5].__setitem__(1, True), "numbers (no text"),
    (lambda doc: doc.__setitem__("version", -1), "version -1 is none Mien wrote"),
    (lambda doc: doc.__setitem__("points", doc["points"] * 3), "expected 80 points, found 240"),
    (lambda doc: doc.__setitem__("layout", "ibug68"), "expected 68 points, found 80"),
])
def test_a_shape_file_mien_did_not_write_is_one_line_naming_it(change, words, tmp_path, capsys):
    """Text and true/false read as numbers, a version below 1, a count of points that is not its
    own layout's were accepted or refused in words about a pairs archive (issue 29's prober)."""
    import json

    from app.data.shapes_io import format_json_shape, read_shape

    doc = json.loads(format_json_shape(read_shape(HAND)[0], "face80"))
    change(doc)
    shape = tmp_path / "odd.face80.json"
    shape.write_text(json.dumps(doc))
    assert main(["data", "show", str(shape), "-o", str(tmp_path / "x.png")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and str(shape) in lines[0] and words in lines[0], lines
    assert not (tmp_path / "x.png").exists()
