"""The panels around the canvas (Dear PyGui): tools on the left, output on the right, timeline below.

Each panel builds its widgets once and ``sync``-s them from the editor's state;
callbacks only forward plain values to ``EditorApp.act`` (which calls the editor
and catches anything that goes wrong).
"""

from __future__ import annotations

import numpy as np

from app.ui import theme
from app.document.preview import PREVIEW_SIZE
from app.animation.methods import get_method
from app.data.facs import au_label
from app.document.files import CANCELLED
from app.document.state import EDITOR_METHODS, EXPORT_FORMATS
from app.wording import counted

FORMAT_LABELS = {"gif": "GIF animation", "mp4": "MP4 video (H.264)", "png": "PNG frames (folder)",
                 "svg": "SVG frames (folder)"}
INTERPOLATION_LABELS = {"controls": "re-solve", "faces": "blend"}
METHOD_LABELS = {m: get_method(m).label for m in EDITOR_METHODS}


def _title(dpg, text: str, fonts: dict) -> None:
    item = dpg.add_text(text, color=theme.TEXT_DIM)
    if "bold" in fonts:
        dpg.bind_item_font(item, fonts["bold"])


def _key(mapping: dict, label: str) -> str:
    return next(k for k, v in mapping.items() if v == label)


class ToolPanel:
    """Mode, landmarks, the expression mix, solver, display, model information."""

    def __init__(self, dpg, app, parent, width: int):
        self.dpg, self.app = dpg, app
        fonts = app.fonts
        labels = app.editor.solver.labels()
        self.labels = labels
        with dpg.child_window(width=width, parent=parent, tag="tools") as self.window:
            _title(dpg, "MODE", fonts)
            self.mode = dpg.add_radio_button(["Expression", "Landmarks"], horizontal=True,
                                             callback=lambda s, a: app.act(app.editor.set_mode, a.lower()))
            self.hint = dpg.add_text("", wrap=width - 24, color=theme.TEXT_DIM)
            dpg.add_spacer(height=2)
            dpg.add_separator()
            _title(dpg, "LANDMARKS", fonts)
            self.source = dpg.add_text("", wrap=width - 24, color=theme.TEXT_DIM)
            with dpg.group(horizontal=True):
                self.mirror = dpg.add_checkbox(label="Mirror editing",
                                               callback=lambda s, a: app.act(app.editor.set_setting, mirror=a))
                dpg.add_button(label="Reset", callback=lambda: app.act(app.editor.reset_landmarks))
            dpg.add_separator()
            _title(dpg, "EXPRESSION MIX", fonts)
            self.weights = {}
            for label in labels:
                self._mix_row(label, label.capitalize(), width)
            units = app.editor.solver.action_units()
            self.units = units
            if units:
                with dpg.collapsing_header(label="Action units (FACS)", default_open=False, tag="action_units"):
                    for unit in units:
                        self._mix_row(unit, unit.upper(), width, tip=au_label(int(unit[2:])))
            dpg.add_separator()
            _title(dpg, "SOLVER", fonts)
            self.method = dpg.add_combo([METHOD_LABELS[m] for m in EDITOR_METHODS], width=width - 24,
                                        default_value=METHOD_LABELS["map-mp"],
                                        callback=lambda s, a: app.act(app.editor.set_method,
                                                                      _key(METHOD_LABELS, a)))
            self.solve_text = dpg.add_text("", color=theme.TEXT_DIM, wrap=width - 24)
            with dpg.group(horizontal=True):
                dpg.add_button(label="Clear all controls", callback=lambda: app.act(app.editor.clear_controls))
                dpg.add_button(label="Clear mix", tag="clear_mix", callback=lambda: app.act(app.editor.clear_mix))
            dpg.add_separator()
            with dpg.collapsing_header(label="Model", default_open=False):
                self.model_text = dpg.add_text("", wrap=width - 30, color=theme.TEXT_DIM)

    def _mix_row(self, label: str, text: str, width: int, tip: str | None = None) -> None:
        """A mixer row: a button that sets this expression alone, a slider for its weight."""
        dpg, app = self.dpg, self.app
        with dpg.group(horizontal=True):
            button = dpg.add_button(label=text, width=86, tag=f"preset_{label}", user_data=label,
                                    callback=lambda s, a, u: app.act(app.editor.apply_preset, u, 1.0))
            with dpg.tooltip(button):
                dpg.add_text(f"{tip or text} alone; the slider mixes it with the others")
            slider = dpg.add_slider_float(default_value=0.0, min_value=0.0, max_value=2.0, format="%.2f",
                                          width=width - 118, tag=f"weight_{label}", user_data=label,
                                          callback=lambda s, a, u: app.act(app.editor.set_mix_weight, u, a))
        with dpg.item_handler_registry() as handlers:
            dpg.add_item_deactivated_after_edit_handler(callback=lambda: app.act(app.editor.end_slider))
        dpg.bind_item_handler_registry(slider, handlers)
        self.weights[label] = slider

    def sync(self, editor) -> None:
        dpg, s = self.dpg, editor.state
        dpg.set_value(self.mode, s.mode.capitalize())
        dpg.set_value(self.hint, "Drag any point: it becomes a control and the face follows. "
                                 "Right-click releases it." if s.mode == "expression" else
                      "Drag points onto the face to correct them; nothing else moves.")
        dpg.set_value(self.source, f"Source: {s.landmark_source}" if s.photo else "No photo")
        dpg.set_value(self.mirror, s.settings.mirror)
        for label, slider in self.weights.items():
            weight = s.mix.weight(label) if s.mix is not None else 0.0
            if not dpg.is_item_active(slider):
                dpg.set_value(slider, weight)
            dpg.bind_item_theme(f"preset_{label}", self.app.themes["accent"] if weight > 0 else 0)
        dpg.set_value(self.method, METHOD_LABELS[s.method])
        n = len(s.controls)
        dpg.set_value(self.solve_text, f"{n} control{'s' * (n != 1)}"
                      + (f" + {len(s.mix_controls)} drags of the mix" if s.mix_controls else "")
                      + f"\nlast solve {editor.solver.last_ms:.2f} ms")

    def show_model(self, info: dict) -> None:
        nodes = info.get("nodes", {})
        lines = [f"Layout {info.get('layout')}, trained on {info.get('pairs')} pairs of "
                 f"{info.get('subjects')} simulated people",
                 "Expressions: " + ", ".join(info.get("labels", [])),
                 f"PCA variance kept: {info.get('variance', 0) * 100:.0f} %", "Nodes (points / motion / shape modes):"]
        lines += [f"  {name}: {n['points']} / {n['motion_modes']} / {n['shape_modes']}" for name, n in nodes.items()]
        self.dpg.set_value(self.model_text, "\n".join(lines))


class OutputPanel:
    """The live sketch preview and the export settings."""

    def __init__(self, dpg, app, parent, width: int):
        self.dpg, self.app = dpg, app
        fonts = app.fonts
        size = PREVIEW_SIZE
        self.registry = dpg.add_texture_registry()
        self.texture = self._blank = dpg.add_static_texture(size, size, self._grey(size), parent=self.registry)
        with dpg.child_window(width=width, parent=parent, tag="output") as self.window:
            with dpg.group(horizontal=True):
                _title(dpg, "SKETCH PREVIEW", fonts)
                dpg.add_spacer(width=width - 250)
                self.style = dpg.add_combo(["sketch", "photo", "both"], default_value="sketch", width=92,
                                           callback=lambda s, a: app.act(app.editor.set_setting, sketch_style=a))
            with dpg.group(horizontal=True):
                dpg.add_spacer(width=(width - 20 - size) // 2 - 8)
                self.image = dpg.add_image(self.texture, width=size, height=size)
            self.preview_text = dpg.add_text("", color=theme.TEXT_DIM)
            dpg.add_separator()
            _title(dpg, "EXPORT THE TIMELINE", fonts)
            self.format = dpg.add_combo([FORMAT_LABELS[f] for f in EXPORT_FORMATS], width=width - 24,
                                        default_value=FORMAT_LABELS["gif"],
                                        callback=lambda s, a: app.act(app.editor.set_setting,
                                                                      export_format=_key(FORMAT_LABELS, a)))
            with dpg.group(horizontal=True):
                self.fps = dpg.add_input_float(label="fps", default_value=12.0, width=70, step=0, format="%.1f",
                                               on_enter=True,
                                               callback=lambda s, a: app.act(app.editor.set_setting, export_fps=a))
                self.size = dpg.add_input_int(label="px", default_value=512, width=70, step=0, on_enter=True,
                                              callback=lambda s, a: app.act(app.editor.set_setting, export_size=a))
                self.interp = dpg.add_combo(list(INTERPOLATION_LABELS.values()), width=-1,
                                            default_value=INTERPOLATION_LABELS["controls"],
                                            callback=lambda s, a: app.act(app.editor.set_setting,
                                                                          interpolation=_key(INTERPOLATION_LABELS, a)))
                with dpg.tooltip(self.interp):
                    dpg.add_text("In-between frames: re-solve = the drags are interpolated and every frame\n"
                                 "is solved by the model (natural in-betweens); blend = the keyframe faces\n"
                                 "are blended point by point.")
            with dpg.group(horizontal=True):
                self.path = dpg.add_input_text(default_value="", width=width - 70, hint="output file",
                                               callback=lambda s, a: app.act(app.editor.set_setting,
                                                                             export_path=a.strip()))
                dpg.add_button(label="…", width=30, callback=lambda: app.act(app.dialogs.ask_export_path))
            with dpg.group(horizontal=True):
                self.export = dpg.add_button(label="Export", width=80, callback=lambda: app.act(app.export))
                dpg.bind_item_theme(self.export, app.themes["accent"])
                self.cancel = dpg.add_button(label="Cancel", width=64,
                                             callback=lambda: app.act(app.editor.cancel_export))
                self.progress = dpg.add_progress_bar(default_value=0.0, width=-1, overlay="")
            self.result = dpg.add_text("", wrap=width - 24, color=theme.TEXT_DIM)

    def sync(self, editor) -> None:
        dpg, s = self.dpg, editor.state.settings
        dpg.set_value(self.style, s.sketch_style)
        dpg.set_value(self.format, FORMAT_LABELS[s.export_format])
        dpg.set_value(self.fps, s.export_fps)
        dpg.set_value(self.size, s.export_size)
        dpg.set_value(self.interp, INTERPOLATION_LABELS[s.interpolation])
        if editor.state.photo is not None and not dpg.is_item_active(self.path):
            dpg.set_value(self.path, editor.export_destination())
        assets = editor.preview.assets
        dpg.set_value(self.preview_text, "drawing the sketch…" if assets is None and editor.state.ready
                      else (f"{assets.strokes} strokes, warped and drawn in {editor.preview.last_ms:.1f} ms"
                            if assets else ""))
        job = editor.export_job
        dpg.configure_item(self.cancel, enabled=job is not None)
        if job is not None:
            progress, overlay, result = job.fraction, f"{job.fraction * 100:.0f} %", ""
        elif editor.export_error is not None:
            cancelled = editor.export_error == CANCELLED
            progress, overlay = 0.0, "cancelled" if cancelled else "failed"
            result = editor.export_error if cancelled else f"Not exported: {editor.export_error}"
        elif editor.last_export is not None:
            r = editor.last_export
            progress, overlay = 1.0, "done"
            result = f"{counted(r['frames'], 'frame')} in {r['seconds']:.1f} s: {r['path']}"
        else:
            progress, overlay, result = 0.0, "", ""
        dpg.set_value(self.progress, progress)
        dpg.configure_item(self.progress, overlay=overlay)
        dpg.set_value(self.result, result)

    @staticmethod
    def _grey(size: int) -> np.ndarray:
        pixels = np.full(size * size * 4, 0.16, np.float32)
        pixels[3::4] = 1.0
        return pixels

    def show_pixels(self, rgba: np.ndarray | None) -> None:
        """Show a new preview frame: a fresh static texture (uploaded once, unlike a dynamic one,
        which is uploaded every frame), then the old one is dropped."""
        dpg, old = self.dpg, self.texture
        if rgba is None:
            self.texture = self._blank
        else:
            self.texture = dpg.add_static_texture(PREVIEW_SIZE, PREVIEW_SIZE, rgba, parent=self.registry)
        dpg.configure_item(self.image, texture_tag=self.texture)
        if old is not self._blank and old != self.texture:
            dpg.delete_item(old)


class TimelinePanel:
    """Keyframes: add, reorder, durations, play; a track with the keyframes and the playhead."""

    TRACK_HEIGHT = 34

    def __init__(self, dpg, app, parent, height: int):
        self.dpg, self.app = dpg, app
        self._shown_keys = None
        self._shown_selected = -2
        with dpg.child_window(height=height, parent=parent, tag="timeline") as self.window:
            with dpg.group(horizontal=True):
                _title(dpg, "TIMELINE", app.fonts)
                dpg.add_spacer(width=8)
                b = dpg.add_button(label="Add keyframe", callback=lambda: app.act(app.editor.add_keyframe))
                dpg.bind_item_theme(b, app.themes["accent"])
                dpg.add_button(label="Update", callback=lambda: app.act(app.editor.update_keyframe))
                dpg.add_button(label="Edit", callback=lambda: app.act(app.editor.load_keyframe))
                dpg.add_button(label="Remove", callback=lambda: app.act(app.editor.remove_keyframe))
                dpg.add_button(label="<", width=26, callback=lambda: app.act(app.editor.move_keyframe, -1))
                dpg.add_button(label=">", width=26, callback=lambda: app.act(app.editor.move_keyframe, 1))
                dpg.add_spacer(width=8)
                self.play = dpg.add_button(label="Play", width=70, callback=lambda: app.act(app.editor.toggle_play))
                self.info = dpg.add_text("", color=theme.TEXT_DIM)
            self.track = dpg.add_drawlist(400, self.TRACK_HEIGHT)
            self.cards = dpg.add_group(horizontal=True)

    def resize(self, width: int) -> None:
        self.dpg.configure_item(self.track, width=max(100, int(width)))

    def sync(self, editor, playhead: float | None) -> None:
        from app.document.timeline import duration, frame_count

        dpg, s = self.dpg, editor.state
        keys = s.keyframes
        total = duration(keys)
        dpg.set_value(self.info, f"{counted(len(keys), 'keyframe')} · {total:.2f} s · {counted(frame_count(s), 'frame')} "
                                 f"at {s.settings.export_fps:g} fps" if keys else
                      "Add the face on screen as a keyframe, then change it and add another")
        dpg.configure_item(self.play, label="Stop" if playhead is not None else "Play")
        if keys is not self._shown_keys or s.selected != self._shown_selected:
            self._rebuild_cards(keys, s.selected)
            self._shown_keys, self._shown_selected = keys, s.selected
        self._draw_track(keys, s.selected, playhead)

    def _rebuild_cards(self, keys, selected) -> None:
        dpg, app = self.dpg, self.app
        dpg.delete_item(self.cards, children_only=True)
        for k, key in enumerate(keys):
            with dpg.child_window(width=160, height=58, parent=self.cards, border=True, no_scrollbar=True):
                dpg.add_selectable(label=f"{k + 1}. {key.name}", default_value=(k == selected), width=142,
                                   callback=lambda s, a, u: app.act(app.editor.select_keyframe, u), user_data=k)
                dpg.add_drag_float(default_value=key.duration, min_value=0.05, max_value=60.0, speed=0.02,
                                   format="%.2f s", width=142,
                                   callback=lambda s, a, u: app.act(app.editor.set_duration, u, a), user_data=k)

    def _draw_track(self, keys, selected, playhead) -> None:
        from app.document.timeline import duration, keyframe_times

        dpg = self.dpg
        width = dpg.get_item_configuration(self.track)["width"]
        memo = (keys, selected, playhead, width)
        if memo == getattr(self, "_track_memo", None):
            return
        self._track_memo = memo
        dpg.delete_item(self.track, children_only=True)
        h = self.TRACK_HEIGHT
        dpg.draw_rectangle((0, 0), (width, h), fill=theme.PANEL_2, color=theme.BORDER, parent=self.track)
        total = duration(keys)
        if not keys:
            return
        scale = (width - 20) / max(total, 1e-9)
        for t in range(int(total) + 1):
            x = 10 + t * scale
            dpg.draw_line((x, h - 8), (x, h), color=theme.TEXT_DIM, parent=self.track)
            dpg.draw_text((x + 2, h - 15), f"{t}s", size=11, color=theme.TEXT_DIM, parent=self.track)
        for k, (t, key) in enumerate(zip(keyframe_times(keys), keys)):
            x0, x1 = 10 + t * scale, 10 + (t + key.duration) * scale
            dpg.draw_rectangle((x0, 6), (x1 - 2, 16), fill=(64, 132, 246, 90 if k != selected else 170),
                               color=(0, 0, 0, 0), parent=self.track)
            r = 6
            colour = theme.PLAYHEAD if k == selected else theme.KEYFRAME
            dpg.draw_quad((x0, 11 - r), (x0 + r, 11), (x0, 11 + r), (x0 - r, 11), fill=colour, color=colour,
                          parent=self.track)
            dpg.draw_text((x0 + 9, 1), key.name, size=12, color=theme.TEXT, parent=self.track)
        if playhead is not None:
            x = 10 + playhead * scale
            dpg.draw_line((x, 0), (x, h), color=theme.PLAYHEAD, thickness=2, parent=self.track)
