"""Every limit on the work a command or the editor may be asked for, stated once.

Checked before any work starts, with a one-line error naming the limit, so that no input
-- a huge photo, a session asking for thousands of frames at 8K -- can take the machine's
memory or an afternoon.
"""

MAX_PIXELS = 100_000_000          # a photo's pixel count (12 000 x 8 000 fits; 20 000 x 20 000 does not)
MIN_PHOTO_SIDE = 16               # smaller pictures cannot hold a face
