"""The photo's background work: its landmarks, another face's, the sketch, the solver's warm-up.

A part the ``Editor`` owns (``editor.photo_jobs``).  Each job runs through the
editor's runner (``editor.jobs``, ``app.jobs.runner``) with its own completion callbacks,
applied on the editor's thread; a new photo or session forgets the jobs of the one before
(``forget``), so a late result never lands on the wrong photo.
"""

from __future__ import annotations

import numpy as np

from app.document import commands
from app.document.state import EDITOR_METHODS

NAMES = ("landmarks", "other face", "sketch", "warm-up")


def _draw_sketch(photo, neutral):
    from app.jobs.sketched import SketchedFace

    return SketchedFace.draw(photo, neutral)


class PhotoJobs:
    """Landmarking, sketch drawing and warm-up for ``editor``; ``faces`` are the faces the
    landmarker found in the photo (a click on another one fits it)."""

    def __init__(self, editor):
        self.editor = editor
        self.faces: tuple = ()

    def _start(self, name: str, fn, on_done, on_error) -> None:
        self.editor.jobs.start(name, fn, on_done, on_error)
        self.editor.jobs.pump()          # inline (tests): applied at once

    def forget(self) -> None:
        """Another photo or session: the jobs of this one are dropped unapplied."""
        self.editor.jobs.discard(*NAMES)
        self.faces = ()

    def _landmarks(self, image, path, at=None):
        """The photo's landmarks by the policy every command follows (``app.jobs.landmarks``),
        with the mean face as the editor's last resort."""
        from app.jobs.landmarks import photo_landmarks

        ed = self.editor
        return photo_landmarks(path, image, landmarker=ed.landmarker, at=at, mean_face=ed.solver.mean_face)

    def _landmarks_failed(self, error: BaseException) -> None:
        self.editor.fail(f"Finding the landmarks failed: {error}", "Landmarks")

    def find_landmarks(self, image, path: str) -> None:
        """Place the photo's landmarks (in the background); the new photo's history starts there."""
        self._start("landmarks", lambda job: self._landmarks(image, path), self._landmarks_found,
                    self._landmarks_failed)

    def _landmarks_found(self, placement) -> None:
        ed = self.editor
        ed.begin(commands.place_landmarks(ed.state, placement.points, placement.source, ed.solver))
        self.faces = placement.faces
        ed.say(placement.message, "info" if placement.found else "warning")
        self.after_landmarks()

    def fit_face_at(self, position) -> bool:
        """A click on another face than the one shown: fit that one instead (in the background).
        Returns whether there was one to fit."""
        from app.jobs.landmarks import face_to_pick

        ed = self.editor
        face = face_to_pick(self.faces, ed.state.neutral, position)
        if face is None or ed.photo is None or "other face" in ed.jobs:
            return False
        image, path, centre = ed.photo, ed.state.photo.path, tuple(face.centre)
        ed.say("Looking for the landmarks of the face you clicked…")
        self._start("other face", lambda job: self._landmarks(image, path, centre), self._other_face_found,
                    self._landmarks_failed)
        return True

    def _other_face_found(self, placement) -> None:
        ed = self.editor
        if placement.source != "landmarker":            # the landmarker failed there: keep this face
            ed.say(f"No landmarks for that face: {placement.message}", "warning")
        elif ed.do(commands.place_landmarks, placement.points, placement.source, ed.solver):
            ed.say(f"{placement.message}; Ctrl+Z goes back to the other face")
            self.after_landmarks()

    def after_landmarks(self) -> None:
        """The face is placed: draw its sketch and, in the background, compile every method's
        solves for it, so the first drag with each is fast."""
        ed = self.editor
        self.draw_sketch()
        if ed.state.neutral is not None and ed.jobs.background:
            neutral, methods = np.asarray(ed.state.neutral), (ed.state.method,) + EDITOR_METHODS
            self._start("warm-up", lambda job: ed.solver.warm_up(neutral, methods), lambda result: None,
                        lambda error: ed.say(f"Warming up the solver failed: {error}", "warning"))

    def draw_sketch(self) -> None:
        """(Re)draw the sketch of the photo for the face's landmarks (the preview and the canvas)."""
        ed = self.editor
        if ed.photo is None or ed.state.neutral is None:
            return
        photo, neutral = ed.photo, np.asarray(ed.state.neutral)
        self._start("sketch", lambda job: _draw_sketch(photo, neutral), self._sketch_drawn,
                    lambda error: ed.say(f"The sketch preview is unavailable: {error}", "warning"))

    def _sketch_drawn(self, assets) -> None:
        self.editor.preview.set_assets(assets)
        self.editor.changed("preview")
