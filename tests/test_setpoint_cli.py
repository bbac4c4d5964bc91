"""`lauv setpoint AXIS VALUE`: degrees at the edge, SI on the wire, setpoint QoS, bad input exit 2."""
from __future__ import annotations

import math
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import wait_until

LAUV = str(Path(sys.executable).parent / "lauv")


@pytest.mark.unit
def test_values_are_converted_to_si():
    from lauv_bringup.setpoint import setpoint_value

    assert setpoint_value("heading", 90.0) == pytest.approx(math.pi / 2)
    assert setpoint_value("heading", -200.0) == pytest.approx(math.radians(-200.0))  # wrapped by the controller
    assert setpoint_value("pitch", 1.0, radians=True) == 1.0
    assert setpoint_value("depth", 5.0) == 5.0
    assert setpoint_value("speed", 1.2) == 1.2
    for axis, value in (("depth", -1.0), ("speed", -0.5), ("heading", math.nan), ("depth", math.inf)):
        with pytest.raises(ValueError, match=axis):
            setpoint_value(axis, value)


@pytest.mark.unit
def test_bad_input_is_one_line_and_exit_2():
    for args in (["depth", "-3"], ["roll", "1"], ["heading", "north"]):
        p = subprocess.run([LAUV, "setpoint", *args, "--wait", "0", "--hold", "0"],
                           capture_output=True, text=True, timeout=60)
        assert p.returncode == 2, (args, p.stderr)
        assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr


@pytest.mark.ros
def test_heading_setpoint_reaches_a_late_subscriber(rclpy_context, ros_env):
    """Published in degrees from another process; received in rad, transient-local."""
    import rclpy
    from std_msgs.msg import Float64

    from lauv_msgs_py.qos import SETPOINT_QOS

    p = subprocess.Popen([LAUV, "setpoint", "heading", "90", "--wait", "0", "--hold", "20"],
                         env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(0.5)  # the publisher is up before the subscriber exists (late joiner)
        node = rclpy.create_node("listener", namespace="/lauv", context=rclpy_context)
        got = []
        node.create_subscription(Float64, "setpoint/heading", lambda m: got.append(m.data), SETPOINT_QOS)
        from rclpy.executors import SingleThreadedExecutor

        ex = SingleThreadedExecutor(context=rclpy_context)
        ex.add_node(node)
        assert wait_until(lambda: bool(got), timeout=15.0, spin=lambda: ex.spin_once(timeout_sec=0.05))
        assert got[0] == pytest.approx(math.pi / 2, abs=1e-12)
        node.destroy_node()
    finally:
        p.terminate()
        p.wait(timeout=10)
