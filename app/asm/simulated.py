"""The default model's training set: rendered simulated faces, with the detector run on each render.

Two renderers draw the faces: the 2-D painter (``app/data/simulate/render``:
anthropometric people painted on a warped layer) and the 3-D one
(``app/data/simulate/render3d``: heads of the ICT kit rasterised and shaded;
it needs the full kit, see ``app/data/simulate/ict/basis.py``).  ``share_3d``
of the faces, spread evenly over the set, come from the 3-D renderer.

Face ``i`` of a set is rendered from its own random stream (spawned from the
seed and, for the 3-D renders, the renderer's tag), so a set is the same
whatever the number of worker processes -- or of machines: ``mapper`` runs the
renders elsewhere (``app.jobs.cluster.ordered_map``, a Dask cluster) -- and its 2-D
faces are those of a 2-D-only set of the same seed.
"""

from __future__ import annotations

import numpy as np

from app.asm.detect import default_detector
from app.asm.train import match_detection

# Outer-eye-corner distance of the renders.  The search frame uses 72 px, and most photos hold
# larger faces (300-W crops ~120 px): mostly render larger, so the frame sees sharp downscaled
# detail as it does in photos, sometimes smaller (a small face in a big picture).
EYE_CORNER_PX = (60.0, 160.0)
RENDER_3D_STREAM = 3          # the 3-D renders' streams are [seed, index, this]
# The shipped model's share of 3-D renders: of 1000-face sets with 0.5, 0.75 and all 3-D, 0.75
# measured best on HELEN and MUCT together (docs/benchmarks.md, the landmarker's sixth-session record).
DEFAULT_SHARE_3D = 0.75


def _single_threaded() -> None:
    import cv2

    cv2.setNumThreads(1)


def is_3d(index: int, share_3d: float) -> bool:
    """Whether face ``index`` of a set is a 3-D render: ``share_3d`` of the faces, evenly spread
    (the first ``k`` faces hold ``round(k * share_3d)`` of them; rounded, as 0.29 * 100 is 28.999...)."""
    def before(k: int) -> int:
        return int(np.floor(k * share_3d + 0.5))

    return before(index + 1) > before(index)


def _render_one(args):
    import cv2

    seed, index, three_d = args
    if three_d:
        from app.data.simulate.render3d.photo import render_head

        rng = np.random.default_rng(np.random.SeedSequence([seed, index, RENDER_3D_STREAM]))
        r = render_head(rng, eye_corner_px=float(rng.uniform(*EYE_CORNER_PX)))
    else:
        from app.data.simulate.render import render_face

        rng = np.random.default_rng(np.random.SeedSequence([seed, index]))
        r = render_face(rng, eye_corner_px=float(rng.uniform(*EYE_CORNER_PX)))
    grey = cv2.cvtColor(r.image, cv2.COLOR_BGR2GRAY)
    detection = match_detection(default_detector().detect(grey), r.points)
    return grey, r.points, detection, r.meta


def render_training_set(count: int, seed: int = 0, jobs: int = 1, progress=None, share_3d: float = 0.0,
                        mapper=None):
    """``(greys, shapes, detections, metas)`` of ``count`` renders (detection None where it missed).

    ``mapper(render, tasks)``: where the renders are made instead of ``jobs`` local processes,
    yielding the renders in the tasks' order."""
    if count < 10:
        raise ValueError(f"--count must be at least 10, got {count}")
    if not 0.0 <= share_3d <= 1.0:
        raise ValueError(f"the share of 3-D renders must be between 0 and 1, got {share_3d}")
    if share_3d > 0:
        from app.data.simulate.ict.basis import load_full_kit

        try:
            load_full_kit()       # a missing kit is one clear error here, not one per worker
        except ValueError as exc:
            raise ValueError(f"{exc} (the 3-D renders need the full ICT kit; --share-3d 0 trains on the "
                             "2-D renders alone)") from None
    tasks = [(seed, i, is_3d(i, share_3d)) for i in range(count)]
    out = []
    if mapper is not None:
        for k, item in enumerate(mapper(_render_one, tasks)):
            out.append(item)
            if progress and (k + 1) % 200 == 0:
                progress(f"rendered {k + 1}/{count} faces")
    elif jobs > 1:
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


def train_simulated(count: int = 3000, seed: int = 0, jobs: int = 1, progress=None,
                    share_3d: float = DEFAULT_SHARE_3D, mapper=None,
                    **train_kwargs):
    """The default landmarker: trained on ``count`` renders only, ``share_3d`` of them 3-D
    (rendered by ``mapper`` when given: ``render_training_set``)."""
    from app.asm.landmarker import Landmarker

    greys, shapes, detections, _ = render_training_set(count, seed, jobs, progress, share_3d, mapper)
    found = sum(d is not None for d in detections)
    info = {"training": "simulated renders", "count": count, "seed": seed, "detected": found,
            "share_3d": share_3d}
    return Landmarker.train(greys, shapes, "face80", detections=detections, progress=progress, seed=seed,
                            info=info, **train_kwargs)
