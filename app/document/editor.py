"""The editor without its window: the state's history, every action, background jobs, playback.

``Editor`` is what the Dear PyGui view talks to.  Every input arrives as a plain method
call with plain values (photo-pixel coordinates, a button, a path) and becomes a pure
command on the state (``app.document.commands``), pushed onto the undo history.  Nothing
in ``app.document`` imports Dear PyGui, so all of it is tested without a display.  Errors
never escape: they become the status line and, for the ones the user must see (a corrupt
session, an unreadable photo, a failed export), a message the view shows in a dialog.

The editor's parts: this module (the history, the mix, keyframes, playback, jobs),
``files`` (opening, saving, recovery, export) and ``gestures`` (the mouse).  The actions
the window offers -- with their menu labels, shortcuts and help -- are listed once in
``app.document.actions``.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass

import numpy as np

from app.document import commands
from app.document.files import SessionFiles
from app.document.gestures import Gesture, Gestures
from app.document.history import History
from app.document.preview import SketchPreview
from app.document.playback import Playback
from app.document.state import EDITOR_METHODS, EditorState, same_work
from app.document.tasks import Job
from app.document.timeline_edit import TimelineEdit


@dataclass(frozen=True)
class Status:
    text: str
    level: str = "info"        # info, warning, error


def _draw_sketch(photo, neutral):
    from app.jobs.sketched import SketchedFace

    return SketchedFace.draw(photo, neutral)


class Editor(SessionFiles, Gestures):
    """The editing session behind the window.

    Parameters
    ----------
    solver : ModelSolver (default: the shipped expression model)
    autosaver : recovery.Autosaver or None (no autosave)
    landmarker : passed to ``app.jobs.landmarks.photo_landmarks`` (default: ``app.asm``'s, if any)
    background : run landmarking and sketch drawing in threads (False: inline, for tests)
    """

    def __init__(self, solver=None, autosaver=None, landmarker=None, background: bool = True):
        if solver is None:
            from app.document.solver import ModelSolver

            solver = ModelSolver()
        self.solver = solver
        self.autosaver = autosaver
        self.landmarker = landmarker
        self.background = background
        self.history = History(EditorState())
        self.session_path: str | None = None
        self.photo: np.ndarray | None = None
        self._saved = self.history.present
        self.status = Status("Open a photo (File > Open photo…, Ctrl+O) to start")
        self.alerts: deque[tuple[str, str]] = deque()     # (title, message) the view shows in a dialog
        self.revision = 0
        self.gesture: Gesture | None = None
        self.active_control: int | None = None
        self.hovered: int | None = None
        self.jobs: dict[str, Job] = {}
        self.faces: tuple = ()                            # the faces the landmarker found in the photo
        self.export_job: Job | None = None
        self.last_export: dict | None = None
        self.export_typed: str | None = None               # the export's file as typed, until it is used
        self.export_error: str | None = None                # why the last export failed, if it did
        self.preview = SketchPreview()
        self.move_ms: deque[float] = deque(maxlen=240)    # command time per mouse move while dragging
        self.playback: Playback | None = None
        self._token = 0                                   # which photo a background result belongs to
        self._merge = None                                # key of the last mergeable undo step
        self.timeline_edit = TimelineEdit(self)           # keyframes dragged in time, easing per segment

    @property
    def state(self) -> EditorState:
        return self.history.present

    @property
    def dirty(self) -> bool:
        """Unsaved work: set by edits and only by edits (not by the view: ``state.same_work``)."""
        return self.state.ready and not same_work(self.state, self._saved)

    def _set(self, history: History) -> None:
        if history is self.history:
            return
        self.history = history
        self.revision += 1
        if self.autosaver is not None and self.state.ready:
            self.autosaver.changed()

    def say(self, text: str, level: str = "info") -> None:
        self.status = Status(text, level)
        self.revision += 1

    def fail(self, message: str, title: str = "Error", dialog: bool = True) -> None:
        self.say(message, "error")
        if dialog:
            self.alerts.append((title, message))

    def _say_held(self, text: str) -> None:
        """``text`` on the status line, with how far the face follows when it is held back
        (a warning then); the line is only rewritten when it changes."""
        held = self.state.held_back
        status = Status(f"{text}: {held.describe()}", "warning") if held else Status(text)
        if status != self.status:
            self.status = status
            self.revision += 1

    def do(self, command, *args, step: bool = True, merge=None, quiet: bool = False, label: str | None = None,
           **kwargs) -> bool:
        """Run ``command(state, *args)``; a new undo step when ``step`` (else the present is replaced).

        ``merge``: consecutive steps with the same key (a slider pulled, a duration dragged) make
        one undo step.  ``label`` names the step for "Undone …" (default: the command's name).
        A ``ValueError`` from the command goes to the status line; returns whether it worked.
        """
        try:
            new = command(self.state, *args, **kwargs)
        except ValueError as exc:
            if not quiet:
                self.say(str(exc), "warning")
            return False
        if step and merge is not None and merge == self._merge:
            step = False
        self._merge = merge if step or merge is not None else self._merge
        label = label or command.__name__.replace("_", " ")
        self._set(self.history.push(new, label) if step else self.history.replace(new))
        return True

    def undo(self) -> None:
        if self.gesture is not None:
            return
        if not self.history.can_undo:
            self.say("Nothing to undo")
            return
        what = self.history.undo_label
        self._set(self.history.undo())
        self._merge = None
        self.say(f"Undone: {what}" if what else "Undone")

    def redo(self) -> None:
        if self.gesture is not None:
            return
        if not self.history.can_redo:
            self.say("Nothing to redo")
            return
        what = self.history.redo_label
        self._set(self.history.redo())
        self._merge = None
        self.say(f"Redone: {what}" if what else "Redone")

    # -- background jobs -------------------------------------------------------
    def _start(self, name: str, fn) -> None:
        token = self._token
        job = Job(name, fn)
        job.token = token
        self.jobs[name] = job
        if self.background:
            job.start()
        else:
            job._run()
        self.pump()

    def pump(self, now: float | None = None) -> None:
        """Apply finished background work; autosave when due.  Called once per frame."""
        for name, job in list(self.jobs.items()):
            if not job.done:
                continue
            del self.jobs[name]
            if getattr(job, "token", None) != self._token:
                continue
            if job.error is not None:
                self._job_failed(name, job)
            elif name == "landmarks":
                self._landmarks_found(job.result)
            elif name == "other face":
                self._other_face_found(job.result)
            elif name == "sketch":
                self.preview.set_assets(job.result)
                self.revision += 1
        if self.export_job is not None and self.export_job.done:
            self._export_finished(self.export_job)
            self.export_job = None
        self.autosave(now)

    def _job_failed(self, name: str, job: Job) -> None:
        if name == "warm-up":
            self.say(f"Warming up the solver failed: {job.error}", "warning")
        elif name == "sketch":
            self.say(f"The sketch preview is unavailable: {job.error}", "warning")
        else:
            self.fail(f"Finding the landmarks failed: {job.error}", "Landmarks")

    def _find_landmarks(self, image, path, at=None):
        """The photo's landmarks by the policy every command follows (``app.jobs.landmarks``),
        with the mean face as the editor's last resort."""
        from app.jobs.landmarks import photo_landmarks

        return photo_landmarks(path, image, landmarker=self.landmarker, at=at, mean_face=self.solver.mean_face)

    def _landmarks_found(self, placement) -> None:
        state = commands.place_landmarks(self.state, placement.points, placement.source, self.solver)
        self.history = History(state)
        self._saved = state
        self.revision += 1
        self.faces = placement.faces
        self.say(placement.message, "info" if placement.found else "warning")
        self._after_landmarks()

    def _other_face_found(self, placement) -> None:
        if placement.source != "landmarker":            # the landmarker failed there: keep this face
            self.say(f"No landmarks for that face: {placement.message}", "warning")
        elif self.do(commands.place_landmarks, placement.points, placement.source, self.solver):
            self.say(f"{placement.message}; Ctrl+Z goes back to the other face")
            self._after_landmarks()

    def _after_landmarks(self) -> None:
        state = self.state
        if self.photo is not None and state.neutral is not None:
            photo, neutral = self.photo, np.asarray(state.neutral)
            self._start("sketch", lambda job: _draw_sketch(photo, neutral))
        if state.neutral is not None and self.background:
            # compile every method's solves for this face now, so the first drag with each is fast
            neutral = np.asarray(state.neutral)
            self._start("warm-up", lambda job: self.solver.warm_up(neutral, (state.method,) + EDITOR_METHODS))

    def _restart_sketch(self) -> None:
        if self.photo is not None and self.state.neutral is not None:
            photo, neutral = self.photo, np.asarray(self.state.neutral)
            self._start("sketch", lambda job: _draw_sketch(photo, neutral))

    @staticmethod
    def _name(index: int) -> str:
        from app.landmarks import get_layout

        return f"{get_layout('face80').point_names[index].replace('_', ' ')} ({index})"

    # -- the expression ----------------------------------------------------------
    def apply_preset(self, label: str, intensity: float = 1.0) -> bool:
        """A preset button: this expression alone at ``intensity``."""
        switched = self.state.mode != "expression"
        ok = self.do(commands.apply_preset, label, intensity, self.solver)
        if ok:
            self._say_held(f"{label.capitalize()} at {intensity:.2f} ({self.solver.last_ms:.1f} ms)"
                           + (" -- switched to Expression mode" if switched else ""))
        return ok

    def set_mix_weight(self, label: str, weight: float) -> bool:
        """A mixer slider pulled: ``label`` at ``weight``, the rest of the mix as it is; one pull
        of one slider is one undo step."""
        switched = self.state.mode != "expression"
        ok = self.do(commands.set_mix_weight, label, weight, self.solver, merge=("mix", label))
        if ok:
            mix = self.state.mix
            self._say_held(f"Mix: {mix.name if mix else 'none'} ({self.solver.last_ms:.1f} ms)"
                           + (" -- switched to Expression mode" if switched else ""))
        return ok

    def end_slider(self) -> None:
        """A slider was let go: the next pull is a new undo step."""
        self._merge = None

    def set_method(self, method: str) -> bool:
        ok = self.do(commands.set_method, method, self.solver)
        if ok:
            self._say_held(f"Method {method}: solved in {self.solver.last_ms:.2f} ms")
        return ok

    def set_mode(self, mode: str) -> bool:
        return self.do(commands.set_mode, mode, step=False)

    def set_setting(self, **changes) -> bool:
        """Display toggles and export choices: remembered, not undo steps."""
        return self.do(commands.change_settings, step=False, **changes)

    def set_canvas_view(self, mode: str) -> bool:
        """What the canvas shows under the points (``state.CANVAS_VIEWS``)."""
        ok = self.set_setting(canvas_view=mode)
        if ok and mode != "curves" and self.preview.assets is None:
            self.say("The canvas shows it once the sketch is drawn…")
        return ok

    def cycle_canvas_view(self) -> None:
        """V: photo and curves -> the photo warped to the face -> the sketch -> …"""
        from app.document.state import CANVAS_VIEWS

        now = self.state.settings.canvas_view
        self.set_canvas_view(CANVAS_VIEWS[(CANVAS_VIEWS.index(now) + 1) % len(CANVAS_VIEWS)])

    def clear_controls(self) -> None:
        if self.do(commands.clear_controls, self.solver):
            self.say("Cleared every control: the neutral face")

    def clear_mix(self) -> None:
        if self.do(commands.clear_mix, self.solver):
            self._say_held("The mix is cleared: only your controls drive the face")

    def reset_landmarks(self) -> None:
        if self.do(commands.reset_landmarks, self.solver):
            self.say("Landmarks reset to where they were placed")

    # -- the timeline ----------------------------------------------------------
    def add_keyframe(self) -> None:
        if self.do(commands.add_keyframe):
            k = self.state.selected
            self.say(f"Added keyframe {k + 1}: {self.state.keyframes[k].name}")

    def _selected(self) -> int | None:
        k = self.state.selected
        if k is None:
            self.say("Select a keyframe first (click its card)", "warning")
        return k

    def update_keyframe(self) -> None:
        k = self._selected()
        if k is not None and self.do(commands.update_keyframe, k):
            self.say(f"Keyframe {k + 1} now holds the face on screen")

    def load_keyframe(self) -> None:
        k = self._selected()
        if k is not None and self.do(commands.load_keyframe, k, self.solver):
            self.say(f"Editing keyframe {k + 1}: change the face, then Update")

    def remove_keyframe(self) -> None:
        k = self._selected()
        if k is not None:
            self.do(commands.remove_keyframe, k)

    def move_keyframe(self, offset: int) -> None:
        k = self._selected()
        if k is not None:
            self.do(commands.move_keyframe, k, offset)

    def select_keyframe(self, k: int) -> None:
        self.do(commands.select_keyframe, k, step=False)

    # -- playback ----------------------------------------------------------------
    def toggle_play(self, now: float | None = None) -> None:
        """Space: play the timeline on the canvas (every frame solved once, then looped), or stop."""
        if self.playback is not None:
            self.stop_play()
            return
        from app.document.timeline import sample_faces

        state = self.state
        if not state.keyframes:
            self.say("The timeline is empty: add keyframes to play", "warning")
            return
        fps = state.settings.export_fps
        faces = sample_faces(state, self.solver, fps=fps)
        self.playback = Playback(faces, fps, time.perf_counter() if now is None else now)
        self.revision += 1
        self.say(f"Playing {len(faces)} frames at {fps:g} fps (Space or Stop to end)")

    def stop_play(self) -> None:
        if self.playback is not None:
            self.playback = None
            self.revision += 1

    def playhead(self, now: float | None = None) -> float | None:
        """Seconds into the timeline while playing, else None."""
        if self.playback is None:
            return None
        return self.playback.time_at(time.perf_counter() if now is None else now)

    def playing_face(self, now: float | None = None) -> np.ndarray | None:
        """The face the timeline shows at ``now`` while playing, else None."""
        if self.playback is None:
            return None
        return self.playback.face_at(time.perf_counter() if now is None else now)
