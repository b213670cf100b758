"""Work off the interface thread: landmarking, drawing the sketch, exports.

A ``Job`` runs one function in a daemon thread and keeps its result or its
error; the editor polls ``done`` once per frame and applies the result on its
own thread (Dear PyGui is only ever called from there).  ``progress`` and
``cancel`` let long jobs report and stop.
"""

from __future__ import annotations

import threading
import time
import traceback
from typing import Callable


class Cancelled(Exception):
    """Raised inside a job's progress callback after ``Job.cancel()``."""


class Job:
    """``fn(job)`` in a background thread; ``job.report(done, total)`` updates ``progress``."""

    def __init__(self, name: str, fn: Callable[["Job"], object]):
        self.name = name
        self._fn = fn
        self.result = None
        self.error: BaseException | None = None
        self.error_trace = ""
        self.done_count = 0
        self.total = 0
        self.started = time.perf_counter()
        self.finished_at: float | None = None
        self._cancel = threading.Event()
        self._finished = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"mien-{name}", daemon=True)

    def start(self) -> "Job":
        self._thread.start()
        return self

    def _run(self) -> None:
        try:
            self.result = self._fn(self)
        except BaseException as exc:  # noqa: BLE001 -- every failure is reported to the interface
            self.error = exc
            self.error_trace = traceback.format_exc()
        finally:
            self.finished_at = time.perf_counter()
            self._finished.set()

    def report(self, done: int, total: int | None = None) -> None:
        if self._cancel.is_set():
            raise Cancelled(f"{self.name} cancelled")
        self.done_count = int(done)
        if total is not None:
            self.total = int(total)

    def cancel(self) -> None:
        self._cancel.set()

    @property
    def cancelled(self) -> bool:
        return self._cancel.is_set()

    @property
    def done(self) -> bool:
        return self._finished.is_set()

    @property
    def fraction(self) -> float:
        return min(1.0, self.done_count / self.total) if self.total else 0.0

    def wait(self, timeout: float | None = None) -> bool:
        return self._finished.wait(timeout)
