"""User-facing errors.

A ``MienError`` carries a one-line message for the user; the command line prints
it and exits with status 2.  ``ValueError`` from bad input is treated the same way
by the CLI, so library code can raise the standard exception.
"""


class MienError(Exception):
    """An error caused by the user's input or environment, reported in one line."""


def unknown_choice(value, known, what: str) -> str:
    """The one wording of a value that is none of the ``known`` ones: "unknown style 'x' (known: a, b)"."""
    return f"unknown {what} {value!r} (known: {', '.join(str(k) for k in known) or 'none'})"


def check_choice(value, known, what: str):
    """``value`` if it is one of ``known``; else a ``ValueError`` naming ``what`` and the known ones."""
    try:
        ok = value in known
    except TypeError:                  # an unhashable value asked of a dict or a set
        ok = False
    if not ok:
        raise ValueError(unknown_choice(value, known, what))
    return value
