"""``mien run`` (the editor, or the headless demo without a display) and ``mien demo``."""

from __future__ import annotations

from pathlib import Path


def demo(args) -> int:
    """The headless main job on the bundled sample: landmarks -> presets -> sketch -> exports.

    Writes, into the output folder, an animated GIF and an MP4 of the sample photo going
    neutral -> expression -> neutral for three presets, a picture strip of all six
    presets (sketch and photo warp), and the landmarks it used.  The photo is read and its
    sketch drawn once, for everything.
    """
    import time

    import cv2
    import numpy as np

    from app.animation import default_model
    from app.atomic import atomic_path
    from app.data.pairs import EXPRESSIONS
    from app.data.shapes_io import write_json_shape
    from app.images import read_photo
    from app.jobs.animate import animate_face
    from app.jobs.landmarks import photo_landmarks, sample_landmarks
    from app.jobs.sketched import SketchedFace
    from app.paths import sample_photo
    from app.progress import ProgressBar

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    photo = sample_photo()
    start = time.perf_counter()
    image = read_photo(photo)
    try:
        placement = photo_landmarks(photo, image)
        neutral, source = placement.points, placement.source
    except ValueError as exc:
        neutral, source = sample_landmarks()
        print(f"landmarker unavailable ({exc}); using the sample's landmark file")
    print(f"{photo.name}: face80 landmarks from {source}")
    write_json_shape(out / "landmarks.face80.json", neutral, "face80", source=str(source))
    model = default_model()
    face = SketchedFace.draw(image, neutral)
    written = []
    for label, style, suffix in (("happy", "sketch", ".gif"), ("surprise", "both", ".gif"),
                                 ("sadness", "photo", ".mp4")):
        target = out / f"{photo.stem}_{label}{suffix}"
        bar = ProgressBar(24, f"{label:9s}")
        info = animate_face(face, target, label, frames=24, fps=12, size=384, style=style, model=model,
                            progress=bar)
        bar.close()
        written.append(f"{target} ({info['frames']} frames{', ' + info['codec'] if 'codec' in info else ''})")
    # All six presets side by side: sketch above, photo warp below.
    faces = [neutral] + [model.expression(neutral, label) for label in EXPRESSIONS]
    rows = [np.hstack([np.asarray(f)[..., :3] for f in face.frames(faces, style, 256)])
            for style in ("sketch", "photo")]
    strip = np.vstack(rows)
    for k, label in enumerate(("neutral",) + EXPRESSIONS):
        cv2.putText(strip, label, (8 + 256 * k, 20), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (40, 40, 40), 1, cv2.LINE_AA)
    target = out / "presets.png"
    with atomic_path(target) as tmp:
        cv2.imwrite(str(tmp), strip)
    written.append(f"{target} (the six presets, sketch and photo warp)")
    print("wrote:\n  " + "\n  ".join(written))
    print(f"done in {time.perf_counter() - start:.1f} s")
    return 0


def run(args) -> int:
    from app.display import display_problem

    problem = display_problem()
    if problem:
        print(f"no display ({problem}): running the headless demo instead of the editor")
        return demo(args)
    from app.paths import sample_photo
    from app.ui.app import main

    return main(str(sample_photo()))
