"""faults: the controller start attacks (wrong type, not a number, a law given as a
number, out of range, a gain that is not a number): each one line naming the key, exit 2, no
traceback (they were a 25-line rclpy traceback and exit 1)."""
from __future__ import annotations

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.faults]


@pytest.mark.parametrize("exe,arg,key", [
    ("lauv_heading_controller", "control_rate_hz:=50", "control_rate_hz"),     # int for a double
    ("lauv_heading_controller", "control_rate_hz:=fast", "control_rate_hz"),
    ("lauv_pitch_controller", "law:=3", "law"),
    ("lauv_speed_controller", "max_speed_mps:=-2.0", "max_speed_mps"),
    ("lauv_pitch_controller", "depth.kd:=abc", "depth.kd"),
])
def test_bad_controller_parameter_one_line_exit_2(processes, exe, arg, key):
    p = processes.start(exe, "--ros-args", "-r", "__ns:=/lauv", "-p", arg)
    assert p.wait(30) == 2
    lines = [ln for ln in processes.log(0).splitlines() if ln.strip()]
    assert len(lines) == 1 and f"'{key}'" in lines[0] and "bad parameter" in lines[0], lines
    assert "Traceback" not in processes.log(0)
