"""Facial sketches: stroke vectors drawn from a photo and its landmarks, warped and animated.

The pieces, one concept per module:

* ``stroke``     -- ``Stroke`` (polyline, width profile, colour) and ``Sketch``
* ``features``   -- strokes re-drawn from the landmarks (lids, irises, brows, nose, lips, teeth, jaw)
* ``details``    -- strokes traced from the photo (hair, ears, glasses, folds), via ``trace``
* ``extract``    -- ``sketch_from_photo``: both together
* ``mesh``       -- landmarks plus still anchors, triangulated; untangled so warps never fold
* ``binding``    -- ``SketchBinding``: barycentric binding of strokes, warp to a new geometry
* ``outline``, ``render``, ``view`` -- anti-aliased rasterisation at any size
* ``photo_warp`` -- the photo, piecewise-affine warped with the same mesh
* ``svg``        -- writing sketches as SVG, reading Mien and plain SVG files
* ``animation``  -- keyframes (geometries or control drags), easing, frame sampling
* ``frames``     -- one frame of a geometry in a style (sketch, photo, both)
* ``export``     -- atomic PNG/SVG frame folders, GIF and MP4; ``progress`` -- the bar
* ``pipeline``   -- the headless job behind ``mien sketch`` / ``mien animate``
* ``simulated``  -- expression geometries from the simulator (tests, benchmarks, pictures)
* ``strip``      -- the documentation's picture strip (``python -m app.sketch.strip``)
"""
