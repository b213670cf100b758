"""Mien writes only where a file may be: never over a device, a pipe, a socket or its own input.

Every case is made inside the test (tmp_path, ``os.mkfifo``, links).  Devices are used only as
*targets*, and checked to be refused and still the same device afterwards.  The harm needs root
(only root may replace a file in ``/dev``; CI runs as root), and a test that let a broken check
through as root would replace the machine's ``/dev/null``: so as root the target is a node of
that device made in tmp_path (``mknod``), and the refusal's own line is checked; as another
user it is ``/dev/null`` / ``/dev/full`` themselves, refused because ``/dev`` is not writable.
Root-only parts say so (``skip`` with the reason).
"""

from __future__ import annotations

import os
import shutil
import socket
import stat
from pathlib import Path

import pytest

from app.cli.main import main
from app.paths import sample_photo

HAND = sample_photo().with_name("hopper.hand.face80.json")
needs_fifo = pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes here")


def _run(argv, capfd) -> tuple[int, str]:
    code = main([str(a) for a in argv])
    out, err = capfd.readouterr()
    assert "Traceback" not in err
    return code, err


@pytest.fixture
def work(tmp_path):
    """A photo, its landmarks, a pairs archive's worth of bytes, a FIFO and a socket."""
    shutil.copy(sample_photo(), tmp_path / "p.png")
    shutil.copy(HAND, tmp_path / "l.json")
    (tmp_path / "P.npz").write_bytes(b"PK not really an archive: the check comes before it is read")
    return tmp_path


def _fingerprint(path: Path):
    info = os.lstat(path)
    return stat.S_IFMT(info.st_mode), info.st_ino, (path.read_bytes() if stat.S_ISREG(info.st_mode) else None)


# (argv with {d} the folder, the output that must stay as it is, a phrase of the refusal)
ONTO_THE_INPUT = [
    (["sketch", "{d}/p.png", "--landmarks", "{d}/l.json", "-o", "{d}/p.png"], "p.png", "it is the input"),
    (["landmark", "{d}/p.png", "--show", "{d}/p.png"], "p.png", "it is the input"),
    (["model", "build", "--pairs", "{d}/P.npz", "-o", "{d}/P.npz"], "P.npz", "it is the input"),
    (["evaluate", "--pairs", "{d}/P.npz", "--json", "{d}/P.npz"], "P.npz", "it is the input"),
    (["data", "show", "{d}/l.json", "-o", "{d}/l.json"], "l.json", "must end in .png"),
]


@pytest.mark.parametrize("argv, kept, phrase", ONTO_THE_INPUT, ids=[" ".join(c[0][:2]) for c in ONTO_THE_INPUT])
def test_an_output_onto_its_own_input_is_refused(work, capfd, argv, kept, phrase):
    before = _fingerprint(work / kept)
    code, err = _run([a.format(d=work) for a in argv], capfd)
    assert code == 2 and phrase in err and len(err.strip().splitlines()) == 1, err
    assert _fingerprint(work / kept) == before


@pytest.mark.parametrize("link", ["symlink", "hardlink"])
def test_the_input_under_another_name_is_recognised(work, capfd, link):
    other = work / "other.png"
    (os.symlink if link == "symlink" else os.link)(work / "p.png", other)
    before = (work / "p.png").read_bytes()
    code, err = _run(["sketch", work / "p.png", "--landmarks", work / "l.json", "-o", other], capfd)
    assert code == 2 and "it is the input" in err and str(work / "p.png") in err, err
    assert (work / "p.png").read_bytes() == before and os.path.lexists(other)


def test_an_animation_onto_the_frames_it_is_made_from_is_refused(work, capfd):
    frames = work / "frames"
    frames.mkdir()
    shutil.copy(sample_photo(), frames / "frame_0000.png")
    before = (frames / "frame_0000.png").read_bytes()
    code, err = _run(["animate", frames / "frame_0000.png", "--landmarks", work / "l.json", "--expression", "happy",
                      "--frames", "2", "--size", "32", "-o", f"{frames}/"], capfd)
    assert code == 2 and "is one of its frames" in err, err
    assert (frames / "frame_0000.png").read_bytes() == before


# (argv with {d} the folder and {t} the target that is not a file)
COMMANDS = [
    ["landmark", "{d}/p.png", "-o", "{t}.json"],
    ["landmark", "{d}/p.png", "--show", "{t}.png"],
    ["sketch", "{d}/p.png", "--landmarks", "{d}/l.json", "-o", "{t}.svg"],
    ["animate", "{d}/p.png", "--landmarks", "{d}/l.json", "--expression", "happy", "--frames", "2", "--size", "32",
     "-o", "{t}.gif"],
    ["model", "build", "--pairs", "{d}/P.npz", "-o", "{t}.npz"],
    ["evaluate", "--pairs", "{d}/P.npz", "--json", "{t}.json"],
    ["data", "simulate", "--people", "1", "-o", "{t}.npz"],
    ["data", "convert", "--from", "pts-pairs", "{d}", "-o", "{t}.npz"],
    ["data", "show", "{d}/l.json", "-o", "{t}.png"],
    ["asm", "train", "--simulated", "--count", "10", "-o", "{t}.npz"],
    ["bench", "--quick", "--json", "{t}.json"],
]


def _fifo(folder: Path, name: str) -> Path:
    os.mkfifo(folder / name)
    return folder / name


@needs_fifo
@pytest.mark.parametrize("argv", COMMANDS, ids=[" ".join(a[:2]) for a in COMMANDS])
def test_no_command_writes_over_a_named_pipe(work, capfd, argv):
    suffix = Path(argv[-1]).suffix
    fifo = _fifo(work, "pipe" + suffix)
    code, err = _run([a.format(d=work, t=work / "pipe") for a in argv], capfd)
    assert code == 2 and "named pipe" in err, err
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_no_command_writes_over_a_socket(work, capfd):
    if not hasattr(socket, "AF_UNIX"):
        pytest.skip("no Unix sockets here")
    path = work / "s.json"
    server = socket.socket(socket.AF_UNIX)
    try:
        server.bind(str(path))
        code, err = _run(["landmark", work / "p.png", "-o", path], capfd)
    finally:
        server.close()
    assert code == 2 and "a socket" in err and stat.S_ISSOCK(os.lstat(path).st_mode), err


@pytest.fixture(params=["null", "full"])
def device(request, tmp_path):
    """A character device as a target.  As root, a node of the same device made in tmp_path
    (``mknod``), so that a broken check could only ever replace that copy, never the machine's
    own ``/dev/null`` (as root it would: CI runs as root); as another user, ``/dev/null`` or
    ``/dev/full`` themselves, which only root could replace."""
    numbers = {"null": (1, 3), "full": (1, 7)}[request.param]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        node = tmp_path / request.param
        try:
            os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(*numbers))
        except (OSError, AttributeError) as exc:
            pytest.skip(f"cannot make a device node here ({exc})")
        return node
    path = Path("/dev") / request.param
    if not path.exists():
        pytest.skip(f"no {path} here")
    return path


@pytest.mark.parametrize("argv", [["bench", "--quick", "--json", "{t}"],
                                  ["evaluate", "--pairs", "{d}/P.npz", "--json", "{t}"],
                                  ["landmark", "{d}/p.png", "--show", "{t}.png"]])
def test_a_device_stays_a_device(work, capfd, device, argv):
    target = Path(argv[-1].format(t=device))
    if target != device:                                   # a name with a suffix: its own node
        if os.geteuid() != 0:
            pytest.skip("needs a device node named like a picture (root only)")
        os.mknod(target, stat.S_IFCHR | 0o666, os.lstat(device).st_rdev)
    before = os.lstat(target)
    code, err = _run([a.format(d=work, t=device) for a in argv], capfd)
    after = os.lstat(target)
    assert code == 2 and stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev, err
    if os.geteuid() == 0:                                  # as root nothing else stood in the way
        assert "it is a character device" in err, err
    assert not [p for p in os.listdir(target.parent) if ".mien-" in p], "no temporary file was left"


def test_two_outputs_of_one_command_may_not_be_one_file(work, capfd):
    (work / "P.npz").unlink()
    assert main(["data", "simulate", "--people", "1", "--intensities", "1", "-o", str(work / "P.npz")]) == 0
    capfd.readouterr()
    code, err = _run(["evaluate", "--pairs", work / "P.npz", "--json", work / "x.png", "--plot", work / "x.png"],
                     capfd)
    assert code == 2 and "the same file" in err, err
    assert not (work / "x.png").exists()


def test_a_directory_in_a_files_place_is_refused(work, capfd):
    (work / "out.json").mkdir()
    code, err = _run(["landmark", work / "p.png", "-o", work / "out.json"], capfd)
    assert code == 2 and "is a folder" in err and (work / "out.json").is_dir(), err


def test_atomic_path_refuses_at_the_moment_of_writing(device):
    """The writers' last line of defence, without any command's check: ``atomic_path`` refuses too."""
    from app.atomic import write_text

    with pytest.raises(OSError, match="character device|not writable"):
        write_text(device, "x")
    assert stat.S_ISCHR(os.lstat(device).st_mode)


def test_an_output_inside_a_file_says_so(tmp_path):
    from app.outputs import check_target

    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(OSError, match=r"notes.txt is a file, not a folder"):
        check_target(tmp_path / "notes.txt" / "x.gif")
    with pytest.raises(OSError, match=r"does not exist"):
        check_target(tmp_path / "missing" / "x.gif")
