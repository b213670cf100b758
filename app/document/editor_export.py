"""The editor's export: where the timeline goes, what it would replace, the export running.

A part the ``Editor`` owns (``editor.export``).  The rendering itself is
``app.document.export.export_state``, shared with ``mien animate --session``; this part
checks everything that can be checked before rendering, runs it as a background job
(``editor.jobs``) and keeps how it ended (``last`` or ``error``) for the view.
"""

from __future__ import annotations

import os
from pathlib import Path

from app.document import commands
from app.jobs.runner import Cancelled, Job

CANCELLED = "cancelled: nothing was written"


class EditorExport:
    """The export of ``editor``'s timeline.

    ``job`` is the export running (None: none), ``last`` the last one's result (path, frames,
    seconds), ``error`` why the last one failed, ``typed`` the file as typed, until it is used.
    """

    def __init__(self, editor):
        self.editor = editor
        self.job: Job | None = None
        self.last: dict | None = None
        self.error: str | None = None
        self.typed: str | None = None

    def destination(self) -> str:
        """The export's file: what the user typed or chose, else a free name beside the last
        export (``name-2``: a new name, never the last one silently reused), else a name beside
        the photo (or in a user folder for the bundled sample), with the format's extension."""
        from app.document.export import output_for_format
        from app.document.places import next_free_name, suggested_export_path

        state = self.editor.state
        s = state.settings
        if self.typed:
            return output_for_format(self.typed, s.export_format)
        base = s.export_path or str(suggested_export_path(state.photo.path if state.photo else None))
        return next_free_name(output_for_format(base, s.export_format))

    def set_path(self, text: str) -> None:
        """The export's file, typed or chosen; not an edit (the session remembers where the last
        export went, once it has started)."""
        text = str(text).strip()
        self.typed = os.path.expanduser(text) if text else None
        self.editor.changed("export")

    def question(self, output: str | None = None) -> str | None:
        """What an export to ``output`` (default: ``destination()``) would replace, as the
        question to ask first (None: nothing would be)."""
        from app.document.export import what_export_replaces

        try:
            return what_export_replaces(self._output(output), self.editor.state.settings.export_format)
        except OSError:
            return None                 # unreadable: ``start`` says why in its checks

    def _output(self, output: str | None) -> str:
        from app.document.export import output_for_format

        text = str(output).strip() if output is not None else ""
        return output_for_format(os.path.expanduser(text), self.editor.state.settings.export_format) if text \
            else self.destination()

    def start(self, output: str | None = None, replace: bool = False) -> bool:
        """Export the timeline to ``output`` (default: ``destination()``) in the background.
        Everything that can be checked before rendering is -- the timeline, the photo, the
        folder, a read-only file or a folder in the way, the frame count -- so a bad
        destination costs no rendering; the path is remembered in the session.

        An existing file or frame folder is replaced only when ``replace`` (the window asks
        first, ``question``); frames never delete what is not theirs
        (``app.sketch.frame_folder``)."""
        from app.document.export import export_state
        from app.document.timeline import frame_count
        from app.limits import check_export
        from app.sketch.export import check_output_folder

        ed = self.editor
        if self.job is not None:
            ed.say("An export is already running", "warning")
            return False
        state = ed.state
        self.error, self.last = None, None
        try:
            if not state.keyframes:
                raise ValueError("the timeline is empty: add a keyframe first (Add keyframe)")
            if ed.photo is None:
                raise ValueError("the photo is missing: relink it (File > Open photo…) before exporting")
            output = self._output(output)
            fmt = state.settings.export_format
            question = None if replace else self.question(output)
            if question:
                raise ValueError(f"{output.rstrip('/')} exists: it is replaced only once you confirm it")
            check_output_folder(output, fmt if fmt in ("png", "svg") else "png", overwrite=replace)
            check_export(frame_count(state), state.settings.export_size)
        except (ValueError, OSError) as exc:
            self.error = str(exc)
            ed.changed("export")
            ed.fail(f"Cannot export: {exc}", "Cannot export")
            return False
        if output != state.settings.export_path:            # the session remembers where it went
            ed.do(commands.change_settings, export_path=output, step=False)
            state = ed.state
        self.typed = None
        photo, solver = ed.photo, ed.solver
        sketched = ed.preview.assets              # the preview's sketch, when it is this face's
        ed.say(f"Exporting {Path(output.rstrip('/')).name}…")
        self.job = ed.jobs.start("export", lambda job: export_state(state, photo, solver, output, sketched,
                                                                    job.report, overwrite=replace),
                                 self._finished, self._failed)
        ed.changed("export")
        return True

    def cancel(self) -> None:
        if self.job is not None:
            self.job.cancel()

    def _finished(self, result: dict) -> None:
        self.last = dict(result, seconds=self.job.seconds)
        self.job = None
        self.editor.changed("export")
        r = self.last
        self.editor.say(f"Exported {r['path']} ({r['frames']} frames in {r['seconds']:.1f} s)")

    def _failed(self, error: BaseException) -> None:
        self.job = None
        self.error = CANCELLED if isinstance(error, Cancelled) else str(error)
        self.editor.changed("export")
        if isinstance(error, Cancelled):
            self.editor.say(f"Export {CANCELLED}", "warning")
        else:
            self.editor.fail(f"Export failed: {error}", "Export failed")
