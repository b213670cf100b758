"""The timeline panel (Dear PyGui): keyframe cards, and a track that shows and moves them in time.

The track draws each keyframe as a diamond at its time and, between two keyframes, the easing
curve of the segment (``app.sketch.keyframes.easing``, the curves the playback and the export
use): how far the face has gone from one keyframe to the next over the segment's time -- a
straight ramp for linear, an S for ease in-out, a step at the end for hold.  A diamond dragged
with the mouse moves that keyframe in time (``Editor.timeline_edit.drag_keyframe``; the others
stay).  Each card holds the keyframe's name, its duration (a number field of
``app.ui.fields``) and the easing of the segment leaving it.
"""

from __future__ import annotations

import numpy as np

from app.sketch.keyframes import EASINGS, easing
from app.ui import theme
from app.ui.panels import _title
from app.wording import counted

EASE_LABELS = {"linear": "linear", "ease-in": "ease in", "ease-out": "ease out", "ease-in-out": "ease in-out",
               "smoothstep": "smooth", "hold": "hold"}
assert set(EASE_LABELS) == set(EASINGS), "a label for every easing"
CARD_WIDTH = 226
MARGIN = 10               # track pixels left and right of the timeline
GRAB = 9                  # track pixels around a diamond that pick it up
CURVE_TOP, CURVE_BOTTOM = 13, 29      # the band the easing curves are drawn in
DIAMOND_Y = 21


class TrackScale:
    """Seconds <-> track pixels for a timeline of ``total`` seconds drawn ``width`` pixels wide."""

    def __init__(self, width: float, total: float):
        self.scale = (float(width) - 2 * MARGIN) / max(float(total), 1e-9)

    def x(self, seconds: float) -> float:
        return MARGIN + seconds * self.scale

    def seconds(self, x: float) -> float:
        return (x - MARGIN) / self.scale


def curve_points(ease: str, x0: float, x1: float, top: float, bottom: float) -> list[tuple[float, float]]:
    """The easing curve of one segment as a polyline from (x0, bottom) to (x1, top)."""
    n = max(8, int((x1 - x0) / 3))
    u = np.linspace(0.0, 1.0, n + 1)
    e = np.asarray(easing(ease)(u), dtype=float)
    return [(float(x0 + a * (x1 - x0)), float(bottom - b * (bottom - top))) for a, b in zip(u, e)]


class TimelinePanel:
    """Keyframes: add, reorder, durations, easing, play; a track with the keyframes and the playhead."""

    TRACK_HEIGHT = 38

    def __init__(self, dpg, app, parent, height: int):
        self.dpg, self.app = dpg, app
        self._cards: list[dict] = []
        self._card_memo = None
        self._grab: int | None = None        # the keyframe whose diamond the mouse holds
        self._grab_total = 0.0
        with dpg.child_window(height=height, parent=parent, tag="timeline") as self.window:
            with dpg.group(horizontal=True):
                _title(dpg, "TIMELINE", app.fonts)
                dpg.add_spacer(width=8)
                edit = app.editor.timeline_edit
                b = dpg.add_button(label="Add keyframe", callback=lambda: app.act(edit.add_keyframe))
                dpg.bind_item_theme(b, app.themes["accent"])
                dpg.add_button(label="Update", callback=lambda: app.act(edit.update_keyframe))
                dpg.add_button(label="Edit", callback=lambda: app.act(edit.load_keyframe))
                dpg.add_button(label="Remove", callback=lambda: app.act(edit.remove_keyframe))
                dpg.add_button(label="<", width=26, callback=lambda: app.act(edit.move_keyframe, -1))
                dpg.add_button(label=">", width=26, callback=lambda: app.act(edit.move_keyframe, 1))
                dpg.add_spacer(width=8)
                self.play = dpg.add_button(label="Play", width=70, callback=lambda: app.act(app.editor.player.toggle))
                self.info = dpg.add_text("", color=theme.TEXT_DIM)
            self.track = dpg.add_drawlist(400, self.TRACK_HEIGHT, tag="timeline_track")
            self.cards = dpg.add_group(horizontal=True)

    def resize(self, width: int) -> None:
        self.dpg.configure_item(self.track, width=max(100, int(width)))

    def sync(self, editor, playhead: float | None) -> None:
        from app.document.timeline import duration, frame_count

        dpg, s = self.dpg, editor.state
        keys = s.keyframes
        total = duration(keys)
        dpg.set_value(self.info, f"{counted(len(keys), 'keyframe')} · {total:.2f} s · {counted(frame_count(s), 'frame')} "
                                 f"at {s.settings.export_fps:g} fps · drag a diamond to move it in time" if keys else
                      "Add the face on screen as a keyframe, then change it and add another")
        dpg.configure_item(self.play, label="Stop" if playhead is not None else "Play")
        self._sync_cards(keys, s.selected)
        self._draw_track(keys, s.selected, playhead, editor.timeline_edit.dragging)

    # -- the cards ---------------------------------------------------------------------------
    def _sync_cards(self, keys, selected) -> None:
        """The cards follow the keyframes; they are rebuilt only when keyframes come, go or are
        renamed -- a new duration or easing is set in place, so a field being typed in stays."""
        dpg, fields = self.dpg, self.app.fields
        shape = tuple(k.name for k in keys)
        if shape != self._card_memo:
            self._card_memo = shape
            self._build_cards(keys)
        for k, (card, key) in enumerate(zip(self._cards, keys)):
            dpg.set_value(card["select"], k == selected)
            fields.show(card["duration"], key.duration)
            dpg.set_value(card["ease"], EASE_LABELS[key.ease])

    def _build_cards(self, keys) -> None:
        dpg, app = self.dpg, self.app
        edit = app.editor.timeline_edit
        dpg.delete_item(self.cards, children_only=True)
        app.fields.forget_missing()
        labels = list(EASE_LABELS.values())
        self._cards = []
        for k, key in enumerate(keys):
            with dpg.child_window(width=CARD_WIDTH, height=54, parent=self.cards, border=True, no_scrollbar=True):
                select = dpg.add_selectable(label=f"{k + 1}. {key.name}", width=CARD_WIDTH - 18, user_data=k,
                                            callback=lambda s, a, u: app.act(edit.select_keyframe, u))
                with dpg.group(horizontal=True):
                    field = app.fields.add(key.duration, lambda v, k=k: app.act(edit.type_duration, k, v),
                                           width=52, tag=f"duration_{k}")
                    dpg.add_text("s", color=theme.TEXT_DIM)
                    ease = dpg.add_combo(labels, default_value=EASE_LABELS[key.ease], width=-1, tag=f"ease_{k}",
                                         user_data=k, callback=lambda s, a, u: app.act(
                                             app.editor.timeline_edit.set_ease, u, _ease_of(a)))
                with dpg.tooltip(ease):
                    dpg.add_text("How the face moves from this keyframe to the next: linear, easing in (slow\n"
                                 "start), out (slow end), in-out (slow at both ends), smooth, or hold (this\n"
                                 "face until the next keyframe, which then appears at once).")
            self._cards.append({"select": select, "duration": field, "ease": ease})

    # -- the track ---------------------------------------------------------------------------
    def _draw_track(self, keys, selected, playhead, dragging) -> None:
        from app.document.timeline import duration, keyframe_times

        dpg = self.dpg
        width = dpg.get_item_configuration(self.track)["width"]
        memo = (keys, selected, playhead, width, dragging)
        if memo == getattr(self, "_track_memo", None):
            return
        self._track_memo = memo
        dpg.delete_item(self.track, children_only=True)
        h = self.TRACK_HEIGHT
        dpg.draw_rectangle((0, 0), (width, h), fill=theme.PANEL_2, color=theme.BORDER, parent=self.track)
        if not keys:
            return
        total = self._total(keys)
        scale = TrackScale(width, total)
        for t in range(int(duration(keys)) + 1):
            x = scale.x(t)
            dpg.draw_line((x, CURVE_BOTTOM), (x, h), color=theme.TEXT_DIM, parent=self.track)
            dpg.draw_text((x + 2, h - 11), f"{t}s", size=11, color=theme.TEXT_DIM, parent=self.track)
        times = keyframe_times(keys)
        for k, (t, key) in enumerate(zip(times, keys)):
            x0, x1 = scale.x(t), scale.x(t + key.duration)
            band = (64, 132, 246, 50 if k != selected else 110)
            dpg.draw_rectangle((x0, CURVE_TOP), (x1 - 2, CURVE_BOTTOM), fill=band, color=(0, 0, 0, 0),
                               parent=self.track)
            if k + 1 < len(keys):
                dpg.draw_polyline(curve_points(key.ease, x0, x1, CURVE_TOP + 2, CURVE_BOTTOM - 2),
                                  color=theme.CURVE, thickness=2, parent=self.track)
            else:                              # the last keyframe's hold: nothing moves
                dpg.draw_line((x0, CURVE_BOTTOM - 2), (x1 - 2, CURVE_BOTTOM - 2), color=theme.CURVE,
                              thickness=2, parent=self.track)
        for k, (t, key) in enumerate(zip(times, keys)):
            x0, r = scale.x(t), 7 if k == dragging else 6
            colour = theme.PLAYHEAD if k in (selected, dragging) else theme.KEYFRAME
            dpg.draw_quad((x0, DIAMOND_Y - r), (x0 + r, DIAMOND_Y), (x0, DIAMOND_Y + r), (x0 - r, DIAMOND_Y),
                          fill=colour, color=theme.BG, parent=self.track)
            dpg.draw_text((x0 + 6, 0), key.name, size=12, color=theme.TEXT, parent=self.track)
        if playhead is not None:
            x = scale.x(playhead)
            dpg.draw_line((x, 0), (x, h), color=theme.PLAYHEAD, thickness=2, parent=self.track)

    def _local(self) -> tuple[float, float]:
        mx, my = self.dpg.get_mouse_pos(local=False)
        x0, y0 = self.dpg.get_item_rect_min(self.track)
        return mx - x0, my - y0

    def _total(self, keys) -> float:
        """The seconds the track spans: the timeline's, but while a diamond is dragged at least what
        it was when picked up -- dragging the last keyframe changes the length, and the track must
        not rescale under the pointer."""
        from app.document.timeline import duration

        return max(duration(keys), self._grab_total) if self.grabbing else duration(keys)

    def _scale(self, keys) -> TrackScale:
        return TrackScale(self.dpg.get_item_configuration(self.track)["width"], self._total(keys))

    def keyframe_at(self, local) -> int | None:
        """The keyframe whose diamond is under ``local`` (track pixels), if any (the first one is not
        draggable: it starts the timeline)."""
        from app.document.timeline import keyframe_times

        keys = self.app.editor.state.keyframes
        if len(keys) < 2 or not 0 <= local[1] <= self.TRACK_HEIGHT:
            return None
        xs = np.array([self._scale(keys).x(t) for t in keyframe_times(keys)])
        k = int(np.argmin(np.abs(xs - local[0])))
        return k if abs(xs[k] - local[0]) <= GRAB and k > 0 else None

    def press(self) -> bool:
        """The left button went down: a diamond under it is picked up (True), else nothing."""
        if not self.dpg.is_item_hovered(self.track):
            return False
        k = self.keyframe_at(self._local())
        if k is None:
            return False
        self._grab, self._grab_total = k, self._total(self.app.editor.state.keyframes)
        self.app.act(self.app.editor.timeline_edit.select_keyframe, k)
        return True

    @property
    def grabbing(self) -> bool:
        return self._grab is not None

    def drag(self) -> None:
        """The mouse moved with a diamond held: that keyframe moves to the time under the pointer."""
        keys = self.app.editor.state.keyframes
        seconds = self._scale(keys).seconds(self._local()[0])
        self.app.act(self.app.editor.timeline_edit.drag_keyframe, self._grab, seconds)

    def release(self) -> None:
        self._grab = None
        self.app.act(self.app.editor.timeline_edit.end_drag)


def _ease_of(label: str) -> str:
    return next(k for k, v in EASE_LABELS.items() if v == label)
