"""The pairs archive: neutral/expression shape pairs of many people (``.npz``).

Arrays: ``neutral (K, N, 2)``, ``expression (K, N, 2)``, ``subject (K,)``
strings, ``label (K,)`` strings, ``layout`` a string; optional ``intensity (K,)``
(1.0 = the expression's full apex, for simulated data), ``source (K,)`` strings
(which simulator made a pair), ``action_units (K, A)`` with
``action_unit_numbers (A,)`` (the FACS action units a pair shows and how strongly,
1 = a prototype's full apex) and ``format_version``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app.landmarks import get_layout
from app.limits import MAX_COORDINATE, MAX_PAIR_INTENSITY
from app.npz import format_version, open_npz, save_npz
from app.schema import Array

FORMAT_VERSION = 1
OPTIONAL = ("intensity", "source", "action_units", "action_unit_numbers")
MAX_ACTION_UNIT = 999          # FACS numbers its action units below 100; room for any extension
COORDINATES = {"low": -MAX_COORDINATE, "high": MAX_COORDINATE}
EXPRESSIONS = ("happy", "anger", "disgust", "fear", "sadness", "surprise")
# Other names real sets use for the same expressions.
LABEL_ALIASES = {"smile": "happy", "happiness": "happy", "angry": "anger", "sad": "sadness",
                 "surprised": "surprise", "disgusted": "disgust", "afraid": "fear", "scared": "fear"}


def canonical_label(label: str) -> str:
    low = str(label).strip().lower()
    return LABEL_ALIASES.get(low, low)


@dataclass(frozen=True, eq=False)
class PairsArchive:
    neutral: np.ndarray
    expression: np.ndarray
    subject: np.ndarray
    label: np.ndarray
    layout: str
    intensity: np.ndarray | None = None
    source: np.ndarray | None = None
    action_units: np.ndarray | None = None
    action_unit_numbers: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = get_layout(self.layout).n_points
        shape = np.shape(self.neutral)
        if len(shape) != 3 or shape[1:] != (n, 2):
            raise ValueError(f"neutral must be (K, {n}, 2) for layout {self.layout}, got {shape}")
        if np.shape(self.expression) != shape:
            raise ValueError(f"expression shape {np.shape(self.expression)} differs from neutral {shape}")
        neutral = Array(shape=shape, **COORDINATES).check(self.neutral, "neutral", {})
        expression = Array(shape=shape, **COORDINATES).check(self.expression, "expression", {})
        k = len(neutral)
        subject = np.asarray(self.subject).astype(str)
        label = np.array([canonical_label(x) for x in np.asarray(self.label).astype(str)], dtype=str)
        if subject.shape != (k,) or label.shape != (k,):
            raise ValueError("subject and label need one entry per pair")
        intensity = None if self.intensity is None else \
            Array(shape=(k,), low=0.0, high=MAX_PAIR_INTENSITY).check(self.intensity, "intensity", {})
        source = None if self.source is None else np.asarray(self.source).astype(str)
        if source is not None and source.shape != (k,):
            raise ValueError("source needs one entry per pair")
        units, numbers = self._checked_action_units(k)
        for name, value in (("neutral", neutral), ("expression", expression), ("subject", subject),
                            ("label", label), ("intensity", intensity), ("source", source),
                            ("action_units", units), ("action_unit_numbers", numbers)):
            if value is not None:
                value.setflags(write=False)
            object.__setattr__(self, name, value)

    def _checked_action_units(self, k: int):
        if (self.action_units is None) != (self.action_unit_numbers is None):
            raise ValueError("action units need their numbers (and the numbers their units)")
        if self.action_units is None:
            return None, None
        numbers = Array(shape=("units",), low=1, high=MAX_ACTION_UNIT).check(
            self.action_unit_numbers, "action_unit_numbers", sizes := {})
        if np.any(numbers != np.round(numbers)) or len(set(numbers.tolist())) != len(numbers):
            raise ValueError("action_unit_numbers must be distinct whole numbers")
        units = Array(shape=(k, "units"), low=0.0, high=MAX_PAIR_INTENSITY).check(self.action_units, "action_units",
                                                                                 sizes)
        return units, numbers.astype(int)

    def __len__(self) -> int:
        return len(self.neutral)

    @property
    def subjects(self) -> np.ndarray:
        return np.unique(self.subject)

    def select(self, mask) -> "PairsArchive":
        mask = np.asarray(mask)

        def pick(array):
            return None if array is None else array[mask]

        return PairsArchive(self.neutral[mask], self.expression[mask], self.subject[mask],
                            self.label[mask], self.layout, pick(self.intensity), pick(self.source),
                            pick(self.action_units), self.action_unit_numbers)

    def with_shapes(self, neutral: np.ndarray, expression: np.ndarray, layout: str) -> "PairsArchive":
        """The same pairs (subjects, labels, sources, action units) with other shapes, e.g. converted."""
        return PairsArchive(neutral, expression, self.subject, self.label, layout, self.intensity, self.source,
                            self.action_units, self.action_unit_numbers)

    def sources(self) -> dict:
        """{source: number of pairs}; pairs of no recorded source count as ``"unspecified"``."""
        names = self.source if self.source is not None else np.full(len(self), "unspecified")
        found, counts = np.unique(names, return_counts=True)
        return {str(f): int(c) for f, c in zip(found, counts)}

    def save(self, path: str | Path) -> None:
        arrays = dict(neutral=self.neutral, expression=self.expression, subject=self.subject,
                      label=self.label, layout=np.array(self.layout),
                      format_version=np.array(FORMAT_VERSION))
        for name in OPTIONAL:
            if getattr(self, name) is not None:
                arrays[name] = getattr(self, name)
        save_npz(path, arrays)

    @classmethod
    def load(cls, path: str | Path) -> "PairsArchive":
        with open_npz(path, "pairs archive", ("neutral", "expression", "subject", "label", "layout")) as data:
            version = format_version(data["format_version"], path, "a pairs archive") if "format_version" in data else 1
            if version > FORMAT_VERSION:
                raise ValueError(f"pairs format {version} is newer than this Mien reads")
            if len(data["neutral"]) == 0:
                raise ValueError("the archive holds no pairs")
            optional = {name: data[name] if name in data else None for name in OPTIONAL}
            return cls(data["neutral"], data["expression"], data["subject"], data["label"],
                       str(data["layout"]), **optional)

    @staticmethod
    def concatenate(archives: list["PairsArchive"]) -> "PairsArchive":
        layouts = {a.layout for a in archives}
        if len(layouts) != 1:
            raise ValueError(f"cannot join archives of layouts {sorted(layouts)}")
        with_intensity = all(a.intensity is not None for a in archives)
        with_source = any(a.source is not None for a in archives)
        units, numbers = _joined_action_units(archives)
        return PairsArchive(
            np.concatenate([a.neutral for a in archives]),
            np.concatenate([a.expression for a in archives]),
            np.concatenate([a.subject for a in archives]),
            np.concatenate([a.label for a in archives]),
            archives[0].layout,
            np.concatenate([a.intensity for a in archives]) if with_intensity else None,
            np.concatenate([a.source if a.source is not None else np.full(len(a), "unspecified")
                            for a in archives]) if with_source else None,
            units, numbers,
        )


def _joined_action_units(archives: list[PairsArchive]):
    """Action units of joined archives over the union of their numbers; an action unit an
    archive's simulator never used is 0 there.  None unless every archive has them."""
    if not all(a.action_units is not None for a in archives):
        return None, None
    numbers = np.array(sorted(set().union(*(a.action_unit_numbers.tolist() for a in archives))), dtype=int)
    blocks = []
    for a in archives:
        block = np.zeros((len(a), len(numbers)))
        block[:, np.searchsorted(numbers, a.action_unit_numbers)] = a.action_units
        blocks.append(block)
    return np.concatenate(blocks), numbers
