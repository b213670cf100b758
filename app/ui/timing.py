"""Figures the status bar shows: frames per second, per-move latency, time to first frame."""

from __future__ import annotations

import os
import time
from collections import deque

import numpy as np


def process_age() -> float:
    """Seconds since this process started (from /proc; since import of this module elsewhere)."""
    try:
        with open("/proc/self/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        start_ticks = int(fields[19])                  # field 22 of stat: start time in clock ticks after boot
        with open("/proc/uptime") as fh:
            uptime = float(fh.read().split()[0])
        return uptime - start_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return time.perf_counter() - _IMPORTED


_IMPORTED = time.perf_counter()


class FrameClock:
    """Frame times over the last ``window`` seconds."""

    def __init__(self, window: float = 1.0):
        self.window = window
        self._stamps: deque[float] = deque()

    def tick(self, now: float | None = None) -> None:
        now = time.perf_counter() if now is None else now
        self._stamps.append(now)
        while self._stamps and now - self._stamps[0] > self.window:
            self._stamps.popleft()

    @property
    def fps(self) -> float:
        if len(self._stamps) < 2:
            return 0.0
        span = self._stamps[-1] - self._stamps[0]
        return (len(self._stamps) - 1) / span if span > 0 else 0.0


def summary(values) -> tuple[float, float]:
    """(median, 95th percentile) of a sequence of milliseconds, (0, 0) when empty."""
    if not values:
        return 0.0, 0.0
    a = np.asarray(values, dtype=float)
    return float(np.median(a)), float(np.percentile(a, 95))
