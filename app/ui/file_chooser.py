"""The editor's file chooser (Dear PyGui): a folder's entries, a typed name, OK and Cancel.

Dear PyGui's own file dialog lists every dot-folder (``.git``, ``.venv``, ``.cache`` …), cannot
be told not to, and opens wherever it was last; this one lists what a person looks for --
folders, then the files of the chosen kinds, hidden entries left out -- and starts where the
editor says (the session's or the photo's folder).  ``listing`` is the part without a screen.
A typed name is taken as the user meant it (``app.document.places.typed_path``): a relative
name goes in the folder shown, an absolute or ``~`` path stays as it is, a folder is opened.
"""

from __future__ import annotations

import os
from pathlib import Path

from app.ui import theme

MAX_ENTRIES = 2000          # a folder of 100 000 photos lists its first entries, and says so


def listing(folder: str | os.PathLike, extensions: tuple[str, ...] = ()) -> tuple[list[str], list[str], int]:
    """``(folders, files, left_out)`` of ``folder``: sorted case-insensitively, hidden (dot)
    entries left out, files only of ``extensions`` (lower-case, with the dot; empty: all), at
    most ``MAX_ENTRIES`` in all (``left_out`` says how many more there were)."""
    folders, files = [], []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return [], [], 0
    for entry in entries:
        if entry.name.startswith("."):
            continue
        try:
            is_dir = entry.is_dir()
        except OSError:
            continue
        if is_dir:
            folders.append(entry.name)
        elif not extensions or os.path.splitext(entry.name)[1].lower() in extensions:
            files.append(entry.name)
    folders.sort(key=str.lower)
    files.sort(key=str.lower)
    total = len(folders) + len(files)
    keep = max(0, MAX_ENTRIES - len(folders))
    return folders[:MAX_ENTRIES], files[:keep], max(0, total - MAX_ENTRIES)


class FileChooser:
    """A modal chooser; ``on_path(path)`` hears the chosen file's path.

    ``kinds``: (label, extensions) pairs for its filter, the first shown first.
    """

    WIDTH, HEIGHT = 760, 480

    def __init__(self, dpg, app, label: str, on_path, kinds, tag: str):
        self.dpg, self.on_path, self.kinds, self.tag = dpg, on_path, tuple(kinds), tag
        self.folder = Path.home()
        self._extensions = self.kinds[0][1]
        with dpg.window(label=label, modal=True, show=False, no_resize=True, width=self.WIDTH,
                        height=self.HEIGHT, no_collapse=True, tag=tag) as self.window:
            with dpg.group(horizontal=True):
                dpg.add_button(label="Up", width=44, tag=f"{tag}_up", callback=lambda: self.go(self.folder.parent))
                dpg.add_button(label="Home", width=52, callback=lambda: self.go(Path.home()))
                self.where = dpg.add_input_text(width=-1, on_enter=True, tag=f"{tag}_where",
                                                callback=lambda s, a: self.go(Path(os.path.expanduser(a))))
            with dpg.child_window(height=self.HEIGHT - 130, tag=f"{tag}_list") as self.list:
                pass
            with dpg.group(horizontal=True):
                dpg.add_text("File name")
                self.name = dpg.add_input_text(width=420, on_enter=True, tag=f"{tag}_name",
                                               callback=lambda: self.accept())
                self.filter = dpg.add_combo([k for k, _ in self.kinds], default_value=self.kinds[0][0], width=-1,
                                            callback=lambda s, a: self._set_filter(a))
            with dpg.group(horizontal=True):
                ok = dpg.add_button(label="OK", width=90, tag=f"{tag}_ok", callback=lambda: self.accept())
                dpg.bind_item_theme(ok, app.themes["accent"])
                dpg.add_button(label="Cancel", width=90, tag=f"{tag}_cancel", callback=lambda: self.close())
                self.note = dpg.add_text("", color=theme.TEXT_DIM)

    # -- state -------------------------------------------------------------------
    def visible(self) -> bool:
        return bool(self.dpg.is_item_shown(self.window))

    def show(self, folder: Path, filename: str = "") -> None:
        dpg = self.dpg
        vw, vh = dpg.get_viewport_client_width(), dpg.get_viewport_client_height()
        dpg.set_item_pos(self.window, (max(0, (vw - self.WIDTH) // 2), max(0, (vh - self.HEIGHT) // 2)))
        dpg.set_value(self.name, filename)
        self.go(folder)
        dpg.configure_item(self.window, show=True)
        dpg.focus_item(self.name)

    def close(self) -> None:
        self.dpg.configure_item(self.window, show=False)

    def go(self, folder: Path) -> None:
        """Show ``folder``'s entries (a folder that cannot be read: said on the note line)."""
        folder = Path(folder)
        if not folder.is_dir():
            self.dpg.set_value(self.note, f"{folder} is not a folder")
            self.dpg.set_value(self.where, str(self.folder))
            return
        self.folder = folder.resolve()
        self.dpg.set_value(self.where, str(self.folder))
        self._fill()

    def _set_filter(self, label: str) -> None:
        self._extensions = dict(self.kinds).get(label, ())
        self._fill()

    def _fill(self) -> None:
        dpg = self.dpg
        folders, files, left_out = listing(self.folder, self._extensions)
        dpg.delete_item(self.list, children_only=True)
        for name in folders:
            dpg.add_selectable(label=f"[folder]  {name}", parent=self.list, user_data=name,
                               callback=lambda s, a, u: self._clicked(u, folder=True))
        for name in files:
            dpg.add_selectable(label=f"          {name}", parent=self.list, user_data=name,
                               callback=lambda s, a, u: self._clicked(u, folder=False))
        dpg.set_value(self.note, f"{left_out} more entries not listed: type the name" if left_out else "")

    def _clicked(self, name: str, folder: bool) -> None:
        """A click on a file fills the name; a second click on it (or on a folder) opens it."""
        if folder:
            self.go(self.folder / name)
        elif self.dpg.get_value(self.name) == name:
            self.accept()
        else:
            self.dpg.set_value(self.name, name)

    def accept(self) -> None:
        """OK: the typed name, taken as the user meant it; a folder is opened instead."""
        from app.document.places import typed_path

        text = str(self.dpg.get_value(self.name)).strip()
        if not text:
            self.dpg.set_value(self.note, "Choose a file or type its name")
            return
        path = typed_path(text, self.folder)
        if path.is_dir():
            self.dpg.set_value(self.name, "")
            self.go(path)
            return
        self.close()
        self.on_path(str(path))
