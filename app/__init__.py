"""Mien: interactive facial-geometric-feature animation of novel faces.

Implements Yang et al., "Interactive Facial-Geometric-Feature Animation for
Generating Expressions of Novel Faces", IEICE Trans. Inf. & Syst. E94-D(5), 2011.

The package imports nothing heavy at start-up; subpackages load numpy, OpenCV,
scikit-learn or Dear PyGui only where they need them.
"""

__version__ = "0.1.0"
