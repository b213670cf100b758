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

