"""The editor's files: photos and sessions opened, saved, autosaved, recovered; the export.

A part the ``Editor`` owns (``editor.files``): the part that touches the disk
(the export is ``editor.export``).  Every failure becomes the status line and, where the user
must see it, a dialog message (``Editor.fail``); the work on screen always survives.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from app.document import commands
from app.document.state import EditorState, PhotoInfo
from app.wording import counted


class SessionFiles:
    """Opening, saving, autosaving and recovering the photo and the session of ``editor``."""

    def __init__(self, editor):
        self.editor = editor

    def open(self, path: str | Path) -> bool:
        """A photo or a session, by its name."""
        from app.document.session import is_session_path

        return self.open_session(path) if is_session_path(path) else self.open_photo(path)

    def _reset(self, state: EditorState, photo: np.ndarray | None, session_path: str | None) -> None:
        ed = self.editor
        ed.photo_jobs.forget()
        ed.export.typed = None
        ed.photo, ed.session_path = photo, session_path
        ed.gestures.reset()
        ed.preview.set_assets(None)
        ed.begin(state)

    def _carried_settings(self):
        """The settings a new photo or session starts with: the display and export choices
        carry over, the export's file does not (it belongs to the work before)."""
        from dataclasses import replace

        ed = self.editor
        return replace(ed.state.settings, export_path="")

    def _keep_unsaved(self) -> str:
        """Opening something else over unsaved work: a copy goes to ``recovery/replaced/`` first.

        Returns a note for the status line ("" when there was nothing to keep)."""
        ed = self.editor
        if not ed.dirty:
            return ""
        from app.atomic import write_text
        from app.document.recovery import recovery_dir
        from app.document.session import format_session

        stem = Path(ed.state.photo.path).stem if ed.state.photo else "session"
        target = recovery_dir() / "replaced" / f"{time.strftime('%Y%m%d-%H%M%S')}-{stem}.mien.json"
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            write_text(target, format_session(ed.state, target))
        except OSError as exc:
            return f" (could not keep the unsaved work: {exc})"
        return f" (the unsaved work before is kept in {target})"

    def open_photo(self, path: str | Path) -> bool:
        from app.document.session import read_photo_info

        ed = self.editor
        try:
            image, info = read_photo_info(path)
        except (ValueError, OSError) as exc:
            ed.fail(f"Cannot open the photo: {exc}", "Cannot open the photo")
            return False
        self._remember(path)
        if ed.state.ready and ed.photo is None:
            return self._relink(image, info)
        kept = self._keep_unsaved()
        self._reset(commands.open_photo(info, self._carried_settings()), image, None)
        if kept:
            ed.alerts.append(("Unsaved work kept", kept.strip(" ()")))
        ed.say(f"Looking for the face in {Path(path).name}…")
        ed.photo_jobs.find_landmarks(image, info.path)
        return True

    def _relink(self, image, info: PhotoInfo) -> bool:
        """The session's photo was missing: this one takes its place, the work stays."""
        ed = self.editor
        old = ed.state.photo
        ed.do(lambda state: state.evolve(photo=info), label="relink the photo")
        ed.photo = image
        ed.changed("photo")
        note = "" if old is None or (old.width, old.height) == (info.width, info.height) else \
            f" -- it is {info.width} x {info.height}, the session's was {old.width} x {old.height}: check the landmarks"
        ed.say(f"Relinked the photo {Path(info.path).name}{note}", "warning" if note else "info")
        ed.photo_jobs.draw_sketch()
        return True

    def open_session(self, path: str | Path) -> bool:
        from app.document.session import read_photo_info, read_session, restore

        ed = self.editor
        try:
            loaded = read_session(path)
            dropped = []
            state = restore(loaded, ed.solver, dropped.append)
            loaded = type(loaded)(loaded.state, loaded.warnings + tuple(dropped), loaded.photo_found)
            photo = None
            if loaded.photo_found:
                try:
                    photo, _ = read_photo_info(state.photo.path)
                except (ValueError, OSError) as exc:
                    loaded = type(loaded)(loaded.state, loaded.warnings + (str(exc),), False)
        except (ValueError, OSError) as exc:
            ed.fail(f"Cannot open the session: {exc}", "Cannot open the session")
            return False
        self._remember(path)
        kept = self._keep_unsaved()
        self._reset(state, photo, str(Path(path).resolve()))
        if kept:
            ed.alerts.append(("Unsaved work kept", kept.strip(" ()")))
        if loaded.warnings:
            ed.fail("; ".join(loaded.warnings), "Session opened with warnings")
            ed.say(f"Opened {Path(path).name}: " + "; ".join(loaded.warnings), "warning")
        else:
            ed.say(f"Opened {Path(path).name}: {counted(len(state.keyframes), 'keyframe')}, "
                   f"{counted(len(state.controls), 'control')}")
        ed.photo_jobs.after_landmarks()
        return True

    def save(self, path: str | Path | None = None) -> bool:
        """Save the session (to ``path``, else where it was last saved); False if it needs a name."""
        from app.document.session import SUFFIX, save_session

        ed = self.editor
        target = path or ed.session_path
        if target is None:
            return False
        target = str(target)
        if not target.lower().endswith(".json"):
            target += SUFFIX
        try:
            save_session(target, ed.state)
        except (ValueError, OSError) as exc:
            ed.fail(f"Cannot save: {exc}", "Cannot save the session")
            return False
        ed.session_path = str(Path(target).resolve())
        ed.saved = ed.state
        self._remember(target)
        if ed.autosaver is not None:
            ed.autosaver.discard()
        ed.say(f"Saved {Path(target).name}")
        return True

    def save_landmarks(self) -> bool:
        """The corrected neutral landmarks as ``PHOTO_STEM.face80.json`` beside the photo, the
        side file every command reads before running the landmarker (``app.jobs.landmarks``); in
        a user folder when the photo's cannot be written (then give it with ``--landmarks``)."""
        from app.data.shapes_io import write_json_shape
        from app.document.places import output_folder
        from app.jobs.landmarks import side_file

        ed = self.editor
        state = ed.state
        if not state.ready or state.photo is None:
            ed.say("Open a photo first: there are no landmarks to save", "warning")
            return False
        beside = side_file(state.photo.path)
        target = beside if beside.parent == output_folder(state.photo.path) else \
            output_folder(state.photo.path) / beside.name
        try:
            write_json_shape(target, np.asarray(state.neutral), "face80", source=state.landmark_source)
        except (ValueError, OSError) as exc:
            ed.fail(f"Cannot save the landmarks: {exc}", "Cannot save the landmarks")
            return False
        how = "every command reads them" if target == beside else \
            f"the photo's folder is not writable: give them with --landmarks {target}"
        ed.say(f"Saved the landmarks in {target} ({how})")
        return True

    def suggested_session_name(self) -> str:
        """Where Save as… starts: the session's file, else beside the photo -- or in a user
        folder when the photo is the bundled sample (``app.document.places``)."""
        from app.document.places import suggested_session_path

        ed = self.editor
        if ed.session_path:
            return ed.session_path
        return str(suggested_session_path(ed.state.photo.path if ed.state.photo else None))

    def new(self) -> None:
        """An empty editor (the work before, if unsaved, is kept in the recovery folder)."""
        ed = self.editor
        kept = self._keep_unsaved()
        self._reset(EditorState(settings=self._carried_settings()), None, None)
        if ed.autosaver is not None:
            ed.autosaver.discard()
        ed.say("New session: open a photo (Ctrl+O)" + kept)

    def discard_changes(self) -> str:
        """The user chose Discard: the unsaved work no longer counts as unsaved (a copy is
        still kept in the recovery folder's ``replaced/``, so nothing is lost for good).
        Returns the note saying where the copy is."""
        ed = self.editor
        kept = self._keep_unsaved()
        ed.saved = ed.state
        if ed.autosaver is not None:
            ed.autosaver.discard()
        ed.say("Discarded the unsaved changes" + kept)
        return kept

    def _remember(self, path) -> None:
        from app.document.recovery import remember_recent

        remember_recent(path)

    def recover(self, item) -> bool:
        """Take back an autosave left by a crashed editor."""
        from app.document import recovery

        ed = self.editor
        if not self.open_session(item.path):
            return False
        ed.session_path = item.session_path
        ed.saved = None            # not saved anywhere yet: keep autosaving it
        if ed.autosaver is not None:
            ed.autosaver.changed()
        recovery.forget(item)
        where = f" (it was editing {Path(item.session_path).name})" if item.session_path else ""
        ed.say(f"Recovered the unsaved work from {time.strftime('%H:%M:%S', time.localtime(item.saved_at))}"
               f"{where}: save it with Ctrl+S")
        return True

    def autosave(self, now: float | None = None, force: bool = False) -> bool:
        ed = self.editor
        if ed.autosaver is None or not ed.state.ready or ed.gestures.current is not None:
            return False
        from app.document.session import format_session

        photo = ed.state.photo.path if ed.state.photo else None
        saved = ed.autosaver.maybe_save(lambda: format_session(ed.state, ed.autosaver.path),
                                        {"session_path": ed.session_path, "photo": photo}, now, force)
        if ed.autosaver.last_error:
            ed.say(ed.autosaver.last_error, "warning")
        return saved

    def close(self) -> None:
        """Leaving: everything saved (or discarded) -> no recovery file; unsaved work -> the
        autosave stays, and the next editor offers it back (the jobs are cancelled by
        ``Editor.close``)."""
        ed = self.editor
        if ed.autosaver is None:
            return
        if ed.dirty:
            ed.autosaver.changed()
            self.autosave(force=True)
        else:
            ed.autosaver.discard()
        ed.autosaver.release()

