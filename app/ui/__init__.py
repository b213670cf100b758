"""The editor's window (``mien edit``): a Dear PyGui view of ``app.document``'s editor.

Only the view: it renders the editor's state and turns input into the editor's method
calls.  ``app`` (``EditorApp``, ``main``: building, the frame loop) owns three parts:
``drawing`` (``Redraw``: state -> widgets, on the editor's change event), ``input`` (mouse and
keys, through the action table of ``app.document.actions``) and ``window_actions`` (the
actions that need the screen); then ``canvas``, ``canvas_view`` (zoom and pan),
``scene`` (what the canvas shows, as arrays), ``panels``, ``dialogs``, ``theme``, ``timing``.

See docs/editor.md and docs/architecture.md.
"""
