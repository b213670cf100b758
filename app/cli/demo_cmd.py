"""``mien run`` (the editor, or the headless demo without a display) and ``mien demo``."""

from __future__ import annotations

import os
from pathlib import Path


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def demo(args) -> int:
    """The headless main job: what a user gets without a screen."""
    import cv2
    import numpy as np

    from app.atomic import atomic_path
    from app.data.figures import people_by_expression_grid
    from app.data.simulate.generator import simulate_database

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    pairs = simulate_database(people=5, seed=0, intensities=(1.0,))
    target = out / "simulated_expressions.png"
    with atomic_path(target) as tmp:
        cv2.imwrite(str(tmp), people_by_expression_grid(pairs, people=5))
    print(f"wrote {target}: 5 simulated people x 6 expressions")
    print("not built yet: landmarker (issue 4), expression model (issue 3), sketch export (issue 5), "
          "editor (issue 6)")
    return 0


def run(args) -> int:
    if not has_display():
        print("no display found (DISPLAY is not set): running the headless demo instead of the editor")
        return demo(args)
    print("the editor is not built yet (issue 6): running the headless demo")
    return demo(args)
