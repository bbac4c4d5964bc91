"""The runner's "graph connected" check: every edge of lauv_bringup.graph must be matched at both
ends, from each node's own ``graph/matched`` counts (lauv_msgs_py.matched), not only visible in
the ROS graph."""
from __future__ import annotations

import json

import pytest

from conftest import wait_until
from lauv_bringup import graph
from lauv_bringup.graph import Edge

NS = "/lauv"


def _all_matched(edges):
    """The reports a fully matched graph gives."""
    need_r, need_w = graph._need(edges, NS)
    rep: dict = {}
    for (node, t), n in need_r.items():
        rep.setdefault(node, {"pub": {}, "sub": {}})["pub"][t] = n
    for (node, t), n in need_w.items():
        rep.setdefault(node, {"pub": {}, "sub": {}})["sub"][t] = n
    return rep


@pytest.mark.unit
def test_unmatched_names_each_end_below_its_count():
    edges = graph.expected_edges(lockstep=True)
    rep = _all_matched(edges)
    assert graph.unmatched(rep, edges, NS) == []
    # the observer's nav writer has four readers in the design; with three matched it is not done
    rep["lauv_observer"]["pub"]["/lauv/nav/odometry"] = 3
    # and the simulator's rudder reader has not matched its writer yet
    rep["lauv_simulator"]["sub"]["/lauv/actuators/rudder"] = 0
    out = graph.unmatched(rep, edges, NS)
    assert out == ["lauv_observer writer /lauv/nav/odometry: 3/4 readers matched",
                   "lauv_simulator reader /lauv/actuators/rudder: 0/1 writers matched"]
    assert graph.describe_unmatched(out).startswith("not matched: lauv_observer writer")
    # a node that has not reported yet counts as nothing matched; more readers than needed is fine
    del rep["lauv_recorder"]
    rep["lauv_observer"]["pub"]["/lauv/nav/odometry"] = 9
    out = graph.unmatched(rep, edges, NS)
    assert any(s.startswith("lauv_recorder reader /lauv/truth/odometry: 0/1") for s in out)
    assert not any(s.startswith("lauv_observer writer") for s in out)


@pytest.mark.unit
def test_needed_counts_follow_the_edge_list():
    edges = [Edge("a", "p", "s1"), Edge("a", "p", "s2"), Edge("a", "q", "s1"), Edge("/clock", "p", "s1")]
    readers, writers = graph._need(edges, NS)
    assert readers == {("p", "/lauv/a"): 2, ("q", "/lauv/a"): 1, ("p", "/clock"): 1}
    assert writers == {("s1", "/lauv/a"): 2, ("s2", "/lauv/a"): 1, ("s1", "/clock"): 1}


@pytest.mark.ros
def test_reporter_publishes_matched_counts_when_they_change(rclpy_context):
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64, String

    from lauv_msgs_py import matched
    from lauv_msgs_py.spin import LeanExecutor

    a = Node("match_a", namespace=NS, context=rclpy_context)
    b = Node("match_b", namespace=NS, context=rclpy_context)
    watcher = Node("match_watch", namespace=NS, context=rclpy_context)
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    a.create_publisher(Float64, "m/x", qos)
    matched.MatchReporter(a, period_s=0.05)
    matched.MatchReporter(b, period_s=0.05)   # one topic, several writers: the reader keeps each
    got: dict = {}
    watcher.create_subscription(String, matched.TOPIC,
                                lambda m: got.__setitem__(*matched.parse(m.data)), matched.READER_QOS)
    ex = [LeanExecutor(n) for n in (a, b, watcher)]

    def spin():
        for e in ex:
            e.spin_once(0.01)

    # nothing reads m/x yet: the report says 0 readers
    assert wait_until(lambda: "match_a" in got and "match_b" in got, 15.0, spin)
    assert got["match_b"] == {"pub": {}, "sub": {}}
    assert got["match_a"]["pub"] == {"/lauv/m/x": 0} and got["match_a"]["sub"] == {}
    b.create_subscription(Float64, "m/x", lambda m: None, qos)
    b.create_subscription(Float64, "m/x", lambda m: None, qos)
    assert wait_until(lambda: got["match_a"]["pub"].get("/lauv/m/x") == 2, 15.0, spin)
    assert matched.counts(b) == {"pub": {}, "sub": {"/lauv/m/x": 2}}   # both readers add up
    assert matched.parse("not json") is None and matched.parse(json.dumps({"node": "x"})) is None
    for n in (a, b, watcher):
        n.destroy_node()


@pytest.mark.ros
def test_reporter_slows_down_once_settled_and_speeds_up_at_a_change(rclpy_context):
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64

    from lauv_msgs_py import matched
    from lauv_msgs_py.spin import LeanExecutor

    a = Node("slow_a", namespace=NS, context=rclpy_context)
    b = Node("slow_b", namespace=NS, context=rclpy_context)
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    a.create_publisher(Float64, "s/x", qos)
    rep = matched.MatchReporter(a, period_s=0.05, settle_s=0.25, slow_period_s=0.5)
    ex = [LeanExecutor(n) for n in (a, b)]

    def spin():
        for e in ex:
            e.spin_once(0.01)

    assert rep.timer.timer_period_ns == 50_000_000
    # 5 unchanged checks later (0.25 s): checked every 0.5 s
    assert wait_until(lambda: rep.timer.timer_period_ns == 500_000_000, 15.0, spin)
    b.create_subscription(Float64, "s/x", lambda m: None, qos)
    # the next (slow) check sees the new reader, reports it and goes back to 0.05 s
    assert wait_until(lambda: (rep.last or {}).get("pub", {}).get("/lauv/s/x") == 1, 15.0, spin)
    assert rep.timer.timer_period_ns == 50_000_000
    for n in (a, b):
        n.destroy_node()
