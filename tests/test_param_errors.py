"""Bad start input of every node: one line and exit 2 for a params file that is missing or not
YAML and for a vehicle file that is not YAML; an unknown (misspelled) parameter is a warning
naming the closest declared name, an error (exit 2) in strict mode."""
from __future__ import annotations

import pytest

from conftest import wait_until
from lauv_msgs_py.core import paramkeys

NODES = ["lauv_heading_controller", "lauv_pitch_controller", "lauv_speed_controller", "lauv_observer",
         "lauv_simulator", "lauv_sensors", "lauv_recorder"]


def _lines(text: str) -> list[str]:
    return [ln for ln in text.splitlines() if ln.strip()]


@pytest.mark.unit
def test_closest_names_and_strict_switch():
    known = ["control_rate_hz", "smc.lam", "smc.lam_i", "law"]
    assert paramkeys.unknown_keys(["contrl_rate_hz", "smc.lamda", "law", "bogus_gain_xyz",
                                   "qos_overrides./x.publisher.depth", "strict_parameters"], known) == [
        ("bogus_gain_xyz", None), ("contrl_rate_hz", "control_rate_hz"), ("smc.lamda", "smc.lam")]
    assert paramkeys.describe("contrl_rate_hz", "control_rate_hz") == \
        "unknown parameter 'contrl_rate_hz' (did you mean 'control_rate_hz'?)"
    assert paramkeys.strict({"LAUV_STRICT_PARAMETERS": "1"}) and not paramkeys.strict({})
    assert not paramkeys.strict({"LAUV_STRICT_PARAMETERS": "1"}, override=False)
    assert paramkeys.strict({}, override=True) and paramkeys.strict({}, override="true")


@pytest.mark.ros
@pytest.mark.faults
@pytest.mark.parametrize("exe", NODES)
def test_params_file_not_yaml_or_missing_one_line_exit_2(processes, tmp_path, exe):
    bad = tmp_path / "bad.yaml"
    bad.write_text("a: [1, 2\n  b: {{\n")
    for i, path in enumerate((bad, tmp_path / "missing.yaml")):
        p = processes.start(exe, "--ros-args", "--params-file", str(path))
        assert p.wait(30) == 2
        lines = _lines(processes.log(i))
        assert len(lines) == 1 and "params file" in lines[0] and str(path) in lines[0], lines


@pytest.mark.ros
@pytest.mark.faults
@pytest.mark.parametrize("exe", ["lauv_simulator", "lauv_observer", "lauv_heading_controller"])
def test_vehicle_file_not_yaml_one_line_exit_2(processes, tmp_path, exe):
    bad = tmp_path / "vehicle.yaml"
    bad.write_text("vehicle: [1,\n")
    p = processes.start(exe, "--ros-args", "-p", f"vehicle_file:={bad}")
    assert p.wait(30) == 2
    lines = _lines(processes.log(0))
    assert len(lines) == 1 and "vehicle_file" in lines[0] and "not YAML" in lines[0], lines


@pytest.mark.ros
@pytest.mark.faults
def test_misspelled_keys_warn_with_the_closest_name(processes, tmp_path):
    pfile = tmp_path / "typo.yaml"
    pfile.write_text("lauv_heading_controller:\n  ros__parameters:\n    contrl_rate_hz: 20.0\n"
                     "    smc.lamda: 1.0\n")
    p = processes.start("lauv_heading_controller", "--ros-args", "--params-file", str(pfile),
                        "-p", "bogus_gain:=1.0")
    want = ["unknown parameter 'contrl_rate_hz' (did you mean 'control_rate_hz'?)",
            "unknown parameter 'smc.lamda' (did you mean 'smc.lam'?)",
            "unknown parameter 'bogus_gain'"]
    assert wait_until(lambda: all(w in processes.log(0) for w in want), 30.0), processes.log(0)
    assert p.poll() is None                     # a warning: the node keeps running


@pytest.mark.ros
@pytest.mark.faults
@pytest.mark.parametrize("exe,how,key,near", [
    ("lauv_heading_controller", "env", "contrl_rate_hz", "control_rate_hz"),
    ("lauv_simulator", "param", "contrl_rate_hz", "control_rate_hz"),
    ("lauv_observer", "env", "nav_mod", "nav_mode")])
def test_strict_mode_makes_an_unknown_key_exit_2(processes, exe, how, key, near):
    args = ["--ros-args", "-p", f"{key}:=gps"]
    if how == "env":
        processes.env["LAUV_STRICT_PARAMETERS"] = "1"
    else:
        args += ["-p", "strict_parameters:=true"]
    p = processes.start(exe, *args)
    assert p.wait(30) == 2
    lines = [ln for ln in _lines(processes.log(0)) if "[INFO]" not in ln]
    assert len(lines) == 1 and f"'{key}'" in lines[0] and f"'{near}'" in lines[0], lines
