"""What a file's fields must be, declared once and checked as a whole before anything is used.

A schema is a dict ``{field: spec}``.  Arrays (``.npz`` members) are checked by ``Array``;
JSON values by ``Whole``, ``Real``, ``Flag``, ``Text``, ``Name``, ``Choice``, ``ListOf``,
``MapOf`` and ``Record``.  Every spec's ``check(value, field, sizes)`` returns the value as
it is used (arrays as float64 or intp) or raises a one-line ``ValueError`` naming the field
(``open_npz`` adds the file's name)::

    PCA = {"mean": Array(shape=("D",)), "components": Array(shape=("D", "M")),
           "eigenvalues": Array(shape=("M",), above=0.0)}
    arrays = read_arrays(data, PCA, prefix="node/FACE/motion/", sizes={"D": 160})

A side named by a string is bound by its first use and must be the same everywhere after.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from app.limits import MAX_LABEL_CHARS

# A name that goes into messages and output names: letters, digits, "_", "-" and ":" only.
_NAME = re.compile(rf"[\w:-]{{1,{MAX_LABEL_CHARS}}}")


_INTP = np.iinfo(np.intp)
_KINDS = {"f": "fractions", "i": "whole numbers", "u": "whole numbers", "U": "text", "S": "bytes",
          "b": "true/false values", "c": "complex numbers", "V": "raw records", "M": "dates", "m": "durations"}


def fail(message: str):
    raise ValueError(message)


def _number_text(value) -> str:
    if isinstance(value, float) and not np.isfinite(value):
        return "a number too large to read" if value == value else "NaN"
    text = repr(value)
    return text if len(text) <= 24 else f"{text[:12]}…({len(text)} characters)"


@dataclass(frozen=True)
class Array:
    """An array of finite ``kind`` ("float", "int" or "text") values of ``shape`` (sides: ints,
    names bound on first use, or None for any) within ``[low, high]`` (``above``: strictly)."""

    kind: str = "float"
    shape: tuple = ()
    low: float | None = None
    high: float | None = None
    above: float | None = None
    max_chars: int = MAX_LABEL_CHARS

    def check(self, value, name: str, sizes: dict) -> np.ndarray:
        a = np.asarray(value)
        expected = {"float": "fiu", "int": "iu", "text": "U"}[self.kind]
        if a.dtype.kind not in expected:
            wanted = {"float": "numbers", "int": "whole numbers", "text": "text"}[self.kind]
            fail(f"{name} must hold {wanted}, not {_KINDS.get(a.dtype.kind, 'values')} ({a.dtype})")
        self._check_shape(a.shape, name, sizes)
        if self.kind == "text":
            if a.dtype.itemsize // 4 > self.max_chars:
                fail(f"{name} is longer than {self.max_chars} characters")
            return a
        if not a.size:
            return a.astype(np.intp if self.kind == "int" else float)
        # One pass each for the lowest and the highest value: NaN and infinities show in them.
        lowest, highest = a.min().item(), a.max().item()
        if not (math.isfinite(lowest) and math.isfinite(highest)):
            fail(f"{name} holds NaN or infinite values")
        if self.kind == "int" and not _INTP.min <= lowest <= highest <= _INTP.max:
            fail(f"{name} holds a number too large ({_number_text(highest)})")
        if self.low is not None and lowest < self.low:
            fail(f"{name} must be at least {self.low:g} (found {_number_text(lowest)})")
        if self.high is not None and highest > self.high:
            fail(f"{name} must be at most {self.high:g} (found {_number_text(highest)})")
        if self.above is not None and lowest <= self.above:
            fail(f"{name} must be above {self.above:g} (found {_number_text(lowest)})")
        return a.astype(np.intp if self.kind == "int" else float, copy=False)

    def _check_shape(self, shape: tuple, name: str, sizes: dict) -> None:
        if len(shape) != len(self.shape):
            fail(f"{name} must have {len(self.shape)} dimension(s), not the shape {shape}")
        for side, want in zip(shape, self.shape):
            if isinstance(want, str):
                want = sizes.setdefault(want, side)
            if want is not None and side != want:
                wanted = tuple(sizes.get(w, w) if isinstance(w, str) else w for w in self.shape)
                fail(f"{name} must have the shape {wanted}, not {shape}")


def read_arrays(data, schema: dict, prefix: str = "", sizes: dict | None = None, optional=()) -> dict:
    """``{prefix + field: checked array}`` for every field of ``schema`` read from ``data`` (an
    ``NpzMembers``); a field in ``optional`` may be absent.  ``sizes`` binds named sides."""
    sizes = {} if sizes is None else sizes
    out = {}
    for name, spec in schema.items():
        key = prefix + name
        if key not in data:
            if name in optional:
                continue
            fail(f"{key} is missing")
        out[key] = spec.check(data[key], key, sizes)
    return out


def text_member(data, key: str, max_chars: int) -> str:
    """A 0-d text member (``np.array("...")``) as a ``str``."""
    if key not in data:
        fail(f"{key} is missing")
    return str(Array("text", (), max_chars=max_chars).check(data[key], key, {}))


# -- JSON values -------------------------------------------------------------------------
@dataclass(frozen=True)
class Whole:
    low: int
    high: int

    def check(self, value, name: str, sizes=None) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            fail(f"{name} must be a whole number, not {_number_text(value)}")
        if not self.low <= value <= self.high:
            fail(f"{name} must be {self.low} to {self.high}, not {_number_text(value)}")
        return value


@dataclass(frozen=True)
class Real:
    low: float
    high: float
    above: bool = False          # strictly above ``low``

    def check(self, value, name: str, sizes=None) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            fail(f"{name} must be a number, not {_number_text(value)}")
        try:
            value = float(value)
        except OverflowError:
            fail(f"{name} is too large a number")
        if not np.isfinite(value) or value < self.low or value > self.high or (self.above and value == self.low):
            fail(f"{name} must be {'above' if self.above else 'at least'} {self.low:g} and at most {self.high:g}, "
                 f"not {_number_text(value)}")
        return value


@dataclass(frozen=True)
class Flag:
    def check(self, value, name: str, sizes=None) -> bool:
        if not isinstance(value, bool):
            fail(f"{name} must be true or false")
        return value


@dataclass(frozen=True)
class Text:
    """Printable text (no control character) of at most ``max_chars``."""

    max_chars: int

    def check(self, value, name: str, sizes=None) -> str:
        if not isinstance(value, str):
            fail(f"{name} must be text, not {_number_text(value)}")
        if len(value) > self.max_chars:
            fail(f"{name} is longer than {self.max_chars} characters")
        if not value.isprintable():
            fail(f"{name} holds control characters")
        return value


@dataclass(frozen=True)
class Name:
    """A plain name (a label, a node, a source): letters, digits, ``_``, ``-`` and ``:``,
    1 to ``MAX_LABEL_CHARS`` of them -- no path separator, no control character."""

    def check(self, value, name: str, sizes=None) -> str:
        if not isinstance(value, str):
            fail(f"{name} must be a name, not {_number_text(value)}")
        if not _NAME.fullmatch(value):
            fail(f"{name} must be a plain name (letters, digits, _, - and :, at most {MAX_LABEL_CHARS}), "
                 f"not {value[:MAX_LABEL_CHARS]!r}")
        return value


@dataclass(frozen=True)
class Choice:
    values: tuple

    def check(self, value, name: str, sizes=None):
        if not isinstance(value, str) or value not in self.values:
            fail(f"{name} must be one of {', '.join(map(repr, self.values))}, not {_number_text(value)}")
        return value


@dataclass(frozen=True)
class ListOf:
    item: object
    max_items: int
    min_items: int = 0
    unique: bool = False

    def check(self, value, name: str, sizes=None) -> list:
        if not isinstance(value, list):
            fail(f"{name} must be a list")
        if not self.min_items <= len(value) <= self.max_items:
            fail(f"{name} must hold {self.min_items} to {self.max_items} items, not {len(value)}")
        out = [self.item.check(v, f"{name}[{i}]") for i, v in enumerate(value)]
        if self.unique and len(set(out)) != len(out):
            fail(f"{name} lists an item twice")
        return out


@dataclass(frozen=True)
class MapOf:
    """A JSON object of at most ``max_items`` keys (checked by ``key``) and values."""

    key: object
    value: object
    max_items: int

    def check(self, value, name: str, sizes=None) -> dict:
        if not isinstance(value, dict) or len(value) > self.max_items:
            fail(f"{name} must be an object of at most {self.max_items} entries")
        return {self.key.check(k, f"{name} key"): self.value.check(v, f"{name}[{k!r}]") for k, v in value.items()}


@dataclass(frozen=True)
class Record:
    """A JSON object with these fields; ``optional`` ones may be absent (``defaults`` fill them),
    other keys are refused when ``closed``."""

    fields: dict
    optional: tuple = ()
    defaults: dict = field(default_factory=dict)
    closed: bool = False

    def check(self, value, name: str = "", sizes=None) -> dict:
        where = f"{name}." if name else ""
        if not isinstance(value, dict):
            fail(f"{name or 'the metadata'} must be an object, not {type(value).__name__}")
        if self.closed:
            unknown = sorted(set(value) - set(self.fields))
            if unknown:
                fail(f"{where}{unknown[0][:MAX_LABEL_CHARS]!r} is not a field Mien knows")
        out = {}
        for key, spec in self.fields.items():
            if key not in value:
                if key in self.optional:
                    if key in self.defaults:
                        out[key] = self.defaults[key]
                    continue
                fail(f"{where}{key} is missing")
            out[key] = spec.check(value[key], f"{where}{key}")
        return out
