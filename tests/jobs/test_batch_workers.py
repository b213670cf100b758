"""A batch's outputs each have a name of their own, its workers die with it, a kill's leftovers go.

The kill tests run a real ``mien landmark|animate DIR --jobs 2`` in its own process group (so
that a failure of the test cannot leave processes behind either), SIGKILL it while its workers
are busy, and check that no process it started survives.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from app.cli.main import main
from app.paths import PROJECT_ROOT, sample_photo

linux_proc = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads the process table in /proc")


def _small_photos(folder: Path, names) -> Path:
    import cv2

    folder.mkdir(parents=True, exist_ok=True)
    image = cv2.resize(cv2.imread(str(sample_photo())), None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA)
    for name in names:
        assert cv2.imwrite(str(folder / name), image)
    return folder


def _summary(capfd) -> tuple[str, str]:
    out, err = capfd.readouterr()
    return out.strip().splitlines()[-1], err


# -- names -------------------------------------------------------------------------------------
def test_photos_sharing_a_stem_get_an_output_each(tmp_path, capfd):
    photos = _small_photos(tmp_path / "in", ["a.jpg", "a.png", "b.png"])
    out = tmp_path / "out"
    assert main(["landmark", str(photos), "-o", f"{out}/"]) == 0
    summary, _ = _summary(capfd)
    names = sorted(p.name for p in out.iterdir())
    assert names == ["a.jpg.face80.json", "a.png.face80.json", "b.face80.json"]
    assert summary.startswith("3 written, 0 skipped") and len(names) == 3
    assert main(["landmark", str(photos), "-o", f"{out}/"]) == 0
    assert _summary(capfd)[0].startswith("0 written, 3 skipped")


def test_output_names_are_decided_for_the_whole_folder():
    from app.jobs.output_names import output_bases

    names = [Path(n) for n in ("a.jpg", "a.png", "a.jpg.png", "B.png", "b.JPG", "c.png")]
    bases = output_bases(names)
    assert bases == {Path("a.jpg"): "a.jpg", Path("a.png"): "a.png", Path("a.jpg.png"): "a.jpg.png",
                     Path("B.png"): "B.png", Path("b.JPG"): "b.JPG", Path("c.png"): "c"}
    assert output_bases(list(reversed(names))) == bases                  # order does not matter
    with pytest.raises(ValueError, match="differ only in case"):
        output_bases([Path("A.png"), Path("a.png")])


def test_an_animation_batch_names_its_outputs_the_same_way(tmp_path):
    from app.jobs.animate import batch_target
    from app.jobs.batch import photo_tasks

    photos = _small_photos(tmp_path / "in", ["a.jpg", "a.png"])
    tasks = photo_tasks(photos, tmp_path / "out", None, lambda base: batch_target(base, "happy", "gif"))
    assert sorted(t.target.name for t in tasks) == ["a.jpg_happy.gif", "a.png_happy.gif"]


@pytest.mark.parametrize("label", ["../evil", "..", "a/b", "x\ny", "", "a b", "a.b", "x" * 65])
def test_a_label_that_is_not_a_plain_name_never_becomes_a_file_name(tmp_path, label):
    from app.jobs.animate import batch_target
    from app.jobs.batch import photo_tasks

    photos = _small_photos(tmp_path / "in", ["a.png"])
    with pytest.raises(ValueError, match="cannot be part of a file name"):
        photo_tasks(photos, tmp_path / "out", None, lambda base: batch_target(base, label, "gif"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in"]        # nothing written, not even OUT/


def test_the_summary_counts_what_is_on_disk(tmp_path):
    from app.jobs.batch import Task, run_batch

    result = run_batch([Task(_claims_but_writes_nothing, tmp_path / "a.png", tmp_path / "a.out")])
    assert result.done == [] and "was not written" in result.failed[0][1]


def _claims_but_writes_nothing(photo, target):
    return "written"


def test_batch_error_lines_escape_the_names(tmp_path, capfd):
    photos = _small_photos(tmp_path / "in", ["good.png"])
    (photos / "bad\nname\x1b[31m.png").write_bytes(b"not a photo")
    assert main(["landmark", str(photos), "-o", str(tmp_path / "out")]) == 1
    _, err = _summary(capfd)
    lines = [line for line in err.splitlines() if "error" in line]
    assert len(lines) == 1 and "bad\\x0aname\\x1b[31m.png" in lines[0] and "\x1b" not in err, err


# -- temporary files a kill left ----------------------------------------------------------------
def _dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_a_dead_writers_temporary_files_are_swept_even_beside_a_finished_output(tmp_path, capfd):
    from app.atomic import machine_tag

    photos = _small_photos(tmp_path / "in", ["a.png"])
    out = tmp_path / "out"
    assert main(["landmark", str(photos), "-o", f"{out}/"]) == 0
    capfd.readouterr()
    dead, alive = _dead_pid(), os.getpid()
    left = {
        f".a.face80.{'mien-'}{machine_tag()}-{dead}-0123abcd.json": False,      # its writer is gone: swept
        f".a.face80.mien-{machine_tag()}-{alive}-0123abcd.json": True,         # a living writer's: kept
        ".a.face80.mien-abcdef-1-0123abcd.json": True,                         # another machine's, new: kept
        f".a_happy.mien-{machine_tag()}-{dead}-89abcdef": False,               # a frame folder's: swept
    }
    for name in left:
        (out / name).mkdir() if "happy" in name else (out / name).write_text("partial")
    old = out / ".b.face80.mien-abcdef-1-00000000.json"                       # another machine's, old
    old.write_text("partial")
    os.utime(old, (time.time() - 7200, time.time() - 7200))
    assert main(["landmark", str(photos), "-o", f"{out}/"]) == 0              # a.face80.json exists: skipped
    assert _summary(capfd)[0].startswith("0 written, 1 skipped")
    assert {name: (out / name).exists() for name in left} == left and not old.exists()


# -- workers die with their batch ---------------------------------------------------------------
def _process_table() -> dict[int, tuple[int, str]]:
    """{pid: (parent pid, state)} of every process."""
    table = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                text = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            fields = text[text.rindex(")") + 2:].split()
            table[int(entry)] = (int(fields[1]), fields[0])
    return table


def _descendants(root: int) -> set[int]:
    table = _process_table()
    found, frontier = set(), {root}
    while frontier:
        frontier = {pid for pid, (parent, _) in table.items() if parent in frontier} - found
        found |= frontier
    return found


def _alive(pids) -> set[int]:
    table = _process_table()
    return {pid for pid in pids if pid in table and table[pid][1] != "Z"}


def _command(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def _kill_mid_batch(argv, ready, timeout=120) -> tuple[set[int], set[int], float]:
    """Start ``mien argv`` in a session of its own, wait until ``ready(descendant pids)``, SIGKILL it;
    returns (the processes it had started, those still alive 15 s later, seconds until all were gone)."""
    import tempfile

    errors = tempfile.TemporaryFile()
    process = subprocess.Popen([sys.executable, "-m", "app", *map(str, argv)], cwd=PROJECT_ROOT,
                               stdout=subprocess.DEVNULL, stderr=errors, start_new_session=True)
    started = set()
    try:
        deadline, going = time.time() + timeout, False
        while time.time() < deadline and process.poll() is None:
            started |= _descendants(process.pid)
            if ready(started):          # asked once: a short-lived child (a version probe) may be gone again
                going = True
                break
            time.sleep(0.05)
        if process.poll() is not None or not going:
            errors.seek(0)
            raise AssertionError(f"the batch never got going: {started}, exit {process.poll()}, "
                                 f"{errors.read().decode(errors='replace')[-800:]}")
        os.kill(process.pid, signal.SIGKILL)
        killed = time.perf_counter()
        process.wait(timeout=30)
        while time.perf_counter() < killed + 15 and _alive(started):
            time.sleep(0.01)
        return started, _alive(started), time.perf_counter() - killed
    finally:
        for pid in _alive(started | {process.pid}):     # only what this test started, by its pid
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


@linux_proc
def test_a_killed_landmark_batch_leaves_no_worker(tmp_path):
    photos = _small_photos(tmp_path / "in", [f"p{k:02d}.png" for k in range(40)])
    started, left, _ = _kill_mid_batch(["landmark", photos, "-o", f"{tmp_path / 'out'}/", "--jobs", "2"],
                                    ready=lambda pids: len(_alive(pids)) >= 2 and any((tmp_path / "out").glob("*.json")))
    assert len(started) >= 2 and left == set(), [(pid, _command(pid)) for pid in left]


@linux_proc
def test_a_killed_mp4_batch_leaves_no_worker_and_no_ffmpeg(tmp_path):
    photos = _small_photos(tmp_path / "in", ["a.png", "b.png", "c.png", "d.png"])
    out = tmp_path / "out"
    argv = ["animate", photos, "--expression", "happy", "--frames", "400", "--size", "256", "--format", "mp4",
            "-o", f"{out}/", "--jobs", "2"]
    started, left, _ = _kill_mid_batch(argv, ready=lambda pids: any("ffmpeg" in _command(p) for p in _alive(pids)))
    assert left == set(), [(pid, _command(pid)) for pid in left]
    again = subprocess.run([sys.executable, "-m", "app", *map(str, argv[:-2]), "--jobs", "1", "--frames", "2"],
                           cwd=PROJECT_ROOT, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert not [p.name for p in out.iterdir() if ".mien-" in p.name], "the next run swept what the kill left"
    assert sorted(p.name for p in out.iterdir()) == [f"{n}_happy.mp4" for n in "abcd"]


@linux_proc
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="ffmpeg's parent-death signal is Linux's prctl")
def test_a_killed_mp4_export_takes_its_ffmpeg_along_at_once(tmp_path):
    """Without the parent-death signal ffmpeg, its input closed, goes on encoding what it holds and
    writes the file's index: measured 0.3 s at 512 and 0.7 s at 1024 pixels; with it, 5 ms."""
    hand = sample_photo().with_name("hopper.hand.face80.json")
    argv = ["animate", sample_photo(), "--landmarks", hand, "--expression", "surprise", "--frames", "400",
            "--size", "1024", "-o", tmp_path / "x.mp4"]
    seen = []

    def encoding_for_a_second(pids) -> bool:
        if not seen and any("ffmpeg" in _command(p) for p in _alive(pids)):
            seen.append(time.perf_counter())
        return bool(seen) and time.perf_counter() - seen[0] > 1.0

    started, left, seconds = _kill_mid_batch(argv, ready=encoding_for_a_second)
    assert left == set(), [(pid, _command(pid)) for pid in left]
    assert seconds < 0.25, f"ffmpeg lived on {seconds:.2f} s after its export was killed"
