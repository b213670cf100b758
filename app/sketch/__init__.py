"""Facial sketches: stroke vectors drawn from a photo and its landmarks, warped and animated.

The pieces, one concept per module:

* ``stroke``    -- ``Stroke`` (polyline, width profile, colour) and ``Sketch``
* ``features``  -- strokes re-drawn from the landmarks (lids, irises, brows, nose, lips, jaw)
* ``details``   -- strokes traced from the photo (hair, ears, glasses, folds), via ``trace``
* ``mesh``      -- landmarks plus still anchors, triangulated; untangled so warps never fold
* ``binding``   -- ``SketchBinding``: barycentric binding of strokes, warp to a new geometry
* ``outline``, ``render``, ``view`` -- anti-aliased rasterisation at any size
* ``simulated`` -- expression geometries from the simulator (tests, benchmarks, pictures)
"""
