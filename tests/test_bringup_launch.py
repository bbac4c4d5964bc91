"""The one node-list function (``lauv_bringup.core.bringup.graph_nodes``) and the launch file that
uses it, tested without the ``launch`` package (it is not on PyPI): the launch file is executed
against small stand-ins of ``launch`` / ``launch_ros`` that record what it builds."""
from __future__ import annotations

import subprocess
import sys
import types
from pathlib import Path

import pytest
import yaml

from lauv_bringup.core import bringup

pytestmark = pytest.mark.unit

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config"
LAUNCH_FILE = REPO / "src" / "lauv_bringup" / "launch" / "lauv.launch.py"


def _config(node: str) -> dict:
    """Every parameter of ``node``: its defaults + config/<node>.yaml overrides."""
    return bringup.node_config(CONFIG, node)


def test_default_graph_is_six_nodes_on_sim_time_with_the_config_values():
    specs = bringup.graph_nodes(bringup.GraphOptions(), CONFIG)
    assert [s.name for s in specs] == [n for n in bringup.NODES if n != "lauv_recorder"]
    for s in specs:
        assert s.executable == s.name and s.package == bringup.NODE_PACKAGES[s.name]
        assert s.parameters["use_sim_time"] is True
        assert s.parameters["lockstep"] is False
        assert set(_config(s.name)) <= set(s.parameters)
        for key, value in _config(s.name).items():
            if key not in ("lockstep", "law", "nav_mode", "speed_factor", "use_sim_time"):
                assert s.parameters[key] == value, (s.name, key)
    by = {s.name: s.parameters for s in specs}
    assert by["lauv_heading_controller"]["law"] == "smc" and by["lauv_pitch_controller"]["law"] == "smc"
    assert by["lauv_observer"]["nav_mode"] == "gps" and by["lauv_sensors"]["nav_mode"] == "gps"
    assert by["lauv_simulator"]["speed_factor"] == 1.0


def test_options_from_launch_text():
    o = bringup.options_from_strings({"law": "dsc", "nav_mode": "dead_reckoning", "record": "true",
                                      "output": "/tmp/x.mcap", "speed_factor": "2", "namespace": "/auv1/"})
    specs = {s.name: s.parameters for s in bringup.graph_nodes(o, CONFIG)}
    assert o.namespace == "auv1"
    assert specs["lauv_recorder"]["output"] == "/tmp/x.mcap" and specs["lauv_recorder"]["use_sim_time"] is True
    assert specs["lauv_pitch_controller"]["law"] == "dsc"
    assert specs["lauv_observer"]["nav_mode"] == "dead_reckoning"
    assert specs["lauv_simulator"]["speed_factor"] == 2.0


def test_without_simulator_the_nodes_use_the_wall_clock():
    o = bringup.options_from_strings({"simulator": "false"})
    names = [s.name for s in bringup.graph_nodes(o, CONFIG)]
    assert "lauv_simulator" not in names and "lauv_sensors" not in names
    assert names == ["lauv_observer", "lauv_heading_controller", "lauv_pitch_controller", "lauv_speed_controller"]
    assert all(s.parameters["use_sim_time"] is False for s in bringup.graph_nodes(o, CONFIG))
    o2 = bringup.options_from_strings({"simulator": "false", "use_sim_time": "true"})
    assert all(s.parameters["use_sim_time"] is True for s in bringup.graph_nodes(o2, CONFIG))


@pytest.mark.parametrize("key", ["lauv_observer", "/lauv/lauv_observer", "/**/lauv_observer", "/**"])
def test_overrides_file_applies_under_the_namespace(tmp_path, key):
    f = tmp_path / "over.yaml"
    f.write_text(yaml.safe_dump({key: {"ros__parameters": {"use_gyro": True}}}))
    o = bringup.options_from_strings({"params_file": str(f)})
    specs = {s.name: s.parameters for s in bringup.graph_nodes(o, CONFIG)}
    assert specs["lauv_observer"]["use_gyro"] is True
    others = [n for n, p in specs.items() if p.get("use_gyro") is True and n != "lauv_observer"]
    assert others == ([n for n in specs if n != "lauv_observer"] if key == "/**" else [])


def test_overrides_for_another_namespace_do_not_apply(tmp_path):
    f = tmp_path / "over.yaml"
    f.write_text(yaml.safe_dump({"/other/lauv_observer": {"ros__parameters": {"use_gyro": True}}}))
    o = bringup.options_from_strings({"params_file": str(f)})
    specs = {s.name: s.parameters for s in bringup.graph_nodes(o, CONFIG)}
    assert specs["lauv_observer"]["use_gyro"] is False


@pytest.mark.parametrize("values, key", [
    ({"law": "lqr"}, "law"), ({"nav_mode": "usbl"}, "nav_mode"), ({"speed_factor": "fast"}, "speed_factor"),
    ({"speed_factor": "-1"}, "speed_factor"), ({"record": "maybe"}, "record"), ({"namespace": "9x"}, "namespace"),
    ({"use_sim_time": "sometimes"}, "use_sim_time"), ({"params_file": "/nonexistent.yaml"}, "params_file"),
    ({"bogus": "1"}, "bogus")])
def test_bad_launch_arguments_name_the_argument(values, key):
    with pytest.raises(bringup.BringupError, match=f"parameter '{key}'"):
        bringup.options_from_strings(values)


def test_malformed_overrides_file_is_one_line(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("lauv_observer: [\n")
    with pytest.raises(bringup.BringupError, match="malformed YAML") as e:
        bringup.options_from_strings({"params_file": str(f)})
    assert "\n" not in str(e.value)


def test_params_file_text_is_keyed_by_the_fully_qualified_name():
    spec = bringup.graph_nodes(bringup.GraphOptions(namespace="auv1"), CONFIG)[0]
    data = yaml.safe_load(bringup.params_file_text(spec, "auv1"))
    assert list(data) == ["/auv1/lauv_simulator"]
    assert data["/auv1/lauv_simulator"]["ros__parameters"] == spec.parameters
    assert bringup.ros_args(spec, "auv1", "/p.yaml") == [
        "--ros-args", "-r", "__ns:=/auv1", "-r", "__node:=lauv_simulator", "--params-file", "/p.yaml"]


def test_lauv_run_and_lauv_up_build_their_nodes_with_graph_nodes(monkeypatch, tmp_path):
    """``lauv run`` (run.node_specs) and ``lauv up`` take the node list from the one function."""
    from lauv_bringup import run, up
    from lauv_bringup.core.scenario import load_scenario

    calls = []
    real = bringup.graph_nodes

    def spy(opts, config, layers=None):
        calls.append(opts)
        return real(opts, config, layers)

    monkeypatch.setattr(bringup, "graph_nodes", spy)
    opts = run.RunOptions(scenario=load_scenario("default"), out_dir=tmp_path)
    params = run.node_parameters(opts, CONFIG)
    assert calls and calls[-1].lockstep is True and calls[-1].record is True
    assert list(params) == list(bringup.NODES)
    assert params["lauv_simulator"]["lockstep_gate"] is True
    assert params["lauv_recorder"]["output"] == str((tmp_path / "run.mcap").resolve())
    import argparse

    p = argparse.ArgumentParser()
    up.add_arguments(p)
    gopts = up.options(p.parse_args(["--law", "pid", "--record", str(tmp_path / "r.mcap")]))
    assert gopts.law == "pid" and gopts.record and gopts.use_sim_time


# ----------------------------------------------------------------------------- the launch file


class _Recorder:
    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


def _fake_launch_modules(values: dict) -> dict:
    """Stand-ins of the launch API the file uses; LaunchConfiguration(name).perform(context)
    returns ``values`` or the declared default."""
    declared: dict = {}

    class DeclareLaunchArgument(_Recorder):
        def __init__(self, name, default_value=None, description=None):
            super().__init__(name, default_value=default_value, description=description)
            declared[name] = default_value

    class LaunchConfiguration:
        def __init__(self, name):
            self.name = name

        def perform(self, context):
            return values.get(self.name, declared[self.name])

    class OpaqueFunction(_Recorder):
        def __init__(self, function):
            super().__init__(function=function)
            self.function = function

    class LaunchDescription(_Recorder):
        def __init__(self, entities):
            super().__init__(entities)
            self.entities = entities

    class Node(_Recorder):
        pass

    mods = {"launch": types.ModuleType("launch"), "launch.actions": types.ModuleType("launch.actions"),
            "launch.substitutions": types.ModuleType("launch.substitutions"),
            "launch_ros": types.ModuleType("launch_ros"), "launch_ros.actions": types.ModuleType("launch_ros.actions")}
    mods["launch"].LaunchDescription = LaunchDescription
    mods["launch.actions"].DeclareLaunchArgument = DeclareLaunchArgument
    mods["launch.actions"].OpaqueFunction = OpaqueFunction
    mods["launch.substitutions"].LaunchConfiguration = LaunchConfiguration
    mods["launch_ros.actions"].Node = Node
    return mods


def _launch(monkeypatch, values: dict):
    for name, mod in _fake_launch_modules(values).items():
        monkeypatch.setitem(sys.modules, name, mod)
    ns: dict = {"__file__": str(LAUNCH_FILE), "__name__": "lauv_launch"}
    exec(compile(LAUNCH_FILE.read_text(), str(LAUNCH_FILE), "exec"), ns)
    desc = ns["generate_launch_description"]()
    args = [e for e in desc.entities if type(e).__name__ == "DeclareLaunchArgument"]
    funcs = [e for e in desc.entities if type(e).__name__ == "OpaqueFunction"]
    assert len(funcs) == 1
    return args, funcs[0].function(context=object())


def test_launch_file_declares_every_argument_with_its_default(monkeypatch):
    args, _ = _launch(monkeypatch, {})
    assert {a.args[0]: a.kwargs["default_value"] for a in args} == \
        {k: d for k, (d, _) in bringup.LAUNCH_ARGUMENTS.items()}
    assert all(a.kwargs["description"] for a in args)


@pytest.mark.parametrize("values", [{}, {"law": "mss", "record": "true", "output": "/tmp/o.mcap",
                                         "namespace": "auv2", "speed_factor": "0.5"},
                                    {"simulator": "false"}, {"rt_priority": "20", "record": "true"},
                                    {"foxglove": "true", "foxglove_port": "9100"}])
def test_launch_file_starts_exactly_the_graph_nodes(monkeypatch, values):
    _, nodes = _launch(monkeypatch, values)
    opts = bringup.options_from_strings(values)
    specs = bringup.graph_nodes(opts, CONFIG)
    got = [(n.kwargs["package"], n.kwargs["executable"], n.kwargs["name"], n.kwargs["namespace"],
            n.kwargs["parameters"], n.kwargs.get("prefix")) for n in nodes]
    assert got == [(s.package, s.executable, s.name, opts.namespace, [s.parameters],
                    " ".join(s.prefix) if s.prefix else None) for s in specs]


def test_rt_priority_prefixes_the_chain_not_the_recorder():
    opts = bringup.options_from_strings({"rt_priority": "20", "record": "true"})
    pre = {s.name: s.prefix for s in bringup.graph_nodes(opts, CONFIG)}
    assert pre.pop("lauv_recorder") == ()
    assert set(pre) == set(bringup.RT_NODES) and all(p == ("chrt", "-f", "20") for p in pre.values())
    assert all(s.prefix == () for s in bringup.graph_nodes(bringup.options_from_strings({}), CONFIG))
    for bad in ("100", "-1", "x"):
        with pytest.raises(bringup.BringupError, match="rt_priority"):
            bringup.options_from_strings({"rt_priority": bad})


def test_launch_file_is_installed_where_ros2_launch_looks():
    """setup.py ships it as share/lauv_bringup/launch/lauv.launch.py; package.xml names launch_ros."""
    setup = (REPO / "src" / "lauv_bringup" / "setup.py").read_text()
    assert "('share/' + PACKAGE + '/launch', ['launch/lauv.launch.py'])" in setup
    xml = (REPO / "src" / "lauv_bringup" / "package.xml").read_text()
    assert "<exec_depend>launch_ros</exec_depend>" in xml


def test_lauv_up_bad_argument_is_one_line_exit_2():
    r = subprocess.run([sys.executable, "-m", "lauv_bringup.cli", "up", "--speed-factor", "-3",
                        "--out", "/tmp/lauv-up-bad"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and "speed_factor" in lines[0], r.stderr
