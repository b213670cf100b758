"""A private X server (Xvfb) for running the editor without a screen: tests, benchmarks, screenshots.

``Xvfb -displayfd`` picks a free display number itself and writes it to a pipe, so
parallel runs never clash over a fixed ``:99``.  The server is stopped when the
``with`` block ends, whatever happens inside.
"""

from __future__ import annotations

import os
import select
import shutil
import subprocess
import time

SCREEN = "1280x800x24"


def missing_tools(tools=("Xvfb", "xdotool")) -> list[str]:
    return [t for t in tools if shutil.which(t) is None]


class Xvfb:
    """``with Xvfb() as display: ...`` -- ``display`` is ``":N"``; ``env()`` is os.environ with it."""

    def __init__(self, screen: str = SCREEN, timeout: float = 15.0):
        self.screen = screen
        self.timeout = timeout
        self.display: str | None = None
        self._proc: subprocess.Popen | None = None

    def __enter__(self) -> str:
        if missing_tools(("Xvfb",)):
            raise OSError("Xvfb is not installed (Debian: apt-get install xvfb xauth xdotool)")
        read, write = os.pipe()
        try:
            self._proc = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", self.screen,
                                           "-nolisten", "tcp", "-noreset"], pass_fds=(write,),
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            os.close(write)
            write = None
            number = b""
            deadline = time.monotonic() + self.timeout
            while not number.endswith(b"\n"):
                left = deadline - time.monotonic()
                if left <= 0 or not select.select([read], [], [], left)[0]:
                    raise OSError("Xvfb did not report its display in time")
                chunk = os.read(read, 16)
                if not chunk:
                    raise OSError("Xvfb exited before reporting its display")
                number += chunk
        except BaseException:
            self.__exit__(None, None, None)
            raise
        finally:
            os.close(read)
            if write is not None:
                os.close(write)
        self.display = f":{number.decode().strip()}"
        return self.display

    def env(self, **extra) -> dict:
        env = dict(os.environ, DISPLAY=self.display or "")
        env.pop("WAYLAND_DISPLAY", None)
        env.update({k: str(v) for k, v in extra.items()})
        return env

    def __exit__(self, *exc) -> None:
        proc, self._proc = self._proc, None
        if proc is not None and proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(5)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(5)
