"""`lauv setpoint AXIS VALUE`: degrees at the edge, SI on the wire, setpoint QoS, bad input exit 2;
a value the consuming node would reject (lauv_control.core.setpoints with the node's limits from
config/ and --params-file) is one line, exit 2, and nothing is published."""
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
    assert setpoint_value("pitch", 0.2, radians=True) == 0.2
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


_CASES = [("heading", 1e300), ("heading", 721.0), ("heading", -719.0), ("heading", 90.0),
          ("pitch", 15.5), ("pitch", -15.0), ("depth", 10000.0), ("depth", 100.0), ("depth", 100.5),
          ("depth", -0.1), ("speed", 2.5), ("speed", 2.0), ("speed", -0.5)]


@pytest.mark.unit
@pytest.mark.parametrize("axis,value", _CASES)
def test_same_decision_as_the_node_rule(axis, value):
    """The CLI accepts exactly what lauv_control.core.setpoints.check accepts with the nodes'
    config limits (the one rule, not a copy)."""
    from lauv_bringup.core.scenario import setpoint_limits
    from lauv_bringup.setpoint import AXES, setpoint_value
    from lauv_control.core import setpoints as sp

    topic = AXES[axis]
    node, pname = sp.LIMITS[topic]
    si = math.radians(value) if axis in ("heading", "pitch") else value
    bad = sp.check(topic, si, setpoint_limits()[node])
    if bad is None:
        assert setpoint_value(axis, value) == pytest.approx(si, rel=1e-15)
    else:
        with pytest.raises(ValueError) as exc:
            setpoint_value(axis, value)
        assert pname in str(exc.value) and node in str(exc.value) and bad[0] in str(exc.value)


@pytest.mark.unit
def test_params_file_limits_are_used(tmp_path):
    from lauv_bringup.setpoint import node_limits, setpoint_value

    f = tmp_path / "over.yaml"
    f.write_text("lauv_pitch_controller:\n  ros__parameters: {max_depth_m: 300.0}\n"
                 "/lauv/lauv_speed_controller:\n  ros__parameters: {max_speed_mps: 1.0}\n")
    lim = node_limits(str(f))
    assert lim["lauv_pitch_controller"]["max_depth_m"] == 300.0
    assert lim["lauv_speed_controller"]["max_speed_mps"] == 1.0
    assert setpoint_value("depth", 250.0, limits=lim) == 250.0
    with pytest.raises(ValueError, match="max_speed_mps = 1"):
        setpoint_value("speed", 1.5, limits=lim)
    with pytest.raises(ValueError, match="does not exist"):
        node_limits(str(tmp_path / "missing.yaml"))


@pytest.mark.unit
@pytest.mark.faults
@pytest.mark.parametrize("args,limit", [
    (["depth", "10000"], "max_depth_m"), (["heading", "1e300"], "heading_max_abs_deg"),
    (["pitch", "0.3", "--rad"], "pitch_max_deg"), (["speed", "nan"], "finite"),
])
def test_out_of_limit_is_one_line_and_exit_2(args, limit):
    p = subprocess.run([LAUV, "setpoint", *args, "--wait", "0", "--hold", "0"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2, (args, p.stderr)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and limit in lines[0] and lines[0].startswith("lauv setpoint: error:"), p.stderr
    assert p.stdout == ""


@pytest.mark.ros
@pytest.mark.faults
def test_rejected_value_publishes_nothing(rclpy_context, ros_env):
    """depth 10000 m: exit 2 before any participant exists (no publisher ever matched, no
    message, the --wait of 20 s not waited); then depth 5 m from the same CLI arrives (the
    subscriber can see a publisher)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from std_msgs.msg import Float64

    from lauv_msgs_py.qos import SETPOINT_QOS

    node = rclpy.create_node("listener", namespace="/lauv", context=rclpy_context)
    got, seen_pub = [], []
    sub = node.create_subscription(Float64, "setpoint/depth", lambda m: got.append(m.data), SETPOINT_QOS)
    ex = SingleThreadedExecutor(context=rclpy_context)
    ex.add_node(node)
    try:
        t0 = time.monotonic()
        p = subprocess.Popen([LAUV, "setpoint", "depth", "10000", "--wait", "20", "--hold", "5"],
                             env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        while p.poll() is None and time.monotonic() - t0 < 60:
            ex.spin_once(timeout_sec=0.02)
            seen_pub.append(sub.get_publisher_count())
        out, err = p.communicate(timeout=10)
        wall = time.monotonic() - t0
        # a participant, had one been created, would have been discoverable until the exit: spin on
        end = time.monotonic() + 2.0
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.02)
            seen_pub.append(sub.get_publisher_count())
        assert p.returncode == 2 and "max_depth_m" in err and len(err.strip().splitlines()) == 1, err
        assert wall < 20.0                       # did not wait for a subscriber
        assert got == [] and max(seen_pub) == 0, (got, max(seen_pub))
        good = subprocess.Popen([LAUV, "setpoint", "depth", "5", "--wait", "20", "--hold", "20"],
                                env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            assert wait_until(lambda: bool(got), timeout=30.0, spin=lambda: ex.spin_once(timeout_sec=0.05))
            assert got == [5.0]
        finally:
            good.terminate()
            good.wait(timeout=10)
    finally:
        ex.shutdown()
        node.destroy_node()
