"""Every action the editor's window offers, listed once: its menu, label, shortcut and help.

The window builds its menus, its key dispatch and its help dialog from ``ACTIONS``, so a
shortcut is written in one place.  An action is a method of the ``Editor`` or of one of its
parts (``target="editor"``; ``"files.save_landmarks"`` is ``editor.files.save_landmarks``) or
of the window's actions, for what needs the screen -- a file chooser, the framing of the
canvas, quitting (``target="window"``: the view's ``WindowActions``).
"""

from __future__ import annotations

from dataclasses import dataclass

MENUS = ("File", "Edit", "View", "Timeline", "Help")


@dataclass(frozen=True)
class Action:
    """One action: ``name`` is the method called on its ``target``, a dotted path for a part's."""

    name: str
    label: str
    menu: str
    shortcut: str = ""
    also: tuple[str, ...] = ()        # other shortcuts doing the same
    help: str = ""                    # the help dialog's line (empty: not listed)
    target: str = "editor"
    separator_before: bool = False

    @property
    def shortcuts(self) -> tuple[str, ...]:
        return ((self.shortcut,) if self.shortcut else ()) + self.also


ACTIONS = (
    Action("new_session", "New session", "File", "Ctrl+N", help="a new, empty session", target="window"),
    Action("ask_open", "Open photo or session…", "File", "Ctrl+O", help="open a photo or a session",
           target="window"),
    Action("save", "Save session", "File", "Ctrl+S", help="save the session", target="window",
           separator_before=True),
    Action("ask_save", "Save session as…", "File", "Ctrl+Shift+S", help="save as", target="window"),
    Action("files.save_landmarks", "Save landmarks beside the photo", "File",
           help="PHOTO.face80.json: mien landmark/sketch/animate read these points"),
    Action("export", "Export timeline", "File", target="window", separator_before=True),
    Action("quit", "Quit", "File", "Ctrl+Q", help="quit (asks first about unsaved changes)", target="window",
           separator_before=True),
    Action("undo", "Undo", "Edit", "Ctrl+Z", help="undo"),
    Action("redo", "Redo", "Edit", "Ctrl+Shift+Z", also=("Ctrl+Y",), help="redo"),
    Action("gestures.delete", "Delete control / keyframe", "Edit", "Delete",
           help="remove the last control (or the selected keyframe)", separator_before=True),
    Action("clear_controls", "Clear all controls", "Edit"),
    Action("reset_landmarks", "Reset landmarks", "Edit"),
    Action("fit_face", "Fit face", "View", "F", help="fit the face", target="window", separator_before=True),
    Action("fit_photo", "Fit photo", "View", target="window"),
    Action("cycle_canvas_view", "Next canvas view", "View", "V",
           help="the canvas: photo and curves, the photo warped to the face, the sketch"),
    Action("timeline_edit.add_keyframe", "Add keyframe", "Timeline", "K", help="add a keyframe"),
    Action("player.toggle", "Play / stop", "Timeline", "Space", help="play / stop the timeline"),
    Action("show_shortcuts", "Keyboard and mouse", "Help", target="window"),
)
# What the mouse and held keys do, for the help dialog (no action of their own: the canvas
# and the key handlers do it).
MOUSE_HELP = (("Hold \\", "before / after: the neutral face while held"),
              ("Mouse wheel", "zoom"), ("Drag the background", "pan (or the middle button)"),
              ("Right click", "release a control"))


def bound(action: Action, targets: dict):
    """The method ``action`` calls, looked up attribute by attribute on ``targets[action.target]``
    (``{"editor": editor, "window": window_actions}``)."""
    found = targets[action.target]
    for name in action.name.split("."):
        found = getattr(found, name)
    return found


def parse_shortcut(text: str) -> tuple[frozenset, str]:
    """``"Ctrl+Shift+Z"`` -> ({"ctrl", "shift"}, "Z")."""
    *mods, key = text.split("+")
    return frozenset(m.lower() for m in mods), key


def action_for_key(key: str, modifiers) -> Action | None:
    """The action a key (``"Z"``, ``"Delete"``, ``"Space"``) with these modifiers runs, if any."""
    pressed = frozenset(modifiers)
    for action in ACTIONS:
        for shortcut in action.shortcuts:
            mods, name = parse_shortcut(shortcut)
            if name == key and mods == pressed:
                return action
    return None


def help_lines() -> list[tuple[str, str]]:
    """(keys, what they do) for the help dialog, in menu order, then the mouse."""
    lines = [(" / ".join(a.shortcuts), a.help) for a in ACTIONS if a.help and a.shortcuts]
    return lines + list(MOUSE_HELP)
