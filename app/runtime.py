"""Process-wide settings for Mien's own programs, made by their entry points.

The command line (``mien``, ``python -m app``), and through it the editor and the
benchmarks, call ``configure_process()`` before NumPy loads.  A program that only
imports the library (``import app.animation``) keeps its own settings: these are
choices for a process Mien runs, not for every importer.  The processes Mien starts --
a batch's workers (``die_with_parent``), ffmpeg (``dies_with_this_process``) -- end with
the process that started them, however it ends.
"""

from __future__ import annotations

import os

BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def configure_process() -> None:
    """One BLAS thread and glibc's malloc keeping freed memory; the user's settings win.

    * Mien's matrices are small (a few hundred rows at most): BLAS threads only add start-up
      cost and, on a busy 2-core machine, contention -- measured: a first solve of a drag
      took 250-300 ms with OpenBLAS's threads and 6-9 ms with one.  Effective only before
      NumPy is imported.
    * ``keep_freed_memory``.
    """
    for name in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(name, "1")
    keep_freed_memory()


def keep_freed_memory() -> None:
    """Let glibc's malloc keep freed blocks of up to tens of MB for reuse.

    A landmark search makes a few hundred temporary arrays of 0.1-4 MB.  By default glibc
    maps the larger ones afresh, or gives the top of its heap back to the system, on every
    free; each next array then page-faults its memory in again: ~2200 page faults and 4-5 ms
    of system time per search, measured.  With these thresholds (the process keeps at most
    64 MB of freed memory) there are none and the search is 15-25 % faster.  Nothing changes
    where the C library has no ``mallopt`` (macOS, Windows) or the user set glibc's
    ``MALLOC_*_`` variables.
    """
    if any(k.startswith("MALLOC_") and k.endswith("_") for k in os.environ):
        return
    try:
        import ctypes

        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError, TypeError):
        return
    m_trim_threshold, m_mmap_threshold = -1, -3     # glibc's <malloc.h>
    mallopt(m_mmap_threshold, 32 << 20)             # both: setting one alone turns off
    mallopt(m_trim_threshold, 64 << 20)             # glibc's adaptive thresholds (worse)


# -- a child process never outlives the process it works for ----------------------------------
PR_SET_PDEATHSIG = 1                    # <linux/prctl.h>
PARENT_POLL_SECONDS = 0.5


def _prctl():
    """Linux's ``prctl`` through ctypes, or None elsewhere (or where it cannot be found)."""
    import sys

    if not sys.platform.startswith("linux"):
        return None
    try:
        import ctypes

        return ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError, TypeError):
        return None


def die_with_parent(signum: int | None = None) -> None:
    """Send this process ``signum`` (default SIGTERM) when its parent ends, however it ends.

    A batch's worker processes wait on a pipe their parent feeds; when the parent is killed
    (SIGKILL gives it no chance to stop them) nothing closes that pipe, and they would wait
    forever, holding the parent's stdout and stderr.  Two watchers: Linux's
    ``PR_SET_PDEATHSIG`` (the kernel sends the signal the moment the parent ends), and, on every
    system, a thread polling ``os.getppid()`` every ``PARENT_POLL_SECONDS`` (an orphan is
    adopted by another process, so its parent's id changes).  The signal's handler is the
    process's own: a worker stops its photo and removes its temporary files.
    """
    import signal
    import threading

    signum = int(signal.SIGTERM if signum is None else signum)
    parent = os.getppid()
    prctl = _prctl()
    if prctl is not None:
        prctl(PR_SET_PDEATHSIG, signum, 0, 0, 0)

    def watch() -> None:
        while os.getppid() == parent:
            threading.Event().wait(PARENT_POLL_SECONDS)
        os.kill(os.getpid(), signum)

    threading.Thread(target=watch, name="mien-parent-watch", daemon=True).start()


def dies_with_this_process():
    """A ``preexec_fn`` for ``subprocess.Popen``: the child (ffmpeg) is killed when this process
    -- strictly, the thread that starts it -- ends, even by SIGKILL; None where Linux's
    ``prctl`` is missing (the child then ends when its stdin pipe closes).

    ``prctl`` is looked up here, before the fork, so the child only makes one foreign call
    between fork and exec (no import, no lock).  If this process ended before the child armed
    the signal, the child exits at once.
    """
    import signal

    prctl = _prctl()
    if prctl is None:
        return None
    parent = os.getpid()
    kill = int(signal.SIGKILL)

    def arm() -> None:
        prctl(PR_SET_PDEATHSIG, kill, 0, 0, 0)
        if os.getppid() != parent:
            os._exit(1)
    return arm
