"""The timeline edited as an animator does: keyframes added, updated, selected, reordered,
dragged in time, each segment's easing.

``TimelineEdit`` is a part the ``Editor`` owns (``editor.timeline_edit``).  Its
methods take plain values (a keyframe's index, seconds, an easing's name) and run pure commands
(``commands.add_keyframe``, ``commands.set_keyframe_time`` …) through the editor's history,
so everything here is tested without a window; the timeline track of the window turns the mouse
into these calls.
"""

from __future__ import annotations

from app.document import commands

SNAP = 0.01          # seconds: a dragged keyframe lands on hundredths of a second


class TimelineEdit:
    """Time and easing edits of ``editor``'s keyframes; ``dragging`` is the keyframe being dragged."""

    def __init__(self, editor):
        self.editor = editor
        self.dragging: int | None = None

    def add_keyframe(self) -> None:
        ed = self.editor
        if ed.do(commands.add_keyframe):
            k = ed.state.selected
            ed.say(f"Added keyframe {k + 1}: {ed.state.keyframes[k].name}")

    def _selected(self) -> int | None:
        k = self.editor.state.selected
        if k is None:
            self.editor.say("Select a keyframe first (click its card)", "warning")
        return k

    def update_keyframe(self) -> None:
        k = self._selected()
        if k is not None and self.editor.do(commands.update_keyframe, k):
            self.editor.say(f"Keyframe {k + 1} now holds the face on screen")

    def load_keyframe(self) -> None:
        k = self._selected()
        if k is not None and self.editor.do(commands.load_keyframe, k, self.editor.solver):
            self.editor.say(f"Editing keyframe {k + 1}: change the face, then Update")

    def remove_keyframe(self) -> None:
        k = self._selected()
        if k is not None:
            self.editor.do(commands.remove_keyframe, k)

    def move_keyframe(self, offset: int) -> None:
        k = self._selected()
        if k is not None:
            self.editor.do(commands.move_keyframe, k, offset)

    def select_keyframe(self, k: int) -> None:
        self.editor.do(commands.select_keyframe, k, step=False)

    def drag_keyframe(self, k: int, seconds: float) -> bool:
        """Keyframe ``k`` dragged to ``seconds`` from the start (snapped to ``SNAP``): the segment
        before it changes, the next keyframe stays where it is (``commands.set_keyframe_time``).

        Every call until ``end_drag`` is the same undo step; returns whether the keyframe moved.
        """
        ed = self.editor
        if self.dragging != k:
            self.end_drag()
            self.dragging = int(k)
        before = ed.state.keyframes
        seconds = round(float(seconds) / SNAP) * SNAP
        if not ed.do(commands.set_keyframe_time, k, seconds, merge=("keyframe time", int(k)),
                     label="move keyframe in time"):
            return False
        if ed.state.keyframes is before:
            return False
        from app.document.timeline import keyframe_times

        t = keyframe_times(ed.state.keyframes)[k]
        ed.say(f"Keyframe {k + 1} at {t:.2f} s (the one before lasts {ed.state.keyframes[k - 1].duration:.2f} s)")
        return True

    def end_drag(self) -> None:
        """The mouse let go: the next drag is a new undo step."""
        if self.dragging is not None:
            self.dragging = None
            self.editor.end_slider()

    def set_ease(self, k: int, ease: str) -> bool:
        """The easing of the segment leaving keyframe ``k`` (one undo step)."""
        ed = self.editor
        if ed.state.keyframes and 0 <= k < len(ed.state.keyframes) and ed.state.keyframes[k].ease == ease:
            return True
        ok = ed.do(commands.set_keyframe_ease, k, ease, label="set easing")
        if ok:
            last = k == len(ed.state.keyframes) - 1
            ed.say(f"Keyframe {k + 1}: {ease}" + (" (used once another keyframe follows)" if last
                                                  else f" to keyframe {k + 2}"))
        return ok

    def type_duration(self, k: int, seconds: float) -> bool:
        """A duration typed into keyframe ``k``'s field (one undo step per typed value)."""
        ed = self.editor
        if ed.state.keyframes and 0 <= k < len(ed.state.keyframes) and ed.state.keyframes[k].duration == seconds:
            return True
        return ed.do(commands.set_keyframe_duration, k, seconds, label="set keyframe duration")
