"""Process-wide settings for Mien's own programs, made by their entry points.

The command line (``mien``, ``python -m app``), and through it the editor and the
benchmarks, call ``configure_process()`` before NumPy loads.  A program that only
imports the library (``import app.animation``) keeps its own settings: these are
choices for a process Mien runs, not for every importer.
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
