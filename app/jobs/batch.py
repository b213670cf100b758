"""A per-photo job over a folder: worker processes, outputs that exist skipped, bad files reported.

``run_batch(tasks, jobs=2)`` runs each ``Task`` -- a module-level function of a photo and
its output, so it can cross into a worker process -- and goes on past a photo that fails
(one line each), so one corrupt file never costs the other 99.  A second run skips every
output already written (``overwrite=True`` redoes them): outputs are written atomically,
so an output that exists is complete, and the summary counts as written only what is on
disk.  Every photo of a folder gets an output name of its own (``output_bases``).

The workers end with the batch, however it ends: Ctrl-C and SIGTERM stop them, and each
watches its parent (``app.runtime.die_with_parent``), so a SIGKILL of the batch stops them
too, each removing its photo's temporary files; a run into the same folder sweeps the
temporary files a killed writer left (``app.atomic.sweep_folder``).

The per-photo functions are plain ``f(photo, target, **options) -> str``, wrapped in a
``PhotoJob`` that also says what the photos share (``load``: the models, loaded once per worker
-- in this process before the workers fork, so that they inherit them, else as each worker
starts) and which options name files the job reads (``files``: sent along to a cluster that
shares no folder).  The workers start once per batch and are sent the photos a few at a time.
The same job runs on a Dask cluster when a folder outgrows one machine (``app.jobs.cluster``,
passed in as ``runner``).  No scheduler of our own beyond the standard library's process pool
and Dask's.
"""

from __future__ import annotations

import contextlib
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from app.atomic import sweep_folder
from app.wording import shown_name

MAX_JOBS = 64
# Photos sent to a worker at once: fewer round trips to the pool, while the work left is still
# shared out evenly (a chunk is at most 1/CHUNKS_PER_WORKER of a worker's share of what is left).
MAX_CHUNK = 4
CHUNKS_PER_WORKER = 6


@dataclass(frozen=True)
class PhotoJob:
    """What a batch does to each photo: ``run(photo, target, **options)`` writes ``target`` and
    returns a line for the log; ``load(**options)`` loads what every photo needs (the models:
    cached by their loaders, so a worker's photos find them loaded); ``files``: the options that
    name files ``run`` reads besides the photo."""

    run: Callable
    load: Callable | None = None
    files: tuple[str, ...] = ()

    def __call__(self, photo, target, **options):
        return self.run(photo, target, **options)

    @staticmethod
    def of(work: Callable) -> "PhotoJob":
        return work if isinstance(work, PhotoJob) else PhotoJob(work)

    def warm_up(self, options: dict) -> None:
        """``load`` the job's models, if it can: a model that fails to load fails each photo's
        job with its own one-line reason, never the worker."""
        if self.load is not None:
            with contextlib.suppress(Exception):
                self.load(**options)


@dataclass(frozen=True)
class Task:
    """One photo's job: ``work(photo, target, **options)`` returns a line for the log."""

    work: Callable
    photo: Path
    target: Path
    options: dict = field(default_factory=dict)


@dataclass
class BatchResult:
    done: list = field(default_factory=list)        # (photo, what was written)
    skipped: list = field(default_factory=list)     # photos whose output exists
    failed: list = field(default_factory=list)      # (photo, one-line reason)
    seconds: float = 0.0

    def summary(self) -> str:
        return (f"{len(self.done)} written, {len(self.skipped)} skipped (already there), "
                f"{len(self.failed)} failed, in {self.seconds:.1f} s")


def one_line(message, photo: Path) -> str:
    """The first line of ``message``, fit for a one-line report: the photo's path and name in it
    escaped first (a newline in a file name must not cut the line), then everything else."""
    text = str(message)
    for raw in (str(photo), photo.name):
        text = text.replace(raw, shown_name(raw))
    lines = text.strip().splitlines()
    return shown_name(lines[0]) if lines else ""


class WorkerStopped(BaseException):
    """SIGTERM in a worker: its photo's job stops and cleans up (temporary files removed)."""


_working = False            # in a worker: a photo's job is running (it has files to clean up)
_in_worker = False


def _stop_worker(signum, frame):
    if not _working:
        os._exit(128 + signum)          # between photos: nothing to clean up, and no one to tell
    raise WorkerStopped()


def run_task(task: Task, shown_as: Path | None = None, rename: Callable[[str], str] = str) -> tuple[bool, str]:
    """In a worker: the task's line, or the one-line reason it failed (never raises).

    ``rename`` turns the paths a cluster's worker used back into the user's (``shown_as``: the
    photo as the user named it)."""
    global _working
    _working = True
    photo = task.photo if shown_as is None else shown_as
    try:
        return True, one_line(rename(str(task.work(task.photo, task.target, **task.options))), photo)
    except (ValueError, OSError) as exc:
        return False, one_line(rename(str(exc)), photo) or type(exc).__name__
    except Exception as exc:  # noqa: BLE001 -- a bug on one photo must not end the batch
        return False, f"internal error ({type(exc).__name__}: {one_line(rename(str(exc)), photo)})"
    except WorkerStopped:
        if _in_worker:                  # the job has cleaned up on the way here: end quietly
            os._exit(143)
        raise
    finally:
        _working = False


def _run_chunk(tasks: list[Task]) -> list[tuple[bool, str]]:
    return [run_task(task) for task in tasks]


def _chunks(tasks: list[Task], workers: int) -> list[list[Task]]:
    """Chunks that shrink as the photos left do (guided scheduling): the last ones single photos,
    so that no worker finishes a long chunk alone at the end."""
    chunks, start = [], 0
    while start < len(tasks):
        size = max(1, min(MAX_CHUNK, (len(tasks) - start) // (workers * CHUNKS_PER_WORKER)))
        chunks.append(tasks[start:start + size])
        start += size
    return chunks


def _start_worker(job: PhotoJob | None = None, options: dict | None = None) -> None:
    """A worker process: Mien's process settings, OpenCV on one thread -- the workers are the
    parallelism (OpenCV's own pool on the same cores only adds contention) -- SIGTERM turned
    into an exception, so that a stopped job removes its temporary files, and sent when the
    parent ends; then the job's models (``job``: when the worker did not inherit them)."""
    import signal

    import cv2

    from app.runtime import configure_process, die_with_parent

    global _in_worker
    _in_worker = True
    configure_process()
    cv2.setNumThreads(1)
    signal.signal(signal.SIGTERM, _stop_worker)
    die_with_parent(signal.SIGTERM)
    if job is not None:
        job.warm_up(options or {})


def _os_threads() -> int:
    try:
        return len(os.listdir("/proc/self/task"))
    except OSError:
        return 0                                   # unknown: assume threads


def _worker_context(job: PhotoJob, options: dict):
    """How workers start, and whether they must load the job's models themselves: forked from
    this process while it has one thread -- after it loaded the models, so that they start warm,
    with NumPy, the job's module and its models -- else from a fork server preloading the
    modules -- forking a process whose OpenCV has started its threads deadlocks the children."""
    import multiprocessing

    methods = multiprocessing.get_all_start_methods()
    if "fork" in methods and _os_threads() == 1:
        import cv2

        cv2.setNumThreads(1)            # as in the workers: loading a model must start no thread here
        job.warm_up(options)
        if _os_threads() == 1:
            return multiprocessing.get_context("fork"), False
    if "forkserver" not in methods:
        return multiprocessing.get_context("spawn"), True
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(["numpy", "cv2", job.run.__module__])
    return context, True


def run_batch(tasks: list[Task], jobs: int = 1, overwrite: bool = False,
              progress: Callable[[int, int], None] | None = None, log: Callable[[str], None] | None = None,
              runner=None) -> BatchResult:
    """Run ``tasks`` in ``jobs`` worker processes (1: in this process), or on ``runner`` (a
    cluster: ``runner.run(tasks)`` yields ``(task, ok, line)`` as photos finish, their outputs
    written); see the module docstring."""
    if not 1 <= int(jobs) <= MAX_JOBS:
        raise ValueError(f"--jobs must be between 1 and {MAX_JOBS}, got {jobs}")
    started = time.perf_counter()
    result = BatchResult()
    for folder in sorted({task.target.parent for task in tasks}):
        sweep_folder(folder)                   # what a killed run left, even beside finished outputs
    todo = []
    for task in tasks:
        if not overwrite and task.target.exists():
            result.skipped.append(task.photo)
        else:
            todo.append(task)
    total = len(todo)

    def record(task: Task, ok: bool, line: str) -> None:
        if ok and not task.target.exists():     # the summary counts what is on disk
            ok, line = False, f"{shown_name(task.target)} was not written (the job ended without it)"
        (result.done if ok else result.failed).append((task.photo, line))
        if log is not None:
            name = shown_name(task.photo.name)
            log(f"{name}: {line}" if ok else f"error: {line}" if name in line else f"{name}: error: {line}")
        if progress is not None:
            progress(len(result.done) + len(result.failed), total)

    if runner is not None:
        for task, ok, line in runner.run(todo):
            record(task, ok, line)
    elif jobs == 1 or total <= 1:
        for task in todo:
            record(task, *run_task(task))
    else:
        _in_processes(todo, min(int(jobs), total), record)
    result.seconds = time.perf_counter() - started
    return result


def _in_processes(todo: list[Task], workers: int, record: Callable) -> None:
    """``todo`` in ``workers`` processes, started once (warm: ``_worker_context``), sent a chunk
    of photos at a time; ``record(task, ok, line)`` as each chunk comes back."""
    from concurrent.futures import ProcessPoolExecutor, as_completed

    job = PhotoJob.of(todo[0].work)
    options = todo[0].options
    context, load_in_workers = _worker_context(job, options)
    initargs = (job, options) if load_in_workers else ()
    with ProcessPoolExecutor(max_workers=workers, initializer=_start_worker, initargs=initargs,
                             mp_context=context) as pool:
        futures = {pool.submit(_run_chunk, chunk): chunk for chunk in _chunks(todo, workers)}
        try:
            for future in as_completed(futures):
                for task, outcome in zip(futures[future], future.result()):
                    record(task, *outcome)
        except BaseException:                   # Ctrl-C, SIGTERM: stop the workers cleanly
            for future in futures:
                future.cancel()
            for process in list(getattr(pool, "_processes", {}).values()):
                with contextlib.suppress(OSError):
                    process.terminate()
            raise


def photo_tasks(folder, out_dir, work: Callable, target_name: Callable[[str], str], **options) -> list[Task]:
    """One task per photo of ``folder`` (by suffix, name order), writing into ``out_dir``
    ``target_name(base)``, ``base`` the photo's own name for outputs (``app.jobs.output_names``)."""
    from app.data.readers import photo_paths
    from app.jobs.output_names import output_bases

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ValueError(f"{out}: the output of a folder of photos must be a folder")
    photos = photo_paths(folder)
    bases = output_bases(photos)
    tasks = [Task(work, photo, out / target_name(bases[photo]), options) for photo in photos]
    _no_clash(tasks, photos if _same_folder(out, Path(folder)) else [])
    out.mkdir(parents=True, exist_ok=True)
    return tasks


def _no_clash(tasks: list[Task], photos_beside: list[Path]) -> None:
    """One line if two tasks would write one file, or a task a photo of the folder (output into
    the photos' own folder); names compared ignoring case, as a case-insensitive disk would."""
    photo_names = {photo.name.casefold(): photo for photo in photos_beside}
    targets: dict[str, Task] = {}
    for task in tasks:
        key = task.target.name.casefold()
        if key in photo_names:
            raise ValueError(f"{shown_name(task.target)} would replace the photo {shown_name(photo_names[key].name)}:"
                             " choose another output folder")
        if key in targets:
            raise ValueError(f"{shown_name(targets[key].photo.name)} and {shown_name(task.photo.name)} would both "
                             f"write {shown_name(task.target.name)}")
        targets[key] = task


def _same_folder(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and a.samefile(b))
    except OSError:
        return False
