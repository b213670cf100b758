"""Dialogs (Dear PyGui): file choosers, error messages, unsaved changes, crash recovery, shortcuts.

File choosers only collect a path and hand it to the app; messages come from the
editor's ``alerts`` queue, so every error the editor reports reaches the screen.
"""

from __future__ import annotations

import time
from pathlib import Path

from app.document.actions import help_lines
from app.ui import theme

PHOTO_KINDS = (("Photos and sessions", (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp", ".json")),
               ("All files", ()))
SESSION_KINDS = (("Sessions (.mien.json)", (".json",)), ("All files", ()))
EXPORT_KINDS = (("GIF and MP4", (".gif", ".mp4")), ("All files", ()))


class Dialogs:
    def __init__(self, dpg, app):
        self.dpg, self.app = dpg, app
        self._pending: list = []
        self.open_chooser = self._chooser("Open a photo or a session", app.actions.open_path, PHOTO_KINDS, "open")
        self.save_chooser = self._chooser("Save the session", app.actions.save_as, SESSION_KINDS, "save")
        self.export_chooser = self._chooser("Export to", self._export_chosen, EXPORT_KINDS, "export")
        with dpg.window(label="Message", modal=True, show=False, no_resize=True, width=520, autosize=True,
                        tag="alert") as self.alert:
            self.alert_text = dpg.add_text("", wrap=490)
            dpg.add_spacer(height=6)
            b = dpg.add_button(label="OK", width=90, tag="alert_ok",
                               callback=lambda: dpg.configure_item(self.alert, show=False))
            dpg.bind_item_theme(b, app.themes["accent"])
        with dpg.window(label="Recover unsaved work", modal=True, show=False, no_resize=True, width=560,
                        autosize=True, tag="recovery") as self.recovery:
            self.recovery_text = dpg.add_text("", wrap=530)
            dpg.add_spacer(height=6)
            with dpg.group(horizontal=True):
                b = dpg.add_button(label="Recover", width=110, tag="recover_button",
                                   callback=lambda: self._recovery_answer("recover"))
                dpg.bind_item_theme(b, app.themes["accent"])
                dpg.add_button(label="Not now", width=110, callback=lambda: self._recovery_answer("later"))
                dpg.add_button(label="Put aside", width=110, callback=lambda: self._recovery_answer("decline"))
        self._recoverable = None
        self._build_unsaved(app)
        self._build_replace(app)
        with dpg.window(label="Keyboard and mouse", modal=True, show=False, no_resize=True, width=460,
                        autosize=True, tag="shortcuts") as self.shortcuts:
            with dpg.table(header_row=False):
                dpg.add_table_column(width_fixed=True, init_width_or_weight=170)
                dpg.add_table_column()
                for keys, what in help_lines():
                    with dpg.table_row():
                        dpg.add_text(keys, color=theme.ACCENT_HOVER)
                        dpg.add_text(what)
            dpg.add_button(label="Close", width=90, callback=lambda: dpg.configure_item(self.shortcuts, show=False))

    def _chooser(self, label, on_path, kinds, name):
        from app.ui.file_chooser import FileChooser

        return FileChooser(self.dpg, self.app, label, lambda path: self.app.act(on_path, path), kinds,
                           f"chooser_{name}")

    def _show(self, chooser, folder: Path | None = None, filename: str = "", fallback=None) -> None:
        from app.document.places import user_folder

        folder = folder if folder is not None and folder.is_dir() else (fallback or user_folder)()
        chooser.show(folder, filename)

    def modal_visible(self) -> bool:
        """A message or question is on screen (the canvas and keys wait for it)."""
        return self.alert_visible() or self.recovery_visible() or self.unsaved_visible() or self.replace_visible()

    def chooser_visible(self) -> bool:
        """A file chooser is open: the keys typed are its file name's, not shortcuts."""
        return any(c.visible() for c in (self.open_chooser, self.save_chooser, self.export_chooser))

    def close_choosers(self) -> None:
        """Escape: the open chooser goes, nothing chosen."""
        for chooser in (self.open_chooser, self.save_chooser, self.export_chooser):
            chooser.close()

    def _suggest(self, chooser, path: str | None) -> None:
        p = Path(path) if path else None
        self._show(chooser, p.parent if p else None, p.name if p else "")

    def ask_open(self) -> None:
        """The chooser starts in the session's folder, else the photo's, else the home folder
        (never the folder the process happened to start in)."""
        ed = self.app.editor
        where = ed.session_path or (ed.state.photo.path if ed.state.photo else None)
        self._show(self.open_chooser, Path(where).parent if where else None, fallback=Path.home)

    def ask_save(self) -> None:
        self._suggest(self.save_chooser, self.app.editor.files.suggested_session_name())

    def ask_export_path(self) -> None:
        self._suggest(self.export_chooser, self.app.editor.export.destination())

    def _export_chosen(self, path: str) -> None:
        self.app.editor.export.set_path(path)

    # -- unsaved work ----------------------------------------------------------
    def ask_unsaved(self, before: str, then, discarded) -> None:
        """Save / Discard / Cancel before ``then()`` (quitting, opening, a new session);
        Discard runs ``discarded()`` instead."""
        ed = self.app.editor
        name = Path(ed.session_path).name if ed.session_path else (
            Path(ed.state.photo.path).name if ed.state.photo else "this session")
        self._then = {"save": then, "discard": discarded}
        self._show_modal(self.unsaved, self.unsaved_text,
                         f"The work on {name} has unsaved changes.\nSave them before {before}?", 460)

    def unsaved_visible(self) -> bool:
        return bool(self.dpg.is_item_shown(self.unsaved))

    def _unsaved_answer(self, answer: str) -> None:
        then, self._then = (self._then or {}).get(answer), None
        self.dpg.configure_item(self.unsaved, show=False)
        if then is not None:
            self.app.act(self.app.actions.answer_unsaved, answer, then)

    def _build_unsaved(self, app) -> None:
        dpg = self.dpg
        self._then = None
        with dpg.window(label="Unsaved changes", modal=True, show=False, no_resize=True, width=460,
                        autosize=True, no_close=True, tag="unsaved") as self.unsaved:
            self.unsaved_text = dpg.add_text("", wrap=430)
            dpg.add_spacer(height=6)
            with dpg.group(horizontal=True):
                b = dpg.add_button(label="Save", width=110, tag="unsaved_save",
                                   callback=lambda: self._unsaved_answer("save"))
                dpg.bind_item_theme(b, app.themes["accent"])
                dpg.add_button(label="Discard", width=110, tag="unsaved_discard",
                               callback=lambda: self._unsaved_answer("discard"))
                dpg.add_button(label="Cancel", width=110, tag="unsaved_cancel",
                               callback=lambda: self._unsaved_answer("cancel"))

    # -- an export over existing files -------------------------------------------
    def ask_replace(self, question: str, then) -> None:
        """Replace / Cancel before an export over what is there; Cancel is the default (the
        highlighted button, and what Enter or Escape answer)."""
        self._replace_then = then
        self._show_modal(self.replace, self.replace_text, question, 500)

    def replace_visible(self) -> bool:
        return bool(self.dpg.is_item_shown(self.replace))

    def answer_replace(self, answer: str) -> None:
        then, self._replace_then = self._replace_then, None
        self.dpg.configure_item(self.replace, show=False)
        if then is not None and answer == "replace":
            self.app.act(self.app.actions.answer_replace, then)

    def _build_replace(self, app) -> None:
        dpg = self.dpg
        self._replace_then = None
        with dpg.window(label="Replace?", modal=True, show=False, no_resize=True, width=500, autosize=True,
                        no_close=True, tag="replace") as self.replace:
            self.replace_text = dpg.add_text("", wrap=470)
            dpg.add_spacer(height=6)
            with dpg.group(horizontal=True):
                dpg.add_button(label="Replace", width=110, tag="replace_yes",
                               callback=lambda: self.answer_replace("replace"))
                b = dpg.add_button(label="Cancel", width=110, tag="replace_cancel",
                                   callback=lambda: self.answer_replace("cancel"))
                dpg.bind_item_theme(b, app.themes["accent"])

    # -- messages --------------------------------------------------------------
    def alert_visible(self) -> bool:
        return bool(self.dpg.is_item_shown(self.alert))

    def show_alert(self, title: str, message: str) -> None:
        self.dpg.configure_item(self.alert, label=title)
        self._show_modal(self.alert, self.alert_text, message, 520)

    def _show_modal(self, tag, text_item, text: str | None, width: int) -> None:
        """A modal window (with ``text`` in ``text_item``), centred across the viewport a third of
        the way down."""
        vw = self.dpg.get_viewport_client_width()
        vh = self.dpg.get_viewport_client_height()
        if text_item is not None:
            self.dpg.set_value(text_item, text)
        self.dpg.set_item_pos(tag, (max(0, (vw - width) // 2), max(0, vh // 3)))
        self.dpg.configure_item(tag, show=True)

    def offer_recovery(self, item) -> None:
        when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(item.saved_at))
        what = f" of {Path(item.photo).name}" if item.photo else ""
        where = f"\nIt belongs to {item.session_path}." if item.session_path else ""
        self._recoverable = item
        self._show_modal(self.recovery, self.recovery_text,
                         f"An editor closed without saving its work{what} (autosaved at {when}).{where}\n\n"
                         "Recover it now? \"Put aside\" keeps the file in the recovery folder's declined/ subfolder.",
                         560)

    def recovery_visible(self) -> bool:
        return bool(self.dpg.is_item_shown(self.recovery))

    def _recovery_answer(self, answer: str) -> None:
        item, self._recoverable = self._recoverable, None
        self.dpg.configure_item(self.recovery, show=False)
        if item is not None:
            self.app.act(self.app.actions.answer_recovery, item, answer)

    def show_shortcuts(self) -> None:
        self._show_modal(self.shortcuts, None, None, 460)
