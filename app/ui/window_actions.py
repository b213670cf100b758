"""The window's own actions: the file choosers and questions, framing, quitting.

A part of ``EditorApp`` (``app.ui.app``): the actions of ``app.document.actions`` whose
target is the window (they need the screen), and the answers of its dialogs.  Whatever a
dialog's answer opens next waits until the dialog has left the screen (``_after_modal``).
"""

from __future__ import annotations


class WindowActions:
    """Menus' and keys' actions that need the window, for ``EditorApp``."""

    def _unless_unsaved(self, before: str, then, discarded=None) -> None:
        """``then()`` now, or after Save / Discard when there are unsaved changes (Cancel: never).

        Discard runs ``discarded`` (default ``then``): the work is given up only by what
        replaces it -- opening or a new session keep a copy in the recovery folder themselves --
        so a file chooser cancelled after Discard leaves the work on screen, still unsaved."""
        if self.editor.dirty:
            self.dialogs.ask_unsaved(before, then, discarded or then)
        else:
            then()

    def answer_unsaved(self, answer: str, then) -> None:
        """The question's answer; what comes next (a file chooser, quitting) runs once the
        question has left the screen."""
        if answer == "discard":
            self._after_modal.append(then)
        elif answer == "save":
            if self.editor.save():
                self._after_modal.append(then)
            elif self.editor.session_path is None and self.editor.state.ready:
                self._after_save = then              # no name yet: Save as…, then go on
                self._after_modal.append(self.dialogs.ask_save)

    def ask_open(self) -> None:
        self._unless_unsaved("opening another file", self.dialogs.ask_open)

    def new_session(self) -> None:
        self._unless_unsaved("starting a new session", self.editor.new)

    def ask_save(self) -> None:
        self._after_save = None
        self.dialogs.ask_save()

    def show_shortcuts(self) -> None:
        self.dialogs.show_shortcuts()

    def quit(self) -> None:
        """File > Quit, Ctrl+Q and the window's close button: asks first about unsaved work."""
        self._unless_unsaved("quitting", self.dpg.stop_dearpygui, self._quit_discarding)

    def _quit_discarding(self) -> None:
        """Quit after Discard: the work no longer counts as unsaved (a copy stays in the recovery
        folder's ``replaced/``), so no autosave is offered back next time."""
        self.editor.discard_changes()
        self.dpg.stop_dearpygui()

    def open_path(self, path: str) -> None:
        """Open ``path`` now (a chosen file; unsaved work before it is kept in the recovery folder)."""
        self.editor.stop_play()
        self.editor.open(path)
        self._fill_recent()

    def open_recent(self, path: str) -> None:
        self._unless_unsaved("opening another file", lambda: self.open_path(path))

    def save(self) -> None:
        if not self.editor.save():
            self.ask_save()

    def save_as(self, path: str) -> None:
        saved = self.editor.save(path)
        self._fill_recent()
        then, self._after_save = self._after_save, None
        if saved and then is not None:
            then()

    def _fit_default(self) -> None:
        """Open on the face when there is one, else on the whole photo."""
        if self.editor.state.neutral is not None and self.editor.state.photo is not None:
            self.fit_face()
        else:
            self.canvas.fit()

    def fit_face(self) -> None:
        """The face fills most of the canvas (F)."""
        from app.ui.canvas_view import face_box

        state = self.editor.state
        if state.neutral is None or state.photo is None:
            self.canvas.fit()
            return
        self.canvas.fit(face_box(state.shown_face()))
        self._canvas_rev = -1

    def fit_photo(self) -> None:
        self.canvas.fit()
        self._canvas_rev = -1

    def export(self) -> None:
        """Export to the path field's file; anything already there is replaced only after the
        user said so (Cancel is the default)."""
        path = self.dpg.get_value(self.output.path)
        question = self.editor.export_question(path)
        if question:
            self.dialogs.ask_replace(question, lambda: self.editor.start_export(path, replace=True))
        else:
            self.editor.start_export(path)

    def answer_replace(self, then) -> None:
        """Replace was chosen: the export starts once the question has left the screen."""
        self._after_modal.append(then)

    def answer_recovery(self, item, answer: str) -> None:
        from app.document import recovery

        if answer == "recover":
            self.editor.recover(item)
        elif answer == "decline":
            target = recovery.decline(item)
            self.editor.say(f"Put the autosave aside in {target}")
