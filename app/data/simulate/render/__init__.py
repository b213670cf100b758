"""A face renderer: photos of simulated faces with exact landmarks, for training the landmarker."""

from app.data.simulate.render.face import Rendered, render_face

__all__ = ["Rendered", "render_face"]
