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


def _two_publishers(rclpy_context, n_before: int):
    """Publishers A and B (two nodes) on actuators/rudder; A has published ``n_before``
    messages to nobody first, so the two sequence numberings are far apart."""
    from rclpy.node import Node

    from lauv_msgs_py.core import topics as T
    from lauv_msgs_py.qos import qos_profile

    table = [row for row in T.TOPIC_TABLE if row[0] == T.ACTUATOR_RUDDER]
    nodes = [Node(n, namespace="/lauv", context=rclpy_context) for n in ("pub_a", "pub_b")]
    pa = topic_publishers(nodes[0], table, qos_profile)
    pub_a, cls = pa[T.ACTUATOR_RUDDER]
    for _ in range(n_before):
        pub_a.publish(cls())
    pb = topic_publishers(nodes[1], table, qos_profile)
    return nodes, pa, pb, cls


def test_two_publishers_on_one_topic_no_false_loss(rclpy_context, processes, tmp_path):
    """Interleaved publishers whose sequence numbers are 5000 apart, then one of them leaving
    in the middle of the traffic: nothing was lost and nothing is counted as lost."""
    from lauv_msgs_py.bag import BagReader
    from lauv_msgs_py.core import topics as T

    nodes, pa, pb, cls = _two_publishers(rclpy_context, 5000)
    out = tmp_path / "two.mcap"
    rec = processes.start("lauv_recorder", "--ros-args", "-r", "__ns:=/lauv", "-p", f"output:={out}")
    assert wait_matched(pa) and wait_matched(pb)
    rng = np.random.default_rng(5)
    warm_up(pa, out, rng)
    warm_up(pb, out, rng)
    pub_a, pub_b = pa[T.ACTUATOR_RUDDER][0], pb[T.ACTUATOR_RUDDER][0]
    sent = 0
    for _ in range(300):
        for pub in (pub_a, pub_b):
            pub.publish(fill_random(cls(), rng))
            sent += 1
        time.sleep(0.002)
    for _ in range(100):                 # B's last burst, then B leaves while A goes on
        pub_b.publish(fill_random(cls(), rng))
        sent += 1
    from rclpy.duration import Duration

    assert pub_b.wait_for_all_acked(Duration(seconds=10))
    nodes[1].destroy_node()
    for _ in range(300):
        pub_a.publish(fill_random(cls(), rng))
        sent += 1
        time.sleep(0.002)
    assert pub_a.wait_for_all_acked(Duration(seconds=10))
    rec.send_signal(signal.SIGINT)
    assert rec.wait(20) == 0
    nodes[0].destroy_node()
    r = BagReader(out)
    stats = r.recorder_info()
    got = len(recorded(r, T.ACTUATOR_RUDDER))
    print(f"two publishers: published {sent}, recorded {got}, recorder reports "
          f"{stats['messages_dropped']} dropped")
    assert got == sent
    assert stats["messages_dropped"] == 0 and stats["gaps"] == {}
    assert "LOST" not in processes.log(0)
    # a channel for every subscribed topic, also those that never had a message
    every = {"/lauv/" + row[0] if not row[0].startswith("/") else row[0] for row in T.TOPIC_TABLE}
    assert every <= set(r.topics), every - set(r.topics)
    assert r.count("/lauv/nav/odometry") == 0 and r.topics["/lauv/nav/odometry"].type_name


def test_two_publishers_loss_counted_per_publisher(rclpy_context, processes, tmp_path):
    """Both publishers overflow their depth-10 histories while the recorder is frozen: the
    loss of each is counted, the total exactly."""
    from lauv_msgs_py.bag import BagReader
    from lauv_msgs_py.core import topics as T

    nodes, pa, pb, cls = _two_publishers(rclpy_context, 2000)
    out = tmp_path / "two_loss.mcap"
    rec = processes.start("lauv_recorder", "--ros-args", "-r", "__ns:=/lauv", "-p", f"output:={out}")
    assert wait_matched(pa) and wait_matched(pb)
    rng = np.random.default_rng(6)
    warm_up(pa, out, rng)
    warm_up(pb, out, rng)
    pubs = (pa[T.ACTUATOR_RUDDER][0], pb[T.ACTUATOR_RUDDER][0])
    sent = 0

    def burst(n, period):
        nonlocal sent
        for _ in range(n):
            for pub in pubs:
                pub.publish(fill_random(cls(), rng))
                sent += 1
            time.sleep(period)

    burst(100, 0.004)
    rec.send_signal(signal.SIGSTOP)
    burst(3000, 0.0)
    rec.send_signal(signal.SIGCONT)
    burst(200, 0.004)
    rec.send_signal(signal.SIGINT)
    assert rec.wait(20) == 0
    for n in nodes:
        n.destroy_node()
    r = BagReader(out)
    got = len(recorded(r, T.ACTUATOR_RUDDER))
    stats = r.recorder_info()
    print(f"two publishers frozen: published {sent}, recorded {got}, recorder reports "
          f"{stats['messages_dropped']} dropped")
    assert got < sent
    assert stats["messages_dropped"] == sent - got
    assert stats["gaps"] == {"/lauv/actuators/rudder": sent - got}
