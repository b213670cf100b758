"""Dialogs (Dear PyGui): file choosers, error messages, unsaved changes, crash recovery, shortcuts.

File choosers only collect a path and hand it to the app; messages come from the
editor's ``alerts`` queue, so every error the editor reports reaches the screen.
"""

from __future__ import annotations

import time
from pathlib import Path

from app.document.actions import help_lines
from app.ui import theme

PHOTO_FILTER = "Photos and sessions{.png,.jpg,.jpeg,.bmp,.tif,.tiff,.webp,.json}"


def chosen_path(data: dict) -> str | None:
    """The path a file chooser's answer names.  Its ``file_path_name`` is the folder joined
    with whatever was typed, so a typed absolute or ``~`` path would land inside the folder;
    the typed name is taken as the user meant it."""
    from app.document.places import typed_path

    name, folder = data.get("file_name") or "", data.get("current_path") or ""
    if name.strip() and folder:
        return str(typed_path(name, folder))
    return data.get("file_path_name") or None


class Dialogs:
    def __init__(self, dpg, app):
        self.dpg, self.app = dpg, app
        self._pending: list = []
        self._open = self._file_dialog("Open a photo or a session", app.open_path, [PHOTO_FILTER, ".*"])
        self._save = self._file_dialog("Save the session", app.save_as, [".json"])
        self._export = self._file_dialog("Export to", self._export_chosen, [".gif", ".mp4", ".*"])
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

    def _file_dialog(self, label, on_path, filters):
        dpg = self.dpg

        def chosen(sender, data):
            if isinstance(data, dict):
                path = chosen_path(data)
                if path:
                    self.app.act(on_path, path)

        with dpg.file_dialog(label=label, show=False, modal=True, width=760, height=480, callback=chosen,
                             directory_selector=False) as tag:
            for ext in filters:
                dpg.add_file_extension(ext)
        return tag

    def _show(self, tag, folder: Path | None = None, filename: str = "") -> None:
        from app.document.places import user_folder

        folder = folder if folder is not None and folder.is_dir() else user_folder()
        self.dpg.configure_item(tag, default_path=str(folder), default_filename=filename)
        self.dpg.show_item(tag)

    def modal_visible(self) -> bool:
        """A message or question is on screen (the canvas and keys wait for it)."""
        return self.alert_visible() or self.recovery_visible() or self.unsaved_visible()

    def chooser_visible(self) -> bool:
        """A file chooser is open: the keys typed are its file name's, not shortcuts."""
        return any(self.dpg.is_item_shown(tag) for tag in (self._open, self._save, self._export))

    def _suggest(self, tag, path: str | None) -> None:
        p = Path(path) if path else None
        self._show(tag, p.parent if p else None, p.name if p else "")

    def ask_open(self) -> None:
        from app.document.places import output_folder

        photo = self.app.editor.state.photo
        self._show(self._open, Path(photo.path).parent if photo else output_folder(None))

    def ask_save(self) -> None:
        self._suggest(self._save, self.app.editor.suggested_session_name())

    def ask_export_path(self) -> None:
        self._suggest(self._export, self.app.editor.export_destination())

    def _export_chosen(self, path: str) -> None:
        self.app.editor.set_setting(export_path=path)

    # -- unsaved work ----------------------------------------------------------
    def ask_unsaved(self, before: str, then) -> None:
        """Save / Discard / Cancel before ``then()`` (quitting, opening, a new session)."""
        ed = self.app.editor
        name = Path(ed.session_path).name if ed.session_path else (
            Path(ed.state.photo.path).name if ed.state.photo else "this session")
        self.dpg.set_value(self.unsaved_text, f"The work on {name} has unsaved changes.\n"
                                              f"Save them before {before}?")
        self._then = then
        self._centre(self.unsaved, 460)
        self.dpg.configure_item(self.unsaved, show=True)

    def unsaved_visible(self) -> bool:
        return bool(self.dpg.is_item_shown(self.unsaved))

    def _unsaved_answer(self, answer: str) -> None:
        then, self._then = self._then, None
        self.dpg.configure_item(self.unsaved, show=False)
        if then is not None and answer != "cancel":
            self.app.act(self.app.answer_unsaved, answer, then)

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

    # -- messages --------------------------------------------------------------
    def alert_visible(self) -> bool:
        return bool(self.dpg.is_item_shown(self.alert))

    def show_alert(self, title: str, message: str) -> None:
        dpg = self.dpg
        dpg.configure_item(self.alert, label=title)
        dpg.set_value(self.alert_text, message)
        self._centre(self.alert, 520)
        dpg.configure_item(self.alert, show=True)

    def _centre(self, tag, width: int) -> None:
        vw = self.dpg.get_viewport_client_width()
        vh = self.dpg.get_viewport_client_height()
        self.dpg.set_item_pos(tag, (max(0, (vw - width) // 2), max(0, vh // 3)))

    def offer_recovery(self, item) -> None:
        when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(item.saved_at))
        what = f" of {Path(item.photo).name}" if item.photo else ""
        where = f"\nIt belongs to {item.session_path}." if item.session_path else ""
        self.dpg.set_value(self.recovery_text, f"An editor closed without saving its work{what} (autosaved at "
                                               f"{when}).{where}\n\nRecover it now? \"Put aside\" keeps the file in "
                                               "the recovery folder's declined/ subfolder.")
        self._recoverable = item
        self._centre(self.recovery, 560)
        self.dpg.configure_item(self.recovery, show=True)

    def recovery_visible(self) -> bool:
        return bool(self.dpg.is_item_shown(self.recovery))

    def _recovery_answer(self, answer: str) -> None:
        item, self._recoverable = self._recoverable, None
        self.dpg.configure_item(self.recovery, show=False)
        if item is not None:
            self.app.act(self.app.answer_recovery, item, answer)

    def show_shortcuts(self) -> None:
        self._centre(self.shortcuts, 460)
        self.dpg.configure_item(self.shortcuts, show=True)
