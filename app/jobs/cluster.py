"""A batch on a Dask cluster: the same per-photo job, run where the workers are.

``mien landmark DIR -o OUT/ --cluster tcp://HOST:PORT`` (and ``mien animate DIR …``) send each
photo's ``PhotoJob`` -- the function the local workers run -- to an existing Dask scheduler;
``mien asm train --simulated --cluster …`` its renders (``ordered_map``).  The optional extra
``mien[cluster]`` brings Dask's ``distributed``; every worker needs the same Mien installed.

* **Photos.**  By default the workers read each photo (and the side files beside it) from the
  path the client has, made absolute: the folder must be at the same path on every machine (a
  network share).  ``send_bytes`` reads them on the client and sends their bytes instead, with
  the files the job's options name (``PhotoJob.files``: a ``--model``), sent once per batch.
* **Outputs** are written by the client, atomically, as a local batch writes them: a worker runs
  the job into a scratch folder of its own and returns the bytes it wrote; the client writes a
  file with ``app.atomic``, a frame folder with ``app.sketch.frame_folder`` (so ``--overwrite``
  means the same).  Error lines name the user's paths, not the worker's scratch.
* **A lost worker** costs only its photos: the scheduler runs them again on another worker
  (Dask's ``allowed-failures``; a photo that kills every worker it meets is reported in a line);
  an exception of the task itself is retried ``RETRIES`` times (a photo's own errors are
  results, not exceptions: they are reported as for ``--jobs``).
* **One job at a time per worker process**: a worker's threads would share its models, and
  OpenCV's face detector is not safe to share; start workers with ``--nthreads 1`` and as many
  ``--nworkers`` as cores (docs/architecture.md).
* At most ``IN_FLIGHT`` photos per worker thread are submitted at a time, so that a folder of
  100 000 photos never sits in the scheduler (or, as bytes, in memory) at once.
"""

from __future__ import annotations

import contextlib
import hashlib
import socket
import tempfile
import threading
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator

from app.jobs.batch import PhotoJob, Task, one_line, run_task
from app.jobs.landmarks import hand_file, side_file

DISTRIBUTED_VERSION = "2026.11.0"           # pyproject.toml's extra: the version tested
INSTALL = f"pip install 'mien[cluster]' (Dask's distributed {DISTRIBUTED_VERSION})"
CONNECT_SECONDS = 10.0
WORKERS_SECONDS = 30.0
IN_FLIGHT = 4
RETRIES = 2

_one_job_at_a_time = threading.Lock()
_copies: dict[str, Path] = {}               # in a worker: the files sent once per batch, by digest


@dataclass(frozen=True)
class Outcome:
    """What a worker made of a photo: the line, and the files to write (``(name, bytes)``: one
    for a file output, the frames for a frame folder)."""

    ok: bool
    line: str
    files: tuple[tuple[str, bytes], ...] = ()
    folder: bool = False


# -- connecting ----------------------------------------------------------------------------------
def connect(address: str):
    """A ``distributed.Client`` of the scheduler at ``address`` with a worker running this
    Mien; else one line (``ValueError``): the extra missing, a bad or dead address, no workers."""
    try:
        import distributed
    except ImportError:
        raise ValueError(f"--cluster needs Dask's distributed, an extra of Mien: {INSTALL}") from None
    _reachable(address)
    client = _client(distributed, address)
    try:
        try:
            client.wait_for_workers(1, timeout=WORKERS_SECONDS)
        except (TimeoutError, OSError):
            raise ValueError(f"the Dask scheduler at {address} has no workers after {WORKERS_SECONDS:.0f} s "
                             f"(start some: dask worker {address} --nthreads 1)") from None
        _same_mien(client, address)
    except BaseException:
        with contextlib.suppress(Exception):
            client.close()
        raise
    return client


def _reachable(address: str) -> None:
    """A well-formed address whose host answers, checked in a moment (Dask would retry for
    ``CONNECT_SECONDS``, then leave a traceback behind as its half-made client is collected)."""
    from distributed.comm import parse_address
    from distributed.comm.addressing import parse_host_port
    from distributed.comm.registry import backends

    try:
        scheme, location = parse_address(address, strict=True)
        if scheme not in backends:
            raise ValueError(f"unknown scheme {scheme}:// (known: {', '.join(sorted(backends))})")
        if scheme not in ("tcp", "tls"):
            return                                   # inproc:// (tests), ucx://: Dask's own connect
        host, port = parse_host_port(location)
        if not 0 < int(port) < 65536:
            raise ValueError(f"port {port} is not between 1 and 65535")
    except (ValueError, TypeError) as exc:
        raise ValueError(f"--cluster {address!r} is not a Dask scheduler's address (tcp://HOST:PORT): "
                         f"{exc}") from None
    try:
        socket.create_connection((host, int(port)), timeout=CONNECT_SECONDS).close()
    except OSError as exc:
        raise ValueError(f"cannot reach the Dask scheduler at {address}: {exc.strerror or exc}") from None


def _client(distributed, address: str):
    """``distributed.Client(address)``, given up on after ``CONNECT_SECONDS`` and a little (a
    port that answers but is no scheduler keeps Dask's handshake waiting forever)."""
    made: dict = {}

    def make() -> None:
        try:
            made["client"] = distributed.Client(address, timeout=CONNECT_SECONDS, set_as_default=False)
        except Exception as exc:  # noqa: BLE001 -- reported below in one line
            made["error"] = f"{type(exc).__name__}: {exc}".splitlines()[0]

    thread = threading.Thread(target=make, daemon=True, name="mien-dask-connect")
    thread.start()
    thread.join(CONNECT_SECONDS + 5)
    if "client" in made:
        return made["client"]
    raise ValueError(f"no Dask scheduler answers at {address} ({made.get('error', 'no answer')})")


def _mien_version() -> str:
    from app import __version__

    return __version__


def _same_mien(client, address: str) -> None:
    from app import __version__

    try:
        versions = client.run(_mien_version)
    except Exception as exc:  # noqa: BLE001 -- a worker without Mien: its unpickling error, in a line
        raise ValueError(f"the workers of {address} cannot run Mien ({type(exc).__name__}: "
                         f"{str(exc).splitlines()[0] if str(exc) else ''}): install it on every worker, "
                         f"{INSTALL}") from None
    other = sorted({v for v in versions.values() if v != __version__})
    if other:
        raise ValueError(f"the workers of {address} run Mien {', '.join(other)}, this is {__version__}: "
                         "install the same version everywhere")


# -- a batch of photos -----------------------------------------------------------------------------
class ClusterRunner:
    """``run_batch``'s runner on a cluster: ``run(tasks)`` yields ``(task, ok, line)`` as photos
    finish, each one's outputs written here first."""

    def __init__(self, client, send_bytes: bool = False, overwrite: bool = False):
        self.client = client
        self.send_bytes = send_bytes
        self.overwrite = overwrite

    def run(self, tasks: list[Task]) -> Iterator[tuple[Task, bool, str]]:
        from distributed import CancelledError, KilledWorker, as_completed

        if not tasks:
            return
        job = PhotoJob.of(tasks[0].work)
        files = self._files(job, tasks[0].options)
        if not self.send_bytes:
            self._workers_see(tasks[0].photo)
        waiting = iter(tasks)
        running = as_completed(loop=self.client.loop)
        of_future: dict = {}

        def submit_next() -> tuple[Task, bool, str] | None:
            task = next(waiting, None)
            if task is None:
                return None
            try:
                inputs = _read_inputs(task.photo) if self.send_bytes else None
            except OSError as exc:
                return task, False, one_line(str(exc), task.photo)
            photo_at = None if self.send_bytes else str(task.photo.resolve())
            future = self.client.submit(run_remote, task, photo_at, inputs, files, pure=False, retries=RETRIES)
            of_future[future] = task
            running.add(future)
            return None

        for _ in range(IN_FLIGHT * max(1, sum(self.client.nthreads().values()))):
            failed = submit_next()
            if failed:
                yield failed
        for future in running:
            task = of_future.pop(future)
            try:
                outcome = future.result()
            except KilledWorker as exc:
                yield task, False, f"the Dask workers running it died ({type(exc).__name__})"
            except CancelledError:
                raise ValueError(f"the Dask scheduler went away mid-batch, {len(of_future) + 1} photos not done "
                                 "(run again: outputs written are skipped)") from None
            except Exception as exc:  # noqa: BLE001 -- a bug on one photo must not end the batch
                yield task, False, f"internal error ({type(exc).__name__}: {one_line(str(exc), task.photo)})"
            else:
                yield (task, *self._write(task, outcome))
            failed = submit_next()
            if failed:
                yield failed

    def _files(self, job: PhotoJob, options: dict) -> dict:
        """The files the job's options name: made absolute (shared paths), or read and sent to
        every worker once (bytes)."""
        named = {key: Path(options[key]) for key in job.files if options.get(key) is not None}
        if not self.send_bytes:
            return {key: (str(path.resolve()), None) for key, path in named.items()}
        sent = {}
        for key, path in named.items():
            data = path.read_bytes()
            digest = hashlib.sha256(data).hexdigest()[:16]
            [future] = self.client.scatter([(f"{digest}{path.suffix}", data)], broadcast=True, hash=False)
            sent[key] = (str(path), future)
        return sent

    def _workers_see(self, photo: Path) -> None:
        import os

        seen = self.client.run(os.path.isfile, str(photo.resolve()))
        blind = sorted(worker for worker, yes in seen.items() if not yes)
        if blind:
            raise ValueError(f"{len(blind)} of {len(seen)} Dask workers do not see {photo.resolve()} (the "
                             "workers read the photos from the same path; share the folder there, or "
                             "--cluster-send-bytes)")

    def _write(self, task: Task, outcome: Outcome) -> tuple[bool, str]:
        """Write what the worker made, atomically, as the job would have here."""
        from app.atomic import write_bytes
        from app.sketch.frame_folder import atomic_folder

        if not outcome.ok:
            return False, outcome.line
        try:
            if outcome.folder:
                kind = "svg" if any(name.endswith(".svg") for name, _ in outcome.files) else "png"
                with atomic_folder(task.target, kind, self.overwrite) as tmp:
                    for name, data in outcome.files:
                        (tmp / name).write_bytes(data)
            else:
                write_bytes(task.target, outcome.files[0][1])
        except (ValueError, OSError) as exc:
            return False, one_line(str(exc), task.photo)
        return True, outcome.line


def _read_inputs(photo: Path) -> dict[str, bytes]:
    """The photo's bytes and its side files' (the landmarks saved beside it), by name."""
    inputs = {photo.name: photo.read_bytes()}
    for side in (side_file(photo), hand_file(photo)):
        if side.is_file():
            inputs[side.name] = side.read_bytes()
    return inputs


# -- on a worker ------------------------------------------------------------------------------------
def run_remote(task: Task, photo_at: str | None, inputs: dict[str, bytes] | None, files: dict) -> Outcome:
    """On a worker: ``task`` run into a scratch folder; what it wrote, as bytes.

    The photo is read at ``photo_at`` (the client's absolute path) or, when that is None, from
    ``inputs`` (the photo and its side files, by name); ``files``: ``{option: (the client's
    path, None | (name, bytes) sent)}``."""
    with _one_job_at_a_time, tempfile.TemporaryDirectory(prefix="mien-cluster-") as scratch:
        scratch = Path(scratch)
        out = scratch / "out"
        out.mkdir()
        renames = [(str(out), str(task.target.parent))]
        photo = Path(photo_at or task.photo)
        if inputs is not None:
            here = scratch / "in"
            here.mkdir()
            for name, data in inputs.items():
                (here / Path(name).name).write_bytes(data)
            photo = here / task.photo.name
        renames.append((str(photo.parent), str(task.photo.parent)))
        options = dict(task.options)
        for key, (theirs, sent) in files.items():
            options[key] = theirs if sent is None else str(_local_copy(*sent))
            renames.append((options[key], str(task.options[key])))

        def rename(text: str) -> str:
            for mine, users in renames:
                text = text.replace(mine, users)
            return text

        target = out / task.target.name
        ok, line = run_task(Task(task.work, photo, target, options), task.photo, rename)
        if not ok:
            return Outcome(False, line)
        if target.is_dir():
            frames = tuple((p.name, p.read_bytes()) for p in sorted(target.iterdir()) if p.is_file())
            return Outcome(True, line, frames, folder=True)
        if not target.is_file():
            return Outcome(False, f"{task.target.name} was not written (the job ended without it)")
        return Outcome(True, line, ((target.name, target.read_bytes()),))


def _local_copy(name: str, data: bytes) -> Path:
    """A file sent once per batch, written once per worker process (kept while it lives)."""
    if name not in _copies or not _copies[name].is_file():
        folder = Path(tempfile.mkdtemp(prefix="mien-cluster-files-"))
        (folder / name).write_bytes(data)
        _copies[name] = folder / name
    return _copies[name]


# -- renders -------------------------------------------------------------------------------------
def _locked(fn: Callable, item):
    with _one_job_at_a_time:
        return fn(item)


def ordered_map(client) -> Callable[[Callable, list], Iterator]:
    """``map(fn, items)`` on the cluster, results in the items' order (``fn`` a module-level
    function, one call at a time per worker process), at most ``IN_FLIGHT`` per worker thread
    queued."""
    def mapped(fn: Callable, items) -> Iterator:
        items = iter(items)
        queued: deque = deque()
        window = IN_FLIGHT * max(1, sum(client.nthreads().values()))

        def submit_next() -> None:
            for item in items:
                queued.append(client.submit(_locked, fn, item, pure=False, retries=RETRIES))
                return

        for _ in range(window):
            submit_next()
        while queued:
            result = queued.popleft().result()
            submit_next()
            yield result

    return mapped
