"""The editor's window (Dear PyGui): layout, input, the frame loop.

The window renders the ``Editor``'s state and turns input into its method calls;
callbacks are thin (a coordinate, a button, a value).  Dear PyGui runs with
manual callback management: after each rendered frame the queued callbacks run
on this thread, so background work never touches the interface and a scripted
session (tests, screenshots) is deterministic.
"""

from __future__ import annotations

import sys
import time
import traceback
from collections import deque
from pathlib import Path

import numpy as np

from app.document.actions import ACTIONS, MENUS
from app.ui import theme
from app.ui.drawing import Redraw
from app.ui.input import CanvasInput
from app.ui.timing import FrameClock, process_age

LEFT_WIDTH = 292
RIGHT_WIDTH = 324
TIMELINE_HEIGHT = 148
STATUS_HEIGHT = 28
MENU_HEIGHT = 22


class EditorApp(Redraw, CanvasInput):
    """The window around an ``Editor``; ``run()`` shows it until it is closed (or a script ends).

    It renders the editor's state and turns input into the editor's method calls; the
    actions of its menus and keys come from ``app.document.actions``.
    """

    def __init__(self, editor, width: int = 1280, height: int = 800, pos=(0, 0), title: str = "Mien",
                 offer_recovery: bool = True):
        import dearpygui.dearpygui as dpg

        self.dpg = dpg
        self.editor = editor
        self.size = (int(width), int(height))
        self.pos = pos
        self.title = title
        self.offer_recovery = offer_recovery
        self.clock = FrameClock()
        self.update_ms: deque[float] = deque(maxlen=240)    # mouse move -> canvas items updated
        self.first_frame_s: float | None = None
        self.frames = 0
        self._rev = -1
        self._canvas_rev = -1
        self._preview_key = None
        self._preview_time = 0.0
        self._photo_key = None
        self._pan_from = None
        self._mods: set[str] = set()
        self._layout_size = None
        self.errors: list[str] = []  # unexpected exceptions caught in callbacks (tests read these)
        self._build()

    # -- building ----------------------------------------------------------------
    def _build(self) -> None:
        from app.ui.canvas import Canvas
        from app.ui.dialogs import Dialogs
        from app.ui.panels import OutputPanel, TimelinePanel, ToolPanel

        dpg = self.dpg
        dpg.create_context()
        dpg.configure_app(manual_callback_management=True)
        installed = theme.install(dpg)
        self.fonts, self.themes = installed["fonts"], installed
        w, h = self.size
        dpg.create_viewport(title=self.title, width=w, height=h, x_pos=self.pos[0], y_pos=self.pos[1],
                            min_width=900, min_height=600, clear_color=theme.BG)
        # no window background: the viewport's clear colour is the same, and software OpenGL
        # pays for every full-screen fill
        with dpg.window(tag="main", no_scrollbar=True, no_background=True):
            self._menu()
            with dpg.group(horizontal=True, tag="top"):
                self.tools = ToolPanel(dpg, self, "top", LEFT_WIDTH)
                with dpg.child_window(tag="canvas_host", width=600, height=500, no_scrollbar=True) as host:
                    dpg.bind_item_theme(host, self.themes["canvas"])
                    self.canvas = Canvas(dpg, host, 600, 500)
                self.output = OutputPanel(dpg, self, "top", RIGHT_WIDTH)
            self.timeline = TimelinePanel(dpg, self, "main", TIMELINE_HEIGHT)
            with dpg.child_window(tag="statusbar", height=STATUS_HEIGHT, no_scrollbar=True) as bar:
                dpg.bind_item_theme(bar, self.themes["status"])
                with dpg.group(horizontal=True):
                    self.status_text = dpg.add_text("")
                    self.perf_text = dpg.add_text("", color=theme.TEXT_DIM)
        if "small" in self.fonts:
            dpg.bind_item_font(self.perf_text, self.fonts["small"])
        self.dialogs = Dialogs(dpg, self)
        with dpg.handler_registry():
            dpg.add_mouse_click_handler(callback=lambda s, a: self.on_mouse_down(a))
            dpg.add_mouse_move_handler(callback=lambda s, a: self.on_mouse_move())
            dpg.add_mouse_release_handler(callback=lambda s, a: self.on_mouse_up(a))
            dpg.add_mouse_wheel_handler(callback=lambda s, a: self.on_wheel(a))
            dpg.add_key_press_handler(callback=lambda s, a: self.on_key(a))
            dpg.add_key_release_handler(callback=lambda s, a: self.on_key_up(a))
        self.tools.show_model(self.editor.solver.describe())
        dpg.setup_dearpygui()
        dpg.show_viewport()
        dpg.set_primary_window("main", True)
        self._layout()

    def _menu(self) -> None:
        """The menus, from the action table (plus Open recent and the View toggles)."""
        dpg = self.dpg
        with dpg.menu_bar():
            for menu in MENUS:
                with dpg.menu(label=menu):
                    for action in (a for a in ACTIONS if a.menu == menu):
                        if action.separator_before:
                            dpg.add_separator()
                        dpg.add_menu_item(label=action.label, shortcut=" / ".join(action.shortcuts),
                                          callback=lambda s, a, u: self.run_action(u), user_data=action)
                        if action.name == "ask_open":
                            self.recent_menu = dpg.add_menu(label="Open recent")
                    if menu == "View":
                        self._view_toggles()
            dpg.add_spacer(width=24)
            self.title_text = dpg.add_text("", color=theme.TEXT_DIM)

    def _view_toggles(self) -> None:
        dpg = self.dpg
        dpg.add_separator()
        self.view_items = {}
        for key, label in (("show_curves", "Feature curves"), ("show_points", "Landmark points"),
                           ("show_ghost", "Neutral face (ghost)"), ("show_tracks", "Drag tracks")):
            self.view_items[key] = dpg.add_menu_item(
                label=label, check=True, user_data=key,
                callback=lambda s, a, u: self.act(self.editor.set_setting, **{u: bool(a)}))

    def run_action(self, action) -> None:
        """An action of the table, on the editor or on the window."""
        target = self.editor if action.target == "editor" else self
        self.act(getattr(target, action.name))

    def _fill_recent(self) -> None:
        from app.document.recovery import recent_files

        dpg = self.dpg
        dpg.delete_item(self.recent_menu, children_only=True)
        items = recent_files()
        if not items:
            dpg.add_menu_item(label="(none yet)", enabled=False, parent=self.recent_menu)
        for path in items:
            dpg.add_menu_item(label=path, parent=self.recent_menu,
                              callback=lambda s, a, u: self.act(self.open_path, u), user_data=path)

    def _layout(self) -> None:
        dpg = self.dpg
        vw, vh = dpg.get_viewport_client_width(), dpg.get_viewport_client_height()
        if (vw, vh) == self._layout_size or vw < 100 or vh < 100:
            return
        self._layout_size = (vw, vh)
        pad, gap = 10, 8
        top_h = vh - MENU_HEIGHT - TIMELINE_HEIGHT - STATUS_HEIGHT - 2 * pad - 2 * 6
        canvas_w = vw - LEFT_WIDTH - RIGHT_WIDTH - 2 * pad - 2 * gap
        for tag in ("tools", "output"):
            dpg.configure_item(tag, height=top_h)
        dpg.configure_item("canvas_host", width=canvas_w, height=top_h)
        self.canvas.resize(canvas_w, top_h)
        self.timeline.resize(vw - 2 * pad - 20)
        self._fit_default()
        self._rev = self._canvas_rev = -1

    # -- the loop ----------------------------------------------------------------
    def run(self, script=None, max_seconds: float | None = None) -> None:
        """Show the window until it is closed; ``script(app)`` (a generator) steps once per frame."""
        dpg = self.dpg
        steps = script(self) if script is not None else None
        started = time.perf_counter()
        self._fill_recent()
        try:
            while dpg.is_dearpygui_running():
                self.frame()
                if steps is not None:
                    try:
                        next(steps)
                    except StopIteration:
                        break
                if max_seconds is not None and time.perf_counter() - started > max_seconds:
                    break
        finally:
            self.editor.close()
            dpg.destroy_context()

    def frame(self) -> None:
        """One frame: background results, state -> widgets, render, queued callbacks."""
        dpg = self.dpg
        try:
            self.editor.pump()
            self._layout()
            self.refresh()
            self._show_alerts()
        except Exception as exc:  # noqa: BLE001 -- the window must survive anything
            self._unexpected(exc)
        dpg.render_dearpygui_frame()
        self.frames += 1
        self.clock.tick()
        if self.first_frame_s is None:
            self.first_frame_s = process_age()
            self._after_first_frame()
        dpg.run_callbacks(dpg.get_callback_queue())

    def _after_first_frame(self) -> None:
        if not self.offer_recovery:
            return
        from app.document.recovery import find_recoverable

        autosaver = self.editor.autosaver
        items = find_recoverable(own=autosaver.path if autosaver is not None else None)
        if items:
            self.dialogs.offer_recovery(items[0])

    def act(self, fn, *args, **kwargs):
        """Run an interface action; anything unexpected is shown, logged, and survived."""
        try:
            return fn(*args, **kwargs)
        except Exception as exc:  # noqa: BLE001
            self._unexpected(exc)
        finally:
            self._rev = self._canvas_rev = -1

    def _unexpected(self, exc: BaseException) -> None:
        text = f"{type(exc).__name__}: {exc}"
        self.errors.append(text)
        traceback.print_exc(file=sys.stderr)
        self.editor.fail(f"Unexpected error (the editor keeps running): {text}", "Unexpected error")

    def _show_alerts(self) -> None:
        if self.editor.alerts and not self.dialogs.alert_visible() and not self.dialogs.recovery_visible():
            title, message = self.editor.alerts.popleft()
            self.dialogs.show_alert(title, message)

    # -- the window's own actions (menus, keys, panels) ----------------------------
    def ask_open(self) -> None:
        self.dialogs.ask_open()

    def ask_save(self) -> None:
        self.dialogs.ask_save()

    def show_shortcuts(self) -> None:
        self.dialogs.show_shortcuts()

    def quit(self) -> None:
        self.dpg.stop_dearpygui()

    def open_path(self, path: str) -> None:
        self.editor.stop_play()
        self.editor.open(path)
        self._fill_recent()

    def save(self) -> None:
        if not self.editor.save():
            self.dialogs.ask_save()

    def save_as(self, path: str) -> None:
        self.editor.save(path)
        self._fill_recent()

    def _fit_default(self) -> None:
        state = self.editor.state
        if state.neutral is not None and state.photo is not None:
            lo, hi = np.min(state.neutral, 0), np.max(state.neutral, 0)
            face_area = float(np.prod(hi - lo))
            if face_area < 0.3 * state.photo.width * state.photo.height:
                self.fit_face()
                return
        self.canvas.fit()

    def fit_face(self) -> None:
        from app.sketch.view import head_box

        state = self.editor.state
        if state.neutral is None or state.photo is None:
            self.canvas.fit()
            return
        self.canvas.fit(head_box(np.asarray(state.neutral), (state.photo.width, state.photo.height),
                                 aspect=self.canvas.width / self.canvas.height))
        self._canvas_rev = -1

    def fit_photo(self) -> None:
        self.canvas.fit()
        self._canvas_rev = -1

    def apply_preset(self, label: str) -> None:
        self.editor.apply_preset(label, float(self.dpg.get_value(self.tools.intensity)))

    def export(self) -> None:
        path = self.dpg.get_value(self.output.path).strip()
        if not path:
            self.dialogs.ask_export_path()
            return
        self.editor.start_export(path)

    def answer_recovery(self, item, answer: str) -> None:
        from app.document import recovery

        if answer == "recover":
            self.editor.recover(item)
        elif answer == "decline":
            target = recovery.decline(item)
            self.editor.say(f"Put the autosave aside in {target}")

    # -- for scripts (tests, screenshots) --------------------------------------------
    def screen_point(self, index: int) -> tuple[int, int]:
        """Viewport pixels of landmark ``index`` as drawn now."""
        face = self.editor.state.shown_face()
        return self.canvas.to_screen(face[index])

    def screenshot(self, path: str | Path) -> None:
        """Ask for the frame buffer as a PNG (written after the next frame or two)."""
        self.dpg.output_frame_buffer(file=str(path))


def main(path: str | None = None, width: int = 1280, height: int = 800, script=None,
         offer_recovery: bool = True) -> int:
    """Open the editor (on ``path``, a photo or a session, if given) and run it until closed."""
    from app.document.editor import Editor
    from app.document.recovery import Autosaver

    import signal

    editor = Editor(autosaver=Autosaver())
    app = EditorApp(editor, width, height, offer_recovery=offer_recovery)
    # a polite kill (or a closed terminal) ends the loop normally, so unsaved work is autosaved
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, lambda *_: app.dpg.stop_dearpygui())
    if path:
        editor.open(path)
    app.run(script)
    return 0
