"""Reading JSON that Mien did not necessarily write: the one boundary for its numbers.

Python's ``json`` reads ``1e400`` as infinity, refuses to read an integer of over 4300 digits
("Exceeds the limit ... for integer string conversion") and gives an integer of 400 digits
that ``float()`` cannot take ("int too large to convert to float").  ``parse_json`` reads
every integer longer than ``MAX_JSON_INT_DIGITS`` as a float instead (infinite when it is
beyond a float's range), so each field's own check -- finite, within its range -- refuses
it in one line naming the field; ``NaN`` and ``Infinity`` spelled out are refused here.
"""

from __future__ import annotations

import json

from app.limits import MAX_JSON_INT_DIGITS


def _integer(text: str):
    digits = len(text) - text.startswith("-")
    return int(text) if digits <= MAX_JSON_INT_DIGITS else float(text)


def parse_json(text: str, where, what: str):
    """The JSON value of ``text`` (numbers as the module docstring says); a one-line
    ``ValueError`` naming ``where`` when it is not JSON (``what``: "a Mien session")."""
    def constant(name):
        raise ValueError(f"{where}: {name} is not a number")

    try:
        return json.loads(text, parse_int=_integer, parse_constant=constant)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{where}: not {what} (not valid JSON: {exc.msg} at line {exc.lineno})") from None
    except RecursionError:
        raise ValueError(f"{where}: not {what} (JSON nested too deeply)") from None
