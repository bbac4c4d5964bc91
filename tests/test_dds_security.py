"""What DDS does not protect (docs/security.md): any participant on the domain can command the
vehicle. A rogue node, with no credentials and no relation to the graph, publishes a fake
estimate and a heading setpoint; the heading controller (started as in a deployment) steers
the rudder to it. Validation limits what a command may be, never who sends it."""
from __future__ import annotations

import time

import numpy as np
import pytest

from conftest import wait_until

pytestmark = [pytest.mark.ros, pytest.mark.faults]


def test_rogue_setpoint_publisher_steers_the_heading_controller(processes, rclpy_context):
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from std_msgs.msg import Float64

    from lauv_msgs_py import converters as conv
    from lauv_msgs_py.core import topics
    from lauv_msgs_py.qos import qos_profile

    p = processes.start("lauv_heading_controller", "--ros-args", "-r", "__ns:=/lauv")
    rogue = Node("rogue", namespace="/lauv", context=rclpy_context)
    ex = SingleThreadedExecutor(context=rclpy_context)
    ex.add_node(rogue)
    rudder = []
    try:
        rogue.create_subscription(Float64, topics.ACTUATOR_RUDDER, lambda m: rudder.append(m.data),
                                  qos_profile(topics.QOS_ACTUATOR))
        odom = rogue.create_publisher(Odometry, topics.NAV_ODOMETRY, qos_profile(topics.QOS_STREAM))
        sp = rogue.create_publisher(Float64, topics.SETPOINT_HEADING, qos_profile(topics.QOS_SETPOINT))
        assert wait_until(lambda: odom.get_subscription_count() > 0 and sp.get_subscription_count() > 0
                          and rogue.count_publishers(topics.ACTUATOR_RUDDER) > 0,
                          30.0, lambda: ex.spin_once(timeout_sec=0.02)), processes.log(0)
        x = np.zeros(12)
        x[6] = 1.2                                   # a fake estimate: heading 0, 1.2 m/s surge
        sp.publish(Float64(data=1.5))                # turn to 1.5 rad (86 deg): a valid setpoint

        def steered() -> bool:
            odom.publish(conv.odometry_from_eta_nu(x[:6], x[6:], conv.ns_to_stamp(time.time_ns())))
            ex.spin_once(timeout_sec=0.02)
            return len(rudder) > 5 and abs(rudder[-1]) > 0.1
        assert wait_until(steered, 30.0, period=0.0), (rudder[-5:], processes.log(0))
        assert p.poll() is None and np.isfinite(rudder).all()
    finally:
        ex.shutdown()
        rogue.destroy_node()
