"""The editor's files: photos and sessions opened, saved, autosaved, recovered; the export.

A part of ``Editor`` (``app.document.editor``), kept apart because it is the part that
touches the disk.  Every failure becomes the status line and, where the user must see it,
a dialog message (``Editor.fail``); the work on screen always survives.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from app.document import commands
from app.document.history import History
from app.document.state import EditorState, PhotoInfo
from app.document.tasks import Cancelled, Job
from app.wording import counted

CANCELLED = "cancelled: nothing was written"


class SessionFiles:
    """Opening, saving, autosaving, recovering and exporting, for ``Editor``."""

    def open(self, path: str | Path) -> bool:
        """A photo or a session, by its name."""
        from app.document.session import is_session_path

        return self.open_session(path) if is_session_path(path) else self.open_photo(path)

    def _reset(self, state: EditorState, photo: np.ndarray | None, session_path: str | None) -> None:
        self._token += 1
        for name in ("landmarks", "other face", "sketch", "warm-up"):
            self.jobs.pop(name, None)
        self.faces = ()
        self.export_typed = None
        self.photo = photo
        self.session_path = session_path
        self.gesture = None
        self.active_control = None
        self.hovered = None
        self.preview.set_assets(None)
        self.history = History(state)
        self._saved = state
        self.revision += 1

    def _carried_settings(self):
        """The settings a new photo or session starts with: the display and export choices
        carry over, the export's file does not (it belongs to the work before)."""
        from dataclasses import replace

        return replace(self.state.settings, export_path="")

    def _keep_unsaved(self) -> str:
        """Opening something else over unsaved work: a copy goes to ``recovery/replaced/`` first.

        Returns a note for the status line ("" when there was nothing to keep)."""
        if not self.dirty:
            return ""
        from app.atomic import write_text
        from app.document.recovery import recovery_dir
        from app.document.session import format_session

        stem = Path(self.state.photo.path).stem if self.state.photo else "session"
        target = recovery_dir() / "replaced" / f"{time.strftime('%Y%m%d-%H%M%S')}-{stem}.mien.json"
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            write_text(target, format_session(self.state, target))
        except OSError as exc:
            return f" (could not keep the unsaved work: {exc})"
        return f" (the unsaved work before is kept in {target})"

    def open_photo(self, path: str | Path) -> bool:
        from app.document.session import read_photo_info

        try:
            image, info = read_photo_info(path)
        except (ValueError, OSError) as exc:
            self.fail(f"Cannot open the photo: {exc}", "Cannot open the photo")
            return False
        self._remember(path)
        if self.state.ready and self.photo is None:
            return self._relink(image, info)
        kept = self._keep_unsaved()
        self._reset(commands.open_photo(info, self._carried_settings()), image, None)
        if kept:
            self.alerts.append(("Unsaved work kept", kept.strip(" ()")))
        self.say(f"Looking for the face in {Path(path).name}…")
        self._start("landmarks", lambda job, image=image, path=info.path: self._find_landmarks(image, path))
        return True

    def _relink(self, image, info: PhotoInfo) -> bool:
        """The session's photo was missing: this one takes its place, the work stays."""
        old = self.state.photo
        self._set(self.history.push(self.state.evolve(photo=info)))
        self.photo = image
        self.revision += 1
        note = "" if old is None or (old.width, old.height) == (info.width, info.height) else \
            f" -- it is {info.width} x {info.height}, the session's was {old.width} x {old.height}: check the landmarks"
        self.say(f"Relinked the photo {Path(info.path).name}{note}", "warning" if note else "info")
        self._restart_sketch()
        return True

    def open_session(self, path: str | Path) -> bool:
        from app.document.session import read_photo_info, read_session, restore

        try:
            loaded = read_session(path)
            dropped = []
            state = restore(loaded, self.solver, dropped.append)
            loaded = type(loaded)(loaded.state, loaded.warnings + tuple(dropped), loaded.photo_found)
            photo = None
            if loaded.photo_found:
                try:
                    photo, _ = read_photo_info(state.photo.path)
                except (ValueError, OSError) as exc:
                    loaded = type(loaded)(loaded.state, loaded.warnings + (str(exc),), False)
        except (ValueError, OSError) as exc:
            self.fail(f"Cannot open the session: {exc}", "Cannot open the session")
            return False
        self._remember(path)
        kept = self._keep_unsaved()
        self._reset(state, photo, str(Path(path).resolve()))
        if kept:
            self.alerts.append(("Unsaved work kept", kept.strip(" ()")))
        if loaded.warnings:
            self.fail("; ".join(loaded.warnings), "Session opened with warnings")
            self.say(f"Opened {Path(path).name}: " + "; ".join(loaded.warnings), "warning")
        else:
            self.say(f"Opened {Path(path).name}: {counted(len(state.keyframes), 'keyframe')}, "
                     f"{counted(len(state.controls), 'control')}")
        self._after_landmarks()
        return True

    def save(self, path: str | Path | None = None) -> bool:
        """Save the session (to ``path``, else where it was last saved); False if it needs a name."""
        from app.document.session import SUFFIX, save_session

        target = path or self.session_path
        if target is None:
            return False
        target = str(target)
        if not target.lower().endswith(".json"):
            target += SUFFIX
        try:
            save_session(target, self.state)
        except (ValueError, OSError) as exc:
            self.fail(f"Cannot save: {exc}", "Cannot save the session")
            return False
        self.session_path = str(Path(target).resolve())
        self._saved = self.state
        self._remember(target)
        if self.autosaver is not None:
            self.autosaver.discard()
        self.say(f"Saved {Path(target).name}")
        return True

    def save_landmarks(self) -> bool:
        """The corrected neutral landmarks as ``PHOTO_STEM.face80.json`` beside the photo, the
        side file every command reads before running the landmarker (``app.jobs.landmarks``); in
        a user folder when the photo's cannot be written (then give it with ``--landmarks``)."""
        from app.data.shapes_io import write_json_shape
        from app.document.places import output_folder
        from app.jobs.landmarks import side_file

        state = self.state
        if not state.ready or state.photo is None:
            self.say("Open a photo first: there are no landmarks to save", "warning")
            return False
        beside = side_file(state.photo.path)
        target = beside if beside.parent == output_folder(state.photo.path) else \
            output_folder(state.photo.path) / beside.name
        try:
            write_json_shape(target, np.asarray(state.neutral), "face80", source=state.landmark_source)
        except (ValueError, OSError) as exc:
            self.fail(f"Cannot save the landmarks: {exc}", "Cannot save the landmarks")
            return False
        how = "every command reads them" if target == beside else \
            f"the photo's folder is not writable: give them with --landmarks {target}"
        self.say(f"Saved the landmarks in {target} ({how})")
        return True

    def suggested_session_name(self) -> str:
        """Where Save as… starts: the session's file, else beside the photo -- or in a user
        folder when the photo is the bundled sample (``app.document.places``)."""
        from app.document.places import suggested_session_path

        if self.session_path:
            return self.session_path
        return str(suggested_session_path(self.state.photo.path if self.state.photo else None))

    def export_destination(self) -> str:
        """The export's file: what the user typed or chose, else a free name beside the last
        export (``name-2``: a new name, never the last one silently reused), else a name beside
        the photo (or in a user folder for the bundled sample), with the format's extension."""
        from app.document.export import output_for_format
        from app.document.places import next_free_name, suggested_export_path

        s = self.state.settings
        if self.export_typed:
            return output_for_format(self.export_typed, s.export_format)
        base = s.export_path or str(suggested_export_path(self.state.photo.path if self.state.photo else None))
        return next_free_name(output_for_format(base, s.export_format))

    def set_export_path(self, text: str) -> None:
        """The export's file, typed or chosen; not an edit (the session remembers where the last
        export went, once it has started)."""
        import os

        text = str(text).strip()
        self.export_typed = os.path.expanduser(text) if text else None
        self.revision += 1

    def export_question(self, output: str | None = None) -> str | None:
        """What an export to ``output`` (default: ``export_destination()``) would replace, as the
        question to ask first (None: nothing would be)."""
        from app.document.export import what_export_replaces

        try:
            return what_export_replaces(self._export_output(output), self.state.settings.export_format)
        except OSError:
            return None                 # unreadable: ``start_export`` says why in its checks

    def _export_output(self, output: str | None) -> str:
        import os

        from app.document.export import output_for_format

        text = str(output).strip() if output is not None else ""
        return output_for_format(os.path.expanduser(text), self.state.settings.export_format) if text \
            else self.export_destination()

    def new(self) -> None:
        """An empty editor (the work before, if unsaved, is kept in the recovery folder)."""
        kept = self._keep_unsaved()
        self._reset(EditorState(settings=self._carried_settings()), None, None)
        if self.autosaver is not None:
            self.autosaver.discard()
        self.say("New session: open a photo (Ctrl+O)" + kept)

    def discard_changes(self) -> str:
        """The user chose Discard: the unsaved work no longer counts as unsaved (a copy is
        still kept in the recovery folder's ``replaced/``, so nothing is lost for good).
        Returns the note saying where the copy is."""
        kept = self._keep_unsaved()
        self._saved = self.state
        if self.autosaver is not None:
            self.autosaver.discard()
        self.say("Discarded the unsaved changes" + kept)
        return kept

    def _remember(self, path) -> None:
        from app.document.recovery import remember_recent

        remember_recent(path)

    def recover(self, item) -> bool:
        """Take back an autosave left by a crashed editor."""
        from app.document import recovery

        if not self.open_session(item.path):
            return False
        self.session_path = item.session_path
        self._saved = None            # not saved anywhere yet: keep autosaving it
        if self.autosaver is not None:
            self.autosaver.changed()
        recovery.forget(item)
        where = f" (it was editing {Path(item.session_path).name})" if item.session_path else ""
        self.say(f"Recovered the unsaved work from {time.strftime('%H:%M:%S', time.localtime(item.saved_at))}"
                 f"{where}: save it with Ctrl+S")
        return True

    def autosave(self, now: float | None = None, force: bool = False) -> bool:
        if self.autosaver is None or not self.state.ready or self.gesture is not None:
            return False
        from app.document.session import format_session

        photo = self.state.photo.path if self.state.photo else None
        saved = self.autosaver.maybe_save(lambda: format_session(self.state, self.autosaver.path),
                                          {"session_path": self.session_path, "photo": photo}, now, force)
        if self.autosaver.last_error:
            self.say(self.autosaver.last_error, "warning")
        return saved

    def close(self) -> None:
        """Leaving: everything saved (or discarded) -> no recovery file; unsaved work -> the
        autosave stays, and the next editor offers it back."""
        for job in self.jobs.values():
            job.cancel()
        if self.export_job is not None:
            self.export_job.cancel()
        if self.autosaver is None:
            return
        if self.dirty:
            self.autosaver.changed()
            self.autosave(force=True)
        else:
            self.autosaver.discard()
        self.autosaver.release()

    def start_export(self, output: str | None = None, replace: bool = False) -> bool:
        """Export the timeline to ``output`` (default: ``export_destination()``) in the
        background.  Everything that can be checked before rendering is -- the timeline, the
        photo, the folder, a read-only file or a folder in the way, the frame count -- so a
        bad destination costs no rendering; the path is remembered in the session.

        An existing file or frame folder is replaced only when ``replace`` (the window asks
        first, ``export_question``); frames never delete what is not theirs
        (``app.sketch.frame_folder``)."""
        from app.document.export import export_state
        from app.document.timeline import frame_count
        from app.limits import check_export
        from app.sketch.export import check_output_folder

        if self.export_job is not None:
            self.say("An export is already running", "warning")
            return False
        state = self.state
        self.export_error, self.last_export = None, None
        try:
            if not state.keyframes:
                raise ValueError("the timeline is empty: add a keyframe first (Add keyframe)")
            if self.photo is None:
                raise ValueError("the photo is missing: relink it (File > Open photo…) before exporting")
            output = self._export_output(output)
            fmt = state.settings.export_format
            question = None if replace else self.export_question(output)
            if question:
                raise ValueError(f"{output.rstrip('/')} exists: it is replaced only once you confirm it")
            check_output_folder(output, fmt if fmt in ("png", "svg") else "png", overwrite=replace)
            check_export(frame_count(state), state.settings.export_size)
        except (ValueError, OSError) as exc:
            self.export_error = str(exc)
            self.fail(f"Cannot export: {exc}", "Cannot export")
            return False
        if output != state.settings.export_path:            # the session remembers where it went
            self.do(commands.change_settings, export_path=output, step=False)
            state = self.state
        self.export_typed = None
        photo = self.photo
        sketched = self.preview.assets              # the preview's sketch, when it is this face's
        job = Job("export", lambda job: export_state(state, photo, self.solver, output, sketched, job.report,
                                                     overwrite=replace))
        job.output = output
        self.export_job = job.start() if self.background else job
        if not self.background:
            job._run()
        self.say(f"Exporting {Path(output.rstrip('/')).name}…")
        return True

    def cancel_export(self) -> None:
        if self.export_job is not None:
            self.export_job.cancel()

    def _export_finished(self, job: Job) -> None:
        if isinstance(job.error, Cancelled):
            self.export_error = CANCELLED
            self.say(f"Export {CANCELLED}", "warning")
        elif job.error is not None:
            self.export_error = str(job.error)
            self.fail(f"Export failed: {job.error}", "Export failed")
        else:
            self.last_export = dict(job.result)
            self.last_export["seconds"] = job.finished_at - job.started
            r = self.last_export
            self.say(f"Exported {r['path']} ({r['frames']} frames in {r['seconds']:.1f} s)")
