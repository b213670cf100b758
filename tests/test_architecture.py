"""The house's structure (docs/architecture.md): layers, no import circles, small files.

Read from the source (``ast``), lazy imports inside functions included: a circle through a
lazy import still ties two modules together.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from app.paths import PROJECT_ROOT

APP = PROJECT_ROOT / "app"
MAX_LINES = 400
# Packages from the bottom up; a package imports only from packages before it.
LAYERS = (
    ("app", "app.errors", "app.limits", "app.atomic", "app.outputs", "app.paths", "app.runtime", "app.display",
     "app.progress", "app.wording"),
    ("app.geometry", "app.schema", "app.json_text", "app.npz", "app.pca", "app.images"),
    ("app.landmarks",),
    ("app.data",),
    ("app.animation", "app.asm", "app.sketch"),
    ("app.jobs",),
    ("app.document",),
    ("app.ui",),
    ("app.testing", "app.bench"),
    ("app.cli", "app.__main__"),
)


def _module(path: Path) -> str:
    parts = list(path.relative_to(PROJECT_ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _graph() -> dict[str, set[str]]:
    modules = {_module(p): p for p in APP.rglob("*.py")}
    edges: dict[str, set[str]] = {m: set() for m in modules}
    for name, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets = []
            if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "app":
                targets = [f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in modules else node.module
                           for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names if a.name.split(".")[0] == "app"]
            edges[name].update(t for t in targets if t in modules and t != name)
    return edges


def _package(module: str) -> str:
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 1 else module


def _layer(package: str) -> int:
    for k, layer in enumerate(LAYERS):
        if package in layer:
            return k
    raise AssertionError(f"{package} is in no layer of tests/test_architecture.py (add it)")


def test_no_import_circles():
    edges = _graph()
    index, low, stack, on_stack, circles = {}, {}, [], set(), []

    def visit(v):                       # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 5000))
    for v in edges:
        if v not in index:
            visit(v)
    assert circles == []


def test_packages_import_only_from_the_layers_below():
    wrong = []
    for module, targets in _graph().items():
        for target in targets:
            a, b = _package(module), _package(target)
            if a != b and _layer(b) > _layer(a):
                wrong.append(f"{module} -> {target}")
    assert wrong == []


def test_the_document_imports_no_view():
    for path in (APP / "document").rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        assert "dearpygui" not in text and "app.ui" not in text, path.name


def test_no_file_is_over_400_lines():
    long = {str(p.relative_to(PROJECT_ROOT)): n for p in APP.rglob("*.py")
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert long == {}


@pytest.mark.parametrize("command", ["photo", "session"])
def test_headless_animation_loads_no_window(tmp_path, command):
    """``mien animate`` and ``mien animate --session`` import neither Dear PyGui nor the view."""
    from app.document import commands
    from app.document.session import read_photo_info, save_session
    from app.document.solver import ModelSolver
    from app.jobs.landmarks import sample_landmarks
    from app.paths import sample_photo

    photo = sample_photo()
    if command == "session":
        _, info = read_photo_info(photo)
        solver = ModelSolver()
        state = commands.place_landmarks(commands.open_photo(info), sample_landmarks()[0], "hand", solver)
        state = commands.add_keyframe(commands.apply_preset(state, "happy", 1.0, solver), duration=0.3)
        session = tmp_path / "s.mien.json"
        save_session(session, state)
        argv = ["animate", "--session", str(session), "--allow-outside-photo", "--size", "64", "-o",
                str(tmp_path / "s.gif")]
    else:
        hand = sample_landmarks()[1]
        argv = ["animate", str(photo), "--landmarks", str(hand), "--expression", "happy", "--frames", "3",
                "--size", "64", "-o", str(tmp_path / "p.gif")]
    code = ("import sys; from app.cli.main import main; rc = main(%r); "
            "bad = sorted(m for m in sys.modules if m.startswith(('dearpygui', 'app.ui'))); "
            "print('LOADED', bad, rc)" % argv)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         cwd=PROJECT_ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "LOADED [] 0"
