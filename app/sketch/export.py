"""Writing animations: PNG or SVG frame folders, animated GIF, MP4 -- all atomic.

Every writer builds its output under a temporary name next to the target and
renames it into place only when complete, so an error (a full disk, an encoder
failure, Ctrl-C) leaves neither a half-written file under the final name nor
the temporary behind.  Files go through ``app.atomic.atomic_path``; folders
through ``atomic_folder`` (a previous frame folder of the same name is replaced
as a whole; a folder holding anything else is never touched).

MP4 is H.264 (yuv420p, plays everywhere) through the ffmpeg binary that the
``imageio-ffmpeg`` wheel bundles; where that is unavailable, OpenCV's ``mp4v``.
GIFs are written with Pillow; frame delays are stored in hundredths of a
second, so 12 fps plays at 12.5.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import tempfile
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from app.atomic import atomic_path, write_text

FRAME_NAME = "frame_{:04d}.{}"
_FRAME_FILE = re.compile(r"frame_\d{4,}\.(png|svg)$")
KINDS = ("png", "svg", "gif", "mp4")


def output_kind(output: str | os.PathLike, frame_format: str = "png") -> str:
    """What to write for an output name: ``gif``, ``mp4``, or a ``png``/``svg`` frame folder."""
    text = str(output)
    path = Path(text)
    suffix = path.suffix.lower()
    if frame_format not in ("png", "svg"):
        raise ValueError(f"unknown frame format {frame_format!r} (png or svg)")
    if text.endswith(("/", os.sep)) or path.is_dir() or suffix == "":
        return frame_format
    if suffix in (".gif", ".mp4"):
        return suffix[1:]
    raise ValueError(f"cannot write {output}: use a .gif or .mp4 file, or a folder (ending in /) for frames")


def _folder_of(output: str | os.PathLike) -> tuple[Path, Path]:
    """``(target without a trailing slash, the folder it goes in)``."""
    target = Path(str(output).rstrip("/\\") or ".")
    return target, (target.parent if str(target.parent) else Path("."))


def check_output_folder(output: str | os.PathLike) -> None:
    """Fail before any work when the output's folder is missing or read-only."""
    _, folder = _folder_of(output)
    if not folder.is_dir():
        raise OSError(f"cannot write {output}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise OSError(f"cannot write {output}: folder {folder} is not writable")


@contextlib.contextmanager
def atomic_folder(target: str | os.PathLike):
    """Yield an empty temporary folder next to ``target``; it becomes ``target`` on success."""
    check_output_folder(target)
    target, parent = _folder_of(target)
    if target.exists() and not target.is_dir():
        raise OSError(f"cannot write frames to {target}: it exists and is not a folder")
    if target.is_dir():
        foreign = [p.name for p in target.iterdir() if not _FRAME_FILE.match(p.name)]
        if foreign:
            raise OSError(f"cannot write frames to {target}: the folder holds other files ({foreign[0]}); "
                          "choose a new or empty folder")
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=parent))
    try:
        yield tmp
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old.", dir=parent))
            os.replace(target, old / "previous")
            os.replace(tmp, target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _tick(progress: Callable | None, i: int) -> None:
    if progress is not None:
        progress(i)


def write_frame_folder(frames: Iterable, folder: str | os.PathLike, progress: Callable | None = None) -> int:
    """Frames as ``frame_0000.png`` (BGR/BGRA arrays) or ``frame_0000.svg`` (SVG text); returns the count."""
    import cv2

    count = 0
    with atomic_folder(folder) as tmp:
        for i, frame in enumerate(frames):
            if isinstance(frame, str):
                (tmp / FRAME_NAME.format(i, "svg")).write_text(frame, encoding="utf-8")
            else:
                name = str(tmp / FRAME_NAME.format(i, "png"))
                if not cv2.imwrite(name, frame):
                    raise OSError(f"could not encode frame {i} as PNG")
            count = i + 1
            _tick(progress, count)
        if count == 0:
            raise ValueError("no frames to write")
    return count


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


def h264_available() -> bool:
    """Whether imageio-ffmpeg's bundled ffmpeg is there to encode H.264."""
    try:
        import imageio_ffmpeg

        return Path(imageio_ffmpeg.get_ffmpeg_exe()).is_file()
    except Exception:  # noqa: BLE001 -- any failure to find the binary means "not available"
        return False


def _even(frame: np.ndarray) -> np.ndarray:
    """Pad to even width and height (yuv420p needs them) by repeating the last row/column."""
    h, w = frame.shape[:2]
    return np.pad(frame, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge") if (h % 2 or w % 2) else frame


def write_mp4(frames: Iterable[np.ndarray], path: str | os.PathLike, fps: float,
              progress: Callable | None = None, codec: str = "auto") -> tuple[int, str]:
    """An MP4 of BGR frames; ``codec`` ``"auto"`` (H.264 if available, else mp4v), ``"h264"`` or
    ``"mp4v"``.  Returns ``(frame count, codec used)``."""
    if codec not in ("auto", "h264", "mp4v"):
        raise ValueError(f"unknown codec {codec!r} (auto, h264, mp4v)")
    use_h264 = codec == "h264" or (codec == "auto" and h264_available())
    if codec == "h264" and not h264_available():
        raise OSError("H.264 needs imageio-ffmpeg's bundled ffmpeg, which is not available here")
    with atomic_path(path, suffix=".mp4") as tmp:
        count = (_mp4_h264 if use_h264 else _mp4_opencv)(frames, tmp, fps, progress)
    return count, ("h264" if use_h264 else "mp4v")


def _encode(frames, progress, prepare, open_writer, write, close) -> int:
    """Feed prepared frames to a writer opened on the first one; returns the frame count."""
    writer = None
    count = 0
    try:
        for i, frame in enumerate(frames):
            data = prepare(frame)
            if writer is None:
                writer = open_writer(data)
            write(writer, data)
            count = i + 1
            _tick(progress, count)
        if writer is None:
            raise ValueError("no frames to write")
    finally:
        if writer is not None:
            close(writer)
    return count


def _mp4_h264(frames, tmp: Path, fps: float, progress) -> int:
    import imageio_ffmpeg

    def feed(writer, data):
        try:
            writer.send(data)
        except (BrokenPipeError, OSError, RuntimeError) as exc:   # the encoder, not the frames
            text = str(exc).strip()
            raise OSError(f"ffmpeg failed while writing the MP4: {text.splitlines()[0] if text else exc!r}") from None

    def start(rgb):
        writer = imageio_ffmpeg.write_frames(str(tmp), (rgb.shape[1], rgb.shape[0]), fps=fps, codec="libx264",
                                             pix_fmt_in="rgb24", pix_fmt_out="yuv420p", macro_block_size=2,
                                             quality=7, ffmpeg_log_level="error")
        feed(writer, None)
        return writer

    return _encode(frames, progress, lambda f: np.ascontiguousarray(_even(f[..., :3])[..., ::-1]),
                   start, feed, lambda w: w.close())


def _mp4_opencv(frames, tmp: Path, fps: float, progress) -> int:
    import cv2

    def start(bgr):
        writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*"mp4v"), float(fps), (bgr.shape[1], bgr.shape[0]))
        if not writer.isOpened():
            raise OSError("OpenCV cannot open an mp4v video writer here")
        return writer

    return _encode(frames, progress, lambda f: np.ascontiguousarray(_even(f[..., :3])), start,
                   lambda w, data: w.write(data), lambda w: w.release())


def write_svg(path: str | os.PathLike, svg_text: str) -> None:
    """One SVG file, atomically."""
    write_text(path, svg_text)


def export(frames: Iterable, output: str | os.PathLike, fps: float, kind: str | None = None,
           progress: Callable | None = None, codec: str = "auto") -> dict:
    """Write ``frames`` (images, or SVG texts for an svg folder) to ``output``; returns what was written."""
    kind = kind or output_kind(output)
    if kind not in KINDS:
        raise ValueError(f"unknown output kind {kind!r} ({', '.join(KINDS)})")
    if not np.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps must be positive, got {fps}")
    if kind == "gif":
        n = write_gif(frames, output, fps, progress)
        return {"kind": kind, "frames": n, "path": str(output)}
    if kind == "mp4":
        n, used = write_mp4(frames, output, fps, progress, codec)
        return {"kind": kind, "frames": n, "path": str(output), "codec": used}
    n = write_frame_folder(frames, output, progress)
    return {"kind": kind, "frames": n, "path": str(output)}
