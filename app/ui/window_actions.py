"""The window's own actions: the file choosers and questions, framing, quitting.

A part ``EditorApp`` (``app.ui.app``) owns: the actions of
``app.document.actions`` whose target is the window (they need the screen), and the answers
of its dialogs.  Whatever a dialog's answer opens next waits until the dialog has left the
screen (``after_modal``, run by the window's frame loop).
"""

from __future__ import annotations


from collections import deque


class WindowActions:
    """Menus' and keys' actions that need the window of ``app`` (an ``EditorApp``).

    ``after_modal``: what a dialog's answer opens next, once the dialog has gone.
    """

    def __init__(self, app):
        self.app = app
        self.editor = app.editor
        self.after_modal = deque()
        self._after_save = None           # what Save as… was asked for (quitting, opening)

    def _unless_unsaved(self, before: str, then, discarded=None) -> None:
        """``then()`` now, or after Save / Discard when there are unsaved changes (Cancel: never).

        Discard runs ``discarded`` (default ``then``): the work is given up only by what
        replaces it -- opening or a new session keep a copy in the recovery folder themselves --
        so a file chooser cancelled after Discard leaves the work on screen, still unsaved."""
        if self.editor.dirty:
            self.app.dialogs.ask_unsaved(before, then, discarded or then)
        else:
            then()

    def answer_unsaved(self, answer: str, then) -> None:
        """The question's answer; what comes next (a file chooser, quitting) runs once the
        question has left the screen."""
        if answer == "discard":
            self.after_modal.append(then)
        elif answer == "save":
            if self.editor.files.save():
                self.after_modal.append(then)
            elif self.editor.session_path is None and self.editor.state.ready:
                self._after_save = then              # no name yet: Save as…, then go on
                self.after_modal.append(self.app.dialogs.ask_save)

    def ask_open(self) -> None:
        self._unless_unsaved("opening another file", self.app.dialogs.ask_open)

    def new_session(self) -> None:
        self._unless_unsaved("starting a new session", self.editor.files.new)

    def ask_save(self) -> None:
        self._after_save = None
        self.app.dialogs.ask_save()

    def show_shortcuts(self) -> None:
        self.app.dialogs.show_shortcuts()

    def quit(self) -> None:
        """File > Quit, Ctrl+Q and the window's close button: asks first about unsaved work."""
        self._unless_unsaved("quitting", self.app.dpg.stop_dearpygui, self._quit_discarding)

    def _quit_discarding(self) -> None:
        """Quit after Discard: the work no longer counts as unsaved (a copy stays in the recovery
        folder's ``replaced/``), so no autosave is offered back next time."""
        self.editor.files.discard_changes()
        self.app.dpg.stop_dearpygui()

    def open_path(self, path: str) -> None:
        """Open ``path`` now (a chosen file; unsaved work before it is kept in the recovery folder)."""
        self.editor.player.stop()
        self.editor.files.open(path)
        self.app.fill_recent()

    def open_recent(self, path: str) -> None:
        self._unless_unsaved("opening another file", lambda: self.open_path(path))

    def save(self) -> None:
        if not self.editor.files.save():
            self.ask_save()

    def save_as(self, path: str) -> None:
        saved = self.editor.files.save(path)
        self.app.fill_recent()
        then, self._after_save = self._after_save, None
        if saved and then is not None:
            then()

    def fit_default(self) -> None:
        """Open on the face when there is one, else on the whole photo."""
        if self.editor.state.neutral is not None and self.editor.state.photo is not None:
            self.fit_face()
        else:
            self.app.canvas.fit()

    def fit_face(self) -> None:
        """The face fills most of the canvas (F)."""
        from app.ui.canvas_view import face_box

        state = self.editor.state
        if state.neutral is None or state.photo is None:
            self.app.canvas.fit()
            return
        self.app.canvas.fit(face_box(state.shown_face()))

    def fit_photo(self) -> None:
        self.app.canvas.fit()

    def export(self) -> None:
        """Export to the path field's file; anything already there is replaced only after the
        user said so (Cancel is the default)."""
        path = self.app.dpg.get_value(self.app.output.path)
        question = self.editor.export.question(path)
        if question:
            self.app.dialogs.ask_replace(question, lambda: self.editor.export.start(path, replace=True))
        else:
            self.editor.export.start(path)

    def answer_replace(self, then) -> None:
        """Replace was chosen: the export starts once the question has left the screen."""
        self.after_modal.append(then)

    def answer_recovery(self, item, answer: str) -> None:
        from app.document import recovery

        if answer == "recover":
            self.editor.files.recover(item)
        elif answer == "decline":
            target = recovery.decline(item)
            self.editor.say(f"Put the autosave aside in {target}")
