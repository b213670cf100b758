"""The timeline edited as an animator does: a keyframe dragged in time, each segment's easing.

``TimelineEdit`` is a part of the ``Editor`` (``editor.timeline_edit``), composed rather than
inherited so the editor stays one screen of history and actions.  Its methods take plain values
(a keyframe's index, seconds, an easing's name) and run pure commands
(``commands.set_keyframe_time``, ``commands.set_keyframe_ease``) through the editor's history,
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
