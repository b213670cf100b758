"""Mien: interactive facial-geometric-feature animation of novel faces.

Implements Yang et al., "Interactive Facial-Geometric-Feature Animation for
Generating Expressions of Novel Faces", IEICE Trans. Inf. & Syst. E94-D(5), 2011.

The package imports nothing heavy at start-up; subpackages load numpy, OpenCV,
scikit-learn or Dear PyGui only where they need them.
"""

import os as _os

__version__ = "0.1.0"

# Mien's matrices are small (a few hundred rows at most): BLAS threads only add start-up cost
# and, on a busy 2-core machine, contention -- measured: a first solve of a drag took 250-300 ms
# with OpenBLAS's threads and 6-9 ms with one.  Set before NumPy loads; a user's setting wins.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")
