"""`lauv replay --wait-for-subscribers S --consumers NODE`: the replay starts only once the named
node subscribes and is matched, whoever else (here an early subscriber standing in for the
recorder) was there first; so a consumer that comes late still gets every message."""
from __future__ import annotations

import time

import pytest

from conftest import wait_until

pytestmark = pytest.mark.ros

N = 100
TOPIC = "/lauv/actuators/rudder"


def _recording(path):
    from std_msgs.msg import Float64

    from lauv_msgs_py.bag import BagWriter
    from lauv_msgs_py.core.msgdef import spec_profile

    with BagWriter(path) as w:
        w.add_topic(TOPIC, "std_msgs/msg/Float64", [spec_profile(True, False, 10)])
        for k in range(N):
            w.write_message(TOPIC, Float64(data=float(k)), 10**12 + k * 10_000_000)


def test_replay_waits_for_the_named_consumer(rclpy_context, processes, tmp_path):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64

    rec = tmp_path / "r.mcap"
    _recording(rec)
    qos = QoSProfile(depth=500, reliability=ReliabilityPolicy.RELIABLE)
    early_node = Node("early_subscriber", namespace="/lauv", context=rclpy_context)
    early = []
    sub_early = early_node.create_subscription(Float64, TOPIC, lambda m: early.append(m.data), qos)
    ex = SingleThreadedExecutor(context=rclpy_context)
    ex.add_node(early_node)
    spin = lambda: ex.spin_once(timeout_sec=0.02)  # noqa: E731
    replay = processes.start("lauv", "replay", str(rec), "--wait-for-subscribers", "60",
                             "--consumers", "late_consumer")
    assert wait_until(lambda: sub_early.get_publisher_count() > 0, 30.0, spin)
    t_matched = time.monotonic()
    # the early subscriber is matched: a replay waiting for any subscriber would start now
    while time.monotonic() - t_matched < 1.5:      # the whole recording is 1 s long
        spin()
    assert early == [] and replay.poll() is None   # ... it did not: it waits for late_consumer
    late_node = Node("late_consumer", namespace="/lauv", context=rclpy_context)
    late = []
    late_node.create_subscription(Float64, TOPIC, lambda m: late.append(m.data), qos)
    ex.add_node(late_node)
    assert wait_until(lambda: replay.poll() is not None and len(late) == N, 60.0, spin), (len(late), replay.poll())
    assert replay.returncode == 0
    assert late == [float(k) for k in range(N)]
    assert early == late
    assert "consumers ready: late_consumer" in processes.log(0)
    ex.shutdown()
    late_node.destroy_node()
    early_node.destroy_node()


def test_consumers_need_a_wait(tmp_path, capsys):
    from lauv_bringup import replay as RP

    _recording(tmp_path / "r.mcap")
    assert RP.cli_main([str(tmp_path / "r.mcap"), "--consumers", "lauv_observer"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--consumers" in err and "wait_for_subscribers_s > 0" in err
    assert RP.cli_main([str(tmp_path / "r.mcap"), "--wait-for-subscribers", "1",
                        "--consumers", "bad name!"]) == 2
    assert RP.consumer_matches("lauv_observer", "lauv_observer", "/lauv")
    assert RP.consumer_matches("/lauv/lauv_observer", "lauv_observer", "/lauv")
    assert not RP.consumer_matches("/other/lauv_observer", "lauv_observer", "/lauv")
