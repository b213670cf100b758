"""``mien bench landmarker``: detection and ASM search time on 640 x 480 photos.

The photos are the bundled sample (hopper) and a few rendered simulated faces,
each placed on a 640 x 480 canvas; every one is fitted repeatedly with the
shipped model.  Figures are wall-clock medians and 90th percentiles per face, and the
search's CPU time (``process_time``), which a busy shared machine disturbs less.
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


def photos(count: int = 4, detector=None) -> list[np.ndarray]:
    """The sample photo and rendered faces on 640 x 480 canvases; renders the detector misses
    are replaced by the next ones (this measures search speed, not detection rate)."""
    import cv2

    from app.asm.detect import FaceDetector
    from app.asm.render import render_face
    from app.paths import sample_photo

    detector = detector or FaceDetector()
    images = [_canvas(cv2.imread(str(sample_photo())))]
    rng = np.random.default_rng(12)
    for _ in range(20 * count):
        if len(images) >= count:
            break
        image = _canvas(render_face(rng, eye_corner_px=110.0).image)
        if detector.detect(cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)):
            images.append(image)
    return images


def run(quick: bool = False) -> dict:
    from app.asm import Landmarker, NoFaceFound
    from app.asm.image import working_image
    from app.asm.reference import ImagePyramid

    lm = Landmarker.default()
    repeats = 3 if quick else 15
    detect, search, total, search_cpu = [], [], [], []
    faces = 0
    second_looks = 0    # fits that looked wrong and took the second look (it is in search_ms)
    for image in photos(2 if quick else 5, lm.detector):
        lm.fit(image)   # warm-up (cascades, caches)
        for _ in range(repeats):
            t0 = time.perf_counter()
            wi = working_image(image)
            detections = lm.detector.detect(wi.grey)
            t1 = time.perf_counter()
            c1 = time.process_time()
            if not detections:
                raise NoFaceFound("benchmark photo without a detected face")
            fit = lm.fit_detection(wi, ImagePyramid(wi.grey), detections[0])
            t2 = time.perf_counter()
            search_cpu.append(1000 * (time.process_time() - c1))
            second_looks += int(fit.second_look)
            detect.append(1000 * (t1 - t0))
            search.append(1000 * (t2 - t1))
            total.append(1000 * (t2 - t0))
        faces += 1

    def stats(xs):
        return {"median": float(np.median(xs)), "p90": float(np.percentile(xs, 90))}

    return {"image": "640x480", "photos": faces, "fits": len(total), "detect_ms": stats(detect),
            "search_ms": stats(search), "search_cpu_ms": stats(search_cpu), "detect_plus_search_ms": stats(total), "second_looks": second_looks}
