"""Loss is never silent: a recorder frozen (SIGSTOP) while a depth-10 reliable publisher keeps
going loses messages in the writer's history; the recorder counts exactly those from the
publication sequence gaps and reports them as messages_dropped."""
from __future__ import annotations

import signal
import time

import numpy as np
import pytest

from lauv_bag_testutil import fill_random, recorded, topic_publishers, wait_matched, warm_up

pytestmark = pytest.mark.ros


def test_frozen_recorder_loss_is_counted(rclpy_context, processes, tmp_path):
    from rclpy.node import Node

    from lauv_msgs_py.bag import BagReader
    from lauv_msgs_py.core import topics as T
    from lauv_msgs_py.qos import qos_profile

    table = [row for row in T.TOPIC_TABLE if row[0] == T.ACTUATOR_RUDDER]   # reliable, depth 10
    out = tmp_path / "loss.mcap"
    rec = processes.start("lauv_recorder", "--ros-args", "-r", "__ns:=/lauv", "-p", f"output:={out}")
    node = Node("loss_publisher", namespace="/lauv", context=rclpy_context)
    pubs = topic_publishers(node, table, qos_profile)
    assert wait_matched(pubs)
    rng = np.random.default_rng(3)
    warm_up(pubs, out, rng)
    pub, cls = pubs[T.ACTUATOR_RUDDER]
    sent = 0

    def burst(n, period):
        nonlocal sent
        for _ in range(n):
            pub.publish(fill_random(cls(), rng))
            sent += 1
            time.sleep(period)

    burst(100, 0.004)
    rec.send_signal(signal.SIGSTOP)     # frozen: no ACKs; 3000 messages overflow the transport
    burst(3000, 0.0)                    # queues and the depth-10 writer history overwrites
    rec.send_signal(signal.SIGCONT)
    burst(200, 0.004)                   # later messages reveal the gap
    rec.send_signal(signal.SIGINT)
    assert rec.wait(20) == 0
    node.destroy_node()
    r = BagReader(out)
    got = len(recorded(r, T.ACTUATOR_RUDDER))
    stats = r.recorder_info()
    print(f"loss test: published {sent}, recorded {got}, recorder reports {stats['messages_dropped']} dropped")
    assert got < sent                                   # the freeze really lost messages
    assert stats["messages_dropped"] == sent - got      # ... and every one of them is counted
    assert stats["gaps"] == {"/lauv/actuators/rudder": sent - got}
    assert "messages missing before sequence" in processes.log(0)
