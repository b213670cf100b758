"""Are a photo's own teeth still its own at an expression's apex?  (issue 27's second target)

For every photo of a folder whose mouth is open with teeth showing at rest (the lips at least 6 %
of the mouth's width apart, and at least 15 % of the opening light and nearly grey: teeth), the
frame of the photo style at the apex of Happy and of Surprise (the shipped model) is compared
with the photo's own mouth where its teeth should be: the band under the new upper inner lip as
deep as the upper half of the photo's opening, against the photo's pixels under its upper inner
lip, column by column from corner to corner (unstretched).  Printed: the mean absolute grey
difference over that band, now and with the mouth painted as before (``--painted-as-before``: the
photo's opening stretched by the warp and painted over).  ``--show OUT.png`` writes the first
eight such faces (photo, Happy, Surprise) for a person to look at -- outside the repository when
the photos are internal data.

    python scripts/own_teeth.py ../shared/data/ibug68-helen-train [--jobs 2] [--show /tmp/teeth.png]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

SIZE = 512
UPPER = (72, 73, 74, 75, 76)


def _teeth_show(image: np.ndarray, neutral: np.ndarray) -> bool:
    import cv2

    mask = np.zeros(image.shape[:2], np.uint8)
    cv2.fillPoly(mask, [np.round(neutral[72:80]).astype(np.int32)], 1)
    inside = image[mask.astype(bool)].astype(float)
    if len(inside) < 30:
        return False
    grey = inside.mean(1)
    light = grey > np.percentile(image[..., 1], 60)
    plain = (inside.max(1) - inside.min(1)) < 0.35 * np.maximum(grey, 1)
    return float(np.mean(light & plain)) >= 0.15


def measure(photo_path: str, as_before: bool = False, keep: bool = False) -> dict | None:
    import cv2

    from app.animation import default_model
    from app.images import read_photo
    from app.jobs.landmarks import photo_landmarks
    from app.jobs.sketched import SketchedFace
    from app.sketch.own_mouth import OwnMouth

    try:
        image = read_photo(photo_path)
        neutral = photo_landmarks(photo_path, image).points
        face = SketchedFace.draw(image, neutral)
    except (ValueError, OSError):
        return None
    renderer = face.renderer("photo", SIZE)
    if renderer.rest_gap < 0.06 or not _teeth_show(image, neutral):
        return None
    if as_before:
        renderer.rest_gap, renderer.own_mouth = 0.0, None
    own = OwnMouth(image, neutral)
    grey = lambda im: cv2.cvtColor(im, cv2.COLOR_BGR2GRAY).astype(np.float32)   # noqa: E731
    row = {"photo": Path(photo_path).name, "rest_gap": renderer.rest_gap}
    frames = [cv2.warpAffine(image, np.array([[renderer.view.scale, 0, renderer.view.offset[0]],
                                              [0, renderer.view.scale, renderer.view.offset[1]]]),
                             renderer.view.size)]
    for label in ("happy", "surprise"):
        g = np.asarray(default_model().expression(neutral, label, 1.0))
        frame = renderer.image(g)
        box = (0, 0) + renderer.view.size
        expected, _, _ = own.layer(box, g, renderer.view, 0.6)
        new = renderer.view.apply(g)
        rest_half = 0.5 * renderer.rest_gap * np.ptp(new[60:72, 0])      # the upper half's depth, roughly
        xs = np.arange(box[2], dtype=float)
        order = np.argsort(new[list(UPPER), 0])
        up = np.interp(xs, new[list(UPPER), 0][order], new[list(UPPER), 1][order])
        ys = np.arange(box[3], dtype=float)[:, None]
        inside = (xs >= new[72, 0] + 2) & (xs <= new[76, 0] - 2)
        band = (ys >= up + 1) & (ys <= up + max(2.0, 0.8 * rest_half)) & inside[None, :]
        row[label] = float(np.abs(grey(frame) - grey(expected))[band].mean()) if band.any() else None
        frames.append(frame)
    if keep:
        c = renderer.view.apply(neutral[60:80]).mean(0).astype(int)
        row["tiles"] = [f[max(0, c[1] - 60):c[1] + 60, max(0, c[0] - 100):c[0] + 100] for f in frames]
    return row


def main(argv=None) -> int:
    from concurrent.futures import ProcessPoolExecutor

    from app.runtime import configure_process

    configure_process()
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folder")
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--painted-as-before", action="store_true")
    p.add_argument("--show", default=None, help="write eight of the faces to this PNG")
    args = p.parse_args(argv)
    photos = sorted(str(f) for f in Path(args.folder).iterdir() if f.suffix.lower() in (".jpg", ".jpeg", ".png"))
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = [r for r in pool.map(measure, photos, [args.painted_as_before] * len(photos),
                                    [bool(args.show)] * len(photos), chunksize=8) if r]
    print(f"{len(rows)} of {len(photos)} photos show teeth in an open mouth; painted as before: "
          f"{args.painted_as_before}")
    for label in ("happy", "surprise"):
        d = np.array([r[label] for r in rows if r.get(label) is not None])
        print(f"{label}: the band under the upper lip against the photo's own teeth: mean {d.mean():.1f}, "
              f"median {np.median(d):.1f}, p90 {np.percentile(d, 90):.1f} grey levels")
    if args.show and rows:
        import cv2

        tiles = [np.hstack([cv2.resize(t, (200, 120)) for t in r["tiles"]]) for r in rows[:8]]
        cv2.imwrite(args.show, np.vstack(tiles))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
