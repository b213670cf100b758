"""Writing animations: PNG or SVG frame folders, animated GIF, MP4 -- all atomic.

Every writer builds its output under a temporary name next to the target and
renames it into place only when complete, so an error (a full disk, an encoder
failure, Ctrl-C) leaves neither a half-written file under the final name nor
the temporary behind.  Files go through ``app.atomic.atomic_path``; frame folders
through ``app.sketch.frame_folder`` (a previous folder of the same kind of frames is
replaced as a whole; a folder holding anything else is refused, or with ``overwrite``
gets the frames beside what it holds, nothing of it deleted).

MP4 (``app.sketch.video``) is H.264 (yuv420p, plays everywhere) through the ffmpeg binary
that the ``imageio-ffmpeg`` wheel bundles; where that is unavailable, OpenCV's ``mp4v``.
GIFs are written with Pillow; frame delays are stored in hundredths of a
second, so 12 fps plays at 12.5.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from app.atomic import atomic_path, check_target, write_text
from app.sketch.frame_folder import FRAME_KINDS, check_frame_folder, frame_index, write_frame_folder

EXPORT_FORMATS = ("gif", "mp4", "png", "svg")    # what an export writes: a file, or a folder of frames


def output_kind(output: str | os.PathLike, frame_format: str = "png") -> str:
    """What to write for an output name: ``gif``, ``mp4``, or a ``png``/``svg`` frame folder."""
    text = str(output)
    path = Path(text)
    suffix = path.suffix.lower()
    if frame_format not in FRAME_KINDS:
        raise ValueError(f"unknown frame format {frame_format!r} (png or svg)")
    if suffix in (".gif", ".mp4") and not text.endswith(("/", os.sep)):
        return suffix[1:]                 # even if a folder has that name: refused when written
    if text.endswith(("/", os.sep)) or path.is_dir() or suffix == "":
        return frame_format
    raise ValueError(f"cannot write {output}: use a .gif or .mp4 file, or a folder (ending in /) for frames")


def check_output_folder(output: str | os.PathLike, frame_format: str = "png", overwrite: bool = False,
                        inputs=()) -> None:
    """Fail before any work when the output cannot be written: its folder missing or read-only,
    a read-only file in its place, a folder where a file goes (an existing folder ``out.mp4``),
    a device, a pipe, a socket, one of ``inputs`` or a folder holding one (``app.outputs``),
    a frame folder holding anything but this kind of frames (unless ``overwrite``)."""
    text = str(output)
    target = Path(text.rstrip("/\\") or ".")
    named_as_file = Path(text).suffix.lower() in (".gif", ".mp4", ".png", ".svg", ".jpg", ".jpeg")
    folder_ok = text.endswith(("/", os.sep)) or Path(text).suffix == "" or (target.is_dir() and not named_as_file)
    check_target(target, folder_ok=folder_ok, inputs=inputs)
    if folder_ok:
        check_frame_folder(target, frame_format, overwrite)
        _no_input_among_frames(target, frame_format, inputs)


def _no_input_among_frames(target: Path, frame_format: str, inputs) -> None:
    """An input that is one of the frames the export replaces (``mien animate out/frame_0003.png
    -o out/``) is refused: the export would replace what it is made from."""
    if not target.is_dir():
        return
    for given in inputs:
        if given is not None and frame_index(Path(given).name, frame_format) is not None \
                and Path(given).resolve().parent == target.resolve():
            raise OSError(f"cannot write frames to {target}: the input {given} is one of its frames "
                          "(choose another folder)")


def _tick(progress: Callable | None, i: int) -> None:
    if progress is not None:
        progress(i)


def write_gif(frames: Iterable[np.ndarray], path: str | os.PathLike, fps: float,
              progress: Callable | None = None) -> int:
    """An endlessly looping animated GIF of BGR frames at ``fps``; returns the frame count.

    Streamed: each frame is encoded as it comes and only the previous one is kept, so an
    animation of any length needs the memory of two frames.  After the first, a frame
    stores only the rectangle that changed since the one before (the rest stays on screen,
    disposal 1), as GIF optimisers do: a face animation changes around the face, so most of
    the picture is encoded once.  Encoded with Pillow (a dependency of the pinned
    Matplotlib): OpenCV 5.1's GIF writer quantises even a grey ramp to 20 colours with
    colour casts.  Grey frames (a sketch) get the exact 256-grey palette; colour frames one
    adaptive palette taken from the first frame (the later ones warp the same photo: no
    palette flicker), Floyd-Steinberg dithered.  Frames are written one by one through
    Pillow's ``getheader``/``getdata``, because its ``save_all`` merges identical frames (the
    held expression), and the file must have the frames asked for.
    """
    from PIL import GifImagePlugin

    delay = max(10, int(round(1000.0 / fps / 10.0)) * 10)      # GIF stores hundredths of a second
    count = 0
    with atomic_path(path, suffix=".gif") as tmp:
        with open(tmp, "wb") as fh:
            picture_of = previous = None
            for frame in frames:
                rgb = np.ascontiguousarray(np.asarray(frame)[..., 2::-1])          # BGR(A) -> RGB
                if picture_of is None:
                    picture_of = _gif_pictures(rgb)
                    picture = picture_of(rgb)
                    header, _ = GifImagePlugin.getheader(picture, None, {"loop": 0})
                    for chunk in header:
                        fh.write(chunk)
                else:
                    picture = picture_of(rgb)
                    if picture.size != (previous.shape[1], previous.shape[0]):
                        raise ValueError(f"frame {count} is {picture.size[0]} x {picture.size[1]}, the first "
                                         f"{previous.shape[1]} x {previous.shape[0]}")
                indices = np.asarray(picture)
                box = _changed_box(previous, indices)
                for chunk in GifImagePlugin.getdata(picture.crop(box), offset=box[:2], duration=delay,
                                                    disposal=1):
                    fh.write(chunk)
                previous = indices
                count += 1
                _tick(progress, count)
            if count == 0:
                raise ValueError("no frames to write")
            fh.write(b";")                                      # GIF trailer
            fh.flush()
            os.fsync(fh.fileno())
    return count


def _gif_pictures(first_rgb: np.ndarray):
    """How every frame becomes a GIF picture, decided on the first: grey, or one colour palette."""
    from PIL import Image

    grey = int((first_rgb.max(-1).astype(np.int16) - first_rgb.min(-1)).max()) <= 8
    if grey:
        return lambda rgb: Image.fromarray(rgb).convert("L")
    palette = Image.fromarray(first_rgb).quantize(colors=256, method=Image.Quantize.FASTOCTREE,
                                                   dither=Image.Dither.NONE)
    return lambda rgb: Image.fromarray(rgb).quantize(palette=palette, dither=Image.Dither.FLOYDSTEINBERG)


def _changed_box(previous: np.ndarray | None, current: np.ndarray) -> tuple[int, int, int, int]:
    """(left, top, right, bottom) of the pixels that differ; the whole frame for the first, one
    pixel when nothing changed (a GIF frame cannot be empty)."""
    h, w = current.shape[:2]
    if previous is None:
        return 0, 0, w, h
    changed = previous != current
    rows, cols = np.flatnonzero(changed.any(1)), np.flatnonzero(changed.any(0))
    if not len(rows):
        return 0, 0, 1, 1
    return int(cols[0]), int(rows[0]), int(cols[-1]) + 1, int(rows[-1]) + 1


def write_svg(path: str | os.PathLike, svg_text: str) -> None:
    """One SVG file, atomically."""
    write_text(path, svg_text)


def export(frames: Iterable, output: str | os.PathLike, fps: float, kind: str | None = None,
           progress: Callable | None = None, codec: str = "auto", overwrite: bool = False) -> dict:
    """Write ``frames`` (images, or SVG texts for an svg folder) to ``output``; returns what was written.

    A GIF or MP4 replaces the file of that name; frames go into a folder as
    ``app.sketch.frame_folder`` says (``overwrite``: beside whatever else the folder holds).
    """
    kind = kind or output_kind(output)
    if kind not in EXPORT_FORMATS:
        raise ValueError(f"unknown output kind {kind!r} ({', '.join(EXPORT_FORMATS)})")
    if not np.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps must be positive, got {fps}")
    if kind == "gif":
        n = write_gif(frames, output, fps, progress)
        return {"kind": kind, "frames": n, "path": str(output)}
    if kind == "mp4":
        from app.sketch.video import write_mp4

        n, used = write_mp4(frames, output, fps, progress, codec)
        return {"kind": kind, "frames": n, "path": str(output), "codec": used}
    n = write_frame_folder(frames, output, progress, kind=kind, overwrite=overwrite)
    return {"kind": kind, "frames": n, "path": str(output)}
