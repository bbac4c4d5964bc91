"""Warnings are never silent: rejected inputs counted per topic and per reason, a new reason
logged at once even inside another's throttle window (lauv_msgs_py.core.rejections); the
heading controller as a process logs two different bad setpoints sent within a second."""
from __future__ import annotations

import math

import pytest

from conftest import wait_until
from lauv_msgs_py.core.rejections import Rejections


class _Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


@pytest.mark.unit
def test_new_reason_logged_inside_the_window_repeats_throttled():
    clk = _Clock()
    r = Rejections(throttle_s=2.0, clock=clk)
    assert r.add("setpoint/depth", "not finite") == (1, True)
    clk.t = 0.1
    assert r.add("setpoint/depth", "out of range") == (1, True)      # new reason: at once
    assert r.add("setpoint/heading", "out of range") == (1, True)    # other topic: at once
    clk.t = 0.5
    assert r.add("setpoint/depth", "not finite") == (2, False)       # repeat within 2 s
    clk.t = 2.1
    assert r.add("setpoint/depth", "not finite") == (3, True)        # window passed
    assert r.by_topic() == {"setpoint/depth": {"not finite": 3, "out of range": 1},
                            "setpoint/heading": {"out of range": 1}}
    assert r.total() == 5 and r.total("setpoint/depth") == 4
    assert r.summary() == "setpoint/depth: 3 not finite, 1 out of range; setpoint/heading: 1 out of range"


@pytest.mark.unit
def test_free_text_reasons_cannot_flood():
    clk = _Clock()
    r = Rejections(throttle_s=2.0, clock=clk, max_reasons=3)
    logged = [r.add("imu", f"value {i}")[1] for i in range(10)]
    assert logged == [True, True, True] + [False] * 7 and r.total("imu") == 10


@pytest.mark.ros
@pytest.mark.faults
def test_heading_controller_logs_two_bad_setpoints_within_a_second(processes, rclpy_context):
    from rclpy.node import Node
    from std_msgs.msg import Float64
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.qos import qos_profile

    p = processes.start("lauv_heading_controller", "--ros-args", "-r", "__ns:=/lauv")
    node = Node("bad_setpoints", namespace="/lauv", context=rclpy_context)
    try:
        pub = node.create_publisher(Float64, topics.SETPOINT_HEADING, qos_profile(topics.QOS_SETPOINT))
        assert wait_until(lambda: pub.get_subscription_count() > 0, 30.0), processes.log(0)
        # setpoint QoS keeps one message: each is sent once the previous one was handled
        first = "rejected setpoint/heading = 1e+300: |heading| > heading_max_abs_deg = 720 deg"
        pub.publish(Float64(data=1e300))
        assert wait_until(lambda: first in processes.log(0), 15.0), processes.log(0)
        pub.publish(Float64(data=math.nan))
        second = "rejected setpoint/heading = nan: not finite"
        assert wait_until(lambda: second in processes.log(0), 15.0), processes.log(0)
        stamps = [float(ln.split("] [")[1].rstrip("]")) for ln in processes.log(0).splitlines()
                  if first in ln or second in ln]
        assert len(stamps) == 2 and stamps[1] - stamps[0] < 2.0   # the new reason inside 2 s
    finally:
        node.destroy_node()
    processes.stop_all()
    assert p.returncode == 0
    assert "rejected setpoints: setpoint/heading: 1 not finite, 1 out of range" in processes.log(0)
