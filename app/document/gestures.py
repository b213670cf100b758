"""The editor's pointer gestures: picking a landmark, dragging it, releasing it.

A part of ``Editor`` (``app.document.editor``).  The view sends plain photo-pixel
positions; a drag is one undo step (the grab on mouse-down, every move replacing the
present), and in Landmarks mode a click on another face fits that face.
"""

from __future__ import annotations

import time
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


class Gestures:
    """Mouse input for ``Editor``: hover, press, drag, release, and the Delete key."""

    def pick(self, position, radius: float) -> int | None:
        """The landmark under ``position`` (photo pixels) within ``radius`` photo pixels."""
        state = self.state
        prefer = tuple(state.control_map()) if state.mode == "expression" else ()
        return nearest_landmark(state.shown_face(), position, radius, prefer)

    def hover(self, position, radius: float) -> None:
        """The pointer is at ``position`` (None: it left the canvas)."""
        if self.gesture is not None:
            return
        index = self.pick(position, radius) if self.state.ready and position is not None else None
        if index != self.hovered:
            self.hovered = index
            self.revision += 1

    def pointer_down(self, position, button: str = "left", radius: float = 6.0) -> bool:
        """Mouse button pressed over the canvas at ``position`` (photo pixels)."""
        if not self.state.ready:
            return False
        index = self.pick(position, radius)
        if button == "right":
            if index is not None and self.state.mode == "expression" and self.state.control(index) is not None:
                self.do(commands.remove_control, index, self.solver)
                self.say(f"Removed the control on {self._name(index)}")
                return True
            return False
        if index is None:
            return self.state.mode == "landmarks" and self._pick_face(position)
        if self.state.mode == "expression":
            self.do(commands.grab, index, label=f"drag of {self._name(index)}")
            self.active_control = index
        self.gesture = Gesture(index, self.state.mode)
        self.hovered = index
        self.revision += 1
        return True

    def pointer_move(self, position) -> float | None:
        """Mouse moved with the button held: the dragged point follows; returns the ms it took."""
        g = self.gesture
        if g is None:
            return None
        t = time.perf_counter()
        if g.mode == "expression":       # the grab on mouse down was the undo step
            ok = self.do(commands.drag_control, g.index, position, self.solver, step=False)
        else:                            # the first move is the step, the others replace it
            ok = self.do(commands.move_landmark, g.index, position, step=not g.moved,
                         label=None if g.moved else f"landmark move of {self._name(g.index)}")
        ms = (time.perf_counter() - t) * 1000.0
        if ok:
            g.moved = True
            self.move_ms.append(ms)
            if g.mode == "expression":
                self._say_held(f"Dragging {self._name(g.index)}")
        return ms

    def pointer_up(self) -> None:
        g = self.gesture
        if g is None:
            return
        self.gesture = None
        if g.mode == "landmarks":
            self.do(commands.finish_landmarks, self.solver, step=False)
            if g.moved:
                self._restart_sketch()
        self.revision += 1
        if g.moved and g.mode == "expression":
            self._say_held(f"Moved {self._name(g.index)}")
        elif g.moved:
            self.say(f"Moved {self._name(g.index)}" + (" (mirrored)" if self.state.settings.mirror else ""))

    def _pick_face(self, position) -> bool:
        """A click on another face than the one shown: fit that one instead (in the background)."""
        from app.jobs.landmarks import face_to_pick

        face = face_to_pick(self.faces, self.state.neutral, position)
        if face is None or self.photo is None or "other face" in self.jobs:
            return False
        image, path, centre = self.photo, self.state.photo.path, tuple(face.centre)
        self.say("Looking for the landmarks of the face you clicked…")
        self._start("other face", lambda job: self._find_landmarks(image, path, centre))
        return True

    def delete(self) -> None:
        """The Delete key: the last grabbed control, else the selected keyframe."""
        if self.active_control is not None and self.state.control(self.active_control) is not None:
            index = self.active_control
            if self.do(commands.remove_control, index, self.solver):
                self.say(f"Removed the control on {self._name(index)}")
            self.active_control = None
        elif self.state.selected is not None:
            name = self.state.keyframes[self.state.selected].name
            if self.do(commands.remove_keyframe, self.state.selected):
                self.say(f"Removed keyframe {name!r}")
        else:
            self.say("Nothing selected to delete")
