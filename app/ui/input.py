"""The window's input: mouse on the canvas, keys through the action table.

A part ``EditorApp`` (``app.ui.app``) owns.  Callbacks stay thin: a position
becomes photo pixels for ``editor.gestures.pointer_*``, a key press becomes the action the
table (``app.document.actions``) names for it.
"""

from __future__ import annotations

import time

import numpy as np

from app.document.actions import action_for_key

DEAD_ZONE = 28.0      # canvas pixels around the points where a missed press does not pan

# Dear PyGui key constants by the names the action table uses.
NAMED_KEYS = {"Delete": "mvKey_Delete", "Space": "mvKey_Spacebar"}
BEFORE_AFTER_KEY = "mvKey_Backslash"     # held: the neutral face (before), released: the expression


class CanvasInput:
    """Mouse and keyboard handlers of ``app`` (an ``EditorApp``).

    ``before``: the before/after key is held (the neutral face is shown); ``panning``: the
    background is being dragged.
    """

    def __init__(self, app):
        self.app = app
        self.dpg = app.dpg
        self.before = False
        self._pan_from = None
        self._mods: set[str] = set()
        dpg = app.dpg
        self._key_names = {getattr(dpg, f"mvKey_{c}"): c for c in "ABCDEFGHIJKLMNOPQRSTUVWXYZ"
                           if hasattr(dpg, f"mvKey_{c}")}
        self._key_names.update({getattr(dpg, const): name for name, const in NAMED_KEYS.items()
                                if hasattr(dpg, const)})

    @property
    def panning(self) -> bool:
        return self._pan_from is not None

    def _mouse_local(self):
        return self.app.canvas.to_local(self.dpg.get_mouse_pos(local=False))

    def _modal_open(self) -> bool:
        return self.app.dialogs.modal_visible() or self.app.dialogs.chooser_visible()

    def on_mouse_down(self, button) -> None:
        dpg, app = self.dpg, self.app
        if not self._modal_open() and button == dpg.mvMouseButton_Left and app.timeline.press():
            return                              # a keyframe's diamond picked up on the timeline
        if self._modal_open() or not dpg.is_item_hovered(app.canvas.drawlist):
            return
        local = self._mouse_local()
        image_xy = app.canvas.to_image(local)
        radius = app.canvas.pick_radius_image()
        gestures = app.editor.gestures
        if button == dpg.mvMouseButton_Left:
            app.editor.player.stop()
            if not app.act(gestures.pointer_down, image_xy, "left", radius) and not self._near_miss(local):
                self._pan_from = local          # the background, well away from every point: pan
        elif button == dpg.mvMouseButton_Right:
            app.act(gestures.pointer_down, image_xy, "right", radius)
        elif button == dpg.mvMouseButton_Middle:
            self._pan_from = local

    def _near_miss(self, local) -> bool:
        """The press missed a point but was close to one: it was meant for the point, so it
        does not pan the photo away (the middle button always pans)."""
        face = self.app.editor.state.shown_face()
        if face is None:
            return False
        d = np.hypot(*(self.app.canvas.view.to_canvas(face) - np.asarray(local, dtype=float)).T)
        return bool(d.min() <= DEAD_ZONE)

    def on_mouse_move(self) -> None:
        app = self.app
        if app.timeline.grabbing:
            app.timeline.drag()
            return
        local = self._mouse_local()
        canvas, gestures = app.canvas, app.editor.gestures
        if gestures.current is not None:
            # the measured path: mouse position -> command -> propagation -> canvas items updated
            t = time.perf_counter()
            try:
                gestures.pointer_move(canvas.to_image(local))
                app.redraw.update_canvas()
            except Exception as exc:  # noqa: BLE001
                app.unexpected(exc)
            app.update_ms.append((time.perf_counter() - t) * 1000.0)
        elif self._pan_from is not None:
            dx, dy = local[0] - self._pan_from[0], local[1] - self._pan_from[1]
            canvas.view = canvas.view.panned(dx, dy)
            self._pan_from = local
        elif canvas.contains(local) and self.dpg.is_item_hovered(canvas.drawlist):
            app.act(gestures.hover, canvas.to_image(local), canvas.pick_radius_image())
        elif gestures.hovered is not None:      # the pointer left the canvas: no hover ring
            app.act(gestures.hover, None, 0.0)

    def on_mouse_up(self, button) -> None:
        app = self.app
        self._pan_from = None
        if app.timeline.grabbing:
            app.timeline.release()
        if app.editor.gestures.current is not None:
            app.act(app.editor.gestures.pointer_up)

    def on_wheel(self, delta) -> None:
        canvas = self.app.canvas
        if self._modal_open() or not self.dpg.is_item_hovered(canvas.drawlist):
            return
        canvas.view = canvas.view.zoom_at(1.15 ** float(delta), self._mouse_local())

    def _typing(self) -> bool:
        return self.dpg.is_item_active(self.app.output.path) or self.app.fields.typing()

    def _modifier(self, key) -> str | None:
        dpg = self.dpg
        if key in (dpg.mvKey_LControl, dpg.mvKey_RControl):
            return "ctrl"
        if key in (dpg.mvKey_LShift, dpg.mvKey_RShift):
            return "shift"
        return None

    def _before_after(self, key, held: bool) -> bool:
        if key != getattr(self.dpg, BEFORE_AFTER_KEY, None) or (held and self._typing()):
            return False
        self.before = held                  # the canvas follows: its framing includes this key
        return True

    def on_key_up(self, key) -> None:
        self._mods.discard(self._modifier(key))
        self._before_after(key, False)

    def on_key(self, key) -> None:
        # Modifiers are tracked from the ordered press/release callbacks: asking is_key_down() when
        # the callback runs (after the frame) can already see Ctrl released in a fast Ctrl+S.
        mod = self._modifier(key)
        if mod is not None:
            self._mods.add(mod)
            return
        dialogs = self.app.dialogs
        if key in (self.dpg.mvKey_Return, self.dpg.mvKey_Escape) and dialogs.replace_visible():
            dialogs.answer_replace("cancel")         # the safe answer is the default one
            return
        if key == self.dpg.mvKey_Escape and dialogs.chooser_visible():
            dialogs.close_choosers()
            return
        if self._modal_open() or self._before_after(key, True):
            return
        name = self._key_names.get(key)
        action = action_for_key(name, self._mods) if name else None
        if action is None or (not self._mods and self._typing()):
            return                      # a plain key typed into a field is the field's
        self.app.run_action(action)
