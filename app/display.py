"""Is there a screen the editor can open a window on?

Dear PyGui aborts the whole process when its window cannot be created, so the
display is tried first with Xlib itself (through ctypes, no extra package):
an unset or unreachable ``DISPLAY`` is reported, not crashed on.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os


def display_problem() -> str | None:
    """``None`` when an X display can be opened, else the reason in a few words."""
    name = os.environ.get("DISPLAY")
    if not name:
        return "DISPLAY is not set"
    library = ctypes.util.find_library("X11") or "libX11.so.6"
    try:
        xlib = ctypes.CDLL(library)
    except OSError:
        return "libX11 is not installed"
    xlib.XOpenDisplay.restype = ctypes.c_void_p
    xlib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    xlib.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = xlib.XOpenDisplay(name.encode())
    if not handle:
        return f"cannot open display {name}"
    xlib.XCloseDisplay(handle)
    return None


def has_display() -> bool:
    return display_problem() is None
