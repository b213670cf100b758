"""Does the photo style show a face at rest as the photo shows it?  (issue 27's first target)

For every photo of a folder: the landmarks by the policy every command follows (the shipped
landmarker), the sketch drawn and bound as ``mien animate`` does, the frame of the neutral face in
the photo style (``--intensity 0``), and the photo framed by the same view (``head_box``,
``View.framing``).  Printed: the mean absolute grey difference over the mouth's box (its 20 points,
+4 px) and, for comparison, over a box on the cheek; with ``--painted-as-before`` the mouth is
painted as it was before (whenever the lips are 2 % of the mouth's width apart).

    python scripts/mouth_at_rest.py ../shared/data/ibug68-helen-train [--jobs 2] [--limit N]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

MOUTH = list(range(60, 80))
SIZE = 512


def _box_mean(diff: np.ndarray, points: np.ndarray, pad: int) -> float:
    lo = np.maximum(np.floor(points.min(0)).astype(int) - pad, 0)
    hi = np.minimum(np.ceil(points.max(0)).astype(int) + pad + 1, diff.shape[::-1])
    return float(diff[lo[1]:hi[1], lo[0]:hi[0]].mean())


def measure(photo_path: str, as_before: bool = False) -> dict:
    import cv2

    from app.images import read_photo
    from app.jobs.landmarks import photo_landmarks
    from app.jobs.sketched import SketchedFace

    try:
        image = read_photo(photo_path)
        neutral = photo_landmarks(photo_path, image).points
        face = SketchedFace.draw(image, neutral)
        renderer = face.renderer("photo", SIZE)
        if as_before:
            renderer.rest_gap = 0.0
        frame = renderer.image(neutral)
    except (ValueError, OSError) as exc:
        return {"photo": Path(photo_path).name, "error": str(exc)[:120]}
    view = renderer.view
    affine = np.array([[view.scale, 0, view.offset[0]], [0, view.scale, view.offset[1]]])
    framed = cv2.warpAffine(image, affine, view.size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    grey = lambda im: cv2.cvtColor(im, cv2.COLOR_BGR2GRAY).astype(np.float32)   # noqa: E731
    diff = np.abs(grey(frame) - grey(framed))
    shown = view.apply(neutral)
    cheek = np.vstack([shown[[2, 3]], shown[[31]]]) if len(shown) > 31 else shown[:3]
    return {"photo": Path(photo_path).name, "mouth": _box_mean(diff, shown[MOUTH], 4),
            "cheek": _box_mean(diff, cheek, 2), "rest_gap": renderer.rest_gap}


def main(argv=None) -> int:
    from concurrent.futures import ProcessPoolExecutor

    from app.runtime import configure_process

    configure_process()
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folder")
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--limit", type=int, default=0)
    p.add_argument("--painted-as-before", action="store_true")
    p.add_argument("--json", default=None)
    args = p.parse_args(argv)
    photos = sorted(str(f) for f in Path(args.folder).iterdir() if f.suffix.lower() in (".jpg", ".jpeg", ".png"))
    if args.limit:
        photos = photos[:args.limit]
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(measure, photos, [args.painted_as_before] * len(photos), chunksize=8))
    ok = [r for r in rows if "error" not in r]
    mouth = np.array([r["mouth"] for r in ok])
    cheek = np.array([r["cheek"] for r in ok])
    print(f"{len(ok)} photos measured ({len(rows) - len(ok)} failed); painted as before: {args.painted_as_before}")
    print(f"mouth box: mean {mouth.mean():.2f}, median {np.median(mouth):.2f}, p95 {np.percentile(mouth, 95):.2f}, "
          f"max {mouth.max():.2f} grey levels; <= 2: {np.mean(mouth <= 2):.1%}")
    print(f"cheek box (control): mean {cheek.mean():.2f}, max {cheek.max():.2f}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
