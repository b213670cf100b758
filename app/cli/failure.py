"""What the command line says when a command fails: one line, never a traceback.

An input error (``MienError``, ``ValueError``, ``OSError``, an image OpenCV rejects, a
number too large, JSON nested too deeply, memory exhausted by an input) is the user's to
fix: one line.  Anything else is a bug: a short line pointing to a log file with the
traceback.  Everything printed is made safe first: control characters escaped (a file name
could carry terminal escapes), endless numbers and texts clipped.
"""

from __future__ import annotations

import re
import time
import traceback

MAX_LINE = 300
_LONG_NUMBER = re.compile(r"\d{24,}")


def is_input_error(exc: BaseException) -> bool:
    from app.errors import MienError

    if isinstance(exc, (MienError, ValueError, OSError, OverflowError, RecursionError, MemoryError)):
        return True
    return type(exc).__module__ == "cv2" and type(exc).__name__ == "error"


def safe_text(text: str, limit: int = MAX_LINE) -> str:
    """``text`` fit for a terminal line: control characters (newlines too) and the marks that
    reorder text shown as escapes (``app.wording.shown_name``), digit runs of 24 or more clipped,
    the whole at most ``limit`` characters."""
    from app.wording import shown_name

    text = shown_name(text)
    text = _LONG_NUMBER.sub(lambda m: m.group()[:12] + f"…({len(m.group())} digits)", text)
    return text if len(text) <= limit else text[:limit - 1] + "…"


def input_error_line(exc: BaseException) -> str:
    if isinstance(exc, RecursionError):
        return "the input is nested too deeply to be read"
    if isinstance(exc, MemoryError):
        return "the input needs more memory than this machine has (too large?)"
    if type(exc).__name__ == "error" and type(exc).__module__ == "cv2":
        message = str(exc).strip().splitlines()
        return safe_text("the image could not be processed (" + (message[-1] if message else "OpenCV error") + ")")
    if isinstance(exc, OSError) and exc.errno is not None and exc.strerror:
        # The system's words without Python's dress ("[Errno 36] File name too long: '…'"):
        # the file first, as every other line names it.
        names = [safe_text(str(name), 120) for name in (exc.filename, exc.filename2) if name is not None]
        return safe_text(f"{' -> '.join(names)}: {exc.strerror}" if names else exc.strerror)
    lines = str(exc).strip().splitlines()
    return safe_text(lines[0] if lines else type(exc).__name__)


def warnings_as_lines() -> None:
    """What reaches the terminal of a warning: NumPy's ``RuntimeWarning`` (an overflow or a division
    by zero in a step whose result is checked for finiteness anyway) nothing, for this process
    and the worker processes it starts afresh (``PYTHONWARNINGS``; the user's own setting wins);
    any other warning one line, never a line of Mien's source."""
    import os
    import sys
    import warnings

    warnings.filterwarnings("ignore", category=RuntimeWarning)
    os.environ.setdefault("PYTHONWARNINGS", "ignore::RuntimeWarning")

    def one_line(message, category, filename, lineno, file=None, line=None):
        text = str(message).strip().splitlines()
        print(f"mien: warning: {safe_text(text[0] if text else category.__name__)}", file=sys.stderr)

    warnings.showwarning = one_line


def report_bug(exc: BaseException, argv) -> str:
    """Write the traceback to the state folder's log and say where, in one line."""
    from app.document.recovery import state_dir

    summary = safe_text(f"{type(exc).__name__}: {exc}", 160)
    try:
        folder = state_dir() / "logs"
        folder.mkdir(parents=True, exist_ok=True)
        log = folder / f"mien-{time.strftime('%Y%m%d-%H%M%S')}.log"
        with open(log, "a", encoding="utf-8") as fh:
            fh.write(f"mien {' '.join(map(str, argv))}\n")
            fh.write("".join(traceback.format_exception(type(exc), exc, exc.__traceback__)))
        where = f"; the details are in {log}"
    except OSError:
        where = ""
    return f"internal error ({summary}){where}: please report it"
