"""The window's input: mouse on the canvas, keys through the action table.

A part of ``EditorApp`` (``app.ui.app``).  Callbacks stay thin: a position becomes photo
pixels for ``Editor.pointer_*``, a key press becomes the action the table
(``app.document.actions``) names for it.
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
    """Mouse and keyboard handlers for ``EditorApp``."""

    def _key_names(self) -> dict:
        names = getattr(self, "_key_name_table", None)
        if names is None:
            dpg = self.dpg
            names = {getattr(dpg, f"mvKey_{c}"): c for c in "ABCDEFGHIJKLMNOPQRSTUVWXYZ" if hasattr(dpg, f"mvKey_{c}")}
            names.update({getattr(dpg, const): name for name, const in NAMED_KEYS.items() if hasattr(dpg, const)})
            self._key_name_table = names
        return names

    def _mouse_local(self):
        return self.canvas.to_local(self.dpg.get_mouse_pos(local=False))

    def _modal_open(self) -> bool:
        return self.dialogs.modal_visible() or self.dialogs.chooser_visible()

    def on_mouse_down(self, button) -> None:
        dpg = self.dpg
        if not self._modal_open() and button == dpg.mvMouseButton_Left and self.timeline.press():
            return                              # a keyframe's diamond picked up on the timeline
        if self._modal_open() or not dpg.is_item_hovered(self.canvas.drawlist):
            return
        local = self._mouse_local()
        image_xy = self.canvas.to_image(local)
        radius = self.canvas.pick_radius_image()
        if button == dpg.mvMouseButton_Left:
            self.editor.stop_play()
            if not self.act(self.editor.pointer_down, image_xy, "left", radius) and not self._near_miss(local):
                self._pan_from = local          # the background, well away from every point: pan
        elif button == dpg.mvMouseButton_Right:
            self.act(self.editor.pointer_down, image_xy, "right", radius)
        elif button == dpg.mvMouseButton_Middle:
            self._pan_from = local

    def _near_miss(self, local) -> bool:
        """The press missed a point but was close to one: it was meant for the point, so it
        does not pan the photo away (the middle button always pans)."""
        face = self.editor.state.shown_face()
        if face is None:
            return False
        d = np.hypot(*(self.canvas.view.to_canvas(face) - np.asarray(local, dtype=float)).T)
        return bool(d.min() <= DEAD_ZONE)

    def on_mouse_move(self) -> None:
        if self.timeline.grabbing:
            self.timeline.drag()
            return
        local = self._mouse_local()
        ed = self.editor
        if ed.gesture is not None:
            # the measured path: mouse position -> command -> propagation -> canvas items updated
            t = time.perf_counter()
            try:
                ed.pointer_move(self.canvas.to_image(local))
                self.update_canvas()
            except Exception as exc:  # noqa: BLE001
                self._unexpected(exc)
            self.update_ms.append((time.perf_counter() - t) * 1000.0)
        elif self._pan_from is not None:
            dx, dy = local[0] - self._pan_from[0], local[1] - self._pan_from[1]
            self.canvas.view = self.canvas.view.panned(dx, dy)
            self._pan_from = local
            self._canvas_rev = -1
        elif self.canvas.contains(local) and self.dpg.is_item_hovered(self.canvas.drawlist):
            self.act(ed.hover, self.canvas.to_image(local), self.canvas.pick_radius_image())
        elif ed.hovered is not None:            # the pointer left the canvas: no hover ring
            self.act(ed.hover, None, 0.0)

    def on_mouse_up(self, button) -> None:
        self._pan_from = None
        if self.timeline.grabbing:
            self.timeline.release()
        if self.editor.gesture is not None:
            self.act(self.editor.pointer_up)

    def on_wheel(self, delta) -> None:
        if self._modal_open() or not self.dpg.is_item_hovered(self.canvas.drawlist):
            return
        self.canvas.view = self.canvas.view.zoom_at(1.15 ** float(delta), self._mouse_local())
        self._canvas_rev = -1

    def _typing(self) -> bool:
        dpg = self.dpg
        return dpg.is_item_active(self.output.path) or self.fields.typing()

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
        if self.before != held:
            self.before = held
            self._canvas_rev = -1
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
        if key in (self.dpg.mvKey_Return, self.dpg.mvKey_Escape) and self.dialogs.replace_visible():
            self.dialogs.answer_replace("cancel")         # the safe answer is the default one
            return
        if key == self.dpg.mvKey_Escape and self.dialogs.chooser_visible():
            self.dialogs.close_choosers()
            return
        if self._modal_open() or self._before_after(key, True):
            return
        name = self._key_names().get(key)
        action = action_for_key(name, self._mods) if name else None
        if action is None or (not self._mods and self._typing()):
            return                      # a plain key typed into a field is the field's
        self.run_action(action)
