"""User-facing errors.

A ``MienError`` carries a one-line message for the user; the command line prints
it and exits with status 2.  ``ValueError`` from bad input is treated the same way
by the CLI, so library code can raise the standard exception.
"""


class MienError(Exception):
    """An error caused by the user's input or environment, reported in one line."""
