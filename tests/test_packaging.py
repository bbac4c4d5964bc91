"""Packaging of every ament_python package: package.xml format 3, ament resource marker,
setup.cfg script dirs for colcon/ros2 run, console scripts in .venv/bin with their wheel
lib/<pkg>/<exe> launchers, entry points that resolve to main(), and one config/<node>.yaml per
node shaped `<node>: ros__parameters:`."""
from __future__ import annotations

import ast
import configparser
import importlib
import importlib.metadata
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.unit

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / "src"
CONFIG = REPO / "config"
PREFIX = Path(sys.prefix)
PACKAGES = sorted(p.name for p in SRC.iterdir() if (p / "package.xml").is_file())

#: the executables of docs/design.md and the package that owns each
EXPECTED = {
    "lauv_simulator": "lauv_dynamics", "lauv_sensors": "lauv_dynamics", "lauv_observer": "lauv_observer",
    "lauv_heading_controller": "lauv_control", "lauv_pitch_controller": "lauv_control",
    "lauv_speed_controller": "lauv_control", "lauv_recorder": "lauv_bringup", "lauv_replay": "lauv_bringup",
    "lauv_foxglove": "lauv_bringup", "lauv": "lauv_bringup",
}
NODES = sorted(e for e in EXPECTED if e != "lauv")   # node executables = node names


def declared_console_scripts(pkg: str) -> dict[str, str]:
    """name -> 'module:func' from the console_scripts list in src/<pkg>/setup.py (parsed, not run)."""
    tree = ast.parse((SRC / pkg / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for k, v in zip(node.keys, node.values):
                if isinstance(k, ast.Constant) and k.value == "console_scripts":
                    out = {}
                    for elt in v.elts:
                        name, target = (s.strip() for s in elt.value.split("=", 1))
                        out[name] = target
                    return out
    return {}


ALL_SCRIPTS = [(pkg, exe, target) for pkg in PACKAGES for exe, target in declared_console_scripts(pkg).items()]


def test_design_packages_and_executables_are_declared():
    assert {"lauv_msgs_py", "lauv_dynamics", "lauv_observer", "lauv_control", "lauv_bringup"} <= set(PACKAGES)
    assert {exe: pkg for pkg, exe, _ in ALL_SCRIPTS} == EXPECTED


@pytest.mark.parametrize("pkg", PACKAGES)
def test_package_xml_format3(pkg):
    root = ET.parse(SRC / pkg / "package.xml").getroot()
    assert root.tag == "package" and root.get("format") == "3"
    assert root.findtext("name") == pkg
    assert root.findtext("export/build_type") == "ament_python"
    deps = {e.text for e in root.findall("exec_depend")}
    assert "rclpy" in deps
    for tag in ("version", "description", "maintainer", "license"):
        assert (root.findtext(tag) or "").strip(), tag
    assert root.findtext("version") == importlib.metadata.version(pkg)   # installed = source


@pytest.mark.parametrize("pkg", PACKAGES)
def test_resource_marker_and_installed_share(pkg):
    assert (SRC / pkg / "resource" / pkg).is_file()
    assert (PREFIX / "share" / "ament_index" / "resource_index" / "packages" / pkg).is_file()
    assert (PREFIX / "share" / pkg / "package.xml").is_file()
    assert (SRC / pkg / pkg / "__init__.py").is_file() and (SRC / pkg / pkg / "core" / "__init__.py").is_file()


@pytest.mark.parametrize("pkg", PACKAGES)
def test_setup_cfg_puts_scripts_in_lib_pkg(pkg):
    cfg = configparser.ConfigParser()
    assert cfg.read(SRC / pkg / "setup.cfg")
    assert cfg.get("develop", "script_dir") == f"$base/lib/{pkg}"
    assert cfg.get("install", "install_scripts") == f"$base/lib/{pkg}"


@pytest.mark.parametrize("pkg", PACKAGES)
def test_installed_entry_points_match_setup_py(pkg):
    eps = importlib.metadata.distribution(pkg).entry_points
    installed = {ep.name: ep.value for ep in eps if ep.group == "console_scripts"}
    assert installed == declared_console_scripts(pkg)


@pytest.mark.parametrize("pkg, exe, target", ALL_SCRIPTS, ids=[e for _, e, _ in ALL_SCRIPTS])
def test_console_script_and_lib_launcher(pkg, exe, target):
    script = PREFIX / "bin" / exe
    assert script.is_file() and os.access(script, os.X_OK), script
    launcher = PREFIX / "lib" / pkg / exe                      # where `ros2 run` looks
    assert launcher.is_file() and os.access(launcher, os.X_OK), launcher
    src_launcher = SRC / pkg / "launchers" / exe
    assert src_launcher.is_file() and os.access(src_launcher, os.X_OK), src_launcher
    text = launcher.read_text()
    assert text.startswith("#!") and exe in text
    assert subprocess.run(["sh", "-n", str(launcher)]).returncode == 0      # syntax only, not run


@pytest.mark.parametrize("pkg, exe, target", ALL_SCRIPTS, ids=[e for _, e, _ in ALL_SCRIPTS])
def test_entry_point_resolves_to_main(pkg, exe, target):
    module, func = target.split(":")
    assert module.startswith(pkg + "."), target
    mod = importlib.import_module(module)
    assert callable(getattr(mod, func, None)), target


def _load(path: Path):
    with open(path) as f:
        return yaml.safe_load(f)


@pytest.mark.parametrize("node", NODES)
def test_node_config_yaml_shape(node):
    path = CONFIG / f"{node}.yaml"
    assert path.is_file(), f"missing config/{node}.yaml"
    data = _load(path)
    assert isinstance(data, dict) and list(data) == [node], f"{path.name}: top level must be only '{node}'"
    assert isinstance(data[node], dict) and list(data[node]) == ["ros__parameters"]
    params = data[node]["ros__parameters"]
    assert isinstance(params, dict), f"{path.name}: ros__parameters must be a mapping (of overrides; may be empty)"
    assert (PREFIX / "share" / "lauv_bringup" / "config" / f"{node}.yaml").is_file()   # shipped


def test_no_stray_yaml_in_config_root():
    """config/ root: node files and the vehicle file lauv.yaml only (scenarios live in scenarios/)."""
    for path in sorted(CONFIG.glob("*.yaml")):
        if path.name == "lauv.yaml":
            assert isinstance(_load(path), dict)
            continue
        assert path.stem in NODES, f"config/{path.name} is not a node's parameter file"
        data = _load(path)
        assert list(data) == [path.stem] and "ros__parameters" in data[path.stem]
