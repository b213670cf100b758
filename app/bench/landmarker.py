"""``mien bench landmarker``: face detection and ASM search time on 640 x 480 photos.

The photos are the bundled sample (hopper) and four rendered simulated faces
(frozen in ``assets/bench/``), each placed on a 640 x 480 canvas; every one is
fitted repeatedly with the shipped model.  Figures are wall-clock medians and
90th percentiles per face, and the CPU time (``process_time``) of the detection
and of the search, which a busy shared machine disturbs less; ``faces_found``
counts the photos whose face the detector found.
"""

from __future__ import annotations

import time

import numpy as np


def _canvas(image: np.ndarray, size=(640, 480)) -> np.ndarray:
    import cv2

    w, h = size
    s = min(w / image.shape[1], h / image.shape[0], 1.0)
    small = cv2.resize(image, (int(image.shape[1] * s), int(image.shape[0] * s)), interpolation=cv2.INTER_AREA)
    out = np.full((h, w, 3), 127, np.uint8)
    y0, x0 = (h - small.shape[0]) // 2, (w - small.shape[1]) // 2
    out[y0:y0 + small.shape[0], x0:x0 + small.shape[1]] = small
    return out


BENCH_RENDERS = 4     # rendered faces frozen in assets/bench/ beside the sample photo


def render_photos(count: int = BENCH_RENDERS, detector=None) -> list[np.ndarray]:
    """Rendered faces on 640 x 480 canvases; renders the detector misses are replaced by the
    next ones (the bench measures search speed, not detection rate)."""
    import cv2

    from app.asm.detect import default_detector
    from app.data.simulate.render import render_face

    detector = detector or default_detector()
    images = []
    rng = np.random.default_rng(12)
    for _ in range(20 * count):
        if len(images) >= count:
            break
        image = _canvas(render_face(rng, eye_corner_px=110.0).image)
        if detector.detect(cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)):
            images.append(image)
    return images


def freeze_photos(folder=None) -> list:
    """Write ``render_photos()`` to ``assets/bench/`` (PNG).  The bench reads those files, not
    fresh renders, so its inputs stay the same when the renderer changes and timings compare
    across versions (they were frozen on 2026-12-16)."""
    import cv2

    from app.paths import assets_dir

    out = assets_dir() / "bench" if folder is None else folder
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for k, image in enumerate(render_photos()):
        path = out / f"render_{k + 1}.png"
        if not cv2.imwrite(str(path), image):
            raise OSError(f"could not write {path}")
        paths.append(path)
    return paths


def photos(count: int = BENCH_RENDERS + 1) -> list[np.ndarray]:
    """The sample photo and the frozen renders (``assets/bench/``), on 640 x 480 canvases."""
    import cv2

    from app.paths import assets_dir, sample_photo

    files = [sample_photo()] + [assets_dir() / "bench" / f"render_{k + 1}.png" for k in range(BENCH_RENDERS)]
    images = []
    for path in files[:count]:
        image = cv2.imread(str(path))
        if image is None:
            raise ValueError(f"{path}: missing benchmark photo (rebuild with app.bench.landmarker.freeze_photos)")
        images.append(_canvas(image))
    return images


def run(quick: bool = False) -> dict:
    from app.asm import Landmarker, NoFaceFound
    from app.asm.detect import choose_face
    from app.asm.image import working_image
    from app.asm.reference import ImagePyramid

    lm = Landmarker.default()
    repeats = 3 if quick else 15
    detect, search, total, detect_cpu, search_cpu = [], [], [], [], []
    faces = found = 0
    for image in photos(2 if quick else BENCH_RENDERS + 1):
        faces += 1
        try:
            lm.fit(image)   # warm-up (network, caches)
        except NoFaceFound:
            continue        # counted as not found; the bench times the photos whose face was found
        found += 1
        for _ in range(repeats):
            t0, c0 = time.perf_counter(), time.process_time()
            wi = working_image(image)
            detection = choose_face(lm.detector.detect(wi.grey))
            t1, c1 = time.perf_counter(), time.process_time()
            lm.fit_detection(wi, ImagePyramid(wi.grey), detection)
            t2, c2 = time.perf_counter(), time.process_time()
            detect.append(1000 * (t1 - t0))
            detect_cpu.append(1000 * (c1 - c0))
            search.append(1000 * (t2 - t1))
            search_cpu.append(1000 * (c2 - c1))
            total.append(1000 * (t2 - t0))
    if not found:
        raise NoFaceFound("the detector found no face on any benchmark photo")

    def stats(xs):
        return {"median": float(np.median(xs)), "p90": float(np.percentile(xs, 90))}

    return {"image": "640x480", "photos": faces, "faces_found": found, "fits": len(total),
            "detect_ms": stats(detect), "detect_cpu_ms": stats(detect_cpu), "search_ms": stats(search),
            "search_cpu_ms": stats(search_cpu), "detect_plus_search_ms": stats(total)}
