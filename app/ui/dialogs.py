"""Dialogs (Dear PyGui): file choosers, error messages, crash recovery, shortcuts.

File choosers only collect a path and hand it to the app; messages come from the
editor's ``alerts`` queue, so every error the editor reports reaches the screen.
"""

from __future__ import annotations

import time
from pathlib import Path

from app.document.actions import help_lines
from app.ui import theme

PHOTO_FILTER = "Photos and sessions{.png,.jpg,.jpeg,.bmp,.tif,.tiff,.webp,.json}"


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
            path = data.get("file_path_name") if isinstance(data, dict) else None
            if path:
                self.app.act(on_path, path)

        with dpg.file_dialog(label=label, show=False, modal=True, width=760, height=480, callback=chosen,
                             directory_selector=False) as tag:
            for ext in filters:
                dpg.add_file_extension(ext)
        return tag

    def _show(self, tag, folder: Path | None = None, filename: str = "") -> None:
        folder = folder if folder is not None and folder.is_dir() else Path.cwd()
        self.dpg.configure_item(tag, default_path=str(folder), default_filename=filename)
        self.dpg.show_item(tag)

    def _suggest(self, tag, path: str | None) -> None:
        p = Path(path) if path else None
        self._show(tag, p.parent if p else None, p.name if p else "")

    def ask_open(self) -> None:
        photo = self.app.editor.state.photo
        self._show(self._open, Path(photo.path).parent if photo else None)

    def ask_save(self) -> None:
        self._suggest(self._save, self.app.editor.suggested_session_name())

    def ask_export_path(self) -> None:
        self._suggest(self._export, self.dpg.get_value(self.app.output.path) or None)

    def _export_chosen(self, path: str) -> None:
        self.dpg.set_value(self.app.output.path, path)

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
