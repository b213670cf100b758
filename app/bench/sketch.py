"""Benchmark of the sketch: drawing it, one animation frame, and whole exports.

Targets (issue 5): warp + render of a 512 x 512 frame <= 8 ms; a 48-frame GIF
export <= 2 s.  The face is the bundled sample with its landmarks; the motion is
a simulated surprise transferred onto it (``app.data.simulate.transfer``), so the
figures do not depend on the expression model.  Every figure is measured here.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

import numpy as np


def _sample():
    from app.paths import sample_photo
    from app.images import read_photo
    from app.jobs.landmarks import sample_landmarks

    points, path = sample_landmarks()
    return read_photo(sample_photo()), points, path.name


def _times(fn, args_list) -> list[float]:
    out = []
    for a in args_list:
        t = time.perf_counter()
        fn(a)
        out.append(time.perf_counter() - t)
    return out


def _ms(times) -> dict:
    t = np.asarray(times) * 1000.0
    return {"median_ms": float(np.median(t)), "p99_ms": float(np.percentile(t, 99)), "n": int(len(t))}


def run(quick: bool = False) -> dict:
    from app.sketch.keyframes import there_and_back
    from app.sketch.binding import SketchBinding
    from app.sketch.export import write_gif
    from app.sketch.video import write_mp4
    from app.sketch.extract import sketch_from_photo
    from app.sketch.frames import FrameRenderer
    from app.jobs.sketched import head_view
    from app.data.simulate.transfer import transfer_expression

    load_before = os.getloadavg()[0]          # other jobs on the machine inflate the timings
    photo, neutral, landmarks = _sample()
    t = time.perf_counter()
    sketch = sketch_from_photo(photo, neutral)
    draw_s = time.perf_counter() - t
    t = time.perf_counter()
    binding = SketchBinding().bind(sketch, neutral)
    bind_s = time.perf_counter() - t
    target = transfer_expression(neutral, "surprise", 1.0, seed=0)
    frames = 48
    geometries = there_and_back(neutral, target, frames, 12.0).sample(frames, 12.0)
    view = head_view(neutral, (photo.shape[1], photo.shape[0]), 512)
    repeats = 1 if quick else 5
    sequence = geometries * repeats

    results = {"photo": f"hopper.png 400x440, landmarks {landmarks}",
               "strokes": len(sketch), "vertices": sketch.n_vertices,
               "draw_sketch_s": draw_s, "bind_s": bind_s}
    renderers = {style: FrameRenderer(binding, view, style, photo=photo) for style in ("sketch", "photo", "both")}
    for style, renderer in renderers.items():
        renderer.image(geometries[0])                                 # warm-up (imports, caches)
        results[f"frame_512_{style}"] = _ms(_times(renderer.image, sequence))

    sketch_frames = renderers["sketch"]
    with tempfile.TemporaryDirectory() as tmp:
        gif_times, mp4_times = [], []
        for k in range(1 if quick else 3):
            t = time.perf_counter()
            write_gif((sketch_frames.image(g) for g in geometries), Path(tmp) / f"a{k}.gif", 12.0)
            gif_times.append(time.perf_counter() - t)
            t = time.perf_counter()
            _, codec = write_mp4((sketch_frames.image(g) for g in geometries), Path(tmp) / f"a{k}.mp4", 12.0)
            mp4_times.append(time.perf_counter() - t)
        gif_bytes = (Path(tmp) / "a0.gif").stat().st_size
        mp4_bytes = (Path(tmp) / "a0.mp4").stat().st_size
    results["gif_48_frames_512_sketch"] = {"median_s": float(np.median(gif_times)), "n": len(gif_times),
                                           "bytes": gif_bytes}
    results["mp4_48_frames_512_sketch"] = {"median_s": float(np.median(mp4_times)), "n": len(mp4_times),
                                           "bytes": mp4_bytes, "codec": codec}
    results["load_average_1min"] = {"before": load_before, "after": os.getloadavg()[0]}
    results["targets"] = {
        "frame_512_sketch_le_8ms": results["frame_512_sketch"]["median_ms"] <= 8.0,
        "gif_48_le_2s": results["gif_48_frames_512_sketch"]["median_s"] <= 2.0,
    }
    return results
