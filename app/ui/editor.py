"""The editor without its window: state history, files, background jobs, gestures.

``Editor`` is what the Dear PyGui view talks to.  Every input arrives as a plain
method call with plain values (photo-pixel coordinates, a button, a path) and
becomes a pure command on the state (``app.ui.commands``), pushed onto the undo
history.  Nothing here imports Dear PyGui, so all of it is tested without a
display.  Errors never escape: they become the status line and, for the ones the
user must see (a corrupt session, an unreadable photo, a failed export), a
message the view shows in a dialog.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app.ui import commands
from app.ui.canvas_view import pick
from app.ui.history import History
from app.ui.jobs import Cancelled, Job
from app.ui.preview import SketchPreview, draw_sketch
from app.ui.state import EDITOR_METHODS, EditorState, PhotoInfo

PHOTO_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp", ".pgm", ".ppm")


@dataclass(frozen=True)
class Status:
    text: str
    level: str = "info"        # info, warning, error


@dataclass
class Gesture:
    """A mouse drag in progress: which point, in which mode, and whether it changed anything."""

    index: int
    mode: str
    moved: bool = False


def read_photo_file(path: str | Path) -> tuple[np.ndarray, PhotoInfo]:
    """The photo's BGR pixels and its ``PhotoInfo`` (one-line ``ValueError`` if unreadable)."""
    from app.sketch.pipeline import read_photo
    from app.ui.session import file_sha256

    path = Path(path)
    image = read_photo(path)
    if image.shape[0] < 16 or image.shape[1] < 16:
        raise ValueError(f"{path}: the photo is too small ({image.shape[1]} x {image.shape[0]})")
    return image, PhotoInfo(str(path.resolve()), file_sha256(path), int(image.shape[1]), int(image.shape[0]))


class Editor:
    """The editing session behind the window.

    Parameters
    ----------
    solver : ModelSolver (default: the shipped expression model)
    autosaver : recovery.Autosaver or None (no autosave)
    landmarker : passed to ``autoplace.place_landmarks`` (default: ``app.asm``'s, if any)
    background : run landmarking and sketch drawing in threads (False: inline, for tests)
    """

    def __init__(self, solver=None, autosaver=None, landmarker=None, background: bool = True):
        if solver is None:
            from app.ui.solver import ModelSolver

            solver = ModelSolver()
        self.solver = solver
        self.autosaver = autosaver
        self.landmarker = landmarker
        self.background = background
        self.history = History(EditorState())
        self.session_path: str | None = None
        self.photo: np.ndarray | None = None
        self._saved = self.history.present
        self.status = Status("Open a photo (File > Open photo…, Ctrl+O) to start")
        self.alerts: deque[tuple[str, str]] = deque()     # (title, message) the view shows in a dialog
        self.revision = 0
        self.gesture: Gesture | None = None
        self.active_control: int | None = None
        self.hovered: int | None = None
        self.jobs: dict[str, Job] = {}
        self.faces: tuple = ()                            # the faces the landmarker found in the photo
        self.export_job: Job | None = None
        self.last_export: dict | None = None
        self.preview = SketchPreview()
        self.move_ms: deque[float] = deque(maxlen=240)    # command time per mouse move while dragging
        self._token = 0                                   # which photo a background result belongs to
        self._merge = None                                # key of the last mergeable undo step

    # -- state -----------------------------------------------------------------
    @property
    def state(self) -> EditorState:
        return self.history.present

    @property
    def dirty(self) -> bool:
        return self.state is not self._saved and self.state.ready

    def _set(self, history: History) -> None:
        if history is self.history:
            return
        self.history = history
        self.revision += 1
        if self.autosaver is not None and self.state.ready:
            self.autosaver.changed()

    def say(self, text: str, level: str = "info") -> None:
        self.status = Status(text, level)
        self.revision += 1

    def fail(self, message: str, title: str = "Error", dialog: bool = True) -> None:
        self.say(message, "error")
        if dialog:
            self.alerts.append((title, message))

    def do(self, command, *args, step: bool = True, merge=None, quiet: bool = False, **kwargs) -> bool:
        """Run ``command(state, *args)``; a new undo step when ``step`` (else the present is replaced).

        ``merge``: consecutive steps with the same key (a slider pulled, a duration dragged) make
        one undo step.  A ``ValueError`` from the command goes to the status line; returns
        whether it worked.
        """
        try:
            new = command(self.state, *args, **kwargs)
        except ValueError as exc:
            if not quiet:
                self.say(str(exc), "warning")
            return False
        if step and merge is not None and merge == self._merge:
            step = False
        self._merge = merge if step or merge is not None else self._merge
        self._set(self.history.push(new) if step else self.history.replace(new))
        return True

    def undo(self) -> None:
        if self.gesture is not None:
            return
        if not self.history.can_undo:
            self.say("Nothing to undo")
            return
        self._set(self.history.undo())
        self._merge = None
        self.say("Undone")

    def redo(self) -> None:
        if self.gesture is not None:
            return
        if not self.history.can_redo:
            self.say("Nothing to redo")
            return
        self._set(self.history.redo())
        self._merge = None
        self.say("Redone")

    # -- opening and saving ----------------------------------------------------
    def open(self, path: str | Path) -> bool:
        """A photo or a session, by its name."""
        from app.ui.session import is_session_path

        return self.open_session(path) if is_session_path(path) else self.open_photo(path)

    def _reset(self, state: EditorState, photo: np.ndarray | None, session_path: str | None) -> None:
        self._token += 1
        for name in ("landmarks", "other face", "sketch", "warm-up"):
            self.jobs.pop(name, None)
        self.faces = ()
        self.photo = photo
        self.session_path = session_path
        self.gesture = None
        self.active_control = None
        self.hovered = None
        self.preview.set_assets(None)
        self.history = History(state)
        self._saved = state
        self.revision += 1

    def _keep_unsaved(self) -> str:
        """Opening something else over unsaved work: a copy goes to ``recovery/replaced/`` first.

        Returns a note for the status line ("" when there was nothing to keep)."""
        if not self.dirty:
            return ""
        from app.atomic import write_text
        from app.ui.recovery import recovery_dir
        from app.ui.session import format_session

        stem = Path(self.state.photo.path).stem if self.state.photo else "session"
        target = recovery_dir() / "replaced" / f"{time.strftime('%Y%m%d-%H%M%S')}-{stem}.mien.json"
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            write_text(target, format_session(self.state, target))
        except OSError as exc:
            return f" (could not keep the unsaved work: {exc})"
        return f" (the unsaved work before is kept in {target})"

    def open_photo(self, path: str | Path) -> bool:
        try:
            image, info = read_photo_file(path)
        except (ValueError, OSError) as exc:
            self.fail(f"Cannot open the photo: {exc}", "Cannot open the photo")
            return False
        self._remember(path)
        if self.state.ready and self.photo is None:
            return self._relink(image, info)
        kept = self._keep_unsaved()
        keep = self.state.settings
        self._reset(commands.open_photo(info, keep), image, None)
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

    def _find_landmarks(self, image, path, at=None):
        from app.ui.autoplace import place_landmarks

        return place_landmarks(image, path, self.solver.mean_face, self.landmarker, at)

    def open_session(self, path: str | Path) -> bool:
        from app.ui.session import read_session, restore

        try:
            loaded = read_session(path)
            state = restore(loaded, self.solver)
            photo = None
            if loaded.photo_found:
                try:
                    photo, _ = read_photo_file(state.photo.path)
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
            self.status = Status(f"Opened {Path(path).name}: " + "; ".join(loaded.warnings), "warning")
        else:
            self.say(f"Opened {Path(path).name}: {len(state.keyframes)} keyframes, "
                     f"{len(state.controls)} controls")
        self._after_landmarks()
        return True

    def save(self, path: str | Path | None = None) -> bool:
        """Save the session (to ``path``, else where it was last saved); False if it needs a name."""
        from app.ui.session import SUFFIX, save_session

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

    def suggested_session_name(self) -> str:
        if self.session_path:
            return self.session_path
        if self.state.photo is not None:
            p = Path(self.state.photo.path)
            return str(p.with_name(p.stem + ".mien.json"))
        return "untitled.mien.json"

    def _remember(self, path) -> None:
        from app.ui.recovery import remember_recent

        remember_recent(path)

    def recover(self, item) -> bool:
        """Take back an autosave left by a crashed editor."""
        from app.ui import recovery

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
        from app.ui.session import format_session

        photo = self.state.photo.path if self.state.photo else None
        saved = self.autosaver.maybe_save(lambda: format_session(self.state, self.autosaver.path),
                                          {"session_path": self.session_path, "photo": photo}, now, force)
        if self.autosaver.last_error:
            self.say(self.autosaver.last_error, "warning")
        return saved

    def close(self) -> None:
        """Leaving: everything saved -> no recovery file; unsaved work -> the autosave stays."""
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

    # -- background jobs -------------------------------------------------------
    def _start(self, name: str, fn) -> None:
        token = self._token
        job = Job(name, fn)
        job.token = token
        self.jobs[name] = job
        if self.background:
            job.start()
        else:
            job._run()
        self.pump()

    def pump(self, now: float | None = None) -> None:
        """Apply finished background work; autosave when due.  Called once per frame."""
        for name, job in list(self.jobs.items()):
            if not job.done:
                continue
            del self.jobs[name]
            if getattr(job, "token", None) != self._token:
                continue
            if job.error is not None:
                self._job_failed(name, job)
            elif name == "landmarks":
                self._landmarks_found(job.result)
            elif name == "other face":
                self._other_face_found(job.result)
            elif name == "sketch":
                self.preview.set_assets(job.result)
                self.revision += 1
        if self.export_job is not None and self.export_job.done:
            self._export_finished(self.export_job)
            self.export_job = None
        self.autosave(now)

    def _job_failed(self, name: str, job: Job) -> None:
        if name == "warm-up":
            self.say(f"Warming up the solver failed: {job.error}", "warning")
        elif name == "sketch":
            self.say(f"The sketch preview is unavailable: {job.error}", "warning")
        else:
            self.fail(f"Finding the landmarks failed: {job.error}", "Landmarks")

    def _landmarks_found(self, placement) -> None:
        state = commands.place_landmarks(self.state, placement.points, placement.source, self.solver)
        self.history = History(state)
        self._saved = state
        self.revision += 1
        self.faces = placement.faces
        self.say(placement.message, "info" if placement.found else "warning")
        self._after_landmarks()

    def _pick_face(self, position) -> bool:
        """A click on another face than the one shown: fit that one instead (in the background)."""
        from app.ui.autoplace import face_to_pick

        face = face_to_pick(self.faces, self.state.neutral, position)
        if face is None or self.photo is None or "other face" in self.jobs:
            return False
        image, path, centre = self.photo, self.state.photo.path, tuple(face.centre)
        self.say("Looking for the landmarks of the face you clicked…")
        self._start("other face", lambda job: self._find_landmarks(image, path, centre))
        return True

    def _other_face_found(self, placement) -> None:
        if placement.source != "landmarker":            # the landmarker failed there: keep this face
            self.say(f"No landmarks for that face: {placement.message}", "warning")
        elif self.do(commands.place_landmarks, placement.points, placement.source, self.solver):
            self.say(f"{placement.message}; Ctrl+Z goes back to the other face")
            self._after_landmarks()

    def _after_landmarks(self) -> None:
        state = self.state
        if self.photo is not None and state.neutral is not None:
            photo, neutral = self.photo, np.asarray(state.neutral)
            self._start("sketch", lambda job: draw_sketch(photo, neutral))
        if state.neutral is not None and self.background:
            # compile every method's solves for this face now, so the first drag with each is fast
            neutral = np.asarray(state.neutral)
            self._start("warm-up", lambda job: self.solver.warm_up(neutral, (state.method,) + EDITOR_METHODS))

    # -- pointer gestures ------------------------------------------------------
    def pick(self, position, radius: float) -> int | None:
        """The landmark under ``position`` (photo pixels) within ``radius`` photo pixels."""
        state = self.state
        prefer = tuple(state.control_map()) if state.mode == "expression" else ()
        return pick(state.shown_face(), position, radius, prefer)

    def hover(self, position, radius: float) -> None:
        if self.gesture is not None:
            return
        index = self.pick(position, radius) if self.state.ready else None
        if index != self.hovered:
            self.hovered = index
            self.revision += 1

    def pointer_down(self, position, button: str = "left", radius: float = 6.0) -> bool:
        """Mouse button pressed over the canvas at ``position`` (photo pixels)."""
        if not self.state.ready:
            return False
        index = self.pick(position, radius)
        if button == "right":
            if index is not None and self.state.mode == "expression" and self.state.control(index) is not None:
                self.do(commands.remove_control, index, self.solver)
                self.say(f"Removed the control on {self._name(index)}")
                return True
            return False
        if index is None:
            return self.state.mode == "landmarks" and self._pick_face(position)
        if self.state.mode == "expression":
            self.do(commands.grab, index)
            self.active_control = index
        self.gesture = Gesture(index, self.state.mode)
        self.hovered = index
        self.revision += 1
        return True

    def pointer_move(self, position) -> float | None:
        """Mouse moved with the button held: the dragged point follows; returns the ms it took."""
        g = self.gesture
        if g is None:
            return None
        t = time.perf_counter()
        if g.mode == "expression":       # the grab on mouse down was the undo step
            ok = self.do(commands.drag_control, g.index, position, self.solver, step=False)
        else:                            # the first move is the step, the others replace it
            ok = self.do(commands.move_landmark, g.index, position, step=not g.moved)
        ms = (time.perf_counter() - t) * 1000.0
        if ok:
            g.moved = True
            self.move_ms.append(ms)
            if g.mode == "expression":
                self._say_held(f"Dragging {self._name(g.index)}")
        return ms

    def _say_held(self, text: str) -> None:
        """``text`` on the status line, with how far the face follows when it is held back
        (a warning then); the line is only rewritten when it changes."""
        held = self.state.held_back
        status = Status(f"{text}: {held.describe()}", "warning") if held else Status(text)
        if status != self.status:
            self.status = status
            self.revision += 1

    def pointer_up(self) -> None:
        g = self.gesture
        if g is None:
            return
        self.gesture = None
        if g.mode == "landmarks":
            self.do(commands.finish_landmarks, self.solver, step=False)
            if g.moved:
                self._restart_sketch()
        self.revision += 1
        if g.moved and g.mode == "expression":
            self._say_held(f"Moved {self._name(g.index)}")
        elif g.moved:
            self.say(f"Moved {self._name(g.index)}" + (" (mirrored)" if self.state.settings.mirror else ""))

    def _restart_sketch(self) -> None:
        if self.photo is not None and self.state.neutral is not None:
            photo, neutral = self.photo, np.asarray(self.state.neutral)
            self._start("sketch", lambda job: draw_sketch(photo, neutral))

    @staticmethod
    def _name(index: int) -> str:
        from app.landmarks import get_layout

        return f"{get_layout('face80').point_names[index].replace('_', ' ')} ({index})"

    def delete(self) -> None:
        """The Delete key: the last grabbed control, else the selected keyframe."""
        if self.active_control is not None and self.state.control(self.active_control) is not None:
            index = self.active_control
            if self.do(commands.remove_control, index, self.solver):
                self.say(f"Removed the control on {self._name(index)}")
            self.active_control = None
        elif self.state.selected is not None:
            name = self.state.keyframes[self.state.selected].name
            if self.do(commands.remove_keyframe, self.state.selected):
                self.say(f"Removed keyframe {name!r}")
        else:
            self.say("Nothing selected to delete")

    # -- expression panel ------------------------------------------------------
    def apply_preset(self, label: str, intensity: float, continuing: bool = False) -> bool:
        """A preset at an intensity; ``continuing`` merges slider moves into one undo step."""
        ok = self.do(commands.apply_preset, label, intensity, self.solver,
                     merge=("preset", label) if continuing else None)
        if ok:
            self._say_held(f"{label.capitalize()} at {intensity:.2f} ({self.solver.last_ms:.1f} ms)")
        return ok

    def set_method(self, method: str) -> bool:
        ok = self.do(commands.set_method, method, self.solver)
        if ok:
            self._say_held(f"Method {method}: solved in {self.solver.last_ms:.2f} ms")
        return ok

    def set_mode(self, mode: str) -> bool:
        return self.do(commands.set_mode, mode, step=False)

    def set_setting(self, **changes) -> bool:
        """Display toggles and export choices: remembered, not undo steps."""
        return self.do(commands.change_settings, step=False, **changes)

    # -- export ----------------------------------------------------------------
    def start_export(self, output: str) -> bool:
        from app.ui.timeline import export_state, output_for_format

        if self.export_job is not None:
            self.say("An export is already running", "warning")
            return False
        state = self.state
        if not state.keyframes:
            self.fail("The timeline is empty: add a keyframe first (Add keyframe)", "Cannot export")
            return False
        output = output_for_format(output, state.settings.export_format)
        photo = self.photo
        assets = self.preview.assets
        binding = assets.binding if assets is not None and assets.neutral is not None and \
            np.array_equal(assets.neutral, state.neutral) else None
        job = Job("export", lambda job: export_state(state, photo, self.solver, output, binding, job.report))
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
            self.say("Export cancelled (nothing was written)", "warning")
        elif job.error is not None:
            self.fail(f"Export failed: {job.error}", "Export failed")
        else:
            self.last_export = dict(job.result)
            self.last_export["seconds"] = job.finished_at - job.started
            r = self.last_export
            self.say(f"Exported {r['path']} ({r['frames']} frames in {r['seconds']:.1f} s)")
