"""log_time in simulated time: every message is logged at the /clock value that had ARRIVED
before it (the lockstep pattern clock k -> commands k -> clock k+1 gives commands k at t_k,
whatever order the executor processes them in), so the report's control-period jitter of a
lockstep run is 0."""
from __future__ import annotations

import signal
import time

import numpy as np
import pytest

from lauv_bag_testutil import recorded, topic_publishers, wait_matched, warm_up

pytestmark = pytest.mark.ros


def test_sim_time_log_times_follow_clock_arrival(rclpy_context, processes, tmp_path):
    from rclpy.node import Node
    from rosgraph_msgs.msg import Clock
    from std_msgs.msg import Float64

    from lauv_msgs_py.bag import BagReader
    from lauv_msgs_py.core import topics as T
    from lauv_msgs_py.qos import qos_profile

    table = [row for row in T.TOPIC_TABLE if row[0] in (T.CLOCK, T.ACTUATOR_RUDDER, T.ACTUATOR_ELEVATOR)]
    out = tmp_path / "sim.mcap"
    rec = processes.start("lauv_recorder", "--ros-args", "-r", "__ns:=/lauv", "-p", f"output:={out}",
                          "-p", "use_sim_time:=true")
    node = Node("sim_publisher", namespace="/lauv", context=rclpy_context)
    pubs = topic_publishers(node, table, qos_profile)
    assert wait_matched(pubs)
    warm_up(pubs, out, np.random.default_rng(1))
    clock_pub = pubs[T.CLOCK][0]
    n = 400
    t0 = 100 * 10**9
    for k in range(n):
        t_k = t0 + k * 20_000_000
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(t_k, 10**9)
        clock_pub.publish(msg)
        time.sleep(0.001)    # clock k is on the wire before the commands k (lockstep order)
        for topic in (T.ACTUATOR_RUDDER, T.ACTUATOR_ELEVATOR):
            pubs[topic][0].publish(Float64(data=float(k)))
        time.sleep(0.004)    # ... and the commands k before clock k+1; 200 Hz, so a lagging
                             # recorder processes several periods in one batch
    rec.send_signal(signal.SIGINT)
    assert rec.wait(20) == 0
    node.destroy_node()
    r = BagReader(out)
    from lauv_msgs_py.bag import deserialize

    for topic in (T.ACTUATOR_RUDDER, T.ACTUATOR_ELEVATOR):
        recs = recorded(r, topic)
        assert len(recs) == n
        ks = [int(deserialize(m.data, Float64).data) for m in recs]
        assert ks == list(range(n))
        logs = np.array([m.log_time_ns for m in recs])
        want = t0 + np.arange(n) * 20_000_000
        wrong = int(np.count_nonzero(logs != want))
        print(f"sim time: {topic}: {wrong} of {n} log times differ from their clock tick")
        # on an oversubscribed machine a reception thread can be late by more than the 4 ms
        # between a command and the next tick; allow that for 1 % of the periods
        assert wrong <= n // 100
