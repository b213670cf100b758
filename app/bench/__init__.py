"""Benchmarks behind ``mien bench``: one module per capability, each with ``run(quick) -> dict``.

A section is named by its module (``app.bench.<name>``) and listed in ``SECTIONS``;
``mien bench`` runs the sections asked for and prints/writes their figures.  The
figures are measured when the command runs, never stored constants.
"""

from __future__ import annotations

import importlib
import platform
import os
from app.errors import check_choice

SECTIONS: list[str] = ["propagation", "sketch", "landmarker", "editor"]


def machine() -> dict:
    """What the figures were measured on."""
    info = {"python": platform.python_version(), "machine": platform.machine(),
            "cpus": os.cpu_count(), "load_average_1min": round(os.getloadavg()[0], 2)}
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    info["cpu"] = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return info


def run_section(name: str, quick: bool = False) -> dict:
    check_choice(name, SECTIONS, "benchmark section")
    return importlib.import_module(f"app.bench.{name}").run(quick=quick)
