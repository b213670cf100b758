"""Shared fixtures: the optional ../shared/data folder, a temporary output folder."""

from __future__ import annotations

import pytest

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
