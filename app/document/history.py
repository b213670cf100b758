"""Undo and redo by snapshots: the states before and after, nothing to invert.

States are immutable and share their arrays, so a snapshot costs a few objects.
A gesture (one mouse drag, one slider pull) is one step: the first change of the
gesture is ``push``-ed, the following ones ``replace`` the present.  Each step keeps a
label ("add keyframe", "drag of mouth corner left (60)") so undo can say what it undid.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from app.document.state import EditorState

LIMIT = 200


@dataclass(frozen=True, eq=False)
class History:
    """``past`` (oldest first), the ``present`` state and the ``future`` (next first).

    ``labels[k]`` names the step that made ``(past + (present,) + future)[k]`` (the first
    state's is "").
    """

    present: EditorState
    past: tuple[EditorState, ...] = ()
    future: tuple[EditorState, ...] = ()
    limit: int = LIMIT
    labels: tuple[str, ...] = ("",)

    def push(self, state: EditorState, label: str = "") -> "History":
        """A new step named ``label``: the present goes to the past, the future is dropped."""
        if state is self.present:
            return self
        past = (self.past + (self.present,))[-self.limit:]
        kept = self.labels[:len(self.past) + 1][-len(past):]
        return replace(self, present=state, past=past, future=(), labels=kept + (str(label),))

    @property
    def undo_label(self) -> str:
        """What ``undo`` would take back."""
        return self.labels[len(self.past)]

    @property
    def redo_label(self) -> str:
        """What ``redo`` would do again."""
        return self.labels[len(self.past) + 1] if self.future else ""

    def replace(self, state: EditorState) -> "History":
        """Change the present without a new step (the rest of a gesture; display toggles)."""
        return replace(self, present=state)

    @property
    def can_undo(self) -> bool:
        return bool(self.past)

    @property
    def can_redo(self) -> bool:
        return bool(self.future)

    def undo(self) -> "History":
        if not self.past:
            return self
        return replace(self, present=self.past[-1], past=self.past[:-1], future=(self.present,) + self.future)

    def redo(self) -> "History":
        if not self.future:
            return self
        return replace(self, present=self.future[0], past=self.past + (self.present,), future=self.future[1:])
