"""The source tree's shape: no function over 80 lines outside the documented hot paths
(docs/architecture.md), and no import cycle between the project's modules (module-level and
function-level imports alike)."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

pytestmark = pytest.mark.unit

SRC = Path(__file__).resolve().parents[1] / "src"
MAX_LINES = 80
#: (module path under src/<pkg>/, function): the hot paths written out on purpose
HOT_PATHS = {("lauv_dynamics/core/model.py", "_derivative")}


def _modules() -> dict[str, Path]:
    mods = {}
    for f in SRC.glob("*/*/**/*.py"):
        if ".egg-info" in str(f):
            continue
        parts = f.relative_to(SRC).parts[1:]
        name = ".".join(parts)[:-3]
        mods[name.removesuffix(".__init__")] = f
    return mods


def test_no_function_over_80_lines_outside_the_hot_paths():
    long = []
    for name, f in _modules().items():
        rel = "/".join(f.relative_to(SRC).parts[1:])
        for n in ast.walk(ast.parse(f.read_text())):
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = n.end_lineno - n.lineno + 1
                if lines > MAX_LINES and (rel, n.name) not in HOT_PATHS:
                    long.append(f"{rel}:{n.lineno} {n.name} ({lines} lines)")
    assert long == []


def _imports(f: Path, name: str, mods: dict) -> set[str]:
    pkg = name.split(".")
    if f.name != "__init__.py":
        pkg = pkg[:-1]
    out = set()
    for n in ast.walk(ast.parse(f.read_text())):
        if isinstance(n, ast.Import):
            out.update(a.name for a in n.names)
        elif isinstance(n, ast.ImportFrom):
            base = pkg[:len(pkg) - n.level + 1] if n.level else []
            m = ".".join(base + ([n.module] if n.module else [])) if n.level else n.module
            out.add(m)
            out.update(f"{m}.{a.name}" for a in n.names)
    return {m for m in out if m in mods and m != name}


def test_no_import_cycles():
    mods = _modules()
    assert "lauv_bringup.run" in mods and "lauv_msgs_py.core.topics" in mods
    graph = {m: _imports(f, m, mods) for m, f in mods.items()}
    assert "lauv_bringup.graph" in graph["lauv_bringup.run"]      # the walker sees imports
    seen, on_path, cycles = set(), [], []

    def visit(m):
        if m in on_path:
            cycles.append(on_path[on_path.index(m):] + [m])
            return
        if m in seen:
            return
        seen.add(m)
        on_path.append(m)
        for d in sorted(graph[m]):
            visit(d)
        on_path.pop()

    for m in sorted(graph):
        visit(m)
    assert cycles == []
