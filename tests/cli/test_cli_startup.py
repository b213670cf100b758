import subprocess
import sys


def run_mien(*args, **kwargs):
    return subprocess.run([sys.executable, "-m", "app", *args], capture_output=True, text=True, **kwargs)


def test_help_imports_nothing_heavy():
    # --help must answer fast: building the parser may not import numpy, cv2, sklearn or dearpygui.
    code = ("import sys; from app.cli.main import build_parser; build_parser(); "
            "heavy = [m for m in ('numpy', 'cv2', 'sklearn', 'scipy', 'dearpygui') if m in sys.modules]; "
            "print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_help_and_version():
    out = run_mien("--help")
    assert out.returncode == 0 and "mien" in out.stdout
    out = run_mien("--version")
    assert out.returncode == 0 and out.stdout.startswith("mien ")


def test_unknown_layout_is_one_line_exit_2():
    out = run_mien("layouts", "nope")
    assert out.returncode == 2
    assert out.stderr.strip().count("\n") == 0 and "unknown layout" in out.stderr
    assert "Traceback" not in out.stderr


def test_unreachable_display_is_reported_not_crashed(tmp_path):
    import os

    env = dict(os.environ, DISPLAY=":77")          # no X server answers there
    out = subprocess.run([sys.executable, "-m", "app", "edit", "assets/samples/hopper.png"],
                         capture_output=True, text=True, env=env, timeout=60)
    assert out.returncode == 2 and "needs a display" in out.stderr and "Traceback" not in out.stderr

    from app.display import display_problem

    saved = os.environ.get("DISPLAY")
    try:
        os.environ["DISPLAY"] = ":77"
        assert display_problem() in ("cannot open display :77", "libX11 is not installed")
        del os.environ["DISPLAY"]
        assert display_problem() == "DISPLAY is not set"
    finally:
        if saved is not None:
            os.environ["DISPLAY"] = saved
