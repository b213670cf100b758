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

from app.ui import theme
from app.ui.scene import build_scene
from app.ui.timing import FrameClock, process_age, summary

LEFT_WIDTH = 292
RIGHT_WIDTH = 324
TIMELINE_HEIGHT = 148
STATUS_HEIGHT = 28
MENU_HEIGHT = 22
PREVIEW_INTERVAL = 0.25      # seconds between sketch previews while dragging or playing (each costs ~8 ms)


class EditorApp:
    """The window around an ``Editor``; ``run()`` shows it until it is closed (or a script ends)."""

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
        self.playing = None          # (faces, fps, start time) while the timeline plays
        self.playhead: float | None = None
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
        dpg = self.dpg
        with dpg.menu_bar():
            with dpg.menu(label="File"):
                dpg.add_menu_item(label="Open photo or session…", shortcut="Ctrl+O",
                                  callback=lambda: self.act(self.dialogs.ask_open))
                self.recent_menu = dpg.add_menu(label="Open recent")
                dpg.add_separator()
                dpg.add_menu_item(label="Save session", shortcut="Ctrl+S", callback=lambda: self.act(self.save))
                dpg.add_menu_item(label="Save session as…", shortcut="Ctrl+Shift+S",
                                  callback=lambda: self.act(self.dialogs.ask_save))
                dpg.add_separator()
                dpg.add_menu_item(label="Export timeline", callback=lambda: self.act(self.export))
                dpg.add_separator()
                dpg.add_menu_item(label="Quit", callback=lambda: dpg.stop_dearpygui())
            with dpg.menu(label="Edit"):
                dpg.add_menu_item(label="Undo", shortcut="Ctrl+Z", callback=lambda: self.act(self.editor.undo))
                dpg.add_menu_item(label="Redo", shortcut="Ctrl+Shift+Z", callback=lambda: self.act(self.editor.redo))
                dpg.add_separator()
                dpg.add_menu_item(label="Delete control / keyframe", shortcut="Delete",
                                  callback=lambda: self.act(self.editor.delete))
                dpg.add_menu_item(label="Clear all controls", callback=lambda: self.act(self.clear_controls))
                dpg.add_menu_item(label="Reset landmarks", callback=lambda: self.act(self.reset_landmarks))
            with dpg.menu(label="View"):
                self.view_items = {}
                for key, label in (("show_curves", "Feature curves"), ("show_points", "Landmark points"),
                                   ("show_ghost", "Neutral face (ghost)"), ("show_tracks", "Drag tracks")):
                    self.view_items[key] = dpg.add_menu_item(
                        label=label, check=True, user_data=key,
                        callback=lambda s, a, u: self.act(self.editor.set_setting, **{u: bool(a)}))
                dpg.add_separator()
                dpg.add_menu_item(label="Fit face", shortcut="F", callback=lambda: self.act(self.fit_face))
                dpg.add_menu_item(label="Fit photo", callback=lambda: self.act(self.fit_photo))
            with dpg.menu(label="Help"):
                dpg.add_menu_item(label="Keyboard and mouse", callback=lambda: self.act(self.dialogs.show_shortcuts))
            dpg.add_spacer(width=24)
            self.title_text = dpg.add_text("", color=theme.TEXT_DIM)

    def _fill_recent(self) -> None:
        from app.ui.recovery import recent_files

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
            self._advance_play()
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
        from app.ui.recovery import find_recoverable

        items = find_recoverable()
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

    # -- drawing -----------------------------------------------------------------
    def _shown(self):
        """The face to draw: the playing frame, else the state's."""
        if self.playing is not None and self.playhead is not None:
            faces, fps, _ = self.playing
            return faces[min(len(faces) - 1, int(self.playhead * fps))]
        return None

    def update_canvas(self) -> None:
        ed = self.editor
        state = ed.state
        photo_key = (id(ed.photo), state.photo)
        if photo_key != self._photo_key:
            self._photo_key = photo_key
            size = (state.photo.width, state.photo.height) if state.photo else None
            self.canvas.set_photo(ed.photo, size)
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
        playing = self.playing is not None
        if self._canvas_rev != ed.revision or playing:
            self.update_canvas()
        if (ed.revision != self._rev and ed.gesture is None) or playing:
            self._rev = ed.revision
            self.tools.sync(ed)
            self.output.sync(ed)
            for key, item in self.view_items.items():
                self.dpg.set_value(item, getattr(ed.state.settings, key))
            self.timeline.sync(ed, self.playhead)
        elif ed.export_job is not None:
            self.output.sync(ed)
        self._update_preview()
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
        busy = ed.gesture is not None or self.playing is not None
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

    def _status(self) -> None:
        dpg, ed = self.dpg, self.editor
        colour = {"info": theme.TEXT, "warning": theme.WARNING, "error": theme.ERROR}[ed.status.level]
        dpg.set_value(self.status_text, ed.status.text)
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

    # -- canvas input ------------------------------------------------------------
    def _mouse_local(self):
        return self.canvas.to_local(self.dpg.get_mouse_pos(local=False))

    def _modal_open(self) -> bool:
        return self.dialogs.alert_visible() or self.dialogs.recovery_visible()

    def on_mouse_down(self, button) -> None:
        dpg = self.dpg
        if self._modal_open() or not dpg.is_item_hovered(self.canvas.drawlist):
            return
        local = self._mouse_local()
        image_xy = self.canvas.to_image(local)
        radius = self.canvas.pick_radius_image()
        if button == dpg.mvMouseButton_Left:
            if self.playing is not None:
                self.stop_play()
            if not self.act(self.editor.pointer_down, image_xy, "left", radius):
                self._pan_from = local
        elif button == dpg.mvMouseButton_Right:
            self.act(self.editor.pointer_down, image_xy, "right", radius)
        elif button == dpg.mvMouseButton_Middle:
            self._pan_from = local

    def on_mouse_move(self) -> None:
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

    def on_mouse_up(self, button) -> None:
        self._pan_from = None
        if self.editor.gesture is not None:
            self.act(self.editor.pointer_up)

    def on_wheel(self, delta) -> None:
        if self._modal_open() or not self.dpg.is_item_hovered(self.canvas.drawlist):
            return
        self.canvas.view = self.canvas.view.zoom_at(1.15 ** float(delta), self._mouse_local())
        self._canvas_rev = -1

    def _typing(self) -> bool:
        dpg = self.dpg
        return any(dpg.is_item_active(i) for i in (self.output.path, self.output.fps, self.output.size))

    def _modifier(self, key) -> str | None:
        dpg = self.dpg
        if key in (dpg.mvKey_LControl, dpg.mvKey_RControl):
            return "ctrl"
        if key in (dpg.mvKey_LShift, dpg.mvKey_RShift):
            return "shift"
        return None

    def on_key_up(self, key) -> None:
        self._mods.discard(self._modifier(key))

    def on_key(self, key) -> None:
        # Modifiers are tracked from the ordered press/release callbacks: asking is_key_down() when
        # the callback runs (after the frame) can already see Ctrl released in a fast Ctrl+S.
        dpg = self.dpg
        mod = self._modifier(key)
        if mod is not None:
            self._mods.add(mod)
            return
        ctrl = "ctrl" in self._mods
        shift = "shift" in self._mods
        if self._modal_open():
            return
        ed = self.editor
        if ctrl:
            if key == dpg.mvKey_Z:
                self.act(ed.redo if shift else ed.undo)
            elif key == dpg.mvKey_Y:
                self.act(ed.redo)
            elif key == dpg.mvKey_S:
                self.act(self.dialogs.ask_save if shift else self.save)
            elif key == dpg.mvKey_O:
                self.act(self.dialogs.ask_open)
            return
        if self._typing():
            return
        if key == dpg.mvKey_Delete:
            self.act(ed.delete)
        elif key == dpg.mvKey_K:
            self.act(self.add_keyframe)
        elif key == dpg.mvKey_F:
            self.act(self.fit_face)
        elif key == dpg.mvKey_Spacebar:
            self.act(self.toggle_play)

    # -- actions (called by panels, menus, keys) ----------------------------------
    def open_path(self, path: str) -> None:
        self.stop_play()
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

    def preset_intensity(self, value: float) -> None:
        preset = self.editor.state.preset
        if preset is not None:
            self.editor.apply_preset(preset.label, float(value), continuing=True)

    def clear_controls(self) -> None:
        from app.ui import commands

        if self.editor.do(commands.clear_controls, self.editor.solver):
            self.editor.say("Cleared every control: the neutral face")

    def clear_preset(self) -> None:
        from app.ui import commands

        self.editor.do(commands.clear_preset, self.editor.solver)

    def reset_landmarks(self) -> None:
        from app.ui import commands

        if self.editor.do(commands.reset_landmarks, self.editor.solver):
            self.editor.say("Landmarks reset to where they were placed")

    def add_keyframe(self) -> None:
        from app.ui import commands

        if self.editor.do(commands.add_keyframe):
            k = self.editor.state.selected
            self.editor.say(f"Added keyframe {k + 1}: {self.editor.state.keyframes[k].name}")

    def _selected(self) -> int | None:
        k = self.editor.state.selected
        if k is None:
            self.editor.say("Select a keyframe first (click its card)", "warning")
        return k

    def update_keyframe(self) -> None:
        from app.ui import commands

        k = self._selected()
        if k is not None and self.editor.do(commands.update_keyframe, k):
            self.editor.say(f"Keyframe {k + 1} now holds the face on screen")

    def load_keyframe(self) -> None:
        from app.ui import commands

        k = self._selected()
        if k is not None and self.editor.do(commands.load_keyframe, k, self.editor.solver):
            self.editor.say(f"Editing keyframe {k + 1}: change the face, then Update")

    def remove_keyframe(self) -> None:
        from app.ui import commands

        k = self._selected()
        if k is not None:
            self.editor.do(commands.remove_keyframe, k)

    def move_keyframe(self, offset: int) -> None:
        from app.ui import commands

        k = self._selected()
        if k is not None:
            self.editor.do(commands.move_keyframe, k, offset)

    def select_keyframe(self, k: int) -> None:
        from app.ui import commands

        self.editor.do(commands.select_keyframe, k, step=False)

    def set_duration(self, k: int, seconds: float) -> None:
        from app.ui import commands

        self.editor.do(commands.set_keyframe_duration, k, seconds, merge=("duration", k))

    def toggle_play(self) -> None:
        if self.playing is not None:
            self.stop_play()
            return
        from app.ui.timeline import sample_faces

        state = self.editor.state
        if not state.keyframes:
            self.editor.say("The timeline is empty: add keyframes to play", "warning")
            return
        fps = state.settings.export_fps
        faces = sample_faces(state, self.editor.solver, fps=fps)
        self.playing = (faces, fps, time.perf_counter())
        self.playhead = 0.0
        self.editor.say(f"Playing {len(faces)} frames at {fps:g} fps (Space or Stop to end)")

    def stop_play(self) -> None:
        if self.playing is not None:
            self.playing, self.playhead = None, None
            self._rev = self._canvas_rev = -1
            self._preview_key = None

    def _advance_play(self) -> None:
        if self.playing is None:
            return
        faces, fps, start = self.playing
        length = len(faces) / fps
        self.playhead = (time.perf_counter() - start) % length

    def export(self) -> None:
        path = self.dpg.get_value(self.output.path).strip()
        if not path:
            self.dialogs.ask_export_path()
            return
        self.editor.start_export(path)

    def answer_recovery(self, item, answer: str) -> None:
        from app.ui import recovery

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
    from app.ui.editor import Editor
    from app.ui.recovery import Autosaver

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
