"""The pairs archive: neutral/expression shape pairs of many people (``.npz``).

Arrays: ``neutral (K, N, 2)``, ``expression (K, N, 2)``, ``subject (K,)``
strings, ``label (K,)`` strings, ``layout`` a string; optional ``intensity (K,)``
(1.0 = the expression's full apex, for simulated data) and ``format_version``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app.landmarks import get_layout
from app.npz import format_version, open_npz, save_npz

FORMAT_VERSION = 1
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

    def __post_init__(self) -> None:
        n = get_layout(self.layout).n_points
        neutral = np.asarray(self.neutral, dtype=float)
        expression = np.asarray(self.expression, dtype=float)
        if neutral.ndim != 3 or neutral.shape[1:] != (n, 2):
            raise ValueError(f"neutral must be (K, {n}, 2) for layout {self.layout}, got {neutral.shape}")
        if expression.shape != neutral.shape:
            raise ValueError(f"expression shape {expression.shape} differs from neutral {neutral.shape}")
        k = len(neutral)
        subject = np.asarray(self.subject).astype(str)
        label = np.array([canonical_label(x) for x in np.asarray(self.label).astype(str)], dtype=str)
        if subject.shape != (k,) or label.shape != (k,):
            raise ValueError("subject and label need one entry per pair")
        if not (np.all(np.isfinite(neutral)) and np.all(np.isfinite(expression))):
            raise ValueError("pairs contain NaN or infinite coordinates")
        intensity = None if self.intensity is None else np.asarray(self.intensity, dtype=float)
        if intensity is not None and intensity.shape != (k,):
            raise ValueError("intensity needs one entry per pair")
        for name, value in (("neutral", neutral), ("expression", expression), ("subject", subject),
                            ("label", label), ("intensity", intensity)):
            if value is not None:
                value.setflags(write=False)
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return len(self.neutral)

    @property
    def subjects(self) -> np.ndarray:
        return np.unique(self.subject)

    def select(self, mask) -> "PairsArchive":
        mask = np.asarray(mask)
        return PairsArchive(self.neutral[mask], self.expression[mask], self.subject[mask],
                            self.label[mask], self.layout,
                            None if self.intensity is None else self.intensity[mask])

    def save(self, path: str | Path) -> None:
        arrays = dict(neutral=self.neutral, expression=self.expression, subject=self.subject,
                      label=self.label, layout=np.array(self.layout),
                      format_version=np.array(FORMAT_VERSION))
        if self.intensity is not None:
            arrays["intensity"] = self.intensity
        save_npz(path, arrays)

    @classmethod
    def load(cls, path: str | Path) -> "PairsArchive":
        with open_npz(path, "pairs archive", ("neutral", "expression", "subject", "label", "layout")) as data:
            version = format_version(data["format_version"], path, "a pairs archive") if "format_version" in data else 1
            if version > FORMAT_VERSION:
                raise ValueError(f"pairs format {version} is newer than this Mien reads")
            if len(data["neutral"]) == 0:
                raise ValueError("the archive holds no pairs")
            return cls(data["neutral"], data["expression"], data["subject"], data["label"],
                       str(data["layout"]), data["intensity"] if "intensity" in data else None)

    @staticmethod
    def concatenate(archives: list["PairsArchive"]) -> "PairsArchive":
        layouts = {a.layout for a in archives}
        if len(layouts) != 1:
            raise ValueError(f"cannot join archives of layouts {sorted(layouts)}")
        with_intensity = all(a.intensity is not None for a in archives)
        return PairsArchive(
            np.concatenate([a.neutral for a in archives]),
            np.concatenate([a.expression for a in archives]),
            np.concatenate([a.subject for a in archives]),
            np.concatenate([a.label for a in archives]),
            archives[0].layout,
            np.concatenate([a.intensity for a in archives]) if with_intensity else None,
        )
