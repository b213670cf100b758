"""The fuzz corpus's options and sketches: every count and size out of its limit, malformed values,
and SVG sketches too large or out of range (issue 29).

``write_inputs(folder)`` writes the few files they need into ``folder``; ``cases(folder)`` returns
``(name, argv, expected)``: each run must end in exit status 2 with one line on stderr that
contains ``expected`` (the option and its limit, from ``app.limits``), quickly -- the limit is
checked before any work.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from app import limits

DIGITS_5000 = "9" * 5000             # Python refuses to convert more than 4300 digits to an int

# Fragments of Python's and NumPy's own messages: none may reach the user.
RAW_FRAGMENTS = ("could not convert", "cannot reshape", "unexpected keyword", "operand", "invalid literal",
                 "object of type", "NoneType", "index out of bounds", "Exceeds the limit", "RuntimeWarning",
                 "Traceback", "[Errno", "int too big", "cannot convert float", "expected non-negative",
                 "invalid int value", "invalid float value", "usage:")


def _whole(name, lo, hi):
    return f"{name} must be a whole number between {lo} and {hi}"


def _pairs(folder: Path) -> Path:
    """A small valid pairs archive: six people, one smile each, from the sample's landmarks."""
    from app.data.pairs import PairsArchive
    from app.jobs.landmarks import sample_landmarks

    rng = np.random.default_rng(29)
    base = sample_landmarks()[0]
    neutral = np.stack([base + rng.normal(0, 2, base.shape) for _ in range(6)])
    expression = neutral + rng.normal(0, 1, neutral.shape)
    path = folder / "pairs.npz"
    PairsArchive(neutral, expression, np.arange(6), np.array(["happy"] * 6), "face80").save(path)
    return path


_SVG = '<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}">{body}</svg>'


def _random_path(n: int) -> str:
    xy = np.random.default_rng(7).uniform(100, 300, (n, 2))
    return "M200 200 " + " ".join(f"L{x:.1f} {y:.1f}" for x, y in xy)


# SVG sketches over a limit or out of range: (file name, text maker, what the refusal says).
SKETCHES = {
    # 16 MB of one path: 29 s and 520 MB to animate before the file's size was checked first.
    "huge": ("huge.svg", lambda: _SVG.format(w=400, h=440, body='<path d="M200 200 ' + "L123.4 234.5 " * 1_250_000
                                                         + '" stroke="black"/>'),
             f"at most {limits.MAX_SVG_BYTES / 1e6:.1f} MB"),
    "elements": ("elements.svg", lambda: _SVG.format(w=400, h=440, body='<line x1="1" y1="2" x2="3" y2="4" '
                                                     'stroke="black"/>' * (limits.MAX_SVG_ELEMENTS + 10)),
                 f"more than {limits.MAX_SVG_ELEMENTS} elements"),
    "points": ("points.svg", lambda: _SVG.format(w=400, h=440, body=f'<path d="{_random_path(limits.MAX_SVG_POINTS + 5)}" '
                                                 'stroke="black"/>'), f"more than {limits.MAX_SVG_POINTS} points"),
    "curves": ("curves.svg", lambda: _SVG.format(w=400, h=440, body='<path d="M200 200 ' + "c1 1 2 2 3 0 "
                                                 * limits.MAX_SVG_POINTS + '" stroke="black"/>'),
               f"more than {limits.MAX_SVG_POINTS} points"),
    "colour": ("colour.svg", lambda: _SVG.format(w=400, h=440, body='<path d="M0 0 L10 10" stroke="rgb(x,1,2)"/>'),
               "no strokes"),
    "width": ("width.svg", lambda: _SVG.format(w="1e400", h=440, body='<path d="M0 0 L10 10" stroke="black"/>'),
              "its width inf is not a picture's size"),
    "overflow": ("overflow.svg", lambda: _SVG.format(w=400, h=440, body='<path transform="scale(1e300)" '
                                                     'd="M0 0 L1e300 1e300" stroke="black"/>'), "out of range"),
    "photo size": ("photo_size.svg", lambda: _SVG.format(w=400, h=440, body='<path d="M0 0 L10 10" stroke="black"/>')
                   .replace("<svg ", '<svg data-mien-view="1 0 0" data-mien-photo-size="1e400 5" '),
                   "data-mien-photo-size"),
    "widths": ("widths.svg", lambda: _SVG.format(w=400, h=440, body='<g data-mien-points="1 2 3 4" '
                                                 'data-mien-widths="1e400 1"/>'), "widths out of range"),
    "a folder": ("a_folder.svg", None, "is a folder"),
}


def _session_doc() -> dict:
    """A session asking for an export at 1e-300 frames per second ("int too big to convert")."""
    from app.jobs.landmarks import sample_landmarks

    neutral = sample_landmarks()[0].round(2).tolist()
    return {"format": "mien-session", "format_version": 1,
            "photo": {"path": "face.png", "sha256": "0" * 64, "width": 400, "height": 440},
            "layout": "face80", "landmarks": {"source": "fuzz", "neutral": neutral},
            "keyframes": [{"name": "a", "duration": 0.2, "method": "map-mp", "preset": None, "controls": [],
                           "face": neutral}],
            "settings": {"export_fps": 1e-300, "export_size": 32}}


def write_inputs(folder: Path) -> None:
    """The files the runs of ``cases(folder)`` read: a photo (also alone in ``photos/``), a pairs
    archive, a session, the SVG sketches."""
    import shutil

    from app.paths import sample_photo

    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(sample_photo(), folder / "face.png")
    (folder / "photos").mkdir(exist_ok=True)
    shutil.copy(sample_photo(), folder / "photos" / "face.png")
    (folder / "out").mkdir(exist_ok=True)
    _pairs(folder)
    (folder / "slow.mien.json").write_text(json.dumps(_session_doc()), encoding="utf-8")
    for file_name, text, _ in SKETCHES.values():
        if text is None:
            (folder / file_name).mkdir(exist_ok=True)
        else:
            (folder / file_name).write_text(text(), encoding="utf-8")


def cases(folder: Path) -> list[tuple[str, list[str], str]]:
    """The runs on the files of ``write_inputs(folder)``, each with the fragment its one line must hold."""
    photo, photos = folder / "face.png", folder / "photos"
    pairs, out = str(folder / "pairs.npz"), str(folder / "out")
    ev = ["evaluate", "--pairs", pairs, "--methods", "tps"]
    sim = ["data", "simulate", "-o", f"{out}/sim.npz"]
    train = ["asm", "train", "--simulated", "-o", f"{out}/m.npz"]
    anim = ["animate", str(photo), "--expression", "happy", "-o", f"{out}/a.gif"]
    L = limits
    runs = [
        ("evaluate --wild 1e9", ev + ["--wild", "1000000000"], _whole("--wild", 0, L.MAX_WILD_DRAGS)),
        ("evaluate --wild -1", ev + ["--wild", "-1"], _whole("--wild", 0, L.MAX_WILD_DRAGS)),
        ("evaluate --wild 5000 digits", ev + ["--wild", DIGITS_5000], "(5000 characters)"),
        ("evaluate --seed -1", ev + ["--wild", "2", "--seed", "-1"], _whole("--seed", 0, L.MAX_SEED)),
        ("evaluate --controls 0", ev + ["--controls", "0"], f"whole number between 1 and {L.MAX_CONTROLS}"),
        ("evaluate --controls 5000 digits", ev + ["--controls", DIGITS_5000], "--controls must be"),
        ("evaluate --controls 16", ev + ["--controls", "16"], "--controls must be between 1 and 15"),
        ("evaluate --controls superscript", ev + ["--controls", "²"], "no control set '²'"),
        ("evaluate --folds 1", ev + ["--folds", "1"], f"whole number between 2 and {L.MAX_FOLDS}"),
        ("evaluate --folds x", ev + ["--folds", "x"], "--folds must be 'subject' or"),
        ("evaluate --folds 1e6", ev + ["--folds", "1000000"], f"whole number between 2 and {L.MAX_FOLDS}"),
        ("evaluate --methods ,", ev[:-2] + ["--methods", ","], "--methods names no method"),
        ("evaluate --limit 0", ["evaluate", "--actions", str(photos), "--limit", "0"],
         _whole("--limit", 1, L.MAX_PHOTOS)),
        ("simulate --people -1", sim + ["--people", "-1"], _whole("--people", 1, L.MAX_SIMULATED_PEOPLE)),
        ("simulate --people 1e9", sim + ["--people", "1000000000"], _whole("--people", 1, L.MAX_SIMULATED_PEOPLE)),
        ("simulate --seed -1", sim + ["--seed", "-1"], _whole("--seed", 0, L.MAX_SEED)),
        ("simulate --seed 2**70", sim + ["--seed", str(2 ** 70)], _whole("--seed", 0, L.MAX_SEED)),
        ("simulate 20000 intensities", sim + ["--intensities", ",".join(["0.5"] * 20000)],
         f"--intensities: at most {L.MAX_INTENSITIES} numbers"),
        ("simulate --intensities x", sim + ["--intensities", "0.5,x"], "--intensities must be comma-separated"),
        ("simulate --intensities nan", sim + ["--intensities", "nan"], "each above 0 and at most 1.5"),
        ("simulate --intensities 0", sim + ["--intensities", "0"], "each above 0 and at most 1.5"),
        ("simulate too many pairs", sim + ["--people", "5000"], f"at most {L.MAX_SIMULATED_PAIRS}"),
        ("calibrate --people 0", ["data", "calibrate", "--ar", str(folder), "--people", "0"],
         _whole("--people", 1, L.MAX_SIMULATED_PEOPLE)),
        ("calibrate --seed -1", ["data", "calibrate", "--ar", str(folder), "--seed", "-1"],
         _whole("--seed", 0, L.MAX_SEED)),
        ("show --max 0", ["data", "show", pairs, "-o", f"{out}/s.png", "--max", "0"],
         _whole("--max", 1, L.MAX_SHOWN_PAIRS)),
        ("show --max 1e9", ["data", "show", pairs, "-o", f"{out}/s.png", "--max", "1000000000"],
         _whole("--max", 1, L.MAX_SHOWN_PAIRS)),
        ("asm train --count 5", train + ["--count", "5"],
         _whole("--count", L.MIN_TRAINING_FACES, L.MAX_TRAINING_FACES)),
        ("asm train --count 1e9", train + ["--count", "1000000000"],
         _whole("--count", L.MIN_TRAINING_FACES, L.MAX_TRAINING_FACES)),
        ("asm train --jobs 0", train + ["--jobs", "0"], _whole("--jobs", 1, L.MAX_JOBS)),
        ("asm train --jobs 10000", train + ["--jobs", "10000"], _whole("--jobs", 1, L.MAX_JOBS)),
        ("asm train --seed -1", train + ["--seed", "-1"], _whole("--seed", 0, L.MAX_SEED)),
        ("asm train --share-3d nan", train + ["--share-3d", "nan"], "--share-3d must be between 0 and 1"),
        ("asm evaluate --folds -1", ["asm", "evaluate", "--images", str(photos), "--folds", "-1"],
         _whole("--folds", 0, L.MAX_FOLDS)),
        ("asm evaluate --limit 0", ["asm", "evaluate", "--images", str(photos), "--limit", "0"],
         _whole("--limit", 1, L.MAX_PHOTOS)),
        ("landmark DIR --jobs 0", ["landmark", str(photos), "-o", f"{out}/lm/", "--jobs", "0"],
         _whole("--jobs", 1, L.MAX_JOBS)),
        ("landmark DIR --jobs 10000", ["landmark", str(photos), "-o", f"{out}/lm/", "--jobs", "10000"],
         _whole("--jobs", 1, L.MAX_JOBS)),
        ("animate DIR --jobs 5000 digits", ["animate", str(photos), "--expression", "happy", "-o", f"{out}/an/",
                                            "--jobs", DIGITS_5000], "--jobs must be a whole number"),
        ("animate --frames 0", anim + ["--frames", "0"], _whole("--frames", 1, L.MAX_FRAMES)),
        ("animate --frames 1e9", anim + ["--frames", "1000000000"], _whole("--frames", 1, L.MAX_FRAMES)),
        ("animate --frames x", anim + ["--frames", "x"], _whole("--frames", 1, L.MAX_FRAMES)),
        ("animate 10000 frames of 8192 px", anim + ["--frames", "10000", "--size", "8192"], "too much for one export"),
        ("animate --fps 0", anim + ["--fps", "0"], f"--fps must be between {L.MIN_FPS:g} and {L.MAX_FPS:g}"),
        ("animate --fps nan", anim + ["--fps", "nan"], "--fps must be between"),
        ("animate --fps 1e-300", anim + ["--fps", "1e-300"], "--fps must be between"),
        ("animate --fps 1e300", anim + ["--fps", "1e300"], "--fps must be between"),
        ("animate --size 0", anim + ["--size", "0"], _whole("--size", L.MIN_FRAME_SIDE, L.MAX_FRAME_SIDE)),
        ("animate --size 1.5", anim + ["--size", "1.5"], _whole("--size", L.MIN_FRAME_SIDE, L.MAX_FRAME_SIDE)),
        ("animate --size 1e6", anim + ["--size", "1000000"], _whole("--size", L.MIN_FRAME_SIDE, L.MAX_FRAME_SIDE)),
        ("animate --intensity nan", anim + ["--intensity", "nan"], "--intensity must be between 0 and 2"),
        ("animate --intensity 1e400", anim + ["--intensity", "1e400"], "--intensity must be between 0 and 2"),
        ("animate --intensity -1", anim + ["--intensity", "-1"], "--intensity must be between 0 and 2"),
        ("sketch --size 0", ["sketch", str(photo), "--size", "0", "-o", f"{out}/k.svg"],
         _whole("--size", L.MIN_FRAME_SIDE, L.MAX_FRAME_SIDE)),
        ("sketch --size 5000 digits", ["sketch", str(photo), "--size", DIGITS_5000, "-o", f"{out}/k.svg"],
         "--size must be a whole number"),
        ("edit --size x", ["edit", "--size", "x"], "--size must look like 1280x800"),
        ("edit --size 100x100", ["edit", "--size", "100x100"],
         f"--size's width must be a whole number between {L.MIN_WINDOW[0]} and {L.MAX_WINDOW_SIDE}"),
        ("edit --size huge", ["edit", "--size", f"{DIGITS_5000}x{DIGITS_5000}"], "--size's width"),
        ("model build --variance nan", ["model", "build", "--pairs", pairs, "--variance", "nan", "-o", f"{out}/b.npz"],
         "--variance must be above 0 and at most 1"),
        ("model build --variance 0", ["model", "build", "--pairs", pairs, "--variance", "0", "-o", f"{out}/b.npz"],
         "--variance must be above 0 and at most 1"),
        ("unknown command", ["bogus"], "invalid choice: 'bogus'"),
        ("missing -o", ["animate", str(photo), "--expression", "happy"], "required: -o/--output"),
        ("unknown option", anim + ["--bogus"], "unrecognized arguments: --bogus"),
        ("session at 1e-300 fps", ["animate", "--session", str(folder / "slow.mien.json"), "-o", f"{out}/s.gif"],
         f"export fps must be between {L.MIN_FPS:g}"),
    ]
    for name, (file_name, _, expected) in SKETCHES.items():
        runs.append((f"--sketch {name}", anim + ["--frames", "2", "--size", "32", "--sketch", str(folder / file_name)],
                     expected))
    return runs
