"""Headless work: what a command does with a photo, shared by the CLI, the editor and batches.

* ``app.images`` (below this package, as the landmarker reads photos too) is the one
  photo decoder;
* ``landmarks`` -- where a photo's landmarks come from (one policy, typed errors);
* ``sketched`` -- a photo's sketch bound to its landmarks, and its frames;
* ``animate`` -- the main job: photo -> landmarks -> sketch -> expression -> GIF/MP4/frames;
* ``batch`` -- any per-photo job over a folder, in worker processes (``cluster``: on Dask);
* ``runner`` -- background work with its own completion callbacks (the editor's ``Jobs``);
* ``strip`` -- the documentation's picture strip.

Nothing here imports the editor or Dear PyGui.
"""
