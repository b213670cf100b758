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


# -- files Mien reads (models, pairs archives, photos): checked from their headers before any decoding
MAX_NPZ_MEMBERS = 10_000          # arrays of one .npz (the expression model has 192)
MAX_NPZ_MEMBER_BYTES = 1 << 30    # one array of a .npz, inflated (the largest shipped one is 0.4 MB)
MAX_NPZ_INFLATION = 100           # inflated / compressed size of an array over NPZ_INFLATION_FLOOR (float data: 1-3)
NPZ_INFLATION_FLOOR = 16 << 20    # arrays up to this size may compress as well as they like (zeros)
MAX_LABEL_CHARS = 64              # an expression label, a tree node or a training source's name in a model
MAX_MODEL_TEXT_CHARS = 100_000    # a model's JSON metadata
MAX_MODEL_NAMES = 256             # labels, action units, sources or tree nodes one model lists
MAX_MODEL_SPAN = 100.0            # a model's coordinate or motion, in eye-corner distances (faces span ~2)
MAX_JSON_INT_DIGITS = 18          # longer integers in a JSON file are read as (possibly infinite) floats
MAX_SEARCH_LEVELS = 6             # pyramid levels of a landmarker model (the shipped one has 3)
MAX_SEARCH_STEPS = 32             # (level, iterations) steps of a landmarker's search schedule
MAX_SEARCH_ITERATIONS = 100       # iterations of one schedule step (the shipped one: at most 4)
MAX_COORDINATE = 1e6              # a landmark coordinate in a pairs archive (pixels, or any unit below it)
MAX_PAIR_INTENSITY = 10.0         # an expression's or an action unit's intensity in a pairs archive (1: the apex)
