"""Running one end-to-end editor scenario (``tests/support/gui_*.py``) in a process of its own."""

from __future__ import annotations

from app.paths import PROJECT_ROOT


def run_scenario(module: str, name: str, display, state_dir, folder, expect_ok: bool = True,
                 timeout: float = 120) -> dict:
    """``python -m module name`` under the private X server ``display``, with its own state and
    scenario folders; its report (``expect_ok``: asserted to have run through without an
    unexpected error)."""
    from app.testing.scripted import run_in_subprocess

    env = display.env(MIEN_STATE_DIR=state_dir, MIEN_SCENARIO_DIR=folder)
    report = run_in_subprocess(module, name, env, timeout=timeout, cwd=PROJECT_ROOT)
    if expect_ok:
        assert report.get("ok"), f"{name}: {report.get('error')}\n{report.get('trace', '')}\n{report['stderr']}"
        assert report["unexpected_errors"] == [], report["unexpected_errors"]
    return report
