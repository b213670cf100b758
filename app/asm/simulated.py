"""The default model's training set: rendered simulated faces, with the detector run on each render.

Face ``i`` of a set is rendered from its own random stream (spawned from the
seed), so a set is the same whatever the number of worker processes.
"""

from __future__ import annotations

import numpy as np

from app.asm.detect import default_detector
from app.data.simulate.render import render_face
from app.asm.train import match_detection

# Outer-eye-corner distance of the renders.  The search frame uses 72 px, and most photos hold
# larger faces (300-W crops ~120 px): mostly render larger, so the frame sees sharp downscaled
# detail as it does in photos, sometimes smaller (a small face in a big picture).
EYE_CORNER_PX = (60.0, 160.0)


def _single_threaded() -> None:
    import cv2

    cv2.setNumThreads(1)


def _render_one(args):
    import cv2

    seed, index = args
    rng = np.random.default_rng(np.random.SeedSequence([seed, index]))
    r = render_face(rng, eye_corner_px=float(rng.uniform(*EYE_CORNER_PX)))
    grey = cv2.cvtColor(r.image, cv2.COLOR_BGR2GRAY)
    detection = match_detection(default_detector().detect(grey), r.points)
    return grey, r.points, detection, r.meta


def render_training_set(count: int, seed: int = 0, jobs: int = 1, progress=None):
    """``(greys, shapes, detections, metas)`` of ``count`` renders (detection None where it missed)."""
    if count < 10:
        raise ValueError(f"--count must be at least 10, got {count}")
    tasks = [(seed, i) for i in range(count)]
    out = []
    if jobs > 1:
        import multiprocessing as mp
        import os

        # One thread per worker: the workers are the parallelism (spawned children read these
        # before importing NumPy and OpenCV).
        for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ.setdefault(var, "1")
        with mp.get_context("spawn").Pool(jobs, initializer=_single_threaded) as pool:
            for k, item in enumerate(pool.imap(_render_one, tasks, chunksize=8)):
                out.append(item)
                if progress and (k + 1) % 200 == 0:
                    progress(f"rendered {k + 1}/{count} faces")
    else:
        for k, t in enumerate(tasks):
            out.append(_render_one(t))
            if progress and (k + 1) % 200 == 0:
                progress(f"rendered {k + 1}/{count} faces")
    greys = [o[0] for o in out]
    shapes = np.array([o[1] for o in out])
    return greys, shapes, [o[2] for o in out], [o[3] for o in out]


def train_simulated(count: int = 3000, seed: int = 0, jobs: int = 1, progress=None, **train_kwargs):
    """The default landmarker: trained on ``count`` renders only."""
    from app.asm.landmarker import Landmarker

    greys, shapes, detections, _ = render_training_set(count, seed, jobs, progress)
    found = sum(d is not None for d in detections)
    info = {"training": "simulated renders", "count": count, "seed": seed, "detected": found}
    return Landmarker.train(greys, shapes, "face80", detections=detections, progress=progress, seed=seed,
                            info=info, **train_kwargs)
