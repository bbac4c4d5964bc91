"""No import cycle among the lauv_* modules: every ``import`` / ``from ... import`` in
src/<pkg>/<pkg>/**.py (module level and inside functions) that names another lauv_* module is
an edge; the test fails on any strongly connected component of more than one module."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

pytestmark = pytest.mark.unit

SRC = Path(__file__).resolve().parents[1] / "src"


def module_files(src: Path) -> dict[str, Path]:
    """Dotted module name -> file, for every package src/<pkg>/<pkg>/."""
    out = {}
    for pkg in sorted(p for p in src.iterdir() if (p / p.name).is_dir()):
        for f in sorted((pkg / pkg.name).rglob("*.py")):
            parts = f.relative_to(pkg).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = f
    return out


def _targets(name: str, is_pkg: bool, node) -> list[str]:
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    if node.level:
        base = name.split(".") if is_pkg else name.split(".")[:-1]
        base = base[: len(base) - (node.level - 1)]
        mod = ".".join(base + ([node.module] if node.module else []))
    else:
        mod = node.module or ""
    return [mod] + [f"{mod}.{a.name}" for a in node.names]


def import_graph(src: Path) -> dict[str, set[str]]:
    """module -> the lauv_* modules it imports (a package's ``__init__`` counts as the package)."""
    files = module_files(src)
    graph = {}
    for name, f in files.items():
        deps = set()
        for node in ast.walk(ast.parse(f.read_text(), str(f))):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                deps.update(t for t in _targets(name, f.name == "__init__.py", node) if t in files and t != name)
        graph[name] = deps
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan, iterative)."""
    index, low, on, stack, out = {}, {}, set(), [], []
    counter = 0
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on.add(root)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                elif w in on:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    out.append(sorted(comp))
    return out


def test_detector_finds_a_cycle(tmp_path):
    pkg = tmp_path / "lauv_x" / "lauv_x"
    (pkg / "core").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "core" / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from lauv_x import b\n")
    (pkg / "b.py").write_text("def f():\n    from .core import c\n")
    (pkg / "core" / "c.py").write_text("from ..a import thing\n")
    (pkg / "d.py").write_text("import lauv_x.a\n")
    g = import_graph(tmp_path)
    assert g["lauv_x.b"] == {"lauv_x.core", "lauv_x.core.c"} and g["lauv_x.core.c"] == {"lauv_x.a"}
    assert cycles(g) == [["lauv_x.a", "lauv_x.b", "lauv_x.core.c"]]


def test_no_import_cycles_among_lauv_modules():
    g = import_graph(SRC)
    assert len(g) > 50 and "lauv_bringup.run" in g and "lauv_bringup.graph" in g["lauv_bringup.run"]
    assert cycles(g) == []
