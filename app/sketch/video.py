"""MP4 export: H.264 through the ffmpeg binary of ``imageio-ffmpeg``, else OpenCV's ``mp4v``.

Frames are streamed to the encoder (none are held), and the file is checked before it
replaces anything: the encoder's exit status (ffmpeg reports a full disk only when it fails
to write the file's index at the end), then the file itself, re-opened and its frame count
compared with the frames sent.  A failure removes the temporary file and leaves the earlier
output untouched (``app.atomic.atomic_path``).
"""

from __future__ import annotations

import os
import subprocess
import tempfile
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from app.atomic import atomic_path
from app.runtime import dies_with_this_process

H264_QUALITY_CRF = 15          # x264's constant rate factor (imageio-ffmpeg's quality 7)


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


def check_video(path: Path, frames: int) -> None:
    """Raise ``OSError`` unless ``path`` opens as a video of ``frames`` frames."""
    import cv2

    capture = cv2.VideoCapture(str(path))
    try:
        if not capture.isOpened():
            raise OSError("the written MP4 cannot be read back (the encoder did not finish it)")
        found = int(round(capture.get(cv2.CAP_PROP_FRAME_COUNT)))
    finally:
        capture.release()
    if found != frames:
        raise OSError(f"the written MP4 holds {found} of the {frames} frames")


def write_mp4(frames: Iterable[np.ndarray], path: str | os.PathLike, fps: float,
              progress: Callable | None = None, codec: str = "auto") -> tuple[int, str]:
    """An MP4 of BGR frames; ``codec`` ``"auto"`` (H.264 if available, else mp4v), ``"h264"`` or
    ``"mp4v"``.  Returns ``(frame count, codec used)``."""
    if codec not in ("auto", "h264", "mp4v"):
        raise ValueError(f"unknown codec {codec!r} (auto, h264, mp4v)")
    use_h264 = codec == "h264" or (codec == "auto" and h264_available())
    if codec == "h264" and not h264_available():
        raise OSError("H.264 needs imageio-ffmpeg's bundled ffmpeg, which is not available here")
    count = [0]
    with atomic_path(path, suffix=".mp4", verify=lambda tmp: check_video(tmp, count[0])) as tmp:
        count[0] = (_ffmpeg_h264 if use_h264 else _opencv_mp4v)(frames, tmp, fps, progress)
    return count[0], ("h264" if use_h264 else "mp4v")


def _frames_of(frames, progress, prepare):
    """Prepared frames (all of one size), ticking ``progress``; ValueError if there are none."""
    shape = None
    count = 0
    for frame in frames:
        data = prepare(frame)
        if shape is None:
            shape = data.shape
        elif data.shape != shape:
            raise ValueError(f"frame {count} is {data.shape[1]} x {data.shape[0]}, the first {shape[1]} x {shape[0]}")
        yield data
        count += 1
        if progress is not None:
            progress(count)
    if shape is None:
        raise ValueError("no frames to write")


def _ffmpeg_h264(frames, tmp: Path, fps: float, progress) -> int:
    import imageio_ffmpeg

    process = None
    count = 0
    with tempfile.TemporaryFile() as log:
        try:
            for rgb in _frames_of(frames, progress, lambda f: np.ascontiguousarray(_even(f[..., :3])[..., ::-1])):
                if process is None:
                    h, w = rgb.shape[:2]
                    command = [imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-hide_banner", "-loglevel", "error",
                               "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r", f"{fps:g}", "-i", "-",
                               "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", str(H264_QUALITY_CRF),
                               "-f", "mp4", str(tmp)]
                    # ffmpeg ends with this process, even killed by SIGKILL (else it would go on
                    # encoding into the temporary file until it read the end of its input).
                    process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                               stderr=log, preexec_fn=dies_with_this_process())
                try:
                    process.stdin.write(rgb.tobytes())
                except BrokenPipeError:
                    break                                  # ffmpeg stopped: its status says why
                count += 1
            if process is not None:
                try:
                    process.stdin.close()
                except BrokenPipeError:
                    pass
                code = process.wait()
        except BaseException:
            if process is not None and process.poll() is None:
                process.kill()
                process.wait()
            raise
        if code != 0:
            log.seek(0)
            lines = [line.strip() for line in log.read().decode(errors="replace").splitlines() if line.strip()]
            raise OSError(f"ffmpeg failed to write the MP4 ({lines[-1] if lines else f'exit status {code}'})")
    return count


def _opencv_mp4v(frames, tmp: Path, fps: float, progress) -> int:
    import cv2

    writer = None
    count = 0
    try:
        for bgr in _frames_of(frames, progress, lambda f: np.ascontiguousarray(_even(f[..., :3]))):
            if writer is None:
                writer = cv2.VideoWriter(str(tmp), cv2.VideoWriter_fourcc(*"mp4v"), float(fps),
                                         (bgr.shape[1], bgr.shape[0]))
                if not writer.isOpened():
                    raise OSError("OpenCV cannot open an mp4v video writer here")
            writer.write(bgr)
            count += 1
    finally:
        if writer is not None:
            writer.release()
    return count
