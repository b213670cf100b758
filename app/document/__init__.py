"""The editing session without its window: everything the user makes, and every action on it.

No module here imports Dear PyGui; all of it is tested without a display, and
``mien animate --session`` exports a saved timeline through it alone.

* ``state`` (frozen values), ``commands`` (state -> state), ``history`` (undo by snapshots);
* ``session`` (the ``.mien.json`` format), ``recovery`` (autosave, crash recovery, recent files);
* ``timeline`` (keyframes -> faces per frame), ``export`` (a timeline's frames written out);
* ``solver`` (the expression model behind one lock, timed), ``preview`` (the live sketch);
* ``editor`` (``Editor``: the history, the expression, the change event), a facade over the
  parts it owns: ``files``, ``editor_export``, ``gestures``, ``timeline_edit``, ``playback``
  (``Player``), ``photo_jobs``, and the job runner (``app.jobs.runner``, on ``concurrent.futures``);
  ``actions`` (the table of menus, shortcuts and help).
"""
