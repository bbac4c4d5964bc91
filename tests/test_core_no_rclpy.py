"""Every ``lauv_*.core.*`` module of every package imports with rclpy (and all of ROS 2's Python
packages) absent: a child interpreter installs a meta-path finder that refuses them, then
imports each core module found on disk. Modules are discovered, so new ones are covered."""
from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.unit

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / "src"
PACKAGES = sorted(p.name for p in SRC.iterdir() if (p / "package.xml").is_file())

#: top-level modules a core must not need: rclpy, the rcl/rosidl layers, ROS message packages
BLOCKED = sorted({
    "rclpy", "rcl_interfaces", "rosidl_runtime_py", "rosidl_parser", "rosidl_generator_py",
    "rpyutils", "ament_index_python", "builtin_interfaces", "std_msgs", "geometry_msgs",
    "nav_msgs", "sensor_msgs", "rosgraph_msgs", "std_srvs", "action_msgs", "unique_identifier_msgs",
    "type_description_interfaces", "service_msgs", "lifecycle_msgs", "diagnostic_msgs",
    "visualization_msgs", "trajectory_msgs", "shape_msgs", "stereo_msgs", "mcap_ros2",
})

CHILD = r'''
import importlib, importlib.abc, json, pkgutil, sys, traceback
blocked = set(json.loads(sys.argv[1]))
packages = json.loads(sys.argv[2])
roots = json.loads(sys.argv[3])

class Refuse(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in blocked:
            raise ImportError(f"{name} is blocked: core modules must not import ROS")
        return None

sys.meta_path.insert(0, Refuse())
sys.path[:0] = roots
out = {"imported": {}, "errors": {}, "leaked": [], "blocker_works": False}
try:
    import rclpy  # noqa: F401
except ImportError:
    out["blocker_works"] = True
for pkg in packages:
    name = pkg + ".core"
    try:
        core = importlib.import_module(name)
        out["imported"][name] = core.__file__
        for info in pkgutil.walk_packages(core.__path__, name + "."):
            try:
                mod = importlib.import_module(info.name)
                out["imported"][info.name] = mod.__file__
            except BaseException:
                out["errors"][info.name] = traceback.format_exc(limit=3)
    except BaseException:
        out["errors"][name] = traceback.format_exc(limit=3)
out["leaked"] = sorted(m for m in sys.modules if m.split(".")[0] in blocked)
print(json.dumps(out))
'''


def core_modules_on_disk() -> set[str]:
    found = set()
    for pkg in PACKAGES:
        core = SRC / pkg / pkg / "core"
        for f in core.rglob("*.py"):
            rel = f.relative_to(SRC / pkg).with_suffix("")
            parts = list(rel.parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            found.add(".".join(parts))
    return found


def run_child(roots: list[str]) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "AMENT_PREFIX_PATH")}
    proc = subprocess.run([sys.executable, "-c", CHILD, json.dumps(BLOCKED), json.dumps(PACKAGES),
                           json.dumps(roots)], env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_every_package_has_a_core():
    assert {"lauv_msgs_py", "lauv_dynamics", "lauv_observer", "lauv_control"} <= set(PACKAGES)
    for pkg in PACKAGES:
        assert (SRC / pkg / pkg / "core" / "__init__.py").is_file(), pkg


def test_source_core_modules_import_without_ros():
    out = run_child([str(SRC / pkg) for pkg in PACKAGES])
    assert out["blocker_works"], "the meta-path blocker did not refuse rclpy"
    assert out["errors"] == {}, "\n".join(f"{k}:\n{v}" for k, v in out["errors"].items())
    assert out["leaked"] == []
    expected = core_modules_on_disk()
    assert set(out["imported"]) == expected
    for name, path in out["imported"].items():       # the source tree, not an installed copy
        assert Path(path).resolve().is_relative_to(SRC), (name, path)
    assert {"lauv_msgs_py.core.frames", "lauv_msgs_py.core.topics", "lauv_msgs_py.core.errors",
            "lauv_msgs_py.core.geodesy", "lauv_msgs_py.core.pressure", "lauv_msgs_py.core.paths"} <= expected


def test_installed_core_modules_import_without_ros():
    out = run_child([])
    assert out["blocker_works"]
    assert out["errors"] == {}, "\n".join(f"{k}:\n{v}" for k, v in out["errors"].items())
    assert out["leaked"] == []
    assert {f"{p}.core" for p in PACKAGES} <= set(out["imported"])


def _imported_roots(tree: ast.AST):
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.lineno, node.module.split(".")[0]
        elif (isinstance(node, ast.Call) and getattr(node.func, "attr", getattr(node.func, "id", ""))
              in ("import_module", "__import__") and node.args and isinstance(node.args[0], ast.Constant)
              and isinstance(node.args[0].value, str)):
            yield node.lineno, node.args[0].value.split(".")[0]


def test_no_core_file_imports_ros_even_lazily():
    """Static check: also catches imports inside functions, which importing alone would not."""
    bad = []
    for pkg in PACKAGES:
        for f in (SRC / pkg / pkg / "core").rglob("*.py"):
            for lineno, root in _imported_roots(ast.parse(f.read_text(), str(f))):
                if root in BLOCKED:
                    bad.append(f"{f.relative_to(REPO)}:{lineno} imports {root}")
    assert bad == []
