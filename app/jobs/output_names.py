"""What each photo's output is called in a batch, and what may go into a file name.

``mien landmark DIR -o OUT/`` writes ``OUT/<stem>.face80.json`` per photo and ``mien animate DIR
-o OUT/`` ``OUT/<stem>_<expression>.gif``.  Two photos of one folder may share a stem
(``a.jpg`` and ``a.png``): they would write one output, the summary would count two, and a rerun
would skip both.  So the name an output is built from (``output_bases``) is the photo's stem,
unless another photo of the folder would get the same name: then each of them keeps its
extension (``a.jpg.face80.json``, ``a.png.face80.json``).  Names are compared ignoring case, as a
case-insensitive disk (macOS, Windows, a USB stick) would; the rule depends only on the folder's
names, so every run names every output the same.  Photos whose names differ only in case
(``A.png``, ``a.png``) cannot be told apart on such a disk and are refused in one line.

A label (an expression of a user's model) becomes part of a file name only if it is a plain
name (``name_part``): a label such as ``../x`` must not write outside OUT/.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

from app.wording import shown_name


def output_bases(photos: list[Path]) -> dict[Path, str]:
    """``{photo: the name its outputs are built from}``: the stem, or the whole name for photos
    whose stems (ignoring case) another photo shares -- repeated until no two are alike."""
    whole: set[Path] = set()
    while True:
        base = {p: p.name if p in whole else p.stem for p in photos}
        groups = defaultdict(list)
        for photo, name in base.items():
            groups[name.casefold()].append(photo)
        clashing = [group for group in groups.values() if len(group) > 1]
        if not clashing:
            return base
        grown = {p for group in clashing for p in group} - whole
        if not grown:                          # whole names alike but for case
            a, b = clashing[0][:2]
            raise ValueError(f"{shown_name(a.name)} and {shown_name(b.name)} differ only in case: their outputs "
                             "would be one file on a case-insensitive disk (rename one)")
        whole |= grown


def name_part(label, what: str = "expression label") -> str:
    """``label`` if it can be part of a file name as it is: a plain name as a model file must hold
    (``app.schema.Name``: letters of any script, digits, ``_``, ``-``, ``:``, at most
    ``MAX_LABEL_CHARS``), so no ``/``, ``.``, space or control character gets into a name --
    checked here again, whatever loaded the model; else one line saying why not."""
    from app.schema import Name

    try:
        return Name().check(label, f"the {what}")
    except ValueError as exc:
        raise ValueError(f"{exc}: it cannot be part of a file name") from None
