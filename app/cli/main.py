"""The ``mien`` command line.

The parser is built from small registration functions that import nothing
heavy; each command's handler is named by ``"module:function"`` and imported
only when that command runs, so ``mien --help`` answers quickly.

Errors the user can act on (``MienError``, ``ValueError``, ``OSError`` on their files,
an image the decoder rejects) are printed as one line naming the file and exit with
status 2; anything else is a bug: one short line and the traceback in a log file (status 70,
``EX_SOFTWARE``).  Status 1 is kept for a folder batch in which some photos failed.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import threading

from app import __version__
from app.cli import commands

# 0 done; 1 a folder batch in which some photos failed, the others done (app.cli.batch)
EXIT_USAGE = 2            # bad usage or input: one line
EXIT_BUG = 70             # sysexits' EX_SOFTWARE: a bug, the traceback in a log file


def build_parser() -> argparse.ArgumentParser:
    from app.cli.options import MienParser

    parser = MienParser(
        prog="mien",
        description="Design natural facial expressions of novel faces by dragging a few points.",
    )
    parser.add_argument("--version", action="version", version=f"mien {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for register in commands.all_registrations():
        register(sub)
    return parser


def _resolve(handler: str):
    module_name, func_name = handler.split(":")
    return getattr(importlib.import_module(module_name), func_name)


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that every ``finally`` and temporary file is
    cleaned up on the way out, as for Ctrl-C."""


def _terminate(signum, frame):
    raise Terminated()


def main(argv: list[str] | None = None) -> int:
    """Run one command: 0 done, 1 some photos of a folder failed, 2 the input's fault (one line),
    70 a bug (a short line and a log file), 130 / 143 interrupted / terminated.  Never a
    traceback on the terminal."""
    import signal

    from app.runtime import configure_process

    configure_process()                  # before any command loads NumPy
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _terminate)
    parser = build_parser()
    from app.cli.failure import input_error_line, is_input_error, report_bug, warnings_as_lines
    from app.cli.options import UsageError

    warnings_as_lines()

    try:
        args = parser.parse_args(argv)
    except UsageError as exc:                  # an option out of its limits, a missing argument
        print(f"mien: error: {input_error_line(exc)}", file=sys.stderr)
        return EXIT_USAGE
    handler = getattr(args, "handler", None)
    if handler is None:
        if getattr(args, "subparser", None) is not None:
            args.subparser.print_help()
        else:
            parser.print_help()
        return 0
    try:
        result = _resolve(handler)(args)
    except BrokenPipeError:
        # The reader went away (``mien … | head``): stop quietly, as other tools do.
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("mien: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print("mien: terminated", file=sys.stderr)
        return 143
    except Exception as exc:  # noqa: BLE001 -- the boundary: every failure becomes one line
        if is_input_error(exc):
            print(f"mien: error: {input_error_line(exc)}", file=sys.stderr)
            return EXIT_USAGE
        print(f"mien: {report_bug(exc, argv if argv is not None else sys.argv[1:])}", file=sys.stderr)
        return EXIT_BUG
    return int(result or 0)


if __name__ == "__main__":
    raise SystemExit(main())
