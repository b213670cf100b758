"""Editors for tests without a window: landmarkers that stand in for ``app.asm``, one editor made
the way the tests need it (no background threads, autosave on request)."""

from __future__ import annotations

from app.document import recovery
from app.document.editor import Editor


class NoLandmarker:
    """Stands in for ``app.asm``: finds no face, so the tests do not depend on its model."""

    def fit(self, image):
        from app.asm import NoFaceFound

        raise NoFaceFound("no face in the test")


class FixedLandmarker:
    def __init__(self, points):
        self.points = points

    def fit(self, image):
        return type("Fit", (), {"points": self.points, "quality": 0.9})()

    def detect(self, image):
        return []


def make_editor(solver, autosave=False, landmarker=None):
    saver = recovery.Autosaver(delay=0.0) if autosave else None
    return Editor(solver=solver, autosaver=saver, landmarker=landmarker or NoLandmarker(), background=False)
