"""The command line's side of a folder of photos: a progress bar, a line per problem, a summary."""

from __future__ import annotations

import contextlib
import sys

from app.errors import MienError


def add_batch_options(p) -> None:
    """--jobs and --overwrite, for a command given a folder of photos (``--overwrite`` also lets
    frames go into a folder that holds other files, beside them)."""
    from app.cli.options import bounded_int
    from app.limits import MAX_JOBS

    p.add_argument("--jobs", type=bounded_int("--jobs", 1, MAX_JOBS), default=1, metavar="N",
                   help="with a folder of photos: worker processes (default 1)")
    add_cluster_option(p, "with a folder of photos: run them on the Dask scheduler at ADDRESS (tcp://HOST:PORT; "
                          "needs the extra mien[cluster]; --jobs then unused); the workers read the photos from "
                          "the same path, unless --cluster-send-bytes")
    p.add_argument("--cluster-send-bytes", action="store_true",
                   help="with --cluster: send each photo's bytes (and a --model's) to the workers, for workers "
                        "that do not share the folder")
    p.add_argument("--overwrite", action="store_true",
                   help="with a folder of photos: redo outputs that exist (default: skip them); frames into a "
                        "folder holding other files or frames of the other kind: write them beside those "
                        "(default: refused; nothing is ever deleted but earlier frames of the same kind)")


def add_cluster_option(p, help_text: str) -> None:
    p.add_argument("--cluster", default=None, metavar="ADDRESS", help=help_text)


def check_batch_options(args, folder: bool) -> None:
    """One line for options that cannot apply: ``--cluster`` (and its ``--cluster-send-bytes``)
    for one photo, which runs here; ``--jobs`` beside ``--cluster``, whose workers are the cluster's."""
    cluster = getattr(args, "cluster", None)
    if not folder and (cluster or getattr(args, "cluster_send_bytes", False)):
        raise ValueError("--cluster is for a folder of photos: one photo runs here (drop --cluster)")
    if cluster and getattr(args, "jobs", 1) != 1:
        raise ValueError("--jobs is for local workers: with --cluster the scheduler's workers run the photos")
    if getattr(args, "cluster_send_bytes", False) and not cluster:
        raise ValueError("--cluster-send-bytes goes with --cluster ADDRESS")


@contextlib.contextmanager
def cluster_client(address: str):
    """A client of the Dask scheduler at ``address`` (one line if there is none), closed after."""
    from app.jobs.cluster import connect

    client = connect(address)
    try:
        yield client
    finally:
        with contextlib.suppress(Exception):
            client.close()


def run_photo_batch(args, work, target_name, **options) -> int:
    """Run ``work`` on every photo of ``args.photo`` into ``args.output``; exit 1 if any failed
    (the command line's exit statuses: ``app.cli.main``)."""
    from app.jobs.batch import photo_tasks, run_batch
    from app.progress import ProgressBar

    try:
        tasks = photo_tasks(args.photo, args.output, work, target_name, **options)
    except ValueError as exc:
        raise MienError(str(exc)) from None
    bar = None

    def progress(done, total):
        nonlocal bar
        if bar is None:
            bar = ProgressBar(total, f"{total} of {len(tasks)} photos", stream=sys.stderr)
        bar(done)

    def log(line):
        if line.startswith("error:") or ": error: " in line:
            print(line, file=sys.stderr)

    with contextlib.ExitStack() as stack:
        runner = None
        if getattr(args, "cluster", None):
            from app.jobs.cluster import ClusterRunner

            client = stack.enter_context(cluster_client(args.cluster))
            runner = ClusterRunner(client, send_bytes=args.cluster_send_bytes, overwrite=args.overwrite)
        result = run_batch(tasks, jobs=args.jobs, overwrite=args.overwrite, progress=progress, log=log,
                           runner=runner)
    if bar is not None:
        bar.close()
    print(result.summary())
    return 1 if result.failed else 0
