"""Every limit on the work a command or the editor may be asked for, stated once.

Checked before any work starts, with a one-line error naming the limit, so that no input
-- a huge photo, a session asking for thousands of frames at 8K -- can take the machine's
memory or an afternoon.
"""

MAX_PIXELS = 100_000_000          # a photo's pixel count (12 000 x 8 000 fits; 20 000 x 20 000 does not)
MAX_PHOTO_SIDE = 100_000          # a photo's width or height as a session states it
MIN_PHOTO_SIDE = 16               # smaller pictures cannot hold a face
MIN_FRAME_SIDE, MAX_FRAME_SIDE = 16, 8192     # an exported frame's width and height
MAX_FRAMES = 10_000               # frames of one export
MAX_EXPORT_PIXELS = 10_000 * 1024 * 1024      # frames x width x height of one export (10 000 at 1024 px)
MAX_KEYFRAMES = 1_000             # keyframes of a session's timeline
SKETCH_WORKING_SIDE = 1000        # the head is traced for the sketch at most this many pixels across


def check_export(frames: int, size: int) -> None:
    """One line unless an export of ``frames`` square frames of ``size`` pixels is within the limits."""
    if not 1 <= int(frames) <= MAX_FRAMES:
        raise ValueError(f"an export has 1 to {MAX_FRAMES} frames, not {frames}")
    if not MIN_FRAME_SIDE <= int(size) <= MAX_FRAME_SIDE:
        raise ValueError(f"--size must be between {MIN_FRAME_SIDE} and {MAX_FRAME_SIDE} pixels, got {size}")
    if int(frames) * int(size) ** 2 > MAX_EXPORT_PIXELS:
        raise ValueError(f"{frames} frames of {size} x {size} pixels is too much for one export (at most "
                         f"{MAX_EXPORT_PIXELS // 1024 ** 2} million pixels in all: fewer frames or a smaller size)")
