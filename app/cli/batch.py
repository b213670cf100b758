"""The command line's side of a folder of photos: a progress bar, a line per problem, a summary."""

from __future__ import annotations

import sys

from app.errors import MienError


def add_batch_options(p) -> None:
    """--jobs and --overwrite, for a command given a folder of photos (``--overwrite`` also lets
    frames go into a folder that holds other files, beside them)."""
    from app.cli.options import bounded_int
    from app.limits import MAX_JOBS

    p.add_argument("--jobs", type=bounded_int("--jobs", 1, MAX_JOBS), default=1, metavar="N",
                   help="with a folder of photos: worker processes (default 1)")
    p.add_argument("--overwrite", action="store_true",
                   help="with a folder of photos: redo outputs that exist (default: skip them); frames into a "
                        "folder holding other files or frames of the other kind: write them beside those "
                        "(default: refused; nothing is ever deleted but earlier frames of the same kind)")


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

    result = run_batch(tasks, jobs=args.jobs, overwrite=args.overwrite, progress=progress, log=log)
    if bar is not None:
        bar.close()
    print(result.summary())
    return 1 if result.failed else 0
