"""The ``mien`` command line.

The parser is built from small registration functions that import nothing
heavy; each command's handler is named by ``"module:function"`` and imported
only when that command runs, so ``mien --help`` answers quickly.

Errors the user can act on (``MienError``, ``ValueError``, ``OSError`` on
their files) are printed as one line and exit with status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from app import __version__
from app.cli import commands

EXIT_USAGE = 2


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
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


def main(argv: list[str] | None = None) -> int:
    from app.runtime import configure_process

    configure_process()                  # before any command loads NumPy
    parser = build_parser()
    args = parser.parse_args(argv)
    handler = getattr(args, "handler", None)
    if handler is None:
        if getattr(args, "subparser", None) is not None:
            args.subparser.print_help()
        else:
            parser.print_help()
        return 0
    from app.errors import MienError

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
    except (MienError, ValueError, OSError) as exc:
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        print(f"mien: error: {message}", file=sys.stderr)
        return EXIT_USAGE
    return int(result or 0)


if __name__ == "__main__":
    raise SystemExit(main())
