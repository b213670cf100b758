"""The editor's window (``mien edit``): a Dear PyGui view of ``app.document``'s editor.

Only the view: it renders the editor's state and turns input into the editor's method
calls.  ``app`` (``EditorApp``, ``main``: building, the frame loop, the window's own
actions), ``drawing`` (state -> widgets), ``input`` (mouse and keys, through the action
table of ``app.document.actions``), ``canvas``, ``canvas_view`` (zoom and pan),
``scene`` (what the canvas shows, as arrays), ``panels``, ``dialogs``, ``theme``, ``timing``.

See docs/editor.md and docs/architecture.md.
"""
