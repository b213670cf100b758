"""Shared fixtures: the optional ../shared/data folder, a private X server for the GUI tests.

The suite runs with the process settings of Mien's own programs (``app.runtime``), made
before NumPy loads; subprocesses (the CLI, the editor scenarios) inherit them.
"""

from __future__ import annotations

from app.runtime import configure_process

configure_process()

import pytest  # noqa: E402

from app.paths import shared_data_dir


def _shared(sub: str):
    path = shared_data_dir() / sub
    if not path.exists():
        pytest.skip(f"{path} is absent (internal evaluation data; not in a fresh clone)")
    return path


@pytest.fixture
def ar22_dir():
    return _shared("ar22")


@pytest.fixture
def helen_dir():
    return _shared("ibug68-helen-train")


@pytest.fixture
def muct_dir():
    return _shared("muct76")


@pytest.fixture(scope="module")
def display():
    """A private Xvfb for a module of end-to-end GUI tests (skipped, with the reason, without
    Xvfb or xdotool)."""
    from app.testing.xvfb import Xvfb, missing_tools

    missing = missing_tools(("Xvfb", "xdotool"))
    if missing:
        pytest.skip(f"{' and '.join(missing)} not installed (Debian: apt-get install xvfb xauth xdotool; "
                    "`make test` does it as root)")
    server = Xvfb()
    with server:
        yield server



# -- the editor without a window (tests/document) ------------------------------------------------
@pytest.fixture(scope="module")
def solver():
    """The shipped expression model's solver, shared by a module's tests."""
    from app.document.solver import ModelSolver

    return ModelSolver()


@pytest.fixture(autouse=True)
def state_dir(tmp_path, monkeypatch):
    """Every test's own state folder (recovery, logs, recent files): never the user's."""
    monkeypatch.setenv("MIEN_STATE_DIR", str(tmp_path / "state"))
    return tmp_path / "state"


@pytest.fixture
def photo(tmp_path):
    """The sample photo and its hand-marked landmarks, copied (the test writes beside them)."""
    import shutil

    from app.paths import sample_photo

    src = sample_photo()
    shutil.copy(src, tmp_path / "hopper.png")
    shutil.copy(src.with_name("hopper.hand.face80.json"), tmp_path / "hopper.hand.face80.json")
    return tmp_path / "hopper.png"


@pytest.fixture
def editor(solver, photo):
    """An editor (no window, no threads) with the copied sample photo open."""
    from tests.support.editing import make_editor

    ed = make_editor(solver)
    assert ed.files.open(photo)
    return ed
