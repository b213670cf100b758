"""A text progress bar on stderr for long exports.

On a terminal the bar redraws in place; into a file or pipe it writes one line
when the job is done, so logs stay readable.
"""

from __future__ import annotations

import sys
import time


class ProgressBar:
    """Call with the number of items done; ``close()`` ends the line.

    Parameters
    ----------
    total : int
    label : str
    stream : file, default ``sys.stderr``
    width : int, characters of the bar
    """

    def __init__(self, total: int, label: str = "", stream=None, width: int = 30):
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.done = 0
        self._start = time.perf_counter()
        self._live = bool(getattr(self.stream, "isatty", lambda: False)())
        self._closed = False

    def _line(self) -> str:
        filled = int(round(self.width * self.done / self.total))
        bar = "#" * filled + "-" * (self.width - filled)
        elapsed = time.perf_counter() - self._start
        return f"{self.label} [{bar}] {self.done}/{self.total} ({elapsed:.1f} s)"

    def __call__(self, done: int) -> None:
        self.done = min(int(done), self.total)
        if self._live:
            self.stream.write("\r" + self._line())
            self.stream.flush()

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self.stream.write(("\r" if self._live else "") + self._line() + "\n")
        self.stream.flush()
