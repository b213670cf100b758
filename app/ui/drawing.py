"""The window's drawing: the editor's state onto the canvas, the panels and the status bar.

A part of ``EditorApp`` (``app.ui.app``).  Only what changed is redrawn: the canvas when
the editor's revision moves (or while playing), the panels when no drag is running, the
sketch preview at most every ``PREVIEW_INTERVAL`` while dragging or playing.
"""

from __future__ import annotations

import time
from pathlib import Path

from app.ui import theme
from app.ui.scene import build_scene
from app.ui.timing import summary

PREVIEW_INTERVAL = 0.25      # seconds between sketch previews while dragging or playing (each costs ~8 ms)
CANVAS_INTERVAL = 0.12       # seconds between renders of the warped photo / sketch canvas while busy
CANVAS_RENDER_SIDE = 1400    # longest side of the canvas render when idle (half of it while busy)
CANVAS_STYLES = {"warped": "photo", "sketch": "sketch"}    # canvas view -> FrameRenderer style


class Redraw:
    """State -> widgets, for ``EditorApp``."""

    def _shown(self):
        """The face to draw instead of the state's: the playing frame, the neutral while the
        before/after key is held; else None (the state's own)."""
        playing = self.editor.playing_face()
        if playing is None and self.before and self.editor.state.ready:
            return self.editor.state.neutral
        return playing

    def update_canvas(self) -> None:
        ed = self.editor
        state = ed.state
        photo_key = (id(ed.photo), state.photo)
        if photo_key != self._photo_key:
            self._photo_key = photo_key
            size = (state.photo.width, state.photo.height) if state.photo else None
            self.canvas.set_photo(ed.photo, size)
            self._fit_default()
        framed = (photo_key, state.neutral is not None)
        if framed != self._framed:             # the landmarks arrived: frame the face
            self._framed = framed
            self._fit_default()
        scene = build_scene(state, self.canvas.view, self._shown())
        if not state.photo:
            message = "Open a photo to start: File > Open photo or session… (Ctrl+O)"
        elif not state.ready:
            message = "Looking for the face…"
        elif ed.photo is None:
            message = "The photo is missing: File > Open photo… to relink it"
        else:
            message = ""
        self.canvas.draw(scene, state.mode, ed.hovered, ed.active_control, message, state.settings.show_points)
        self._canvas_rev = ed.revision

    def refresh(self) -> None:
        """State -> widgets.  While a drag runs only the canvas follows (the panels catch up on release)."""
        ed = self.editor
        playing = self.editor.playback is not None
        if self._canvas_rev != ed.revision or playing:
            self.update_canvas()
        if (ed.revision != self._rev and ed.gesture is None) or playing:
            self._rev = ed.revision
            self.tools.sync(ed)
            self.output.sync(ed)
            for key, item in self.view_items.items():
                self.dpg.set_value(item, getattr(ed.state.settings, key))
            for mode, item in self.canvas_view_items.items():
                self.dpg.set_value(item, ed.state.settings.canvas_view == mode)
            self.timeline.sync(ed, ed.playhead())
        elif ed.export_job is not None:
            self.output.sync(ed)
        self._update_preview()
        self._update_canvas_view()
        self._status()

    def _update_preview(self) -> None:
        """Render the sketch of the face on screen when it changed: at most every
        ``PREVIEW_INTERVAL`` seconds while dragging or playing (it costs several ms), at once otherwise."""
        ed = self.editor
        face = self._shown()
        face = ed.state.shown_face() if face is None else face
        key = (id(face), ed.state.settings.sketch_style, id(ed.preview.assets))
        if key == self._preview_key:
            return
        busy = ed.gesture is not None or ed.playback is not None
        now = time.perf_counter()
        if busy and now - self._preview_time < PREVIEW_INTERVAL:
            return
        self._preview_key, self._preview_time = key, now
        try:
            rgba = ed.preview.render(face, ed.state.settings.sketch_style) if face is not None else None
        except ValueError as exc:
            ed.say(f"Preview: {exc}", "warning")
            rgba = None
        self.output.show_pixels(rgba)

    def _update_canvas_view(self) -> None:
        """The warped photo or the sketch under the points, when the canvas shows one: rendered
        for the canvas's zoom and pan when the face or the framing changed, at most every
        ``CANVAS_INTERVAL`` and at half resolution while dragging or playing."""
        from app.sketch.view import View

        ed = self.editor
        mode = ed.state.settings.canvas_view
        if mode not in CANVAS_STYLES or ed.preview.assets is None or ed.photo is None:
            if self._canvas_key is not None:
                self._canvas_key = None
                self.canvas.show_rendered(None)
            return
        face = self._shown()
        face = ed.state.shown_face() if face is None else face
        busy = ed.gesture is not None or ed.playback is not None or self._pan_from is not None
        v, size = self.canvas.view, (self.canvas.width, self.canvas.height)
        key = (id(face), mode, v, size, id(ed.preview.assets), busy)
        now = time.perf_counter()
        if key == self._canvas_key or (busy and now - self._canvas_time < CANVAS_INTERVAL):
            return
        self._canvas_key, self._canvas_time = key, now
        k = min(1.0, CANVAS_RENDER_SIDE / max(size)) * (0.5 if busy else 1.0)
        view = View(v.scale * k, (v.offset[0] * k, v.offset[1] * k),
                    (max(2, round(size[0] * k)), max(2, round(size[1] * k))))
        try:
            image = ed.preview.render_view(face, CANVAS_STYLES[mode], view)
        except ValueError as exc:
            ed.say(f"Canvas view: {exc}", "warning")
            image = None
        self.canvas.show_rendered(image, view)

    def _clipped(self, text: str, width: float) -> str:
        """``text`` cut with "…" to fit ``width`` pixels (the whole message is in the dialog or the
        tooltip), so the timing beside it stays on the bar."""
        key = (text, int(width))
        if key == getattr(self, "_clip_memo", (None,))[0]:
            return self._clip_memo[1]
        size = self.dpg.get_text_size(text)
        out = text
        if size and size[0] > width > 0:
            lo, hi = 0, len(text)
            while lo < hi:                                  # the longest prefix that fits
                mid = (lo + hi + 1) // 2
                fits = (self.dpg.get_text_size(text[:mid] + "…") or (0,))[0] <= width
                lo, hi = (mid, hi) if fits else (lo, mid - 1)
            out = text[:lo].rstrip() + "…"
        self._clip_memo = (key, out)
        return out

    def _status(self) -> None:
        dpg, ed = self.dpg, self.editor
        colour = {"info": theme.TEXT, "warning": theme.WARNING, "error": theme.ERROR}[ed.status.level]
        small = self.fonts.get("small", 0)
        perf_width = (dpg.get_text_size(dpg.get_value(self.perf_text), font=small) or (0,))[0]
        full = dpg.get_viewport_client_width() - 40
        # a message too long to stand beside the timing gets the whole bar (the timing steps
        # aside until it is shorter); only what does not fit even then is cut (the whole message
        # is in the tooltip and the dialogs)
        beside = (dpg.get_text_size(ed.status.text) or (0,))[0] <= full - perf_width
        dpg.configure_item(self.perf_text, show=beside)
        dpg.set_value(self.status_text, self._clipped(ed.status.text, full - perf_width if beside else full))
        dpg.set_value(self.status_tip, ed.status.text)
        dpg.configure_item(self.status_text, color=colour)
        med, p95 = summary(self.update_ms)
        start = f"start {self.first_frame_s:.2f} s" if self.first_frame_s is not None else ""
        dirty = " · unsaved" if ed.dirty else ""
        photo = Path(ed.state.photo.path).name if ed.state.photo else "no photo"
        session = Path(ed.session_path).name if ed.session_path else "new session"
        dpg.set_value(self.title_text, f"Mien  ·  {photo}  ·  {session}{' *' if ed.dirty else ''}")
        move = f"move→geometry {med:.1f} ms (p95 {p95:.1f})" if self.update_ms else "move→geometry –"
        dpg.set_value(self.perf_text, f"   |   solve {ed.solver.last_ms:.2f} ms · {move} · "
                                      f"{self.clock.fps:.0f} fps · {start}{dirty}")
