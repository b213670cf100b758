"""Argparse ``type=`` functions for every count and size an option takes, and the parser that
reports a wrong one in one line.

Each type function checks its option's value against its limit in ``app.limits`` while the
command line is parsed, so that nothing starts on a value out of range; the check itself is
``app.limits.whole_number`` / ``number_in``, which library code calls too.
"""

from __future__ import annotations

import argparse
import re

from app import limits
from app.errors import MienError


class UsageError(MienError):
    """A command line argparse refused: one line, exit status 2, like any input error."""


class MienParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are a ``UsageError`` of one line (argparse's own prints
    the usage over several lines and exits), with a pointer to the command's ``--help``."""

    def error(self, message: str):
        found = re.match(r"argument ([^:]+): (.*)", message, re.S)
        if found and any(found.group(2).startswith(name) for name in found.group(1).split("/")):
            message = found.group(2)                  # our own message already names the option
        raise UsageError(f"{message} (see `{self.prog} --help`)")


def _argparse_type(check, name: str):
    """A ``type=`` function running ``check(text)``: its ``ValueError`` becomes argparse's
    ``ArgumentTypeError``, so that the message is ours rather than "invalid int value"."""
    def parse(text: str):
        try:
            return check(text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    parse.__name__ = name.lstrip("-")
    return parse


def bounded_int(name: str, lo: int, hi: int):
    """``type=`` for a whole number from ``lo`` to ``hi``."""
    return _argparse_type(lambda text: limits.whole_number(name, text, lo, hi), name)


def bounded_float(name: str, lo: float, hi: float, above: bool = False):
    """``type=`` for a finite number in [``lo``, ``hi``] (``lo`` excluded when ``above``)."""
    return _argparse_type(lambda text: limits.number_in(name, text, lo, hi, above=above), name)


def seed(name: str = "--seed"):
    """``type=`` for a random seed."""
    return bounded_int(name, 0, limits.MAX_SEED)


def word_or_count(name: str, words: tuple[str, ...], lo: int, hi: int, other_words: bool = False):
    """``type=`` for one of ``words`` or a whole number from ``lo`` to ``hi`` (given back as its
    text, e.g. ``--folds subject|K``); ``other_words``: any other name passes too (a control set)."""
    def check(text: str) -> str:
        if text in words or (other_words and not re.fullmatch(r"[+-]?\d+(\.\d*)?", text.strip())):
            return text
        try:
            return str(limits.whole_number(name, text, lo, hi))
        except ValueError:
            raise ValueError(f"{name} must be {' or '.join(repr(w) for w in words)}"
                             f"{', a name' if other_words else ''} or a whole number between {lo} and {hi}, "
                             f"got {limits.shown(text)}") from None
    return _argparse_type(check, name)


def _window_size(text: str) -> tuple[int, int]:
    parts = str(text).strip().lower().split("x")
    if len(parts) != 2 or not all(parts):
        raise ValueError(f"--size must look like 1280x800 (WIDTHxHEIGHT), got {limits.shown(text)}")
    (min_w, min_h), top = limits.MIN_WINDOW, limits.MAX_WINDOW_SIDE
    return (limits.whole_number("--size's width", parts[0], min_w, top),
            limits.whole_number("--size's height", parts[1], min_h, top))


window_size = _argparse_type(_window_size, "--size")
"""``type=`` for the editor's window size WIDTHxHEIGHT."""


def number_list(name: str, lo: float, hi: float, most: int, above: bool = False):
    """``type=`` for at most ``most`` comma-separated numbers, each in [``lo``, ``hi``] (``lo``
    excluded when ``above``), given back as a tuple in their order."""
    def check(text: str) -> tuple[float, ...]:
        items = [item for item in str(text).split(",") if item.strip()]
        if not items:
            raise ValueError(f"{name} is empty: give comma-separated numbers")
        if len(items) > most:                          # counted before any is converted
            raise ValueError(f"{name}: at most {most} numbers, got {len(items)}")
        try:
            return tuple(limits.number_in(name, item, lo, hi, above=above) for item in items)
        except ValueError:
            raise ValueError(f"{name} must be comma-separated numbers, each {limits.range_text(lo, hi, above)}, "
                             f"got {limits.shown(text)}") from None
    return _argparse_type(check, name)
