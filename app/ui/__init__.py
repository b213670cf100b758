"""The editor (``mien edit``): a pure state and its commands, and a Dear PyGui view of them.

* no display needed: ``state`` (frozen values), ``commands`` (state -> state),
  ``history`` (undo by snapshots), ``session`` (``.mien.json``), ``recovery``
  (autosave, crash recovery, recent files), ``editor`` (``Editor``: files, jobs,
  gestures, errors), ``scene``/``canvas_view`` (what the canvas shows), ``timeline``
  (keyframes -> frames -> export), ``solver``, ``autoplace``, ``preview``, ``jobs``;
* the window: ``app`` (``EditorApp``, ``main``), ``canvas``, ``panels``, ``dialogs``,
  ``theme``; ``scripted`` and ``xvfb`` drive it under a private X server.

See docs/editor.md.
"""
