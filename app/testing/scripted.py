"""Driving the real editor window from a script: real X input (xdotool) while it renders.

A script is a generator ``script(app)`` that ``EditorApp.run`` steps once per
frame; the render loop keeps running on the main thread while xdotool commands
are sent from a helper thread, so Dear PyGui receives them as from a mouse and
a keyboard.  Used by the end-to-end tests, ``mien bench editor`` and the README
screenshots.  ``run_in_subprocess`` runs one script per process (one Dear PyGui
context per process) and returns what it reported.
"""

from __future__ import annotations

import json
import subprocess
import sys
import threading
import time
from pathlib import Path


class Xdo:
    """xdotool commands run one after another in a thread, ``pause`` seconds apart."""

    def __init__(self, commands, pause: float = 0.05):
        self.commands = [list(map(str, c)) for c in commands]
        self.pause = pause
        self.errors: list[str] = []
        self.marks: dict[str, float] = {}
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self) -> None:
        for cmd in self.commands:
            if cmd[0] == "mark":                 # a timestamp, e.g. when the button went down
                self.marks[cmd[1]] = time.perf_counter()
                continue
            if cmd[0] == "sleep":
                time.sleep(float(cmd[1]))
                continue
            done = subprocess.run(["xdotool", *cmd], capture_output=True, text=True)
            if done.returncode != 0:
                self.errors.append(f"xdotool {' '.join(cmd)}: {done.stderr.strip()}")
            time.sleep(self.pause)

    def start(self) -> "Xdo":
        self._thread.start()
        return self

    @property
    def running(self) -> bool:
        return self._thread.is_alive()


def drag_commands(start, end, steps: int = 20, hold: float = 0.25):
    """Press at ``start``, move in ``steps`` to ``end``, release (viewport pixels)."""
    (x0, y0), (x1, y1) = start, end
    cmds = [("mousemove", int(x0), int(y0)), ("sleep", hold), ("mousedown", 1), ("mark", "down"),
            ("sleep", hold)]
    for k in range(1, steps + 1):
        u = k / steps
        cmds.append(("mousemove", int(round(x0 + u * (x1 - x0))), int(round(y0 + u * (y1 - y0)))))
    cmds += [("sleep", hold), ("mouseup", 1), ("mark", "up")]
    return cmds


def click_commands(x, y, button: int = 1, hold: float = 0.2):
    """Move, wait for the window to see the pointer there, press, hold, release: a click that
    registers even when a frame takes a few hundred milliseconds (a loaded machine)."""
    return [("mousemove", int(x), int(y)), ("sleep", hold), ("mousedown", button), ("sleep", hold),
            ("mouseup", button), ("sleep", hold)]


def item_centre(dpg, tag) -> tuple[int, int]:
    (x, y), (w, h) = dpg.get_item_rect_min(tag), dpg.get_item_rect_size(tag)
    return int(x + w / 2), int(y + h / 2)


def wait_frames(n: int):
    for _ in range(n):
        yield


def wait_until(condition, timeout: float = 30.0, what: str = "a condition"):
    """Yield frames until ``condition()`` holds; raise after ``timeout`` seconds."""
    deadline = time.perf_counter() + timeout
    while not condition():
        if time.perf_counter() > deadline:
            raise TimeoutError(f"timed out waiting for {what}")
        yield


def wait_idle(app, timeout: float = 40.0):
    """Until the landmarks, the sketch and the solver warm-up are done."""
    ed = app.editor
    yield from wait_until(lambda: ed.state.ready and not ed.jobs and ed.preview.assets is not None, timeout,
                          "the editor to finish loading")
    yield from wait_frames(3)
    if app.dialogs.alert_visible() or app.dialogs.recovery_visible():
        raise RuntimeError("a dialog covers the window: " + (app.dpg.get_value(app.dialogs.alert_text)
                                                             or app.dpg.get_value(app.dialogs.recovery_text)))


def run_xdo(commands, pause: float = 0.05):
    """Send ``commands`` while the window keeps rendering; returns the finished ``Xdo``
    (its ``frame_times`` are when each frame was done)."""
    xdo = Xdo(commands, pause).start()
    xdo.frame_times = []
    while xdo.running:
        xdo.frame_times.append(time.perf_counter())
        yield
    if xdo.errors:
        raise RuntimeError(xdo.errors[0])
    return xdo


def screenshot(app, path):
    """Write the next frame to ``path`` (PNG) and wait until it is there."""
    path = Path(path)
    if path.exists():
        path.unlink()
    app.screenshot(path)
    yield from wait_until(lambda: path.is_file() and path.stat().st_size > 0, 10.0, f"screenshot {path.name}")
    yield from wait_frames(1)


def fps_between(xdo, start: str = "down", end: str = "up") -> float:
    """Frames per second the window rendered between two marks of an ``Xdo`` run."""
    t0, t1 = xdo.marks[start], xdo.marks[end]
    n = sum(1 for t in xdo.frame_times if t0 <= t <= t1)
    return n / (t1 - t0) if t1 > t0 else 0.0


def run_in_subprocess(module: str, name: str, env: dict, timeout: float = 90.0, cwd=None) -> dict:
    """``python -m module name OUT.json`` under ``env``; returns its report plus ``returncode``/``stderr``."""
    import tempfile

    with tempfile.TemporaryDirectory(prefix="mien-gui-") as tmp:
        out = Path(tmp) / "report.json"
        try:
            done = subprocess.run([sys.executable, "-m", module, name, str(out)], env=env, cwd=cwd,
                                  capture_output=True, text=True, timeout=timeout)
            code, err = done.returncode, done.stderr
        except subprocess.TimeoutExpired as exc:
            code, err = "timeout", (exc.stderr or b"").decode(errors="replace") if isinstance(exc.stderr, bytes) \
                else (exc.stderr or "")
        report = json.loads(out.read_text()) if out.is_file() else {}
    report["returncode"] = code
    report["stderr"] = err[-4000:]
    return report


def scenario_main(scenarios: dict, argv=None, editor_kwargs=None) -> int:
    """The ``__main__`` of a scenario module: run ``scenarios[name](app, report)`` and write the report."""
    from app.runtime import configure_process

    configure_process()                     # as ``mien edit`` does (BLAS threads: set by the parent)
    from app.paths import sample_photo
    from app.ui.app import EditorApp
    from app.document.editor import Editor
    from app.document.recovery import Autosaver

    argv = sys.argv[1:] if argv is None else argv
    name, out = argv[0], Path(argv[1])
    report: dict = {"scenario": name, "_out": str(out)}
    spec = scenarios[name]
    options = getattr(spec, "options", {})
    editor = Editor(autosaver=Autosaver(delay=float(options.get("autosave_delay", 2.0))), **(editor_kwargs or {}))
    app = EditorApp(editor, offer_recovery=options.get("offer_recovery", True))
    if options.get("open") is not None:          # a path, as on the command line
        editor.files.open(options["open"]())
    elif options.get("open_sample", True):
        editor.files.open(sample_photo())

    def script(app):
        try:
            yield from spec(app, report)
            report["ok"] = True
        except Exception as exc:  # noqa: BLE001 -- reported to the test, which fails with it
            import traceback

            report["ok"] = False
            report["error"] = f"{type(exc).__name__}: {exc}"
            report["trace"] = traceback.format_exc()
        report["unexpected_errors"] = list(app.errors)
        report["first_frame_s"] = app.first_frame_s
        out.write_text(json.dumps(report, indent=1, default=str))

    app.run(script)
    return 0 if report.get("ok") else 1
