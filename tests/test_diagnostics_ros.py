"""ros: a node's /diagnostics (lauv_speed_controller, in process, lockstep on simulated time
driven by this test): the expected status name, hardware_id and keys, OK at the expected rate,
WARN in the period of an injected bad setpoint, OK again after it."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import wait_until

pytestmark = pytest.mark.ros

NS = "/lauv"


def test_speed_controller_status_ok_then_warn_after_bad_setpoint(rclpy_context):
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock
    from nav_msgs.msg import Odometry
    from std_msgs.msg import Float64

    from lauv_control.nodes.speed import SpeedNode
    from lauv_msgs_py import converters as conv
    from lauv_msgs_py import diagnostics
    from lauv_msgs_py.core import diagnostics as D
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.qos import CLOCK_QOS, SETPOINT_QOS, STREAM_QOS, qos_profile

    node = SpeedNode(context=rclpy_context, namespace=NS, parameter_overrides=[
        Parameter("use_sim_time", value=True), Parameter("lockstep", value=True)])
    test = rclpy.create_node("diag_test", namespace=NS, context=rclpy_context)
    ex = SingleThreadedExecutor(context=rclpy_context)
    ex.add_node(node)
    ex.add_node(test)
    got: list = []
    try:
        test.create_subscription(DiagnosticArray, D.TOPIC, lambda m: got.extend(diagnostics.from_message(m)),
                                 qos_profile(topics.QOS_DIAGNOSTICS))
        clock = test.create_publisher(Clock, topics.CLOCK, CLOCK_QOS)
        nav = test.create_publisher(Odometry, topics.NAV_ODOMETRY, STREAM_QOS)
        sp = test.create_publisher(Float64, topics.SETPOINT_SPEED, SETPOINT_QOS)

        def spin():
            ex.spin_once(timeout_sec=0.01)

        assert wait_until(lambda: nav.get_subscription_count() > 0 and sp.get_subscription_count() > 0
                          and node.diagnostics.pub.get_subscription_count() > 0, 20.0, spin)
        eta, nu = np.zeros(6), np.array([1.0, 0, 0, 0, 0, 0])

        def period(k: int) -> None:
            """Clock t_k, then nav k; returns once the node has answered it."""
            ns = k * 20_000_000
            clock.publish(Clock(clock=conv.ns_to_stamp(ns)))
            assert wait_until(lambda: node.get_clock().now().nanoseconds == ns, 10.0, spin)
            n = node.n_commands
            nav.publish(conv.odometry_cdr_from_eta_nu(eta, nu, conv.ns_to_stamp(ns)))
            assert wait_until(lambda: node.n_commands == n + 1, 10.0, spin)

        for k in range(1, 176):            # to 3.5 s: statuses at 1, 2, 3 s
            period(k)
        sp.publish(Float64(data=-1.0))     # below 0 m/s: rejected, counted
        assert wait_until(lambda: node.rejections.total(topics.SETPOINT_SPEED) == 1, 10.0, spin)
        for k in range(176, 276):          # to 5.5 s: statuses at 4, 5 s
            period(k)
        assert wait_until(lambda: len(got) >= 5, 10.0, spin)
    finally:
        ex.shutdown()
        test.destroy_node()
        node.destroy_node()

    assert [s.name for s in got[:5]] == ["lauv_speed_controller: control"] * 5
    assert all(s.hardware_id == "lauv" for s in got)
    second = dict(got[1].values)
    assert float(second["actuators/propeller rate (Hz)"]) == pytest.approx(50.0, rel=0.05)
    assert second["actuators/propeller expected (Hz)"] == "50"
    assert second["commands at the limit (fraction)"] == "0" and second["longest run at the limit (s)"] == "0"
    assert second["stale events (neutral)"] == "0" and second["rejected (all)"] == "0"
    assert [s.level for s in got[:5]] == [D.OK, D.OK, D.OK, D.WARN, D.OK], [s.message for s in got[:5]]
    warn = got[3]
    assert "1 new rejected setpoint/speed" in warn.message and warn.message.startswith("WARN")
    assert any(k.startswith("rejected setpoint/speed: ") and v == "1" for k, v in warn.values)
