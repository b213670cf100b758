"""A folder of photos: worker processes, a bad file reported and skipped, a second run skips."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest

from app.jobs.batch import BatchResult, Task, run_batch
from app.paths import PROJECT_ROOT, sample_photo


def _mien(*args):
    return subprocess.run([sys.executable, "-m", "app", *map(str, args)], capture_output=True, text=True,
                          timeout=300, cwd=PROJECT_ROOT)


@pytest.fixture
def folder(tmp_path):
    photos = tmp_path / "photos"
    photos.mkdir()
    for name in ("a", "b", "c"):
        shutil.copy(sample_photo(), photos / f"{name}.png")
    (photos / "broken.jpg").write_bytes(b"\xff\xd8\xff\xe0 not a whole jpeg")
    (photos / "notes.txt").write_text("not a photo: left alone")
    return photos


def test_landmark_a_folder_twice(folder, tmp_path):
    out = tmp_path / "out"
    r = _mien("landmark", folder, "-o", f"{out}/", "--jobs", "2")
    assert r.returncode == 1, r.stderr                       # one file failed
    assert sorted(p.name for p in out.iterdir()) == ["a.face80.json", "b.face80.json", "c.face80.json"]
    assert "broken.jpg" in r.stderr and "not a readable image" in r.stderr and "Traceback" not in r.stderr
    assert r.stdout.strip().splitlines()[-1].startswith("3 written, 0 skipped (already there), 1 failed")
    again = _mien("landmark", folder, "-o", f"{out}/", "--jobs", "2")
    assert again.stdout.strip().splitlines()[-1].startswith("0 written, 3 skipped (already there), 1 failed")
    redo = _mien("landmark", folder, "-o", f"{out}/", "--overwrite")
    assert redo.stdout.strip().splitlines()[-1].startswith("3 written, 0 skipped")


def test_animate_a_folder(folder, tmp_path):
    out = tmp_path / "gifs"
    r = _mien("animate", folder, "--expression", "surprise", "--frames", "3", "--size", "64", "-o", f"{out}/",
              "--jobs", "2")
    assert r.returncode == 1 and "broken.jpg" in r.stderr, r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["a_surprise.gif", "b_surprise.gif", "c_surprise.gif"]
    from PIL import Image

    assert Image.open(out / "a_surprise.gif").n_frames == 3


def _square(photo, target, factor=1):
    if photo.stem == "bad":
        raise ValueError(f"{photo}: no good")
    if photo.stem == "bug":
        raise KeyError("a bug")
    target.write_text(str(factor * len(photo.stem)))
    return "ok"


def test_run_batch_reports_every_failure_and_goes_on(tmp_path):
    tasks = [Task(_square, tmp_path / f"{n}.png", tmp_path / f"{n}.out", {"factor": 2})
             for n in ("one", "bad", "bug", "three")]
    result = run_batch(tasks, jobs=2)
    assert isinstance(result, BatchResult)
    assert sorted(p.stem for p, _ in result.done) == ["one", "three"]
    reasons = dict((p.stem, why) for p, why in result.failed)
    assert reasons["bad"].endswith("no good") and reasons["bug"].startswith("internal error (KeyError")
    assert (tmp_path / "one.out").read_text() == "6"
    again = run_batch(tasks, jobs=1)
    assert len(again.skipped) == 2 and len(again.failed) == 2
    with pytest.raises(ValueError, match="--jobs"):
        run_batch(tasks, jobs=0)
