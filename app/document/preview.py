"""The live sketch beside the photo: the photo's sketch warped to the face on screen.

Drawing the sketch from the photo takes a fraction of a second to a second, so the editor
draws it (``app.jobs.sketched.SketchedFace.draw``) as a background job; once it arrives,
``SketchPreview.render`` warps and renders one small frame per change of the face (a few
milliseconds) as the RGBA floats a texture takes.
"""

from __future__ import annotations

import time

import numpy as np

PREVIEW_SIZE = 256


def to_rgba(bgr: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """BGR(A) uint8 -> flat float32 RGBA in 0..1 (the layout of a Dear PyGui texture)."""
    h, w = bgr.shape[:2]
    if out is None or out.size != h * w * 4:
        out = np.empty(h * w * 4, np.float32)
    view = out.reshape(h, w, 4)
    np.multiply(bgr[..., 2::-1], 1.0 / 255.0, out=view[..., :3], casting="unsafe")
    if bgr.shape[2] == 4:
        np.multiply(bgr[..., 3], 1.0 / 255.0, out=view[..., 3], casting="unsafe")
    else:
        view[..., 3] = 1.0
    return out


class SketchPreview:
    """Renders the live preview; ``render(face, style)`` returns RGBA floats or None (not ready).

    It runs on the interface thread, throttled by the window while dragging: a worker
    thread was tried and made every mouse move wait for the GIL (up to the 5 ms
    switch interval), which costs more than it saves.
    """

    def __init__(self, size: int = PREVIEW_SIZE):
        self.size = size
        self.assets = None             # the photo's SketchedFace, once drawn
        self._renderers = {}
        self._buffer = None
        self.last_ms = 0.0
        self.last_canvas_ms = 0.0

    def set_assets(self, assets) -> None:
        self.assets = assets
        self._renderers = {}

    def _renderer(self, style: str, where: str = "preview", lines: bool = True):
        # the canvas has renderers of its own: each keeps the sampling grid of its frame size
        r = self._renderers.get((where, style, lines))
        if r is None:
            r = self._renderers[(where, style, lines)] = self.assets.renderer(style, self.size, expression_lines=lines)
        return r

    def render_view(self, face: np.ndarray, style: str, view, lines: bool = True) -> np.ndarray | None:
        """``face`` in ``style`` seen through ``view`` (an ``app.sketch.view.View``, e.g. the
        editor's canvas): BGR uint8 of the view's size, or None before the sketch is drawn.
        ``lines``: the skin's creases with the expression."""
        if self.assets is None or face is None:
            return None
        t = time.perf_counter()
        image = self._renderer(style, "canvas", lines).with_view(view).image(np.asarray(face, dtype=float))
        self.last_canvas_ms = (time.perf_counter() - t) * 1000.0
        return image

    def render(self, face: np.ndarray, style: str = "sketch", lines: bool = True) -> np.ndarray | None:
        if self.assets is None or face is None:
            return None
        t = time.perf_counter()
        image = self._renderer(style, lines=lines).image(np.asarray(face, dtype=float))
        self._buffer = to_rgba(image, self._buffer)
        self.last_ms = (time.perf_counter() - t) * 1000.0
        return self._buffer
