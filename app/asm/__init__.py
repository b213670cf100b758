"""In-house Active Shape Model landmarker: places the face80 landmarks on a photo.

``Landmarker.default()`` is trained on rendered simulated faces only (no annotated
photos ship with Mien); ``Landmarker.train`` learns from any annotated photos.
"""

from app.asm.detect import NoFaceFound
from app.asm.landmarker import Fit, Landmarker, LandmarkerUnavailable

__all__ = ["Fit", "Landmarker", "LandmarkerUnavailable", "NoFaceFound"]
