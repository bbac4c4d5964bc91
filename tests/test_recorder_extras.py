"""Extra topics (names or globs, `extra_topics`) and every topic under the namespace
(`record_all`) are discovered at run time and recorded with their own types."""
from __future__ import annotations

import signal
import time

import pytest

pytestmark = pytest.mark.ros


def test_extra_topics_and_record_all(rclpy_context, processes, tmp_path):
    from rclpy.node import Node
    from std_msgs.msg import String

    from lauv_msgs_py.bag import BagError, BagReader

    a, b = tmp_path / "extras.mcap", tmp_path / "all.mcap"
    r1 = processes.start("lauv_recorder", "--ros-args", "-r", "__ns:=/lauv", "-p", f"output:={a}",
                         "-p", "extra_topics:=extra/* /other/thing", "-p", "discovery_period_s:=0.2")
    r2 = processes.start("lauv_recorder", "--ros-args", "-r", "__ns:=/lauv", "-r", "__node:=rec_all",
                         "-p", f"output:={b}", "-p", "record_all:=true", "-p", "discovery_period_s:=0.2")
    node = Node("extras_pub", context=rclpy_context)
    names = ["/lauv/extra/a", "/other/thing", "/lauv/not_extra"]
    pubs = {n: node.create_publisher(String, n, 10) for n in names}
    want = {a: {"/lauv/extra/a", "/other/thing"}, b: {"/lauv/extra/a", "/lauv/not_extra"}}

    def recorded(path):
        try:
            return {t for t, i in BagReader(path).topics.items() if i.message_count}
        except BagError:
            return set()

    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline and not all(want[p] <= recorded(p) for p in want):
        for n, p in pubs.items():
            p.publish(String(data=n))
        time.sleep(0.1)   # publishing period while the recorders discover the topics
    for r in (r1, r2):
        r.send_signal(signal.SIGINT)
        assert r.wait(20) == 0
    node.destroy_node()
    ra, rb = BagReader(a), BagReader(b)
    # the extras that had messages; a channel (0 messages) for every other subscribed topic
    # (and /diagnostics, a topic of the design: the two recorders' own statuses)
    assert {t for t, i in ra.topics.items() if i.message_count} - {"/diagnostics"} == {"/lauv/extra/a", "/other/thing"}
    assert "/lauv/not_extra" not in ra.topics and ra.count("/lauv/truth/odometry") == 0
    assert ra.topics["/lauv/truth/odometry"].type_name == "nav_msgs/msg/Odometry"
    assert {"/lauv/extra/a", "/lauv/not_extra"} <= set(rb.topics) and "/other/thing" not in rb.topics
    assert ra.topics["/other/thing"].type_name == "std_msgs/msg/String"
    assert "string data" in ra.topics["/other/thing"].schema_text
