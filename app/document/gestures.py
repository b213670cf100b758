"""The editor's pointer gestures: picking a landmark, dragging it, releasing it.

A part the ``Editor`` owns (``editor.gestures``).  The view sends plain
photo-pixel positions; a drag is one undo step (the grab on mouse-down, every move replacing
the present), and in Landmarks mode a click on another face fits that face.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass

import numpy as np

from app.document import commands


@dataclass
class Gesture:
    """A mouse drag in progress: which point, in which mode, and whether it changed anything."""

    index: int
    mode: str
    moved: bool = False


def nearest_landmark(points: np.ndarray | None, position, radius: float, prefer=()) -> int | None:
    """The landmark nearest ``position`` within ``radius`` (same units), or None.

    Points listed in ``prefer`` (the controls) win over others within the radius,
    so a control sitting on top of another landmark stays grabbable.
    """
    if points is None or len(points) == 0:
        return None
    d = np.hypot(*(np.asarray(points, dtype=float) - np.asarray(position, dtype=float).reshape(2)).T)
    prefer = [i for i in prefer if 0 <= i < len(points) and d[i] <= radius]
    if prefer:
        return int(min(prefer, key=lambda i: d[i]))
    i = int(np.argmin(d))
    return i if d[i] <= radius else None


def point_name(index: int) -> str:
    """"mouth corner left (60)": a face80 landmark as the status line names it."""
    from app.landmarks import get_layout

    return f"{get_layout('face80').point_names[index].replace('_', ' ')} ({index})"


class Gestures:
    """Mouse input for ``editor``: hover, press, drag, release, and the Delete key.

    ``current`` is the drag in progress, ``hovered`` the point under the pointer,
    ``active_control`` the control grabbed last (Delete removes it), ``move_ms`` the command
    time per mouse move while dragging.
    """

    def __init__(self, editor):
        self.editor = editor
        self.current: Gesture | None = None
        self.hovered: int | None = None
        self.active_control: int | None = None
        self.move_ms: deque[float] = deque(maxlen=240)

    def reset(self) -> None:
        """A new photo or session: no drag, no hovered or grabbed point."""
        self.current = self.hovered = self.active_control = None

    def pick(self, position, radius: float) -> int | None:
        """The landmark under ``position`` (photo pixels) within ``radius`` photo pixels."""
        state = self.editor.state
        prefer = tuple(state.control_map()) if state.mode == "expression" else ()
        return nearest_landmark(state.shown_face(), position, radius, prefer)

    def hover(self, position, radius: float) -> None:
        """The pointer is at ``position`` (None: it left the canvas)."""
        if self.current is not None:
            return
        index = self.pick(position, radius) if self.editor.state.ready and position is not None else None
        if index != self.hovered:
            self.hovered = index
            self.editor.changed("pointer")

    def pointer_down(self, position, button: str = "left", radius: float = 6.0) -> bool:
        """Mouse button pressed over the canvas at ``position`` (photo pixels)."""
        ed = self.editor
        if not ed.state.ready:
            return False
        index = self.pick(position, radius)
        if button == "right":
            if index is not None and ed.state.mode == "expression" and ed.state.control(index) is not None:
                ed.do(commands.remove_control, index, ed.solver)
                ed.say(f"Removed the control on {point_name(index)}")
                return True
            return False
        if index is None:
            return ed.state.mode == "landmarks" and ed.photo_jobs.fit_face_at(position)
        if ed.state.mode == "expression":
            ed.do(commands.grab, index, label=f"drag of {point_name(index)}")
            self.active_control = index
        self.current = Gesture(index, ed.state.mode)
        self.hovered = index
        ed.changed("pointer")
        return True

    def pointer_move(self, position) -> float | None:
        """Mouse moved with the button held: the dragged point follows; returns the ms it took."""
        g, ed = self.current, self.editor
        if g is None:
            return None
        t = time.perf_counter()
        if g.mode == "expression":       # the grab on mouse down was the undo step
            ok = ed.do(commands.drag_control, g.index, position, ed.solver, step=False)
        else:                            # the first move is the step, the others replace it
            ok = ed.do(commands.move_landmark, g.index, position, step=not g.moved,
                       label=None if g.moved else f"landmark move of {point_name(g.index)}")
        ms = (time.perf_counter() - t) * 1000.0
        if ok:
            g.moved = True
            self.move_ms.append(ms)
            if g.mode == "expression":
                ed.say_held(f"Dragging {point_name(g.index)}")
        return ms

    def pointer_up(self) -> None:
        g, ed = self.current, self.editor
        if g is None:
            return
        self.current = None
        if g.mode == "landmarks":
            ed.do(commands.finish_landmarks, ed.solver, step=False)
            if g.moved:
                ed.photo_jobs.draw_sketch()
        ed.changed("pointer")
        if g.moved and g.mode == "expression":
            ed.say_held(f"Moved {point_name(g.index)}")
        elif g.moved:
            ed.say(f"Moved {point_name(g.index)}" + (" (mirrored)" if ed.state.settings.mirror else ""))

    def delete(self) -> None:
        """The Delete key: the last grabbed control, else the selected keyframe."""
        ed = self.editor
        if self.active_control is not None and ed.state.control(self.active_control) is not None:
            index = self.active_control
            if ed.do(commands.remove_control, index, ed.solver):
                ed.say(f"Removed the control on {point_name(index)}")
            self.active_control = None
        elif ed.state.selected is not None:
            name = ed.state.keyframes[ed.state.selected].name
            if ed.do(commands.remove_keyframe, ed.state.selected):
                ed.say(f"Removed keyframe {name!r}")
        else:
            ed.say("Nothing selected to delete")
