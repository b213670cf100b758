"""Reading a photo file: the one decoder of every command and the editor.

``read_photo(path)`` returns 8-bit BGR pixels, decided the same way for every caller:

* only a regular file is read (a folder, a named pipe or a device is refused before any
  byte is read, so nothing can hang);
* the size is read from the header alone (``FORMATS``) and a picture over ``MAX_PIXELS`` is
  refused before a pixel is decoded (a 20000 x 20000 photo would take gigabytes); a picture
  whose header gives no size is not decoded at all;
* the EXIF orientation of a phone photo is applied, so its pixels are upright;
* 16-bit and float pictures are scaled by their type's range, grey ones become BGR, and a
  transparent background is laid over white (a transparent PNG is not a black one);
* anything unreadable -- an unknown format, a truncated file -- is one ``ValueError``
  sentence naming the file.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
import threading
from pathlib import Path

import numpy as np

from app.limits import MAX_DECODED_BYTES, MAX_PIXELS

# What the header alone sizes (Pillow) and OpenCV then decodes; OpenCV's Radiance HDR and PFM
# have no header reader here, and photos of faces do not come in them.
FORMATS = ("PNG", "JPEG", "WebP", "BMP", "TIFF", "GIF", "AVIF", "PPM/PGM", "Sun raster")
# EXIF orientation tag values -> what brings the pixels upright: an OpenCV rotation, then a flip
# (1: left-right, 0: top-bottom), as Pillow's ``ImageOps.exif_transpose`` does.
_ORIENTATION = {2: (None, 1), 3: ("ROTATE_180", None), 4: (None, 0), 5: ("ROTATE_90_CLOCKWISE", 1),
                6: ("ROTATE_90_CLOCKWISE", None), 7: ("ROTATE_90_COUNTERCLOCKWISE", 1),
                8: ("ROTATE_90_COUNTERCLOCKWISE", None)}


def require_regular_file(path: Path, what: str = "a photo") -> None:
    """One line unless ``path`` is a regular file: reading a named pipe or a device could
    wait forever, and a folder is no file."""
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        raise ValueError(f"{path}: no such file") from None
    except OSError as exc:
        raise ValueError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    if stat.S_ISDIR(mode):
        raise ValueError(f"{path}: is a folder, not {what}")
    if not stat.S_ISREG(mode):
        raise ValueError(f"{path}: not a regular file (a pipe or a device), not {what}")


def _header(data: bytes) -> tuple[int | None, int, int]:
    """(pixel count, EXIF orientation, bytes a decoded pixel takes) from the header alone -- no
    pixel is decoded, so a picture declaring 16777216 x 16777216 pixels costs nothing;
    (None, 1, 0) when Pillow does not know the header (then the picture is not read: its size
    would be known only after decoding it)."""
    import io
    import logging

    from PIL import Image

    # Pillow logs what it refuses (a TIFF of 9 samples per pixel) before raising; with no handler
    # of the program's, Python's last-resort handler would print that line beside Mien's own.
    logging.getLogger("PIL").addHandler(logging.NullHandler())
    guard, Image.MAX_IMAGE_PIXELS = Image.MAX_IMAGE_PIXELS, None      # Mien's own limit applies
    try:
        with Image.open(io.BytesIO(data)) as im:
            width, height = im.size
            depth = _pixel_bytes(im, data)
            if width * height > MAX_PIXELS:
                return width * height, 1, depth
            return width * height, _orientation(im, data), depth
    except Exception:  # noqa: BLE001 -- a format Pillow does not know, or a damaged header
        return None, 1, 0
    finally:
        Image.MAX_IMAGE_PIXELS = guard


def _pixel_bytes(im, data: bytes) -> int:
    """Bytes per pixel of what OpenCV decodes (all channels kept): the header's channels (a palette
    becomes three) times the bytes of a sample -- Pillow names 16-bit grey and 32-bit modes, but
    shows a 16-bit colour PNG or TIFF as 8-bit RGB, so their headers' bit depths are read."""
    channels = max(len(im.getbands()), 3 if im.mode in ("P", "PA") else 1)
    if im.mode in ("I", "F") or im.mode.startswith("I;32"):
        return channels * 4
    bits = 16 if im.mode.startswith("I;16") else 8
    if im.format == "PNG" and len(data) > 24:
        bits = max(bits, data[24])                    # IHDR's bit depth
    elif im.format == "TIFF":
        per_sample = im.tag_v2.get(258, (8,))
        bits = max([bits] + [int(b) for b in (per_sample if isinstance(per_sample, tuple) else (per_sample,))])
    return channels * max(1, -(-bits // 8))


def _orientation(im, data: bytes) -> int:
    """The EXIF orientation of an opened picture, read without decoding it: Pillow's PNG
    ``getexif`` decodes the whole image to find an eXIf chunk after the pixels, so PNG's
    chunks are walked here instead."""
    from PIL import Image

    try:
        if im.format == "PNG":
            exif = Image.Exif()
            block = im.info.get("exif") or _png_chunk(data, b"eXIf")
            if block:
                exif.load(block)
        else:
            exif = im.getexif()
        return int(exif.get(0x0112, 1))
    except Exception:  # noqa: BLE001 -- a broken EXIF block is no orientation, not an error
        return 1


def _png_chunk(data: bytes, kind: bytes) -> bytes | None:
    """The data of a PNG's first chunk of ``kind`` (chunks skipped by their lengths, not read)."""
    at = 8
    while at + 8 <= len(data):
        length = int.from_bytes(data[at:at + 4], "big")
        if data[at + 4:at + 8] == kind:
            return data[at + 8:at + 8 + length]
        if data[at + 4:at + 8] == b"IEND":
            break
        at += 12 + length
    return None


@contextlib.contextmanager
def _codec_messages():
    """Catch what the image codecs inside OpenCV print on the process's stderr (libpng's
    "IDAT: incorrect data check"...), so a command's stderr holds only its own one line; the
    caught text can explain an error.  Only on the main thread: the redirection is process-wide."""
    if threading.current_thread() is not threading.main_thread():
        yield lambda: ""
        return
    try:
        saved = os.dup(2)
    except OSError:
        yield lambda: ""
        return
    import cv2

    text = []
    level = cv2.utils.logging.getLogLevel()
    cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_SILENT)
    with tempfile.TemporaryFile() as capture:
        os.dup2(capture.fileno(), 2)
        try:
            yield lambda: "".join(text)
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            cv2.utils.logging.setLogLevel(level)
            capture.seek(0)
            text.append(capture.read().decode(errors="replace"))


def to_bgr_uint8(image: np.ndarray, where="image") -> np.ndarray:
    """8-bit BGR pixels of a grey, BGR, BGRA, 16-bit or float picture (alpha over white).

    Converted a band of rows at a time: a 100-million-pixel 16-bit picture converted whole
    would take its size eight times over in float temporaries (7 GB for 9999 x 9999 RGBA)."""
    a = np.asarray(image)
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[..., 0]
    if a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] not in (3, 4)) or a.dtype.kind not in "uif":
        raise ValueError(f"{where}: not a picture (shape {a.shape}, {a.dtype})")
    if a.dtype == np.uint8 and a.ndim == 3 and a.shape[2] == 3:
        return np.ascontiguousarray(a)
    rows = max(1, _BAND_PIXELS // max(1, a.shape[1]))
    bands = [a[y:y + rows] for y in range(0, a.shape[0], rows)]
    if a.dtype.kind == "f":
        top = 1.0 if max((_finite(b).max(initial=0.0) for b in bands), default=0.0) <= 1.0 else 255.0
    elif a.dtype != np.uint8:
        top = float(np.iinfo(a.dtype).max) if a.max(initial=0) > 255 else 255.0
    else:
        top = 255.0
    out = np.empty(a.shape[:2] + (3,), np.uint8)
    for y, band in zip(range(0, a.shape[0], rows), bands):
        out[y:y + rows] = _bgr_band(band, top)
    return out


_BAND_PIXELS = 1 << 20          # pixels converted at once: ~30 MB of temporaries for 16-bit RGBA


def _finite(a: np.ndarray) -> np.ndarray:
    return np.nan_to_num(a.astype(np.float64), nan=0.0, posinf=1.0, neginf=0.0)


def _bgr_band(a: np.ndarray, top: float) -> np.ndarray:
    """8-bit BGR of some rows, samples scaled from ``top`` to 255."""
    if a.dtype.kind == "f":
        a = np.clip(_finite(a) * (255.0 / top), 0, 255).astype(np.uint8)
    elif a.dtype != np.uint8:
        a = np.clip(a.astype(np.float64) * (255.0 / top), 0, 255).astype(np.uint8)
    if a.ndim == 2:
        return np.repeat(a[..., None], 3, axis=2)
    if a.shape[2] == 4:
        alpha = a[..., 3:4].astype(np.float32) / 255.0
        return (a[..., :3].astype(np.float32) * alpha + 255.0 * (1.0 - alpha) + 0.5).astype(np.uint8)
    return a


def decode_photo(data: bytes, where="photo") -> np.ndarray:
    """8-bit BGR pixels of an encoded picture (its EXIF orientation applied)."""
    import cv2

    if not data:
        raise ValueError(f"{where}: the file is empty")
    pixels, orientation, depth = _header(data)
    if pixels is None:
        raise ValueError(f"{where}: not a readable image (unknown format or damaged header; Mien reads "
                         f"{', '.join(FORMATS)})")
    if pixels > MAX_PIXELS:
        raise ValueError(f"{where}: the picture has {pixels / 1e6:.0f} million pixels; Mien reads at most "
                         f"{MAX_PIXELS / 1e6:.0f} million (shrink it first)")
    if pixels * depth > MAX_DECODED_BYTES:           # 16-bit colour: the same pixels take twice the memory
        raise ValueError(f"{where}: the picture's {pixels / 1e6:.0f} million pixels of {depth} bytes would take "
                         f"{pixels * depth / 2 ** 20:.0f} MB decoded; Mien reads at most "
                         f"{MAX_DECODED_BYTES / 2 ** 20:.0f} MB (shrink it or save it with 8 bits a channel)")
    with _codec_messages() as said:
        try:
            image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
        except cv2.error:
            image = None
    if image is None or image.size == 0:
        # The codecs' own words (libpng, libjpeg) explain it; OpenCV's log lines do not.
        detail = [line.strip() for line in said().splitlines() if line.strip() and not line.startswith("[")]
        reason = detail[-1] if detail else "unknown format or truncated file"
        raise ValueError(f"{where}: not a readable image ({reason})")
    if image.shape[0] * image.shape[1] > MAX_PIXELS:          # a header that said less than it held
        raise ValueError(f"{where}: the picture is too large ({image.shape[1]} x {image.shape[0]})")
    bgr = to_bgr_uint8(image, where)
    rotate, flip = _ORIENTATION.get(orientation, (None, None))
    if rotate is not None:
        bgr = cv2.rotate(bgr, getattr(cv2, rotate))
    if flip is not None:
        bgr = cv2.flip(bgr, flip)
    return np.ascontiguousarray(bgr)


def read_photo(path) -> np.ndarray:
    """8-bit BGR pixels of a photo file, upright (see the module docstring); ``ValueError`` otherwise."""
    path = Path(path)
    require_regular_file(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ValueError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    return decode_photo(data, path)
