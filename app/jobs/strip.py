"""The documentation's picture strip: the bundled sample, neutral -> happy -> surprise -> sadness.

One row per style (the sketch, the warped photo, the sketch's lines over it),
one column per expression, captioned.  The expressions come from the shipped
expression model (``app.animation.default_model``), or with ``--simulated``
from the simulator's motion moved onto the sample (``app.data.simulate.transfer``).
The landmarks are the landmarker's ``hopper.face80.json`` when present, else
the hand-marked ``hopper.hand.face80.json``.

Regenerate (one command)::

    .venv/bin/python -m app.jobs.strip              # writes docs/img/sketch_strip.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from app.paths import PROJECT_ROOT, sample_photo
from app.jobs.landmarks import sample_landmarks

LABELS = ("neutral", "happy", "surprise", "sadness")


def strip_geometries(neutral: np.ndarray, simulated: bool = False, intensity: float = 1.0) -> dict:
    """Label -> face geometry for the strip's columns."""
    out = {"neutral": np.asarray(neutral, dtype=float)}
    if simulated:
        from app.data.simulate.transfer import transfer_expression

        for label in LABELS[1:]:
            out[label] = transfer_expression(neutral, label, intensity, seed=3)
        return out
    from app.animation import default_model

    model = default_model()
    for label in LABELS[1:]:
        out[label] = np.asarray(model.expression(neutral, label, intensity), dtype=float)
    return out


def make_strip(photo: np.ndarray, neutral: np.ndarray, geometries: dict, tile: int = 256,
               styles=("sketch", "photo", "both")) -> np.ndarray:
    """A captioned grid: a row per style, a column per geometry (BGR uint8)."""
    import cv2

    from app.jobs.sketched import SketchedFace

    face = SketchedFace.draw(photo, neutral)
    rows = [np.hstack(list(face.frames(geometries.values(), style, tile))) for style in styles]
    grid = np.vstack(rows)
    caption = np.full((28, grid.shape[1], 3), 255, np.uint8)
    for k, label in enumerate(geometries):
        size = cv2.getTextSize(label, cv2.FONT_HERSHEY_SIMPLEX, 0.6, 1)[0]
        x = k * tile + (tile - size[0]) // 2
        cv2.putText(caption, label, (x, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (40, 40, 40), 1, cv2.LINE_AA)
    return np.vstack([caption, grid])


def main(argv=None) -> int:
    import cv2

    from app.atomic import atomic_path
    from app.images import read_photo

    parser = argparse.ArgumentParser(prog="python -m app.jobs.strip", description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default=str(PROJECT_ROOT / "docs" / "img" / "sketch_strip.png"))
    parser.add_argument("--simulated", action="store_true",
                        help="simulated motion moved onto the sample instead of the expression model")
    parser.add_argument("--tile", type=int, default=256, help="size of one picture (default 256)")
    args = parser.parse_args(argv)
    photo = read_photo(sample_photo())
    neutral, source = sample_landmarks()
    strip = make_strip(photo, neutral, strip_geometries(neutral, args.simulated), args.tile)
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(args.output) as tmp:
        if not cv2.imwrite(str(tmp), strip):
            raise OSError(f"could not write {args.output}")
    motion = "simulated motion" if args.simulated else "the expression model"
    print(f"wrote {args.output} (landmarks {source.name}, expressions from {motion})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
