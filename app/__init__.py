"""Mien: interactive facial-geometric-feature animation of novel faces.

Implements Yang et al., "Interactive Facial-Geometric-Feature Animation for
Generating Expressions of Novel Faces", IEICE Trans. Inf. & Syst. E94-D(5), 2011.

The package imports nothing heavy at start-up and changes no process setting;
subpackages load NumPy, OpenCV, scikit-learn or Dear PyGui only where they need them.
Mien's own programs set their process up in ``app.runtime``.
"""

__version__ = "0.1.0"
