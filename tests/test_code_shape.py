"""The source tree's shape: no function over 80 lines outside the documented hot paths
(docs/architecture.md; the import cycles are tests/test_import_cycles.py)."""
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
