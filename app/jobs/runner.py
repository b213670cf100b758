"""Work off the interface thread: landmarking, drawing the sketch, warming the solver, exports.

``Jobs`` runs each function through a ``concurrent.futures.Executor`` and keeps its ``Future``;
the editor calls ``pump()`` once per frame, which hands each finished job's result (or error)
to the completion callbacks the job was started with -- on the editor's own thread, since Dear
PyGui is only ever called from there.  ``Job.report`` and ``Job.cancel`` let long jobs show
progress and stop.  ``background=False`` runs every job inline (``InlineExecutor``), for tests.
"""

from __future__ import annotations

import threading
import time
from concurrent.futures import Executor, Future
from typing import Callable


class Cancelled(Exception):
    """Raised inside a job's ``report`` after ``Job.cancel()``."""


class InlineExecutor(Executor):
    """Runs each submitted function at once, on the caller's thread (tests, scripts)."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future: Future = Future()
        future.set_running_or_notify_cancel()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 -- every failure is reported through the future
            future.set_exception(exc)
        return future


class DaemonThreadExecutor(Executor):
    """Runs each submitted function in a daemon thread of its own.

    Not ``ThreadPoolExecutor``: its workers are joined when the interpreter exits, so a
    landmarking or a warm-up still running when the window closes would keep the process alive;
    the editor's jobs are given up on quit (the work is autosaved before), and the few that run
    at once (landmarks, sketch, warm-up, export) each need a thread anyway.
    """

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future: Future = Future()

        def run():
            if not future.set_running_or_notify_cancel():
                return
            try:
                future.set_result(fn(*args, **kwargs))
            except BaseException as exc:  # noqa: BLE001
                future.set_exception(exc)

        threading.Thread(target=run, name=f"mien-{getattr(fn, '__qualname__', 'job')}", daemon=True).start()
        return future


class Job:
    """One job: its ``future``, its progress (``report(done, total)``) and what to do when it ends.

    ``on_done(result)`` or ``on_error(exception)`` is called by ``Jobs.pump`` on the editor's thread.
    """

    def __init__(self, name: str, on_done: Callable[[object], None], on_error: Callable[[BaseException], None]):
        self.name = name
        self.on_done, self.on_error = on_done, on_error
        self.future: Future | None = None
        self.done_count = 0
        self.total = 0
        self.started = time.perf_counter()
        self.finished_at: float | None = None
        self._cancel = threading.Event()

    def report(self, done: int, total: int | None = None) -> None:
        if self._cancel.is_set():
            raise Cancelled(f"{self.name} cancelled")
        self.done_count = int(done)
        if total is not None:
            self.total = int(total)

    def cancel(self) -> None:
        """Stop at the next ``report`` (or before it starts)."""
        self._cancel.set()
        if self.future is not None:
            self.future.cancel()

    @property
    def done(self) -> bool:
        return self.future is not None and self.future.done()

    @property
    def fraction(self) -> float:
        return min(1.0, self.done_count / self.total) if self.total else 0.0

    @property
    def seconds(self) -> float:
        """How long it ran (until now while running)."""
        return (self.finished_at or time.perf_counter()) - self.started

    def finish(self) -> None:
        """Hand the result or the error to the callbacks (the job must be done)."""
        if self.future.cancelled():
            self.on_error(Cancelled(f"{self.name} cancelled"))
        elif self.future.exception() is not None:
            self.on_error(self.future.exception())
        else:
            self.on_done(self.future.result())


class Jobs:
    """The editor's running jobs by name; one job per name (a new one replaces the old one,
    whose result is then never applied)."""

    def __init__(self, background: bool = True):
        self.background = background
        self.executor: Executor = DaemonThreadExecutor() if background else InlineExecutor()
        self._running: dict[str, Job] = {}

    def start(self, name: str, fn: Callable[[Job], object], on_done: Callable[[object], None],
              on_error: Callable[[BaseException], None]) -> Job:
        """``fn(job)`` off the interface thread; its result goes to ``on_done`` at a later ``pump``."""
        job = Job(name, on_done, on_error)

        def call():
            try:
                return fn(job)
            finally:
                job.finished_at = time.perf_counter()

        self._running[name] = job
        job.future = self.executor.submit(call)
        return job

    def pump(self) -> None:
        """Apply every finished job's result through its callbacks."""
        for name, job in list(self._running.items()):
            if job.done and self._running.get(name) is job:
                del self._running[name]
                job.finish()

    def get(self, name: str) -> Job | None:
        return self._running.get(name)

    def discard(self, *names: str) -> None:
        """Forget these jobs: they are cancelled and their results never applied."""
        for name in names:
            job = self._running.pop(name, None)
            if job is not None:
                job.cancel()

    def cancel_all(self) -> None:
        for job in self._running.values():
            job.cancel()

    def __contains__(self, name: str) -> bool:
        return name in self._running

    def __len__(self) -> int:
        return len(self._running)
