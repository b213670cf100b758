"""Arguments of ``mien edit`` (the Dear PyGui editor)."""

from __future__ import annotations

from app.cli.options import window_size


def register(sub) -> None:
    p = sub.add_parser("edit", help="Open the expression editor (needs a display).",
                       description="The interactive editor: open a photo, correct its landmarks, drag "
                                   "expressions live, build a timeline of keyframes and export it. "
                                   "PATH is a photo or a saved session (.mien.json).")
    p.add_argument("path", nargs="?", default=None, help="a photo or a session (.mien.json) to open")
    p.add_argument("--size", type=window_size, default="1280x800", help="window size WIDTHxHEIGHT (default 1280x800)")
    p.add_argument("--expression-model", default=None, metavar="MODEL",
                   help="an expression model from `mien model build --pairs YOURS.npz -o MODEL` "
                        "(default: the shipped one)")
    p.add_argument("--no-recovery", dest="recovery", action="store_false",
                   help="do not offer to recover work autosaved by an editor that crashed")
    p.set_defaults(handler="app.cli.ui_cmd:edit")
