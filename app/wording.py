"""Words in messages: "1 keyframe", "3 keyframes"; a file name shown as it can be read."""

from __future__ import annotations

import re

# Control characters (a newline or a terminal escape in a file name would break the one-line
# message or drive the terminal) and the invisible marks that reorder text on screen.
_UNSHOWABLE = re.compile("[\x00-\x1f\x7f-\x9f\u200e\u200f\u202a-\u202e\u2066-\u2069]")


def counted(n: int, noun: str, plural: str | None = None) -> str:
    """``n`` and ``noun``, in the plural unless ``n`` is one (``plural`` for irregular nouns)."""
    return f"{n} {noun if n == 1 else (plural or noun + 's')}"


def shown_name(name) -> str:
    """A file name (or path) for a message: every control character, newline and tab included,
    and every direction mark written as an escape (``a\\x0ab.png``), so the name stays on one
    line and shows what it is."""
    return _UNSHOWABLE.sub(lambda m: f"\\x{ord(m.group()):02x}" if ord(m.group()) < 0x100
                           else f"\\u{ord(m.group()):04x}", str(name))
